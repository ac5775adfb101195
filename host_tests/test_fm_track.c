/* test_fm_track.c - mode-frequency tracker (include/gyrokit/fm_track.h).
 *
 * Expected values come from the signal definition (tones of exactly known frequency and
 * amplitude generated here), from the analog loop design (|Hf| = 1/sqrt(2) at the bandwidth,
 * step overshoot exp(-pi zeta/sqrt(1 - zeta^2))) and from textbook loop formulas, never from
 * the code under test. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "gyrokit/fm_track.h"
#include "unity.h"

void setUp(void) {}
void tearDown(void) {}

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* 1.2 s at 200 kHz; outputs at D = 10. Fits the Cortex-M test targets. */
#define NMAX 240000
#define OMAX (NMAX / 10 + 2)
static gk_real xs[NMAX], ys[NMAX];
static gk_fm_track_out outs[OMAX], outs2[OMAX];

#define FS 200000.0
#define F1 10450.123456789
#define F2 10140.654321987
#define BW 10.0

#if GK_REAL_IS_FLOAT
#define REL_ACC 2e-6
/* Signal generation: the phase is formed in double, cos/sin/log of the float build's
 * precision (the samples are floats; this keeps the suite fast on a float-only FPU). */
#define RCOS(x) ((double)cosf((float)(x)))
#define RSIN(x) ((double)sinf((float)(x)))
#define RLOG(x) ((double)logf((float)(x)))
#define RSQRT(x) ((double)sqrtf((float)(x)))
#else
#define REL_ACC 1e-7
#define RCOS(x) cos(x)
#define RSIN(x) sin(x)
#define RLOG(x) log(x)
#define RSQRT(x) sqrt(x)
#endif

/* ---- deterministic white Gaussian noise (xorshift64* + Box-Muller) ---- */
static uint64_t rng_s = 88172645463325252ull;
static double urand(void)
{
    rng_s ^= rng_s >> 12;
    rng_s ^= rng_s << 25;
    rng_s ^= rng_s >> 27;
    return ((double)((rng_s * 2685821657736338717ull) >> 11) + 0.5) / 9007199254740992.0;
}
static double grand(void)
{
    double u = urand(), v = urand();
    return RSQRT(-2.0 * RLOG(u)) * RCOS(2.0 * M_PI * v);
}
/* sigma of white noise giving snr_db for a tone of amplitude a (power a^2/2) */
static double sigma_for(double a, double snr_db)
{
    return sqrt(a * a / 2.0 / pow(10.0, snr_db / 10.0));
}

/* phase (rad) of a tone f at sample n, accurate: 2 pi frac(f n / fs) */
static double tone_phase(double f, long n)
{
    double turns = f / FS * (double)n;
    return 2.0 * M_PI * (turns - floor(turns));
}

static gk_fm_track_config make_cfg(unsigned decim, unsigned modes)
{
    gk_fm_track_config c;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_config_default(&c));
    c.fs_hz = (gk_real)FS;
    c.f_hz[0] = (gk_real)(F1 + 2.0); /* guesses off by a few Hz, inside the lock-in range */
    c.f_hz[1] = (gk_real)(F2 - 3.0);
    c.bw_hz = (gk_real)BW;
    c.decim = decim;
    c.modes = modes;
    return c;
}

/* Two independent tones, optional leakage, noise at snr_db (0: none). */
static void gen_pair(long n, double a1, double a2, double leak, double snr_db)
{
    long k;
    double s1 = snr_db > 0 ? sigma_for(a1, snr_db) : 0.0,
           s2 = snr_db > 0 ? sigma_for(a2, snr_db) : 0.0;
    for (k = 0; k < n; k++) {
        double m1 = a1 * RCOS(tone_phase(F1, k) + 0.3), m2 = a2 * RCOS(tone_phase(F2, k) + 1.1);
        xs[k] = (gk_real)(m1 + leak * m2 + s1 * grand());
        ys[k] = (gk_real)(m2 + leak * m1 + s2 * grand());
    }
}

static gk_status run(gk_fm_track *t, long n, gk_fm_track_out *o, size_t *nout)
{
    gk_fm_track_buf b;
    gk_status st;
    b.out = o;
    b.cap = OMAX;
    st = gk_fm_track_process(t, xs, t->modes == 2u ? ys : NULL, (size_t)n, &b);
    TEST_ASSERT_EQUAL_UINT((unsigned)n, (unsigned)b.n_used);
    *nout = b.n_out;
    return st;
}

