/* test_tfg.c - TFG sense demodulator and capacitance linearisation (include/gyrokit/tfg.h).
 *
 * Expected values come from the definition (A cos + B sin -> scale*A, scale*B), from the
 * analog Butterworth promise 1/sqrt(1 + (f/fc)^(2N)) and from textbook step-response facts,
 * never from the code under test. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "gyrokit/tfg.h"
#include "unity.h"

void setUp(void) {}
void tearDown(void) {}

#ifndef M_SQRT1_2
#define M_SQRT1_2 0.70710678118654752440
#endif
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* Buffers sized to what the tests need, so that the suite also fits a Cortex-M target
 * (7.5 MB double, 3.8 MB float): NMAX input samples / outputs per run (the longest runs are
 * 0.2 s at 1 MHz; D = 1 runs need as many outputs as inputs), RMAX reference samples (the
 * external-reference test: 0.15 s at 1 MHz), NOUT2 outputs of the second instance in the
 * comparison tests (at most 15000: 0.15 s at 1 MHz with D = 10). */
#define NMAX 200000
#define RMAX 150000
#define NOUT2 20000
static gk_real xin[NMAX];
static gk_real rin[RMAX], qin[RMAX];
static gk_real orate[NMAX], oquad[NMAX];
static gk_real orate2[NOUT2], oquad2[NOUT2];

/* Arithmetic noise floor of the demodulator relative to the input amplitude: inside an NCO
 * segment (<= GK_TFG_NCO_RESEED = 64 samples) the float Horner mixing sum (D steps) and the
 * chained flush phasor (at most 64/D advances) accumulate at most ~(D + 64/D) * 3 eps <=
 * 65 * 3 eps of phase/amplitude error (2.3e-5, nothing is carried over to the next segment)
 * and the filter adds eps-level rounding; double is ~1e-13. Tolerances below
 * are built on this floor with a 2-4x margin. */
#if GK_REAL_IS_FLOAT
#define FLOOR_REL 5e-5
#else
#define FLOOR_REL 1e-10
#endif

#include "tfg_calls.h"

static gk_tfg_demod_config cfg_make(double fs, double f0, double phase, double fc, int order,
                                    unsigned decim, double scale)
{
    gk_tfg_demod_config c;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_config_default(&c));
    c.fs_hz = (gk_real)fs;
    c.f0_hz = (gk_real)f0;
    c.phase_rad = (gk_real)phase;
    c.cutoff_hz = (gk_real)fc;
    c.order = order;
    c.decim = decim;
    c.scale = (gk_real)scale;
    return c;
}

/* Cycles of a tone of ratio r = f/fs at sample i, reduced to [0, 1): in double (one multiply
 * and a floor, exact to i r 1.1e-16 cycles: 4e-12 after 4e6 samples at r = 0.01). */
static double cycles(double i, double r)
{
    double c = i * r;
    return c - floor(c);
}

/* cos/sin(2 pi cyc + phase), evaluated in the real type under test: in the float build the
 * angle is rounded to float (|angle| < 2 pi + 4.1 -> error <= 4.8e-7 rad, i.e. 4.8e-7 of the
 * amplitude, 100x below the float floor FLOOR_REL), which also keeps the test fast on an FPU
 * without double precision (Cortex-M4F: double trigonometry is emulated); double build: all
 * double, as accurate as double allows. */
static void cis(double cyc, double phase, double *c, double *s)
{
#if GK_REAL_IS_FLOAT
    float th = 6.28318531f * (float)cyc + (float)phase;
    *c = (double)cosf(th);
    *s = (double)sinf(th);
#else
    double th = 2.0 * M_PI * cyc + phase;
    *c = cos(th);
    *s = sin(th);
#endif
}

/* x[i] = A cos(th) + B sin(th), th = 2 pi f (i0 + i)/fs + phase, with exact phase reduction
 * (see cycles and cis) so the input itself is as accurate as the real type allows. */
static void make_tone_at(gk_real *x, size_t i0, size_t n, double fs, double f, double phase,
                         double A, double B)
{
    size_t i;
    for (i = 0; i < n; i++) {
        double c, s;
        cis(cycles((double)(i0 + i), f / fs), phase, &c, &s);
        x[i] = (gk_real)(A * c + B * s);
    }
}

static void make_tone(size_t n, double fs, double f, double phase, double A, double B)
{
    TEST_ASSERT_TRUE(n <= NMAX);
    make_tone_at(xin, 0, n, fs, f, phase, A, B);
}

static size_t run_all(gk_tfg_demod *d, size_t n)
{
    size_t no = 0, used = 0;
    TEST_ASSERT_EQUAL_INT(GK_OK, proc8(d, xin, n, orate, oquad, NMAX, &no, &used));
    TEST_ASSERT_EQUAL_UINT((unsigned)n, (unsigned)used);
    return no;
}

static double promise(double f, double fc, int order)
{
    return 1.0 / sqrt(1.0 + pow(f / fc, 2.0 * order));
}

static void test_defaults(void)
{
    gk_tfg_demod_config c;
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_tfg_demod_config_default(NULL));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_config_default(&c));
    TEST_ASSERT_EQUAL_INT(4, c.order);
    TEST_ASSERT_EQUAL_UINT(1u, c.decim);
    TEST_ASSERT_DOUBLE_WITHIN(0.0, 100.0, (double)c.cutoff_hz);
    TEST_ASSERT_DOUBLE_WITHIN(0.0, 1.0, (double)c.scale);
    TEST_ASSERT_DOUBLE_WITHIN(1e-9, 1e-3, (double)c.settle_tol);
}

static void test_bad_configs_rejected(void)
{
    gk_tfg_demod d, keep, keep2;
    gk_tfg_demod_config good = cfg_make(1e6, 10e3, 0.0, 100.0, 4, 10, 1.0), c;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &good));
    keep = d;
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_tfg_demod_init(NULL, &good));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_tfg_demod_init(&d, NULL));
    c = good;
    c.fs_hz = (gk_real)NAN;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
    c = good;
    c.f0_hz = (gk_real)INFINITY;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
    c = good;
    c.phase_rad = (gk_real)NAN;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
    c = good;
    c.scale = (gk_real)-INFINITY;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
    c = good;
    c.cutoff_hz = (gk_real)NAN;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
    c = good;
    c.fs_hz = 0;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
    c = good;
    c.fs_hz = -1;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
    c = good;
    c.f0_hz = 0;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
    c = good;
    c.f0_hz = 500e3; /* exactly Nyquist */
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
    c = good;
    c.f0_hz = 600e3;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
    c = good;
    c.cutoff_hz = 0;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
    c = good;
    c.order = 0;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
    c = good;
    c.order = 9;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
    /* orders above the compile-time maximum of this build are a configuration error */
    c = good;
    c.order = GK_TFG_MAX_ORDER;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
    if (GK_TFG_MAX_ORDER < GK_TFG_ORDER_MAX) {
        c = good;
        c.order = GK_TFG_MAX_ORDER + 1;
        TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
    }
    /* the default configuration fits the 256 B per-instance RAM budget in both real types */
    if (GK_TFG_MAX_ORDER == GK_TFG_ORDER_DEFAULT) TEST_ASSERT_TRUE(sizeof(gk_tfg_demod) <= 256);
    c = good;
    c.decim = 0;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
    c = good;
    c.decim = GK_TFG_DECIM_MAX + 1u;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
    c = good;
    c.scale = 0;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
    /* cutoff not below f0 */
    c = cfg_make(1e6, 100.0, 0.0, 100.0, 4, 1, 1.0);
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
    /* alias rule (figures from the independent numpy computation of
     * host_tests/py/test_tfg_alias.py): whole-period integrate-and-dump is accepted
     * (200 kHz / 10 kHz / D 20: 42.33 dB; D 10: 48.28 dB), the folding-free D 4 and
     * 1 MHz / D 25 too (nothing folds into the passband), 50 kHz / 4 kHz / D 50 is refused
     * (34.17 dB < 40 dB) unless the floor is lowered */
    {
        gk_real db = 0;
        c = cfg_make(200e3, 10e3, 0.0, 100.0, 4, 20, 1.0);
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_alias_check(&c, &db));
        TEST_ASSERT_FLOAT_WITHIN(0.02, 42.33, db);
        c = cfg_make(200e3, 10e3, 0.0, 100.0, 4, 10, 1.0);
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_alias_check(&c, &db));
        TEST_ASSERT_FLOAT_WITHIN(0.02, 48.28, db);
        c = cfg_make(1e6, 10e3, 0.0, 100.0, 4, 25, 1.0);
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
        c = cfg_make(200e3, 10e3, 0.0, 100.0, 4, 4, 1.0);
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_alias_check(&c, &db));
        TEST_ASSERT_TRUE(db == (gk_real)GK_TFG_ALIAS_DB_MAX);
        c = cfg_make(50e3, 4e3, 0.0, 100.0, 4, 50, 1.0);
        keep2 = d;
        TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
        TEST_ASSERT_EQUAL_MEMORY(&keep2, &d, sizeof d);
        TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_alias_check(&c, &db));
        TEST_ASSERT_FLOAT_WITHIN(0.02, 34.17, db);
        c.alias_floor_db = 34;
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_alias_check(&c, &db));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
        /* f0 product band reaching the passband directly (f0 - B <= cutoff): about 0 dB */
        c = cfg_make(48e3, 150.0, 0.0, 100.0, 4, 1, 1.0);
        TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_alias_check(&c, &db));
        TEST_ASSERT_TRUE(db < 1.0);
        /* the new fields' ranges; a figure that cannot be computed is NaN */
        c = good;
        c.alias_floor_db = -1;
        TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
        c = good;
        c.alias_floor_db = 301;
        TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
        c = good;
        c.alias_floor_db = (gk_real)NAN;
        TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_alias_check(&c, &db));
        TEST_ASSERT_TRUE(db != db);
        c = good;
        c.input_bw_hz = -1;
        TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
        c = good;
        c.input_bw_hz = c.f0_hz;
        TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
        /* passband in the lower half of the output band: cutoff < fs/(4D) */
        c = cfg_make(200e3, 10e3, 0.0, 100.0, 4, 500, 1.0);
        TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
        TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_tfg_demod_alias_check(NULL, &db));
        TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_tfg_demod_alias_check(&good, NULL));
    }
    d = keep;
    c = good;
    c.fs_hz = -5;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
    TEST_ASSERT_EQUAL_MEMORY(&keep, &d, sizeof d); /* failed init leaves d untouched */
}

static void test_not_init_and_nulls(void)
{
    gk_tfg_demod d;
    gk_real r, q;
    int ready;
    size_t no;
    memset(&d, 0, sizeof d);
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, proc8(&d, xin, 1, orate, oquad, 1, &no, NULL));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, samp(&d, 0, &r, &q, &ready));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_tfg_demod_reset(&d));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, proc8(NULL, xin, 1, orate, oquad, 1, &no, NULL));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, samp(&d, 0, NULL, &q, &ready));
}

/* A/B recovery with phase, scale and decimation; synchronous (image on a boxcar null) and
 * asynchronous (image below the output Nyquist) configurations. */
static void check_ab(double fs, double f0, unsigned D, double phase, double A, double B, double sc)
{
    gk_tfg_demod d;
    gk_tfg_demod_config c = cfg_make(fs, f0, phase, 100.0, 4, D, sc);
    size_t n = (size_t)(0.12 * fs), no, k;
    double amp = sqrt(A * A + B * B) * fabs(sc);
    /* settled after 0.1 s: the 4th-order 100 Hz Butterworth envelope decays like
     * exp(-2 pi 100 cos(3pi/8) t) = exp(-240 t) -> 4e-11 of the step at 0.1 s */
    size_t k0 = (size_t)(0.1 * fs) / D;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
    make_tone(n, fs, f0, phase, A, B);
    no = run_all(&d, n);
    TEST_ASSERT_EQUAL_UINT((unsigned)(n / D), (unsigned)no);
    for (k = k0; k < no; k++) {
        /* image residual <= (100/20000)^4 = 6e-10 of amp plus the arithmetic floor */
        TEST_ASSERT_DOUBLE_WITHIN(4 * FLOOR_REL * amp + 1e-9 * amp, sc * A, (double)orate[k]);
        TEST_ASSERT_DOUBLE_WITHIN(4 * FLOOR_REL * amp + 1e-9 * amp, sc * B, (double)oquad[k]);
    }
}

static void test_ab_recovery_with_phase(void)
{
    check_ab(1e6, 10e3, 10, 0.7, 0.3, -1.2, 2.5);
    check_ab(200e3, 10e3, 1, -2.9, 1.0, 0.0, 1.0);
    check_ab(1e6, 10e3, 16, 1.234, -0.5, 0.25, -3.0);
    check_ab(1e6, 12345.678, 7, 4.0, 0.0, 1.0, 1e3);
}

/* Amplitude of a tone at f0 + df after demodulation: z = rate - j quad = A H(df) e^{j 2 pi df t}
 * in steady state (both channels pass the same real filter); projected onto e^{j 2 pi df t_k}
 * over tmeas so that what is left of the mixing image (another frequency) averages out. */
static double envelope(double fs, double f0, unsigned D, int order, double fc, double df,
                       double tsettle, double tmeas)
{
    gk_tfg_demod d;
    gk_tfg_demod_config c = cfg_make(fs, f0, 0.3, fc, order, D, 1.0);
    size_t n = (size_t)((tsettle + tmeas) * fs), no, k, k0, cnt = 0;
    double sr = 0, si = 0;
    /* the response is measured, not the alias rule: the droop-heavy case (fc = 2400 Hz at
     * f0 = 3.5 kHz) has its DC-band product f0 - fc inside the passband (a one-tone input
     * has no DC content) */
    c.alias_floor_db = 0;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
    make_tone(n, fs, f0 + df, 0.3, 1.0, 0.0);
    no = run_all(&d, n);
    k0 = (size_t)(tsettle * fs) / D;
    for (k = k0; k < no; k++) {
        /* phase 2 pi df t_k, t_k = ((k+1) D - 1)/fs */
        double cph, sph;
        double zr = (double)orate[k], zi = -(double)oquad[k];
        cis(cycles((double)(k + 1) * D - 1, df / fs), 0.0, &cph, &sph);
        sr += zr * cph + zi * sph;
        si += zi * cph - zr * sph;
        cnt++;
    }
    return sqrt(sr * sr + si * si) / (double)cnt;
}

static void test_cutoff_is_minus_3db(void)
{
    static const unsigned Ds[] = {1, 10, 24};
    static const int orders[] = {1, 2, 3, 4, 5, 8};
    size_t i, j;
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 6; j++) {
            if (orders[j] > GK_TFG_MAX_ORDER) continue; /* not compiled in (-DGK_TFG_MAX_ORDER) */
            /* settle 0.15 s: the slowest pole (order 8) decays like exp(-2 pi 100 * 0.195 t),
             * e^-18 after 0.15 s. The image residue (20 kHz, <= 5e-3 for N = 1) is another
             * frequency and projects out to < 1e-5 over 0.05 s. Tolerance 5e-4 relative
             * (0.004 dB) covers that and the float floor. */
            double e = envelope(1e6, 10e3, Ds[i], orders[j], 100.0, 100.0, 0.15, 0.05);
            TEST_ASSERT_DOUBLE_WITHIN(5e-4 * M_SQRT1_2, M_SQRT1_2, e);
        }
    }
    /* cutoff at 0.12 fout (fs 200 kHz, D 10, fout 20 kHz, fc 2.4 kHz, f0 3.5 kHz): the boxcar
     * alone droops to 0.977 at fc, so this checks the droop-compensated corner */
    for (j = 0; j < 6; j++) {
        double e;
        if (orders[j] > GK_TFG_MAX_ORDER) continue;
        e = envelope(200e3, 3.5e3, 10, orders[j], 2400.0, 2400.0, 0.02, 0.02);
        TEST_ASSERT_DOUBLE_WITHIN(5e-4 * M_SQRT1_2, M_SQRT1_2, e);
    }
}

static void test_response_function(void)
{
    gk_tfg_demod d;
    gk_tfg_demod_config c = cfg_make(1e6, 10e3, 0.0, 100.0, 4, 16, 1.0);
    gk_real m;
    double f;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
    /* exact design points: |H(0)| = 1, |H(fc)| = 1/sqrt(2) (to rounding: 1e-5 float, 1e-12) */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_response(&d, 0, &m));
    TEST_ASSERT_DOUBLE_WITHIN(GK_REAL_IS_FLOAT ? 1e-5 : 1e-12, 1.0, (double)m);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_response(&d, 100, &m));
    TEST_ASSERT_DOUBLE_WITHIN(GK_REAL_IS_FLOAT ? 1e-5 : 1e-12, M_SQRT1_2, (double)m);
    /* never above the analog Butterworth promise below the output Nyquist frequency
     * (1e-4 relative slack for float rounding of the tan/pow evaluation) */
    for (f = 110; f < 31250; f *= 1.1) {
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_response(&d, (gk_real)f, &m));
        TEST_ASSERT_TRUE((double)m <= promise(f, 100, 4) * (1 + 1e-4));
    }
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_tfg_demod_response(&d, -1, &m));
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID, gk_tfg_demod_response(&d, (gk_real)NAN, &m));
}

/* Ripple of the rate output at the image frequency for a pure carrier. */
static double image_ripple(double fs, double f0, unsigned D, int order)
{
    gk_tfg_demod d;
    gk_tfg_demod_config c = cfg_make(fs, f0, 0.0, 100.0, order, D, 1.0);
    size_t n = (size_t)(0.2 * fs), no, k, k0;
    double lo = 1e300, hi = -1e300;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
    make_tone(n, fs, f0, 0.0, 1.0, 0.0);
    no = run_all(&d, n);
    k0 = (size_t)(0.15 * fs) / D;
    for (k = k0; k < no; k++) {
        double v = (double)orate[k];
        if (v < lo) lo = v;
        if (v > hi) hi = v;
    }
    return 0.5 * (hi - lo);
}

static void test_image_rejected(void)
{
    /* asynchronous config, image 20 kHz below fout/2 = 31.25 kHz: ripple amplitude = the
     * designed |H(2 f0)| and at most the promise 1/sqrt(1+(2f0/fc)^2N). Order 1 and 2 give a
     * measurable ripple (5e-3, 2.5e-5); the sampled peak of a 20 kHz ripple at 62.5 kHz can
     * sit below the true peak by up to 1 - cos(pi*20/62.5) = 48 %, so the lower bound is 0.5. */
    gk_tfg_demod d;
    gk_tfg_demod_config c;
    gk_real m;
    int order;
    for (order = 1; order <= 2; order++) {
        double r = image_ripple(1e6, 10e3, 16, order);
        c = cfg_make(1e6, 10e3, 0.0, 100.0, order, 16, 1.0);
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_response(&d, 20e3, &m));
        TEST_ASSERT_TRUE(r <= promise(20e3, 100, order) * 1.01 + FLOOR_REL);
        TEST_ASSERT_TRUE(r >= 0.5 * (double)m);
    }
    /* order 4: promise 6e-10 -> ripple at the arithmetic floor; also without decimation */
    TEST_ASSERT_TRUE(image_ripple(1e6, 10e3, 16, 4) <= promise(20e3, 100, 4) + FLOOR_REL);
    TEST_ASSERT_TRUE(image_ripple(200e3, 10e3, 1, 4) <= promise(20e3, 100, 4) + FLOOR_REL);
    {
        double r = image_ripple(200e3, 10e3, 1, 1);
        TEST_ASSERT_TRUE(r <= promise(20e3, 100, 1) * 1.01 + FLOOR_REL);
        TEST_ASSERT_TRUE(r >= 0.5 * promise(20e3, 100, 1));
    }
}

static void test_out_of_band_tones_rejected(void)
{
    /* tone at f0 + df: envelope = |H(df)| <= promise(df); orders 1, 2, 4 at 300 Hz, 1 kHz, 3 kHz
     * (order 4 at 3 kHz is 1.2e-6, measurable in double only, so float skips it). */
    static const double dfs[] = {300.0, 1000.0, 3000.0};
    static const int orders[] = {1, 2, 4};
    size_t i, j;
    gk_tfg_demod d;
    gk_real m;
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) {
            double p = promise(dfs[i], 100.0, orders[j]);
            double e;
            gk_tfg_demod_config c = cfg_make(1e6, 10e3, 0.3, 100.0, orders[j], 10, 1.0);
            if (p < 100 * FLOOR_REL) continue;
            e = envelope(1e6, 10e3, 10, orders[j], 100.0, dfs[i], 0.1, 0.02);
            TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
            TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_response(&d, (gk_real)dfs[i], &m));
            /* measured = designed within 1 % (+floor), and designed <= promise */
            TEST_ASSERT_DOUBLE_WITHIN(0.01 * (double)m + 2 * FLOOR_REL, (double)m, e);
            TEST_ASSERT_TRUE((double)m <= p * (1 + 1e-4));
        }
    }
}