static double mean_f(const gk_fm_track_out *o, size_t k0, size_t k1, int mode)
{
    double s = 0;
    size_t k;
    for (k = k0; k < k1; k++) s += (double)o[k].f_hz[mode];
    return s / (double)(k1 - k0);
}

/* bit-identical outputs (fields compared: the struct may have padding) */
static void assert_same_outputs(const gk_fm_track_out *a, const gk_fm_track_out *b, size_t n)
{
    size_t k;
    for (k = 0; k < n; k++) {
        TEST_ASSERT_EQUAL_MEMORY(a[k].f_hz, b[k].f_hz, sizeof a[k].f_hz);
        TEST_ASSERT_EQUAL_MEMORY(a[k].df_hz, b[k].df_hz, sizeof a[k].df_hz);
        TEST_ASSERT_EQUAL_MEMORY(a[k].amp, b[k].amp, sizeof a[k].amp);
        TEST_ASSERT_EQUAL_INT(a[k].lock[0], b[k].lock[0]);
        TEST_ASSERT_EQUAL_INT(a[k].lock[1], b[k].lock[1]);
        TEST_ASSERT_EQUAL_INT(a[k].locked, b[k].locked);
    }
}

static void test_defaults_and_design(void)
{
    gk_fm_track_config c = make_cfg(10u, 2u);
    gk_fm_track t;
    gk_fm_track_info in;
    double z = 0.70710678118654752, wn = 2.0 * M_PI * BW, T = 10.0 / FS, a;
    TEST_ASSERT_EQUAL_UINT(10u, c.decim);
    TEST_ASSERT_EQUAL_UINT(2u, c.modes);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_init(&t, &c));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_design(&t, &in));
    /* zeta = 1/sqrt(2): wn^2/(s^2 + sqrt2 wn s + wn^2) is a Butterworth, corner = fn */
    TEST_ASSERT_DOUBLE_WITHIN(1e-5 * BW, BW, (double)in.fn_hz);
    TEST_ASSERT_DOUBLE_WITHIN(1e-3, 20000.0, (double)in.fout_hz);
    /* noise bandwidth wn (zeta + 1/(4 zeta))/2 = 0.5303 wn */
    TEST_ASSERT_DOUBLE_WITHIN(1e-4 * 33.32, 0.5 * wn * (z + 0.25 / z), (double)in.noise_bw_hz);
    TEST_ASSERT_DOUBLE_WITHIN(1e-4 * BW, 2.0 * z * BW, (double)in.lock_in_hz);
    TEST_ASSERT_DOUBLE_WITHIN(1e-3, 5000.0, (double)in.hold_hz);
    /* gains of the pole-mapped loop: 1 - Kp = exp(-2 zeta wn T) */
    a = exp(-z * wn * T);
    TEST_ASSERT_DOUBLE_WITHIN(1e-5 * (1 - a * a), 1.0 - a * a, (double)in.kp);
    TEST_ASSERT_DOUBLE_WITHIN(1e-4 * in.ki, 1.0 + a * a - 2.0 * a * cos(wn * sqrt(1 - z * z) * T),
                              (double)in.ki);
    /* |boxcar| at the image 2 f: |sin(2 pi f D/fs)/(D sin(2 pi f/fs))| */
    TEST_ASSERT_DOUBLE_WITHIN(
        1e-4, fabs(sin(2 * M_PI * (F1 + 2.0) * 10 / FS) / (10 * sin(2 * M_PI * (F1 + 2.0) / FS))),
        (double)in.image_gain);
}

static void test_bad_configs_rejected(void)
{
    gk_fm_track t, before;
    gk_fm_track_config c0 = make_cfg(10u, 2u), c;
    memset(&t, 0x5a, sizeof t);
    memcpy(&before, &t, sizeof t);
#define REJECT(stmt)                                                                               \
    do {                                                                                           \
        c = c0;                                                                                    \
        stmt;                                                                                      \
        TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_fm_track_init(&t, &c));                              \
        TEST_ASSERT_EQUAL_MEMORY(&before, &t, sizeof t);                                           \
    } while (0)
    REJECT(c.fs_hz = (gk_real)NAN);
    REJECT(c.fs_hz = 0);
    REJECT(c.f_hz[0] = (gk_real)INFINITY);
    REJECT(c.f_hz[1] = -1);
    REJECT(c.f_hz[1] = (gk_real)(FS / 2));
    REJECT(c.bw_hz = 0);
    REJECT(c.bw_hz = (gk_real)(FS / 10 / 19)); /* above fout/20 */
    REJECT(c.damping = (gk_real)0.2);
    REJECT(c.damping = (gk_real)1.0);
    REJECT(c.amp_min = -1);
    REJECT(c.decim = 0u);
    REJECT(c.decim = GK_FM_TRACK_DECIM_MAX + 1u);
    REJECT(c.modes = 0u);
    REJECT(c.modes = 3u);
    REJECT(c.decim = 1u);                /* no image attenuation at D = 1 */
    REJECT(c.f_hz[0] = (gk_real)5000.0); /* 2f = fout/2: image gain 1/(10 sin(pi/20)) = 0.64 */
#undef REJECT
    /* f_hz[1] is not used with one mode */
    c = c0;
    c.modes = 1u;
    c.f_hz[1] = (gk_real)NAN;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_init(&t, &c));
    /* config inside the instance */
    memcpy(&before, &t, sizeof t);
    TEST_ASSERT_EQUAL_INT(GK_E_ALIAS,
                          gk_fm_track_init(&t, (const gk_fm_track_config *)(const void *)&t));
    TEST_ASSERT_EQUAL_MEMORY(&before, &t, sizeof t);
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_fm_track_init(NULL, &c));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_fm_track_init(&t, NULL));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_fm_track_config_default(NULL));
}

static void test_not_init_nulls_alias_buffer(void)
{
    gk_fm_track t;
    gk_fm_track_config c = make_cfg(10u, 2u);
    gk_fm_track_buf b;
    gk_fm_track_info in;
    gk_real f;
    gk_fm_track_lock lk;
    int ready;
    memset(&t, 0, sizeof t);
    b.out = outs;
    b.cap = 4;
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_fm_track_process(&t, xs, ys, 10, &b));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_fm_track_reset(&t));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_fm_track_design(&t, &in));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_fm_track_get(&t, 0, &f, NULL, &lk));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_init(&t, &c));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_fm_track_process(NULL, xs, ys, 10, &b));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_fm_track_process(&t, xs, ys, 10, NULL));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_fm_track_process(&t, NULL, ys, 10, &b));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_fm_track_process(&t, xs, NULL, 10, &b));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_fm_track_sample(&t, 0, 0, NULL, &ready));
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_fm_track_get(&t, 2, &f, NULL, NULL));
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_fm_track_phase(&t, 2, &f, NULL));
    /* corrupted state is caught */
    t.blk_left = 0u;
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_fm_track_process(&t, xs, ys, 10, &b));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_init(&t, &c));
    /* output buffer overlapping the instance or the input; too small a buffer */
    memset(xs, 0, 40 * sizeof xs[0]);
    memset(ys, 0, 40 * sizeof ys[0]);
    b.out = (gk_fm_track_out *)(void *)&t;
    b.cap = 1;
    TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_fm_track_process(&t, xs, ys, 10, &b));
    b.out = (gk_fm_track_out *)(void *)xs;
    TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_fm_track_process(&t, xs, ys, 10, &b));
    b.out = outs;
    b.cap = 3;
    TEST_ASSERT_EQUAL_INT(GK_E_BUFFER, gk_fm_track_process(&t, xs, ys, 40, &b));
    TEST_ASSERT_EQUAL_UINT(0u, (unsigned)b.n_used);
    TEST_ASSERT_EQUAL_UINT(10u, t.blk_left);
    b.cap = 4;
    TEST_ASSERT_EQUAL_INT(GK_W_NOT_SETTLED, gk_fm_track_process(&t, xs, ys, 40, &b));
    TEST_ASSERT_EQUAL_UINT(4u, (unsigned)b.n_out);
    TEST_ASSERT_EQUAL_INT(GK_FM_TRACK_ACQUIRING, outs[3].lock[0]);
}