static void test_step_response(void)
{
    /* Carrier switched on at n = 0 (filter at rest): the rate output is the low-pass step
     * response. Order 1: 1 - exp(-t/tau), tau = 1/(2 pi fc); at t = tau it is 0.632; the
     * box delay (D-1)/2/fs = 4.5 us = 0.3 % of tau shifts it by ~0.1 %, bilinear warping
     * at fc/fout = 0.5 % is negligible -> tolerance 1 %. Order 4: Butterworth overshoot is
     * 10.8 % for the analog prototype -> [10 %, 11.7 %]; final value exact. */
    gk_tfg_demod d;
    gk_tfg_demod_config c = cfg_make(1e6, 10e3, 0.0, 100.0, 1, 10, 1.0);
    size_t n = 200000, no, k, kt;
    double tau = 1.0 / (2 * M_PI * 100.0), peak = 0;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
    make_tone(n, 1e6, 10e3, 0.0, 1.0, 0.0);
    no = run_all(&d, n);
    kt = (size_t)(tau * 100e3); /* output k at t = ((k+1)*10-1)/fs */
    TEST_ASSERT_DOUBLE_WITHIN(0.01, 1 - exp(-(((double)kt + 1) * 10 - 1) / 1e6 / tau),
                              (double)orate[kt]);
    /* monotone up to the 20 kHz image ripple, which order 1 only attenuates to 5e-3 (its
     * peak-to-peak is 2 x that) */
    for (k = 1; k < no; k++)
        TEST_ASSERT_TRUE(orate[k] >= orate[k - 1] - 2 * promise(20e3, 100, 1) - FLOOR_REL);
    TEST_ASSERT_DOUBLE_WITHIN(promise(20e3, 100, 1) + 4 * FLOOR_REL, 1.0, (double)orate[no - 1]);

    c.order = 4;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
    no = run_all(&d, n);
    for (k = 0; k < no; k++)
        if ((double)orate[k] > peak) peak = (double)orate[k];
    TEST_ASSERT_TRUE(peak > 1.100 && peak < 1.117);
    TEST_ASSERT_DOUBLE_WITHIN(4 * FLOOR_REL, 1.0, (double)orate[no - 1]);
}

static void test_block_split_equals_single_block(void)
{
    gk_tfg_demod a, b;
    /* an odd order (second- and first-order sections): 5 when compiled in, else 3 */
    gk_tfg_demod_config c =
        cfg_make(1e6, 12345.678, 0.5, 100.0, GK_TFG_MAX_ORDER >= 5 ? 5 : 3, 13, 2.0);
    size_t n = 50000, no = 0, used, i = 0, tot = 0, step = 1;
    make_tone(n, 1e6, 12345.678, 0.1, 1.0, 0.4);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&a, &c));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&b, &c));
    TEST_ASSERT_EQUAL_INT(GK_OK, proc8(&a, xin, n, orate, oquad, NMAX, &no, &used));
    while (i < n) {
        size_t m = step < n - i ? step : n - i, k;
        TEST_ASSERT_EQUAL_INT(
            GK_OK, proc8(&b, xin + i, m, orate2 + tot, oquad2 + tot, NOUT2 - tot, &k, &used));
        tot += k;
        i += m;
        step = (step * 7 + 3) % 200 + 1;
    }
    TEST_ASSERT_EQUAL_UINT((unsigned)no, (unsigned)tot);
    TEST_ASSERT_EQUAL_MEMORY(orate, orate2, no * sizeof(gk_real));
    TEST_ASSERT_EQUAL_MEMORY(oquad, oquad2, no * sizeof(gk_real));
    /* the single-sample API gives the same sequence */
    {
        int ready;
        gk_real r, q;
        tot = 0;
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_reset(&b));
        for (i = 0; i < n; i++) {
            TEST_ASSERT_EQUAL_INT(GK_OK, samp(&b, xin[i], &r, &q, &ready));
            if (ready) {
                orate2[tot] = r;
                oquad2[tot] = q;
                tot++;
            }
        }
        TEST_ASSERT_EQUAL_UINT((unsigned)no, (unsigned)tot);
        TEST_ASSERT_EQUAL_MEMORY(orate, orate2, no * sizeof(gk_real));
    }
}

static void test_buffer_too_small(void)
{
    gk_tfg_demod d;
    gk_tfg_demod_config c = cfg_make(1e6, 10e3, 0.0, 100.0, 4, 10, 1.0);
    size_t no = 99, used = 99;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
    make_tone(100, 1e6, 10e3, 0.0, 1.0, 0.0);
    TEST_ASSERT_EQUAL_INT(GK_E_BUFFER, proc8(&d, xin, 100, orate, oquad, 9, &no, &used));
    TEST_ASSERT_EQUAL_UINT(0u, (unsigned)no);
    TEST_ASSERT_EQUAL_UINT(0u, (unsigned)used);
    TEST_ASSERT_EQUAL_INT(GK_OK, proc8(&d, xin, 100, orate, oquad, 10, &no, &used));
    TEST_ASSERT_EQUAL_UINT(10u, (unsigned)no);
    /* NULL output arrays discard the outputs */
    TEST_ASSERT_EQUAL_INT(GK_OK, proc8(&d, xin, 100, NULL, NULL, 10, &no, &used));
    TEST_ASSERT_EQUAL_UINT(10u, (unsigned)no);
}

static void test_nan_rejected_and_state_kept(void)
{
    /* Run B meets a NaN at index bad: it must stop there with GK_E_INVALID, n_used = bad, and
     * continuing after the bad sample must give exactly the outputs of run A, which never saw
     * the sample (x with x[bad] deleted). */
    gk_tfg_demod a, b;
    gk_tfg_demod_config c = cfg_make(1e6, 10e3, 0.4, 100.0, 4, 10, 1.0);
    size_t n = 20000, bad = 12345, noa1, noa2, nob1, nob2, used;
    gk_real keep, r, q;
    int ready, kind;
    for (kind = 0; kind < 3; kind++) {
        make_tone(n, 1e6, 10e3, 0.4, 1.0, 0.5);
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&a, &c));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&b, &c));
        keep = xin[bad];
        TEST_ASSERT_EQUAL_INT(GK_OK, proc8(&a, xin, bad, orate, oquad, NMAX, &noa1, &used));
        TEST_ASSERT_EQUAL_INT(GK_OK, proc8(&a, xin + bad + 1, n - bad - 1, orate + noa1,
                                           oquad + noa1, NMAX - noa1, &noa2, &used));
        xin[bad] = kind == 0 ? (gk_real)NAN : kind == 1 ? (gk_real)INFINITY : (gk_real)-INFINITY;
        TEST_ASSERT_EQUAL_INT(GK_E_INVALID, proc8(&b, xin, n, orate2, oquad2, NOUT2, &nob1, &used));
        TEST_ASSERT_EQUAL_UINT((unsigned)bad, (unsigned)used);
        TEST_ASSERT_EQUAL_UINT((unsigned)noa1, (unsigned)nob1);
        TEST_ASSERT_EQUAL_INT(GK_OK, proc8(&b, xin + bad + 1, n - bad - 1, orate2 + nob1,
                                           oquad2 + nob1, NOUT2 - nob1, &nob2, &used));
        TEST_ASSERT_EQUAL_UINT((unsigned)(noa1 + noa2), (unsigned)(nob1 + nob2));
        TEST_ASSERT_EQUAL_MEMORY(orate, orate2, (noa1 + noa2) * sizeof(gk_real));
        TEST_ASSERT_EQUAL_MEMORY(oquad, oquad2, (noa1 + noa2) * sizeof(gk_real));
        xin[bad] = keep;
    }
    /* single-sample API */
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID, samp(&b, (gk_real)NAN, &r, &q, &ready));
    TEST_ASSERT_EQUAL_INT(0, ready);
    /* a NaN as the very first sample of a block */
    xin[0] = (gk_real)NAN;
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID, proc8(&b, xin, 10, orate2, oquad2, NOUT2, &nob1, &used));
    TEST_ASSERT_EQUAL_UINT(0u, (unsigned)used);
    TEST_ASSERT_EQUAL_UINT(0u, (unsigned)nob1);
}

static void test_external_reference(void)
{
    gk_tfg_demod a, b;
    gk_tfg_demod_config c = cfg_make(1e6, 10e3, 0.9, 100.0, 4, 10, 1.5);
    size_t n = 150000, i, noa, nob, used;
    make_tone(n, 1e6, 10e3, 0.9, 0.8, -0.6);
    for (i = 0; i < n; i++) {
        double cr, sr;
        cis(cycles((double)i, 0.01), 0.9, &cr, &sr);
        rin[i] = (gk_real)(2.0 * cr); /* amplitude 2: outputs double */
        qin[i] = (gk_real)(2.0 * sr);
    }
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&a, &c));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&b, &c));
    TEST_ASSERT_EQUAL_INT(GK_OK, proc8(&a, xin, n, orate, oquad, NMAX, &noa, &used));
    TEST_ASSERT_EQUAL_INT(GK_OK, proc10(&b, xin, rin, qin, n, orate2, oquad2, NOUT2, &nob, &used));
    TEST_ASSERT_EQUAL_UINT((unsigned)noa, (unsigned)nob);
    for (i = 0; i < noa; i++) {
        /* same mixing up to the NCO floor: |ext - 2*int| <= 4 floor * amplitude (1.5*2) */
        TEST_ASSERT_DOUBLE_WITHIN(4 * FLOOR_REL * 3.0 + 1e-12, 2.0 * (double)orate[i],
                                  (double)orate2[i]);
        TEST_ASSERT_DOUBLE_WITHIN(4 * FLOOR_REL * 3.0 + 1e-12, 2.0 * (double)oquad[i],
                                  (double)oquad2[i]);
    }
    TEST_ASSERT_DOUBLE_WITHIN(8 * FLOOR_REL * 3.0, 2 * 1.5 * 0.8, (double)orate2[noa - 1]);
    /* without rq: quad is NaN, rate unchanged */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_reset(&b));
    TEST_ASSERT_EQUAL_INT(GK_OK, proc10(&b, xin, rin, NULL, n, orate2, oquad2, NOUT2, &nob, &used));
    TEST_ASSERT_TRUE(isnan((double)oquad2[nob - 1]));
    TEST_ASSERT_DOUBLE_WITHIN(8 * FLOOR_REL * 3.0, 2 * 1.5 * 0.8, (double)orate2[nob - 1]);
    /* NULL ri rejected; non-finite reference stops like a non-finite sample */
    TEST_ASSERT_EQUAL_INT(GK_E_NULL,
                          proc10(&b, xin, NULL, qin, n, orate2, oquad2, NOUT2, &nob, &used));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_reset(&b));
    qin[777] = (gk_real)NAN;
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID,
                          proc10(&b, xin, rin, qin, n, orate2, oquad2, NOUT2, &nob, &used));
    TEST_ASSERT_EQUAL_UINT(777u, (unsigned)used);
    TEST_ASSERT_EQUAL_UINT(77u, (unsigned)nob);
}

static void test_no_phase_drift_long_run(void)
{
    /* 4e6 samples at an incommensurate f0/fs. A free-running float rotator drifts by ~3e-8 rad
     * per sample (cos/sin of the increment rounded) -> ~0.1 rad here, i.e. a rate->quad leak
     * of 10 %; the re-seeded NCO keeps rate/quad at A/B within the arithmetic floor. */
    gk_tfg_demod d;
    gk_tfg_demod_config c = cfg_make(1e6, 10007.3, 0.2, 100.0, 4, 20, 1.0);
    size_t chunk = 200000, no, used, t;
    const double A = 1.0, B = 0.0;
    /* the NCO runs at exactly the configured f0 as stored in gk_real (10007.2998046875 Hz in
     * float); the input must use the same value or the test measures its own mismatch */
    const double f0 = (double)c.f0_hz;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
    for (t = 0; t < 20; t++) {
        make_tone_at(xin, t * chunk, chunk, 1e6, f0, 0.2, A, B);
        TEST_ASSERT_EQUAL_INT(GK_OK, proc8(&d, xin, chunk, orate, oquad, NMAX, &no, &used));
    }
    /* float: the input phase itself is rounded to float (|th| <= 2 pi -> 2.4e-7 rad) */
    TEST_ASSERT_DOUBLE_WITHIN(4 * FLOOR_REL, A, (double)orate[no - 1]);
    TEST_ASSERT_DOUBLE_WITHIN(4 * FLOOR_REL, B, (double)oquad[no - 1]);
}

/* ---------------- capacitance linearisation ---------------- */

static gk_tfg_cap_config cap_paper(void)
{
    gk_tfg_cap_config c;
    (void)gk_tfg_cap_config_default(&c);
    c.eps_as = (gk_real)(8.8541878128e-12 * 1e-9); /* eps0 * 1e-9 m^2 */
    c.d1_m = (gk_real)1e-6;
    c.d2_m = (gk_real)2e-6;
    return c;
}

static double dc_exact(double v, double e, double d1, double d2)
{
    /* 1/(d1^2-v^2) - 1/(d2^2-v^2) written without cancellation (matters for d2 ~ d1) */
    return 4 * e * v * ((d2 - d1) * (d2 + d1)) / (((d1 - v) * (d1 + v)) * ((d2 - v) * (d2 + v)));
}

static void test_cap_roundtrip(void)
{
    /* v -> dC (computed here in double) -> v: relative error <= 16 eps (forward rounding ~4
     * eps, inverse measured <= 2.1 eps, conversion of dC to the real type 1 eps; margin). */
    static const double ratios[] = {1.05, 2.0, 10.0, 100.0};
    size_t i, j;
    for (i = 0; i < 4; i++) {
        gk_tfg_cap_config c = cap_paper();
        c.d2_m = (gk_real)(1e-6 * ratios[i]);
        for (j = 0; j <= 400; j++) {
            double v = (double)c.d1_m * (-0.9999 + 1.9998 * (double)j / 400.0);
            gk_real vr = (gk_real)v, out;
            double dc = dc_exact((double)vr, (double)c.eps_as, (double)c.d1_m, (double)c.d2_m);
            TEST_ASSERT_EQUAL_INT(GK_OK, capx_invert(&c, (gk_real)dc, &out));
            TEST_ASSERT_DOUBLE_WITHIN(16 * GK_REAL_EPSILON * fabs((double)vr) + 1e-30, (double)vr,
                                      (double)out);
        }
    }
    {
        gk_tfg_cap_config c = cap_paper();
        gk_real v, dc;
        /* tiny and huge readouts */
        TEST_ASSERT_EQUAL_INT(GK_OK, capx_invert(&c, (gk_real)1e-30, &v));
        TEST_ASSERT_DOUBLE_WITHIN(1e-6 * 1e-30 / 2.6562e-8,
                                  1e-30 / (4 * 8.8541878128e-21 * 0.75e12), (double)v);
        TEST_ASSERT_EQUAL_INT(GK_OK, capx_invert(&c, (gk_real)1e20, &v));
        TEST_ASSERT_TRUE((double)v < 1e-6 && (double)v > 0.999999 * 1e-6);
        TEST_ASSERT_EQUAL_INT(GK_OK, capx_invert(&c, 0, &v));
        TEST_ASSERT_TRUE(v == 0);
        TEST_ASSERT_EQUAL_INT(GK_OK, capx_forward(&c, (gk_real)0.3e-6, &dc));
        TEST_ASSERT_DOUBLE_WITHIN(1e-6 * fabs((double)dc),
                                  dc_exact(0.3e-6, (double)c.eps_as, 1e-6, 2e-6), (double)dc);
    }
}

static void test_cap_linearize_removes_cubic(void)
{
    /* v_L = V0 + V, v_R = -V0 + V (anti-phase signal V0 and in-phase vibration V, eq. 10).
     * Linearised output is exactly G*2*V0; the raw difference dC_L - dC_R carries the
     * 3rd-order term (3/2) V^2 (1/d1^2 + 1/d2^2) relative to the signal. */
    gk_tfg_cap_config c = cap_paper();
    gk_real g, out;
    double V0 = 2e-9, V = 0.2e-6;
    double e = (double)c.eps_as;
    double dcl = dc_exact(V0 + V, e, 1e-6, 2e-6), dcr = dc_exact(-V0 + V, e, 1e-6, 2e-6);
    TEST_ASSERT_EQUAL_INT(GK_OK, capx_gain(&c, &g));
    TEST_ASSERT_DOUBLE_WITHIN(1e-6 * (double)g, 4 * e * (1e12 - 0.25e12), (double)g);
    TEST_ASSERT_EQUAL_INT(GK_OK, capx_linearize(&c, (gk_real)dcl, (gk_real)dcr, &out));
    /* cancellation in v_L - v_R: relative error ~ eps * |V|/|V0| = 100 eps -> 400 eps, plus
     * the fast path's fit error (at most GK_TFG_CAP_FAST_TOL d1 per gyro, d2/d1 = 2) */
    TEST_ASSERT_DOUBLE_WITHIN(400 * GK_REAL_EPSILON * 2 * V0 * (double)g +
                                  2 * GK_TFG_CAP_FAST_TOL * 1e-6 * (double)g,
                              2 * V0 * (double)g, (double)out);
    /* raw differential is off by far more than that (about 3/2 V^2 (1/d1^2+1/d2^2) = 7.5 %
     * at the instantaneous level) */
    TEST_ASSERT_TRUE(fabs((dcl - dcr) - 2 * V0 * (double)g) > 0.05 * 2 * V0 * (double)g);
}

static void test_cap_bad_inputs(void)
{
    gk_tfg_cap_config c = cap_paper(), b;
    gk_real v;
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, capx_invert(NULL, 0, &v));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, capx_invert(&c, 0, NULL));
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID, capx_invert(&c, (gk_real)NAN, &v));
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID, capx_invert(&c, (gk_real)INFINITY, &v));
    b = c;
    b.d2_m = b.d1_m;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, cap_init_status(&b));
    b = c;
    b.d2_m = (gk_real)0.5e-6;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, cap_init_status(&b));
    b = c;
    b.d2_m = (gk_real)101e-6;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, cap_init_status(&b));
    b = c;
    b.eps_as = 0;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, cap_init_status(&b));
    b = c;
    b.d1_m = -1e-6f;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, cap_init_status(&b));
    b = c;
    b.d1_m = (gk_real)NAN;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, cap_init_status(&b));
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, capx_forward(&c, (gk_real)1e-6, &v));
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID, capx_linearize(&c, 0, (gk_real)NAN, &v));
    {
        static const double bad[] = {0.0, 1.0, -0.25, 1.5};
        size_t i;
        for (i = 0; i < 4; i++) {
            b = c;
            b.fast_range = (gk_real)bad[i];
            TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, cap_init_status(&b));
        }
        b = c;
        b.fast_range = (gk_real)NAN;
        TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, cap_init_status(&b));
    }
}

/* v with dc_exact(v) = dc, by bisection in double on the forward model of this file (an
 * independent reference for the inverse: 200 halvings of (-d1, d1)). */
static double v_bisect(double dc, double e, double d1, double d2)
{
    double lo = -d1, hi = d1;
    int i;
    for (i = 0; i < 200; i++) {
        double m = 0.5 * (lo + hi);
        if (m <= lo || m >= hi) break;
        if (dc_exact(m, e, d1, d2) < dc)
            lo = m;
        else
            hi = m;
    }
    return 0.5 * (lo + hi);
}