/* Item 2: steady state at 80 dB SNR, two modes, and the split. */
static void test_steady_state_accuracy(void)
{
    gk_fm_track t;
    gk_fm_track_config c = make_cfg(10u, 2u);
    gk_fm_track_info in;
    size_t nout, k, k0, first_lock = 0;
    double e1, e2, es, lock_t;
    gk_status st;
    gen_pair(NMAX, 1.0, 0.8, 0.0, 80.0);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_init(&t, &c));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_design(&t, &in));
    st = run(&t, NMAX, outs, &nout);
    TEST_ASSERT_EQUAL_INT(GK_W_NOT_SETTLED, st); /* the call includes the acquisition */
    TEST_ASSERT_EQUAL_UINT(NMAX / 10, (unsigned)nout);
    for (k = 0; k < nout && !outs[k].locked; k++) {
    }
    first_lock = k;
    lock_t = (double)(first_lock + 1) * 10.0 / FS;
    /* lock declared after the indicator's designed time, and within a few settling times */
    TEST_ASSERT_TRUE(lock_t >= 0.9 * (double)in.lock_s);
    TEST_ASSERT_TRUE(lock_t <= 2.0 * (double)in.settle_s);
    for (k = first_lock; k < nout; k++) TEST_ASSERT_EQUAL_INT(1, outs[k].locked); /* no loss */
    TEST_ASSERT_EQUAL_INT(GK_FM_TRACK_ACQUIRING, outs[0].lock[0]);
    /* a further call while locked: GK_OK */
    {
        gk_fm_track_buf b;
        b.out = outs2;
        b.cap = OMAX;
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_process(&t, xs, ys, 1000, &b));
    }
    k0 = nout / 2; /* 0.6 s after start: > 3 settling times */
    e1 = (mean_f(outs, k0, nout, 0) - F1) / F1;
    e2 = (mean_f(outs, k0, nout, 1) - F2) / F2;
    {
        /* split from the offsets (full precision in float) and the guesses */
        double sd = 0;
        for (k = k0; k < nout; k++) sd += (double)outs[k].df_hz[1] - (double)outs[k].df_hz[0];
        sd /= (double)(nout - k0);
        es = (sd + ((double)c.f_hz[1] - (double)c.f_hz[0])) - (F2 - F1);
    }
    TEST_ASSERT_DOUBLE_WITHIN(REL_ACC, 0.0, e1);
    TEST_ASSERT_DOUBLE_WITHIN(REL_ACC, 0.0, e2);
    TEST_ASSERT_DOUBLE_WITHIN(REL_ACC * F1, 0.0, es); /* split, same absolute budget */
    /* every single output, not just the mean, is within 20x the budget */
    for (k = k0; k < nout; k++) {
        TEST_ASSERT_DOUBLE_WITHIN(20 * REL_ACC * F1, F1, (double)outs[k].f_hz[0]);
        TEST_ASSERT_DOUBLE_WITHIN(20 * REL_ACC * F2, F2, (double)outs[k].f_hz[1]);
    }
    /* amplitudes: 1 and 0.8 within 1e-3 */
    TEST_ASSERT_DOUBLE_WITHIN(1e-3, 1.0, (double)outs[nout - 1].amp[0]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-3, 0.8, (double)outs[nout - 1].amp[1]);
}

/* Item 2: FM inside the loop bandwidth follows the designed response. */
static void test_fm_response_at_bandwidth(void)
{
    static const double fms[3] = {BW / 2, BW, 2 * BW};
    int i;
    for (i = 0; i < 3; i++) {
        const double fm = fms[i], dev = 1.0;
        gk_fm_track t;
        gk_fm_track_config c = make_cfg(10u, 2u);
        size_t nout, k, k0, per = (size_t)(20000.0 / fm + 0.5), nk;
        double sc = 0, ss = 0, mean = 0, mag, want, x2;
        long n;
        for (n = 0; n < NMAX; n++) {
            double ph = tone_phase(F1, n) + dev / fm * RSIN(2 * M_PI * fm * (double)n / FS);
            xs[n] = (gk_real)RCOS(ph);
            ys[n] = (gk_real)(0.8 * RCOS(tone_phase(F2, n)));
        }
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_init(&t, &c));
        (void)run(&t, NMAX, outs, &nout);
        /* whole modulation periods after 0.2 s */
        k0 = 4000;
        nk = ((nout - k0) / per) * per;
        for (k = k0; k < k0 + nk; k++) mean += (double)outs[k].f_hz[0];
        mean /= (double)nk;
        for (k = k0; k < k0 + nk; k++) {
            /* output k averages the frequency over samples up to (k+1) D - 1 */
            double tk = (double)((k + 1) * 10) / FS;
            sc += ((double)outs[k].f_hz[0] - mean) * RCOS(2 * M_PI * fm * tk);
            ss += ((double)outs[k].f_hz[0] - mean) * RSIN(2 * M_PI * fm * tk);
        }
        mag = 2.0 * sqrt(sc * sc + ss * ss) / (double)nk / dev;
        /* analog design |wn^2/(s^2 + sqrt2 wn s + wn^2)| = 1/sqrt(1 + (f/bw)^4) */
        x2 = (fm / BW) * (fm / BW);
        want = 1.0 / sqrt(1.0 + x2 * x2);
        TEST_ASSERT_DOUBLE_WITHIN(0.5, 20 * log10(want), 20 * log10(mag));
        if (i == 1) TEST_ASSERT_DOUBLE_WITHIN(0.1, -3.0103, 20 * log10(mag));
        TEST_ASSERT_DOUBLE_WITHIN(1e-3, F1, mean);
    }
}