static void test_cap_fast_path(void)
{
    /* linearize(dc, 0)/G is the fast path's v(dc) (v(0) = 0 exactly). Over |v| <= fast_range
     * d1 it stays within the reported bound (plus rounding: G v, the division by G and the
     * conversion of dC, 16 eps d1) of the bisected inverse; for d2/d1 >= 2 the bound meets the
     * target GK_TFG_CAP_FAST_TOL d1 (float: every tested ratio). Beyond the range the call
     * inverts exactly (16 eps |v|, as test_cap_roundtrip). */
    static const double ratios[] = {1.05, 2.0, 10.0, 100.0};
    static const double ranges[] = {0.5, 0.2, 0.5, 0.5};
    size_t i, j;
    for (i = 0; i < 4; i++) {
        gk_tfg_cap_config c = cap_paper();
        gk_tfg_cap cap;
        gk_real g, err, out;
        uint32_t nt;
        double d1, d2, e, xm = ranges[i];
        c.d2_m = (gk_real)(1e-6 * ratios[i]);
        c.fast_range = (gk_real)xm;
        d1 = (double)c.d1_m;
        d2 = (double)c.d2_m;
        e = (double)c.eps_as;
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_cap_init(&cap, &c));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_cap_gain(&cap, &g));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_cap_fast_info(&cap, &nt, &err));
        TEST_ASSERT_TRUE(nt >= 1u && nt <= GK_TFG_CAP_FAST_NMAX);
        TEST_ASSERT_TRUE((double)err > 0.0);
        if (GK_REAL_IS_FLOAT || ratios[i] >= 2.0)
            TEST_ASSERT_TRUE((double)err <= GK_TFG_CAP_FAST_TOL * d1);
        for (j = 0; j <= 400; j++) {
            double v = d1 * xm * (-1.0 + 2.0 * (double)j / 400.0) * (1.0 - 1e-6);
            gk_real dcr = (gk_real)dc_exact(v, e, d1, d2);
            double vref = v_bisect((double)dcr, e, d1, d2);
            TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_cap_linearize(&cap, dcr, 0, &out));
            TEST_ASSERT_DOUBLE_WITHIN((double)err + 16 * GK_REAL_EPSILON * d1, vref,
                                      (double)out / (double)g);
        }
        for (j = 0; j <= 40; j++) {
            double v = d1 * (xm + (0.999 - xm) * (double)j / 40.0) * (j % 2 ? -1.0 : 1.0);
            gk_real dcr = (gk_real)dc_exact(v * 1.001, e, d1, d2);
            double vref = v_bisect((double)dcr, e, d1, d2);
            TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_cap_linearize(&cap, dcr, 0, &out));
            TEST_ASSERT_DOUBLE_WITHIN(16 * GK_REAL_EPSILON * fabs(vref), vref,
                                      (double)out / (double)g);
        }
        /* a corrupted term count is refused */
        cap.nfast = GK_TFG_CAP_FAST_NMAX + 1u;
        TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_tfg_cap_linearize(&cap, 0, 0, &out));
        cap.nfast = 0u;
        TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_tfg_cap_linearize(&cap, 0, 0, &out));
    }
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_tfg_cap_fast_info(NULL, NULL, NULL));
}

/* ---------------- settling (GK_W_NOT_SETTLED) ---------------- */

/* A unit step at the mixer output from n = 0: external reference mode with x = 1 and
 * r_i = r_q = 1/2, so 2 x r = 1 exactly and there is no mixing image. Runs n samples in
 * blocks of `blk` (1: the single-sample call), stores the rate outputs in orate[] and the
 * first settled output index (from the flags) in *first; checks that within every call the
 * flags are one contiguous not-settled prefix. Returns the number of outputs. */
static size_t step_run(gk_tfg_demod *d, size_t n, size_t blk, size_t *first)
{
    size_t i, tot = 0;
    int seen_settled = 0;
    *first = (size_t)-1;
    TEST_ASSERT_TRUE(n <= RMAX);
    for (i = 0; i < n; i++) {
        xin[i] = GK_R(1.0);
        rin[i] = GK_R(0.5);
        qin[i] = GK_R(0.5);
    }
    for (i = 0; i < n; i += blk) {
        size_t m = n - i < blk ? n - i : blk, k;
        gk_tfg_demod_out o;
        gk_status st;
        o.rate = orate + tot;
        o.quad = oquad + tot;
        o.cap = NMAX - tot;
        st = gk_tfg_demod_process_ext(d, xin + i, rin + i, qin + i, m, &o);
        TEST_ASSERT_TRUE(st == GK_OK || st == GK_W_NOT_SETTLED);
        TEST_ASSERT_EQUAL_UINT((unsigned)m, (unsigned)o.n_used);
        TEST_ASSERT_TRUE(o.settled_from <= o.n_out);
        /* GK_W_NOT_SETTLED exactly when an output of this call is not settled */
        TEST_ASSERT_EQUAL_INT(o.settled_from > 0u ? GK_W_NOT_SETTLED : GK_OK, st);
        if (o.settled_from > 0u) TEST_ASSERT_FALSE(seen_settled); /* never back */
        for (k = 0; k < o.n_out; k++) {
            if (k >= o.settled_from && *first == (size_t)-1) *first = tot + k;
        }
        if (o.settled_from < o.n_out) seen_settled = 1;
        tot += o.n_out;
    }
    return tot;
}

/* Index after the last output with |y - 1| > tol (the observed settling count). */
static size_t observed_settling(size_t no, double tol)
{
    size_t k, last = 0;
    for (k = 0; k < no; k++)
        if (fabs((double)orate[k] - 1.0) > tol) last = k + 1;
    return last;
}

static void test_settling_flags_follow_step_response(void)
{
    /* (fs, f0, fc, order, D, tol) */
    static const double cf[][6] = {
        {48000, 1000, 100, 4, 8, 1e-3}, {1e6, 10e3, 100, 4, 10, 1e-3},
        {48000, 1000, 100, 1, 1, 1e-3}, {48000, 1000, 50, 3, 2, 1e-4},
        {200e3, 10e3, 100, 2, 4, 1e-2}, {200e3, 3.5e3, 2400, 4, 10, 1e-3},
    };
    size_t i;
    for (i = 0; i < sizeof cf / sizeof cf[0]; i++) {
        gk_tfg_demod d;
        gk_tfg_demod_config c =
            cfg_make(cf[i][0], cf[i][1], 0.0, cf[i][2], (int)cf[i][3], (unsigned)cf[i][4], 1.0);
        uint32_t K = 0;
        size_t n, no, first, obs;
        c.settle_tol = (gk_real)cf[i][5];
        c.alias_floor_db = 0; /* a step input: the alias rule is not under test */
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_settling(&d, &K));
        TEST_ASSERT_TRUE(K > 0u);
        n = (size_t)(2 * K + 50) * (size_t)cf[i][4];
        if (n > RMAX) n = RMAX;
        TEST_ASSERT_TRUE(n / (size_t)cf[i][4] > (size_t)K + 10u);
        no = step_run(&d, n, 4096, &first);
        /* the flags flip at K */
        TEST_ASSERT_EQUAL_UINT((unsigned)K, (unsigned)first);
        /* K is where |y - 1| falls below tol for good, as the filter runs it (double: the
         * same index; float: rounding of y (~1e-7) may move a crossing by one output) */
        obs = observed_settling(no, cf[i][5]);
        if (GK_REAL_IS_FLOAT)
            TEST_ASSERT_TRUE(obs + 1u >= (size_t)K && obs <= (size_t)K + 1u);
        else
            TEST_ASSERT_EQUAL_UINT((unsigned)K, (unsigned)obs);
        /* after reset the same, whatever the block size (7 samples per call, single samples) */
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_reset(&d));
        (void)step_run(&d, n, 7, &first);
        TEST_ASSERT_EQUAL_UINT((unsigned)K, (unsigned)first);
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_reset(&d));
        (void)step_run(&d, n, 1, &first);
        TEST_ASSERT_EQUAL_UINT((unsigned)K, (unsigned)first);
    }
}

static void test_settling_single_sample_call(void)
{
    gk_tfg_demod d;
    gk_tfg_demod_config c = cfg_make(48000, 1000, 0.0, 100.0, 4, 8, 1.0);
    uint32_t K = 0;
    size_t k = 0, i;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_settling(&d, &K));
    for (i = 0; k < (size_t)K + 20u; i++) {
        gk_real r, q;
        int ready = 0;
        gk_status st = gk_tfg_demod_sample(&d, GK_R(1.0), &r, &q, &ready);
        if (!ready) {
            TEST_ASSERT_EQUAL_INT(GK_OK, st);
            continue;
        }
        TEST_ASSERT_EQUAL_INT(k < (size_t)K ? GK_W_NOT_SETTLED : GK_OK, st);
        k++;
    }
    /* the tolerance enters K: a looser one settles earlier; outside (0, 0.5] it is refused */
    {
        uint32_t K2 = 0;
        c.settle_tol = GK_R(0.05);
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_settling(&d, &K2));
        TEST_ASSERT_TRUE(K2 < K);
        c.settle_tol = 0;
        TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
        c.settle_tol = GK_R(0.6);
        TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
        c.settle_tol = (gk_real)NAN;
        TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &c));
    }
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_tfg_demod_settling(&d, NULL));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_tfg_demod_settling(NULL, &K));
}

/* ---------------- aliasing, corruption, edge cases (regressions) ---------------- */

static void test_init_with_aliased_config(void)
{
    /* a configuration stored inside the instance being initialised (a union or a reused
     * pool): refused with GK_E_ALIAS before any byte is written (it used to write out of
     * bounds: the order was read back after the instance had overwritten it) */
    union {
        gk_tfg_demod d;
        gk_tfg_demod_config c;
        unsigned char raw[sizeof(gk_tfg_demod) + sizeof(gk_tfg_demod_config)];
    } u, before;
    gk_tfg_demod_config good = cfg_make(48000, 1000, 0.0, 100.0, 4, 8, 1.0);
    gk_tfg_demod_config *tail;
    memset(&u, 0x3C, sizeof u);
    u.c = good;
    before = u;
    TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_tfg_demod_init(&u.d, &u.c));
    TEST_ASSERT_EQUAL_MEMORY(&before, &u, sizeof u);
    /* overlapping only the last bytes of the instance */
    tail = (gk_tfg_demod_config *)(void *)(u.raw + sizeof(gk_tfg_demod) - sizeof(gk_real));
    memcpy(tail, &good, sizeof good);
    before = u;
    TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_tfg_demod_init(&u.d, tail));
    TEST_ASSERT_EQUAL_MEMORY(&before, &u, sizeof u);
    /* adjacent, not overlapping: accepted */
    tail = (gk_tfg_demod_config *)(void *)(u.raw + sizeof(gk_tfg_demod));
    memcpy(tail, &good, sizeof good);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&u.d, tail));
    {
        /* output arrays overlapping the instance */
        gk_tfg_demod_out o;
        size_t i;
        for (i = 0; i < 16; i++) xin[i] = GK_R(1.0);
        o.rate = &u.d.g;
        o.quad = NULL;
        o.cap = 2;
        TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_tfg_demod_process(&u.d, xin, 16, &o));
        o.rate = orate;
        o.quad = &u.d.sec[0].s1[0];
        TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_tfg_demod_process(&u.d, xin, 16, &o));
        o.quad = oquad;
        TEST_ASSERT_EQUAL_INT(GK_W_NOT_SETTLED, gk_tfg_demod_process(&u.d, xin, 16, &o));
        TEST_ASSERT_EQUAL_UINT(2u, (unsigned)o.n_out);
    }
}