/* Step inside the lock-in range: no loss of lock, designed overshoot, settles. */
static void test_frequency_step(void)
{
    gk_fm_track t;
    gk_fm_track_config c = make_cfg(10u, 1u);
    gk_fm_track_info in;
    const double step = 5.0;  /* Hz, < lock-in 14.1 Hz */
    const long nstep = 60000; /* 0.3 s */
    double ph = 0, peak = 0, overshoot, ts;
    size_t nout, k, kst = (size_t)(nstep / 10), kset;
    long n;
    c.f_hz[0] = (gk_real)F1;
    for (n = 0; n < NMAX; n++) {
        double f = F1 + (n >= nstep ? step : 0.0);
        xs[n] = (gk_real)RCOS(ph);
        ph += 2 * M_PI * f / FS;
        if (ph > 2 * M_PI) ph -= 2 * M_PI;
    }
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_init(&t, &c));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_design(&t, &in));
    (void)run(&t, NMAX, outs, &nout);
    for (k = kst - 100; k < nout; k++) {
        TEST_ASSERT_EQUAL_INT(GK_FM_TRACK_LOCKED, outs[k].lock[0]);
        if ((double)outs[k].f_hz[0] - F1 > peak) peak = (double)outs[k].f_hz[0] - F1;
    }
    overshoot = peak / step - 1.0;
    /* exp(-pi zeta / sqrt(1 - zeta^2)) = 4.32 % for zeta = 1/sqrt(2) */
    TEST_ASSERT_DOUBLE_WITHIN(0.01, exp(-M_PI), overshoot);
    /* within 1e-3 of the step after the documented settling time, and stays there */
    ts = (double)in.settle_s;
    kset = kst + (size_t)(ts * 20000.0) + 1;
    TEST_ASSERT_TRUE(kset < nout);
    for (k = kset; k < nout; k++)
        TEST_ASSERT_DOUBLE_WITHIN(1e-3 * step + 20 * REL_ACC * F1, F1 + step,
                                  (double)outs[k].f_hz[0]);
}

/* Amplitude changes do not disturb the frequency; losing the signal is reported, and the
 * loop relocks when it returns. */
static void test_amplitude_and_signal_loss(void)
{
    gk_fm_track t;
    gk_fm_track_config c = make_cfg(10u, 1u);
    size_t nout, k;
    long n;
    const long n1 = 60000, n2 = 120000, n3 = 150000;
    int lost = 0, relocked = 0;
    double sig = sigma_for(1.0, 80.0);
    c.f_hz[0] = (gk_real)F1;
    c.amp_min = (gk_real)0.01;
    rng_s = 1234567u;
    for (n = 0; n < NMAX; n++) {
        double a = n < n1 ? 1.0 : n < n2 ? 0.1 : n < n3 ? 0.0 : 0.5;
        xs[n] = (gk_real)(a * RCOS(tone_phase(F1, n)) + sig * grand());
    }
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_init(&t, &c));
    (void)run(&t, NMAX, outs, &nout);
    /* amplitude step 1 -> 0.1 at 0.3 s: still locked, frequency undisturbed, amplitude 0.1 */
    for (k = (size_t)(n1 / 10) - 10; k < (size_t)(n2 / 10); k++) {
        TEST_ASSERT_EQUAL_INT(GK_FM_TRACK_LOCKED, outs[k].lock[0]);
        TEST_ASSERT_DOUBLE_WITHIN(1e-6 * F1 + 20 * REL_ACC * F1, F1, (double)outs[k].f_hz[0]);
    }
    TEST_ASSERT_DOUBLE_WITHIN(1e-3, 0.1, (double)outs[n2 / 10 - 1].amp[0]);
    /* signal removed at 0.6 s: below amp_min -> LOST at the first output */
    TEST_ASSERT_EQUAL_INT(GK_FM_TRACK_LOST, outs[n2 / 10 + 1].lock[0]);
    for (k = (size_t)(n2 / 10) + 1; k < (size_t)(n3 / 10); k++)
        if (outs[k].lock[0] == GK_FM_TRACK_LOST) lost++;
    TEST_ASSERT_EQUAL_INT((int)(n3 / 10 - n2 / 10 - 1), lost);
    /* back at 0.75 s with amplitude 0.5: relocks */
    for (k = (size_t)(n3 / 10); k < nout; k++)
        if (outs[k].lock[0] == GK_FM_TRACK_LOCKED) relocked = 1;
    TEST_ASSERT_TRUE(relocked);
    TEST_ASSERT_EQUAL_INT(GK_FM_TRACK_LOCKED, outs[nout - 1].lock[0]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-3, 0.5, (double)outs[nout - 1].amp[0]);
    TEST_ASSERT_DOUBLE_WITHIN(20 * REL_ACC * F1, F1, (double)outs[nout - 1].f_hz[0]);
}

/* Without amp_min, a noise-only input is detected by the phase-error indicator. */
static void test_noise_only_not_locked(void)
{
    gk_fm_track t;
    gk_fm_track_config c = make_cfg(10u, 1u);
    size_t nout, k;
    long n;
    int locked = 0;
    for (n = 0; n < 100000; n++) xs[n] = (gk_real)grand();
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_init(&t, &c));
    TEST_ASSERT_EQUAL_INT(GK_W_NOT_SETTLED, run(&t, 100000, outs, &nout));
    for (k = 0; k < nout; k++) locked += outs[k].locked;
    TEST_ASSERT_EQUAL_INT(0, locked);
}

/* Results do not depend on how the caller splits its blocks (hot path vs general path).
 * Outputs of one call over the record == outputs of calls of 1..37 samples == the sample call;
 * amp scales both pickoffs (1e16: the squared Goertzel states pass the whole-block path's limit
 * test, so blocks are redone on the general path). */
static void split_equals_single_call(double amp)
{
    gk_fm_track a, b;
    gk_fm_track_config c = make_cfg(10u, 2u);
    gk_fm_track_buf bf;
    size_t na, nb = 0, i = 0, step = 1;
    gen_pair(40000, amp, 0.8 * amp, 0.1, 80.0);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_init(&a, &c));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_init(&b, &c));
    (void)run(&a, 40000, outs, &na);
    while (i < 40000) {
        size_t m = step;
        if (m > 40000 - i) m = 40000 - i;
        bf.out = outs2 + nb;
        bf.cap = OMAX - nb;
        TEST_ASSERT_TRUE(gk_fm_track_process(&b, xs + i, ys + i, m, &bf) >= 0);
        TEST_ASSERT_EQUAL_UINT((unsigned)m, (unsigned)bf.n_used);
        nb += bf.n_out;
        i += m;
        step = (step * 7 + 3) % 37 + 1; /* 1..37 samples per call */
    }
    TEST_ASSERT_EQUAL_UINT((unsigned)na, (unsigned)nb);
    assert_same_outputs(outs, outs2, na);
    /* the single-sample call too */
    {
        int ready;
        size_t k = 0;
        gk_fm_track_out o;
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_reset(&b));
        for (i = 0; i < 40000; i++) {
            TEST_ASSERT_TRUE(gk_fm_track_sample(&b, xs[i], ys[i], &o, &ready) >= 0);
            if (ready) {
                assert_same_outputs(&outs[k], &o, 1);
                k++;
            }
        }
        TEST_ASSERT_EQUAL_UINT((unsigned)na, (unsigned)k);
    }
}