static void test_corrupted_fields_not_trusted(void)
{
    /* a valid magic with decim = 0 used to crash processing with SIGFPE */
    gk_tfg_demod d, keep;
    gk_tfg_demod_config c = cfg_make(48000, 1000, 0.0, 100.0, 4, 8, 1.0);
    gk_tfg_demod_out o;
    gk_real r, q;
    int ready, t, i;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
    keep = d;
    for (i = 0; i < 64; i++) xin[i] = GK_R(0.5);
    for (t = 0; t < 6; t++) {
        d = keep;
        if (t == 0) d.decim = 0u;
        if (t == 1) d.blk_left = 0u;
        if (t == 2) d.nsec = 200u;
        if (t == 3) d.seg_off = 1000u;
        if (t == 4) d.seg_len = 0u;
        if (t == 5) d.decim = 7u; /* inconsistent with seg_len = 64 */
        o.rate = orate;
        o.quad = oquad;
        o.cap = 64;
        TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_tfg_demod_process(&d, xin, 64, &o));
        TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_tfg_demod_process_ext(&d, xin, xin, xin, 64, &o));
        TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_tfg_demod_reset(&d));
        {
            /* the single-sample call reaches a flush point within D samples and refuses */
            gk_status st = GK_OK;
            for (i = 0; i < 16 && st == GK_OK; i++)
                st = gk_tfg_demod_sample(&d, GK_R(0.5), &r, &q, &ready);
            TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, st);
        }
    }
    d = keep;
    d.decim = 0u;
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_tfg_demod_output_rate(&d, &r));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_tfg_demod_response(&d, 1, &r));
}

static void test_response_at_subnormal_frequency(void)
{
    /* f/fs subnormal in the real type: |H| is 1 to rounding (boxcar and Butterworth are 1 at
     * DC); the plain quotient sin(pi f D/fs)/(D sin(pi f/fs)) of two subnormals was 58 % off
     * in float */
    gk_tfg_demod d;
    gk_tfg_demod_config c = cfg_make(1000, 50, 0.0, 10.0, 4, 3, 1.0);
    gk_real m, f = GK_R(400.0);
    int k, n = 0;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
    for (k = 0; k < 1100 && f > 0; k++) {
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_response(&d, f, &m));
        if (f < GK_R(1e-6)) { /* boxcar 1 - (pi f/fs)^2 (D^2 - 1)/6 > 1 - 2e-17 */
            TEST_ASSERT_DOUBLE_WITHIN(4 * GK_REAL_EPSILON, 1.0, (double)m);
            n++;
        }
        f = f * GK_R(0.5);
    }
    TEST_ASSERT_TRUE(n > 100); /* down through the subnormal range */
}

/* ---------------- capacitance instance ---------------- */

static void test_cap_instance_shape(void)
{
    gk_tfg_cap_config c, moved;
    gk_tfg_cap cap, zero, before;
    gk_real v1, v2, g;
    union {
        gk_tfg_cap c;
        gk_tfg_cap_config cfg;
    } u;
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_tfg_cap_config_default(NULL));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_cap_config_default(&c));
    TEST_ASSERT_DOUBLE_WITHIN(1e-6 * 8.8541878128e-20, 8.8541878128e-20, (double)c.eps_as);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, 1e-6, (double)c.d1_m);
    TEST_ASSERT_DOUBLE_WITHIN(1e-12, 2e-6, (double)c.d2_m);
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_tfg_cap_init(NULL, &c));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_tfg_cap_init(&cap, NULL));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_cap_init(&cap, &c));
    /* validated once: the configuration struct is not consulted again */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_cap_invert(&cap, (gk_real)1e-16, &v1));
    moved = c;
    c.d1_m = (gk_real)NAN;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_cap_invert(&cap, (gk_real)1e-16, &v2));
    TEST_ASSERT_TRUE(v1 == v2);
    /* G = 4 eps (1/d1^2 - 1/d2^2) = 4 * 8.854e-20 * 0.75e12 */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_cap_gain(&cap, &g));
    TEST_ASSERT_DOUBLE_WITHIN(1e-6 * 2.6563e-7, 4 * 8.8541878128e-20 * 0.75e12, (double)g);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_cap_reset(&cap));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_cap_invert(&cap, (gk_real)1e-16, &v2));
    TEST_ASSERT_TRUE(v1 == v2);
    /* failed init: instance unchanged */
    before = cap;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_cap_init(&cap, &c));
    TEST_ASSERT_EQUAL_MEMORY(&before, &cap, sizeof cap);
    /* never initialised */
    memset(&zero, 0, sizeof zero);
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_tfg_cap_invert(&zero, 0, &v1));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_tfg_cap_forward(&zero, 0, &v1));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_tfg_cap_gain(&zero, &v1));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_tfg_cap_linearize(&zero, 0, 0, &v1));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_tfg_cap_reset(&zero));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_tfg_cap_reset(NULL));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_tfg_cap_gain(NULL, &v1));
    /* a configuration inside the instance's storage */
    u.cfg = moved;
    TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_tfg_cap_init(&u.c, &u.cfg));
    TEST_ASSERT_EQUAL_MEMORY(&moved, &u.cfg, sizeof moved);
}

/* ---- table path (fixed mixing weights from a caller's work buffer) ---- */
static gk_real work[GK_TFG_WORK_LEN(400u, 1u)];
static int16_t x16[RMAX];
static int32_t x32[RMAX];

static gk_tfg_demod_config tab_cfg(unsigned D, double phase, double scale)
{
    gk_tfg_demod_config c = cfg_make(200e3, 10e3, phase, 100.0, 4, D, scale);
    c.work = work;
    c.work_len = sizeof work / sizeof work[0];
    return c;
}

/* Whole carrier periods (or half periods: the phase pattern repeats every 20 samples): the
 * table path runs, recovers scale*A and scale*B to the float resolution (<= 1e-6 relative,
 * noise-free input) and its outputs do not depend on how the samples are split. */
static void test_table_path_exact_and_split_independent(void)
{
    static const unsigned Ds[3] = {1u, 10u, 20u};
    const double A = 0.75, B = -0.4, sc = 2.5, phase = 0.4, amp = sc * 0.85;
    const size_t n = 40000; /* 0.2 s: settled after 0.05 s */
    size_t i, k;
    for (i = 0; i < 3; i++) {
        gk_tfg_demod d;
        gk_tfg_demod_config c = tab_cfg(Ds[i], phase, sc);
        gk_tfg_demod_path path = GK_TFG_PATH_NCO;
        size_t need = 0, no = 0, nu = 0, j, no2 = 0;
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_work_len(&c, &need));
        TEST_ASSERT_EQUAL_UINT(GK_TFG_WORK_LEN(20u, Ds[i] > 20u ? 20u : Ds[i]) *
                                   (Ds[i] > 20u ? 1u : 1u),
                               (unsigned)need);
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_mode(&d, &path));
        TEST_ASSERT_EQUAL_INT(GK_TFG_PATH_TABLE, path);
        make_tone(n, 200e3, 10e3, phase, A, B);
        no = run_all(&d, n);
        TEST_ASSERT_EQUAL_UINT((unsigned)(n / Ds[i]), (unsigned)no);
        /* steady state: the filter's float floor ~eps/g (g = tan(pi fc D/fs)): measured
         * 5e-7 / 2.5e-6 / 1.6e-5 at D = 20 / 10 / 1, the same on the NCO path; double: the
         * 2 f0 image at D = 1 ((100/20000)^4 = 6e-10), else 1e-12 */
        for (k = (size_t)(0.15 * 200e3) / Ds[i]; k < no; k++) {
            const double tol = GK_REAL_IS_FLOAT ? (Ds[i] == 20u   ? 1e-6
                                                   : Ds[i] == 10u ? 5e-6
                                                                  : 4e-5)
                                                : (Ds[i] == 1u ? 2e-9 : 1e-11);
            TEST_ASSERT_DOUBLE_WITHIN(tol * amp, sc * A, (double)orate[k]);
            TEST_ASSERT_DOUBLE_WITHIN(tol * amp, sc * B, (double)oquad[k]);
        }
        /* split into blocks of 7 and 1, and the single-sample call: bit for bit */
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_reset(&d));
        for (j = 0; j < n && no2 + 7u <= NOUT2;) {
            const size_t m = (j % 3u == 0u) ? 1u : 7u;
            const size_t mm = m < n - j ? m : n - j;
            size_t o1 = 0;
            if (j % 5u == 0u) {
                gk_real r, q;
                int ready = 0;
                TEST_ASSERT_EQUAL_INT(GK_OK, samp(&d, xin[j], &r, &q, &ready));
                if (ready) {
                    orate2[no2] = r;
                    oquad2[no2] = q;
                    no2++;
                }
                j++;
                continue;
            }
            TEST_ASSERT_EQUAL_INT(
                GK_OK, proc8(&d, xin + j, mm, orate2 + no2, oquad2 + no2, NOUT2 - no2, &o1, &nu));
            TEST_ASSERT_EQUAL_UINT((unsigned)mm, (unsigned)nu);
            no2 += o1;
            j += mm;
        }
        TEST_ASSERT_TRUE(no2 > 100u);
        TEST_ASSERT_EQUAL_MEMORY(orate, orate2, no2 * sizeof(gk_real));
        TEST_ASSERT_EQUAL_MEMORY(oquad, oquad2, no2 * sizeof(gk_real));
    }
}

/* The table and the NCO path compute the same demodulator: outputs agree to the arithmetic
 * floor; an f0 without a short phase period, or a work buffer too short, runs the NCO path. */