static void test_block_split_equals_single_call(void) { split_equals_single_call(1.0); }

static void test_block_split_equals_single_call_large(void) { split_equals_single_call(1e16); }

/* A NaN stops processing at its index; replacing it and continuing gives the clean run. */
static void test_nan_consumption(void)
{
    gk_fm_track b;
    gk_fm_track_config c = make_cfg(10u, 2u);
    gk_fm_track_buf bf;
    const size_t bad = 12345;
    gk_real keep;
    size_t na, nb;
    gen_pair(30000, 1.0, 0.8, 0.0, 80.0);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_init(&b, &c));
    keep = ys[bad];
    ys[bad] = (gk_real)NAN;
    bf.out = outs2;
    bf.cap = OMAX;
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID, gk_fm_track_process(&b, xs, ys, 30000, &bf));
    TEST_ASSERT_EQUAL_UINT((unsigned)bad, (unsigned)bf.n_used);
    TEST_ASSERT_EQUAL_UINT((unsigned)(bad / 10), (unsigned)bf.n_out);
    nb = bf.n_out;
    ys[bad] = keep;
    xs[bad + 5] = (gk_real)INFINITY; /* a second bad sample, in x */
    bf.out = outs2 + nb;
    bf.cap = OMAX - nb;
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID,
                          gk_fm_track_process(&b, xs + bad, ys + bad, 30000 - bad, &bf));
    TEST_ASSERT_EQUAL_UINT(5u, (unsigned)bf.n_used);
    nb += bf.n_out;
    xs[bad + 5] = (gk_real)RCOS(tone_phase(F1, (long)bad + 5) + 0.3); /* stand-in value */
    /* reference: one clean run over the same (repaired) input */
    {
        gk_fm_track ref;
        size_t nr;
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_init(&ref, &c));
        (void)run(&ref, 30000, outs, &nr); /* clean reference with the same stand-in */
        na = nr;
    }
    bf.out = outs2 + nb;
    bf.cap = OMAX - nb;
    TEST_ASSERT_TRUE(gk_fm_track_process(&b, xs + bad + 5, ys + bad + 5, 30000 - bad - 5, &bf) >=
                     0);
    nb += bf.n_out;
    TEST_ASSERT_EQUAL_UINT((unsigned)na, (unsigned)nb);
    assert_same_outputs(outs, outs2, na);
}

/* Huge finite samples: GK_E_OVERFLOW, nothing of the block segment consumed. */
static void test_overflow(void)
{
    gk_fm_track t;
    gk_fm_track_config c = make_cfg(10u, 1u);
    gk_fm_track_buf bf;
    long n;
    for (n = 0; n < 100; n++) xs[n] = (gk_real)RCOS(tone_phase(F1, n));
    xs[57] = GK_REAL_MAX;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_init(&t, &c));
    bf.out = outs;
    bf.cap = OMAX;
    TEST_ASSERT_EQUAL_INT(GK_E_OVERFLOW, gk_fm_track_process(&t, xs, NULL, 100, &bf));
    TEST_ASSERT_EQUAL_UINT(50u, (unsigned)bf.n_used);
    TEST_ASSERT_EQUAL_UINT(5u, (unsigned)bf.n_out);
    TEST_ASSERT_EQUAL_UINT(10u, t.blk_left);
}

/* Near matching: each pickoff carries 30 % of the other mode; split 5 bw. The means over
 * whole beat periods stay within the budget, the beat ripple is r * split * |Hf(split)|. */