static void test_table_path_matches_nco_path(void)
{
    gk_tfg_demod dt, dn;
    gk_tfg_demod_config c = tab_cfg(10u, 0.3, 1.0), cn;
    gk_tfg_demod_path path = GK_TFG_PATH_TABLE;
    const size_t n = 30000;
    size_t no, no2 = 0, k, need = 1;
    cn = c;
    cn.work = NULL;
    cn.work_len = 0;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&dt, &c));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&dn, &cn));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_mode(&dn, &path));
    TEST_ASSERT_EQUAL_INT(GK_TFG_PATH_NCO, path);
    make_tone(n, 200e3, 10e3 + 37.0, 0.1, 0.6, 0.2); /* a rate signal at 37 Hz */
    no = run_all(&dt, n);
    TEST_ASSERT_EQUAL_INT(GK_OK, proc8(&dn, xin, n, orate2, oquad2, NOUT2, &no2, NULL));
    TEST_ASSERT_EQUAL_UINT((unsigned)no, (unsigned)no2);
    for (k = 0; k < no; k++) {
        TEST_ASSERT_DOUBLE_WITHIN(4 * FLOOR_REL, (double)orate2[k], (double)orate[k]);
        TEST_ASSERT_DOUBLE_WITHIN(4 * FLOOR_REL, (double)oquad2[k], (double)oquad[k]);
    }
    c.f0_hz = (gk_real)10007.3; /* no period within GK_TFG_TABLE_MAX samples */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_work_len(&c, &need));
    TEST_ASSERT_EQUAL_UINT(0u, (unsigned)need);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&dt, &c));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_mode(&dt, &path));
    TEST_ASSERT_EQUAL_INT(GK_TFG_PATH_NCO, path);
    c = tab_cfg(10u, 0.3, 1.0);
    c.work_len = GK_TFG_WORK_LEN(20u, 10u) - 1u; /* too short */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&dt, &c));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_mode(&dt, &path));
    TEST_ASSERT_EQUAL_INT(GK_TFG_PATH_NCO, path);
    c.work_len = GK_TFG_WORK_LEN(20u, 10u);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&dt, &c));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_mode(&dt, &path));
    TEST_ASSERT_EQUAL_INT(GK_TFG_PATH_TABLE, path);
    /* a work buffer without length, or overlapping the instance */
    c.work_len = 0;
    c.work = NULL;
    c.work_len = 5;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&dt, &c));
    {
        union {
            gk_tfg_demod d;
            gk_real w[GK_TFG_WORK_LEN(20u, 10u)];
        } u;
        gk_tfg_demod_config ca = tab_cfg(10u, 0.3, 1.0);
        memset(&u, 0x5A, sizeof u);
        ca.work = u.w;
        ca.work_len = GK_TFG_WORK_LEN(20u, 10u);
        TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_tfg_demod_init(&u.d, &ca));
    }
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_tfg_demod_work_len(NULL, &need));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_tfg_demod_mode(&dt, NULL));
}

/* int16 codes with offset 0 on the table path: the inlined loop (no clip count) forms the offset
 * term anyway and must give the counting loop's outputs (which skips the term) bit for bit, also
 * for blocks of zero codes (sums of +-0 products) and weights of either sign. */
static void test_integer_adc_offset_zero_same_bits(void)
{
    static const uint32_t ds[2] = {10u, 20u};
    const size_t n = 12000;
    size_t i, j;
    make_tone(n, 200e3, 10e3 + 21.0, 0.2, 0.5, -0.3);
    for (i = 0; i < n; i++) x16[i] = (int16_t)lrint((double)xin[i] * 30000.0);
    for (i = 0; i < 400; i++) x16[i] = 0; /* whole blocks of zero codes first */
    for (j = 0; j < 2; j++) {
        gk_tfg_demod dc, dn;
        const gk_tfg_demod_config c = tab_cfg(ds[j], 0.0, 1.0);
        gk_tfg_adc adc;
        gk_tfg_demod_out oc, on;
        gk_tfg_demod_path path = GK_TFG_PATH_NCO;
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_adc_default(&adc));
        adc.scale = (gk_real)(1.0 / 30000.0);
        adc.offset = 0;
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&dc, &c));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_mode(&dc, &path));
        TEST_ASSERT_EQUAL_INT(GK_TFG_PATH_TABLE, path);
        dn = dc;
        oc.rate = orate;
        oc.quad = oquad;
        oc.cap = NMAX;
        on.rate = orate2;
        on.quad = oquad2;
        on.cap = NOUT2;
        adc.count_clip = 1;
        TEST_ASSERT_EQUAL_INT(GK_OK, settled_ok(gk_tfg_demod_process_i16(&dc, x16, n, &adc, &oc)));
        adc.count_clip = 0;
        TEST_ASSERT_EQUAL_INT(GK_OK, settled_ok(gk_tfg_demod_process_i16(&dn, x16, n, &adc, &on)));
        TEST_ASSERT_EQUAL_UINT((unsigned)(n / ds[j]), (unsigned)oc.n_out);
        TEST_ASSERT_EQUAL_UINT((unsigned)oc.n_out, (unsigned)on.n_out);
        TEST_ASSERT_EQUAL_MEMORY(orate, orate2, oc.n_out * sizeof orate[0]);
        TEST_ASSERT_EQUAL_MEMORY(oquad, oquad2, oc.n_out * sizeof oquad[0]);
    }
}

/* Integer ADC input: the i16/i32 calls equal the real call on scale*(code - offset) to the
 * arithmetic floor, on both paths; clipped codes are counted exactly; bad ADC descriptors are
 * refused with nothing consumed. */
static void test_integer_adc_input(void)
{
    const double q = 30000.0, off = 12.0, sc = 1.0 / q;
    const size_t n = 30000;
    int table;
    size_t i, k;
    make_tone(n, 200e3, 10e3 + 21.0, 0.2, 0.5, -0.3);
    for (i = 0; i < n; i++) {
        x16[i] = (int16_t)lrint((double)xin[i] * q + off);
        x32[i] = (int32_t)lrint((double)xin[i] * q * 64.0 + off);
    }
    /* clipped codes at both limits of a 12-bit range inside int16 */
    for (table = 0; table < 2; table++) {
        gk_tfg_demod d16, d32, dr;
        gk_tfg_demod_config c = tab_cfg(20u, 0.0, 1.0);
        gk_tfg_adc adc, adc32;
        gk_tfg_demod_out o;
        size_t no = 0, nr = 0;
        if (!table) {
            c.work = NULL;
            c.work_len = 0;
        }
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_adc_default(&adc));
        TEST_ASSERT_EQUAL_INT(-32768, adc.code_min);
        TEST_ASSERT_EQUAL_INT(32767, adc.code_max);
        adc.scale = (gk_real)sc;
        adc.offset = (gk_real)off;
        adc32 = adc;
        adc32.scale = (gk_real)(sc / 64.0);
        adc32.code_min = -2000000;
        adc32.code_max = 2000000;
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d16, &c));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d32, &c));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&dr, &c));
        for (i = 0; i < n; i++) xin[i] = (gk_real)(((double)x16[i] - off) * sc);
        TEST_ASSERT_EQUAL_INT(GK_OK, proc8(&dr, xin, n, orate2, oquad2, NOUT2, &nr, NULL));
        o.rate = orate;
        o.quad = oquad;
        o.cap = NMAX;
        TEST_ASSERT_EQUAL_INT(GK_OK, settled_ok(gk_tfg_demod_process_i16(&d16, x16, n, &adc, &o)));
        TEST_ASSERT_EQUAL_UINT((unsigned)n, (unsigned)o.n_used);
        TEST_ASSERT_EQUAL_UINT(0u, (unsigned)o.n_clip);
        no = o.n_out;
        TEST_ASSERT_EQUAL_UINT((unsigned)nr, (unsigned)no);
        for (k = 0; k < no; k++) {
            TEST_ASSERT_DOUBLE_WITHIN(4 * FLOOR_REL, (double)orate2[k], (double)orate[k]);
            TEST_ASSERT_DOUBLE_WITHIN(4 * FLOOR_REL, (double)oquad2[k], (double)oquad[k]);
        }
        /* rate/quad of the 0.5/-0.3 tone at 21 Hz: |H(21 Hz)| ~ 1 */
        TEST_ASSERT_DOUBLE_WITHIN(
            0.02, 0.583,
            sqrt((double)orate[no - 1] * orate[no - 1] + (double)oquad[no - 1] * oquad[no - 1]));
        TEST_ASSERT_EQUAL_INT(GK_OK,
                              settled_ok(gk_tfg_demod_process_i32(&d32, x32, n, &adc32, &o)));
        TEST_ASSERT_EQUAL_UINT((unsigned)no, (unsigned)o.n_out);
        /* the int32 codes carry 64x finer quantisation than the int16 reference's */
        for (k = 0; k < no; k++) {
            TEST_ASSERT_DOUBLE_WITHIN(5e-5, (double)orate2[k], (double)orate[k]);
        }
        /* the clip count does not change the outputs (int32 codes without it run the counting
         * loop, int16 codes their own loop): bit for bit the counted call's, n_clip 0 */
        {
            gk_tfg_demod dn;
            gk_tfg_adc an = adc32;
            gk_tfg_demod_out on;
            an.count_clip = 0;
            on.rate = orate2;
            on.quad = oquad2;
            on.cap = NOUT2;
            TEST_ASSERT_TRUE(no <= NOUT2);
            TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&dn, &c));
            TEST_ASSERT_EQUAL_INT(GK_OK,
                                  settled_ok(gk_tfg_demod_process_i32(&dn, x32, n, &an, &on)));
            TEST_ASSERT_EQUAL_UINT((unsigned)no, (unsigned)on.n_out);
            TEST_ASSERT_EQUAL_UINT(0u, (unsigned)on.n_clip);
            TEST_ASSERT_EQUAL_MEMORY(orate, orate2, no * sizeof orate[0]);
            TEST_ASSERT_EQUAL_MEMORY(oquad, oquad2, no * sizeof oquad[0]);
        }
        /* clipping: codes at/beyond the limits counted, split calls count the same */
        {
            static const int16_t clipped[8] = {32767, 32767, -32768, 100, 4095, 4096, 0, -1};
            gk_tfg_adc a12 = adc;
            size_t nc = 0;
            a12.code_min = 0;
            a12.code_max = 4095;
            o.rate = NULL;
            o.quad = NULL;
            TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_reset(&d16));
            TEST_ASSERT_EQUAL_INT(GK_OK,
                                  settled_ok(gk_tfg_demod_process_i16(&d16, clipped, 8, &a12, &o)));
            TEST_ASSERT_EQUAL_UINT(7u, (unsigned)o.n_clip); /* all but 100 */
            for (i = 0; i < 8; i++) {
                TEST_ASSERT_EQUAL_INT(
                    GK_OK, settled_ok(gk_tfg_demod_process_i16(&d16, clipped + i, 1, &adc, &o)));
                nc += o.n_clip;
            }
            TEST_ASSERT_EQUAL_UINT(3u, (unsigned)nc); /* 32767 twice, -32768 */
            a12.count_clip = 0;
            TEST_ASSERT_EQUAL_INT(GK_OK,
                                  settled_ok(gk_tfg_demod_process_i16(&d16, clipped, 8, &a12, &o)));
            TEST_ASSERT_EQUAL_UINT(0u, (unsigned)o.n_clip);
            /* descriptor errors: nothing consumed, state unchanged */
            {
                gk_tfg_demod keep = d16;
                gk_tfg_adc bad = adc;
                TEST_ASSERT_EQUAL_INT(GK_E_NULL,
                                      gk_tfg_demod_process_i16(&d16, clipped, 8, NULL, &o));
                bad.scale = (gk_real)NAN;
                TEST_ASSERT_EQUAL_INT(GK_E_INVALID,
                                      gk_tfg_demod_process_i16(&d16, clipped, 8, &bad, &o));
                bad = adc;
                bad.scale = 0;
                TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_tfg_demod_process_i32(&d16, x32, 8, &bad, &o));
                bad = adc;
                bad.code_min = bad.code_max;
                TEST_ASSERT_EQUAL_INT(GK_E_RANGE,
                                      gk_tfg_demod_process_i16(&d16, clipped, 8, &bad, &o));
                TEST_ASSERT_EQUAL_MEMORY(&keep, &d16, sizeof keep);
                TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_tfg_adc_default(NULL));
            }
        }
    }
}