static void test_leakage_separation(void)
{
    gk_fm_track t;
    gk_fm_track_config c = make_cfg(10u, 2u);
    size_t nout, k, k0 = 6000, per, nk;
    const double r = 0.3, fa = 10000.0, fb = 10050.0; /* split 50 Hz = 5 bw */
    double mean_a = 0, mean_b = 0, lo = 1e30, hi = -1e30, want, x2;
    long n;
    for (n = 0; n < NMAX; n++) {
        double m1 = RCOS(tone_phase(fa, n)), m2 = 0.9 * RCOS(tone_phase(fb, n) + 1.0);
        xs[n] = (gk_real)(m1 + r * m2);
        ys[n] = (gk_real)(m2 + r * m1);
    }
    c.f_hz[0] = (gk_real)(fa + 1.0);
    c.f_hz[1] = (gk_real)(fb - 1.0);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_init(&t, &c));
    (void)run(&t, NMAX, outs, &nout);
    per = 400; /* one beat period (1/50 s) at 20 kHz */
    nk = ((nout - k0) / per) * per;
    for (k = k0; k < k0 + nk; k++) {
        mean_a += (double)outs[k].f_hz[0];
        mean_b += (double)outs[k].f_hz[1];
        if ((double)outs[k].f_hz[0] < lo) lo = (double)outs[k].f_hz[0];
        if ((double)outs[k].f_hz[0] > hi) hi = (double)outs[k].f_hz[0];
        TEST_ASSERT_EQUAL_INT(1, outs[k].locked);
    }
    mean_a /= (double)nk;
    mean_b /= (double)nk;
    TEST_ASSERT_DOUBLE_WITHIN(REL_ACC * fa, fa, mean_a);
    TEST_ASSERT_DOUBLE_WITHIN(REL_ACC * fb, fb, mean_b);
    /* ripple: instantaneous frequency of 1 + (r 0.9) e^{j 2 pi split t} swings by about
     * r' split, then the loop's |Hf| = 1/sqrt(1 + 25^2) */
    x2 = 25.0;
    want = r * 0.9 * (fb - fa) / sqrt(1.0 + x2 * x2);
    TEST_ASSERT_DOUBLE_WITHIN(0.3 * want, want, 0.5 * (hi - lo));
}

/* One mode (TFG drive pickoff): the reference phase at the next sample is continuous and
 * equal to the drive phase. */
static void test_single_mode_drive_phase(void)
{
    gk_fm_track t;
    gk_fm_track_config c = make_cfg(20u, 1u);
    gk_fm_track_buf bf;
    gk_real turns, f;
    const double fd = 4000.0, ph0 = 0.7;
    long n, total = 100000;
    double want, d;
    c.f_hz[0] = (gk_real)(fd + 3.0);
    c.bw_hz = (gk_real)20.0;
    for (n = 0; n < total; n++) xs[n] = (gk_real)(0.2 * RCOS(tone_phase(fd, n) + ph0));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_init(&t, &c));
    bf.out = outs;
    bf.cap = OMAX;
    TEST_ASSERT_EQUAL_INT(GK_W_NOT_SETTLED,
                          gk_fm_track_process(&t, xs, NULL, (size_t)total - 7, &bf));
    TEST_ASSERT_EQUAL_INT(1, outs[bf.n_out - 1].locked);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_phase(&t, 0, &turns, &f));
    TEST_ASSERT_DOUBLE_WITHIN(REL_ACC * fd * 20, fd, (double)f);
    want = fd * (double)(total - 7) / FS + ph0 / (2 * M_PI);
    want -= floor(want);
    d = (double)turns - want;
    d -= floor(d + 0.5);
    TEST_ASSERT_DOUBLE_WITHIN(1e-3, 0.0, d);
}

/* Reset gives exactly the run after init. */
static void test_reset_repeats(void)
{
    gk_fm_track t;
    gk_fm_track_config c = make_cfg(10u, 2u);
    size_t na, nb;
    gen_pair(20000, 1.0, 0.8, 0.0, 80.0);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_init(&t, &c));
    (void)run(&t, 20000, outs, &na);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_track_reset(&t));
    (void)run(&t, 20000, outs2, &nb);
    TEST_ASSERT_EQUAL_UINT((unsigned)na, (unsigned)nb);
    assert_same_outputs(outs, outs2, na);
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_defaults_and_design);
    RUN_TEST(test_bad_configs_rejected);
    RUN_TEST(test_not_init_nulls_alias_buffer);
    RUN_TEST(test_steady_state_accuracy);
    RUN_TEST(test_fm_response_at_bandwidth);
    RUN_TEST(test_frequency_step);
    RUN_TEST(test_amplitude_and_signal_loss);
    RUN_TEST(test_noise_only_not_locked);
    RUN_TEST(test_block_split_equals_single_call);
    RUN_TEST(test_block_split_equals_single_call_large);
    RUN_TEST(test_nan_consumption);
    RUN_TEST(test_overflow);
    RUN_TEST(test_leakage_separation);
    RUN_TEST(test_single_mode_drive_phase);
    RUN_TEST(test_reset_repeats);
    return UNITY_END();
}