/* The table path's weights (cos, sin of the exact phase ph0 + j f0/fs turns, computed by the
 * library without libm) against the C library's long double functions: within 3 ulps of 1
 * in float (3.6e-7) and 1e-15 in double (a few ulps with the rounding of the phase offset
 * phase_rad/(2 pi) to the accumulator); where long double is double (the Cortex-M targets) the
 * reference's own rounding of its angle (up to 9 x 2^-53 rad) and of cos/sin adds to it: 8e-15. */
static void test_table_weights_accurate(void)
{
    static gk_real work[GK_TFG_WORK_LEN(200u, 10u)];
    static const double ph[3] = {0.0, 1.234, -2.9};
    const double tol = GK_REAL_IS_FLOAT ? 3.6e-7 : (LDBL_MANT_DIG > 53 ? 1e-15 : 8e-15);
    int p;
    for (p = 0; p < 3; p++) {
        gk_tfg_demod d;
        gk_tfg_demod_config c = cfg_make(200e3, 11e3, ph[p], 100.0, 4, 10u, 1.0);
        gk_tfg_demod_path path = GK_TFG_PATH_NCO;
        unsigned j;
        c.work = work;
        c.work_len = GK_TFG_WORK_LEN(200u, 10u);
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_mode(&d, &path));
        TEST_ASSERT_EQUAL_INT(GK_TFG_PATH_TABLE, path);
        for (j = 0; j < 200u; j++) {
            const long double cyc = (long double)j * 11000.0L / 200000.0L;
            const long double a =
                2.0L * 3.14159265358979323846264338327950288L * (cyc - floorl(cyc)) +
                (long double)ph[p];
            TEST_ASSERT_DOUBLE_WITHIN(tol, (double)cosl(a), (double)work[2u * j]);
            TEST_ASSERT_DOUBLE_WITHIN(tol, (double)sinl(a), (double)work[2u * j + 1u]);
        }
    }
}

/* Run-time retune (gk_tfg_demod_retune): a drive whose frequency steps from f1 to f2 at sample
 * ns, phase-continuous (the phase at ns is where f1 left it), demodulated with the reference
 * retuned to f2 at ns, keeps rate = A and quad = B through the step: no phase jump (a jump of
 * dphi would rotate (A, B) by dphi: the naive restart at phase 2 pi f2 ns/fs is 2 pi 20 Hz
 * 0.2 s = 25 rad off here). The tolerance: the 2 f0 image at 2 f2 folds to 40 Hz at the
 * output rate 10 kHz, next to the boxcar's null at 20 kHz (|B(2 f2)| = 0.002, computed below
 * from the boxcar's definition) and inside the passband (|W| <= 1): that fraction of the
 * amplitude (5 % margin), plus the arithmetic floor. Without the retune the
 * outputs rotate at f2 - f1 (the test can fail). Both paths; the table path moves to the NCO. */
static void test_retune_follows_frequency_step(void)
{
    const double fs = 200e3, f1 = 10e3, f2 = 10e3 + 20.0, A = 0.5, B = -0.3, amp = 0.583;
    const size_t n = 60000, ns = 40010; /* the step inside an output block */
    const double img = fabs(sin(M_PI * 2.0 * f2 * 20.0 / fs) / (20.0 * sin(M_PI * 2.0 * f2 / fs)));
    static gk_real work[GK_TFG_WORK_LEN(20u, 20u)];
    int table;
    size_t i;
    for (i = 0; i < n; i++) {
        const double cyc = i < ns ? cycles((double)i, f1 / fs)
                                  : cycles((double)ns, f1 / fs) + cycles((double)(i - ns), f2 / fs);
        double c, sn;
        cis(cyc - floor(cyc), 0.0, &c, &sn);
        xin[i] = (gk_real)(A * c + B * sn);
    }
    for (table = 0; table < 2; table++) {
        gk_tfg_demod d, plain, keep;
        gk_tfg_demod_config c = cfg_make(fs, f1, 0.0, 100.0, 4, 20u, 1.0);
        gk_tfg_demod_path path = GK_TFG_PATH_NCO;
        size_t n1 = 0, n2 = 0, np = 0, k;
        uint32_t settle = 0;
        double worst = 0.0;
        c.retune_hz = (gk_real)50.0;
        if (table) {
            c.work = work;
            c.work_len = GK_TFG_WORK_LEN(20u, 20u);
        }
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&plain, &c));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_mode(&d, &path));
        TEST_ASSERT_EQUAL_INT(table ? GK_TFG_PATH_TABLE : GK_TFG_PATH_NCO, path);
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_settling(&d, &settle));
        TEST_ASSERT_EQUAL_INT(GK_OK, proc8(&d, xin, ns, orate, oquad, NMAX, &n1, NULL));
        /* bad requests change nothing */
        keep = d;
        TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_tfg_demod_retune(NULL, (gk_real)f2));
        TEST_ASSERT_EQUAL_INT(GK_E_INVALID, gk_tfg_demod_retune(&d, (gk_real)NAN));
        TEST_ASSERT_EQUAL_INT(GK_E_INVALID, gk_tfg_demod_retune(&d, (gk_real)INFINITY));
        TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_tfg_demod_retune(&d, (gk_real)(f1 + 60.0)));
        TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_tfg_demod_retune(&d, (gk_real)(f1 - 60.0)));
        TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_tfg_demod_retune(&d, (gk_real)-1.0));
        TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_tfg_demod_retune(&d, (gk_real)(fs)));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_retune(&d, (gk_real)f1)); /* no change */
        TEST_ASSERT_EQUAL_MEMORY(&keep, &d, sizeof d);
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_retune(&d, (gk_real)f2));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_mode(&d, &path));
        TEST_ASSERT_EQUAL_INT(GK_TFG_PATH_NCO, path);
        TEST_ASSERT_EQUAL_INT(
            GK_OK, proc8(&d, xin + ns, n - ns, orate + n1, oquad + n1, NMAX - n1, &n2, NULL));
        TEST_ASSERT_EQUAL_INT(GK_OK, proc8(&plain, xin, n, orate2, oquad2, NOUT2, &np, NULL));
        TEST_ASSERT_EQUAL_UINT((unsigned)np, (unsigned)(n1 + n2));
        for (k = settle + 50u; k < n1 + n2; k++) {
            const double e = fmax(fabs((double)orate[k] - A), fabs((double)oquad[k] - B));
            if (e > worst) worst = e;
        }
        TEST_ASSERT_TRUE_MESSAGE(worst <= 1.05 * img * amp + 4 * FLOOR_REL * amp,
                                 "rate/quad continuous through the retune");
        /* without the retune the outputs rotate by 2 pi 20 Hz t: 0.12 rad after 1 ms */
        TEST_ASSERT_TRUE(fabs((double)orate2[np - 1] - A) > 0.05);
    }
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_defaults);
    RUN_TEST(test_retune_follows_frequency_step);
    RUN_TEST(test_table_weights_accurate);
    RUN_TEST(test_bad_configs_rejected);
    RUN_TEST(test_not_init_and_nulls);
    RUN_TEST(test_ab_recovery_with_phase);
    RUN_TEST(test_cutoff_is_minus_3db);
    RUN_TEST(test_response_function);
    RUN_TEST(test_image_rejected);
    RUN_TEST(test_out_of_band_tones_rejected);
    RUN_TEST(test_step_response);
    RUN_TEST(test_block_split_equals_single_block);
    RUN_TEST(test_buffer_too_small);
    RUN_TEST(test_nan_rejected_and_state_kept);
    RUN_TEST(test_external_reference);
    RUN_TEST(test_no_phase_drift_long_run);
    RUN_TEST(test_cap_roundtrip);
    RUN_TEST(test_cap_linearize_removes_cubic);
    RUN_TEST(test_cap_bad_inputs);
    RUN_TEST(test_settling_flags_follow_step_response);
    RUN_TEST(test_settling_single_sample_call);
    RUN_TEST(test_init_with_aliased_config);
    RUN_TEST(test_corrupted_fields_not_trusted);
    RUN_TEST(test_response_at_subnormal_frequency);
    RUN_TEST(test_cap_instance_shape);
    RUN_TEST(test_cap_fast_path);
    RUN_TEST(test_table_path_exact_and_split_independent);
    RUN_TEST(test_table_path_matches_nco_path);
    RUN_TEST(test_integer_adc_input);
    RUN_TEST(test_integer_adc_offset_zero_same_bits);
    return UNITY_END();
}
