/* test_robust_tfg.c - adversarial inputs for every public function of the TFG demodulator and
 * the capacitance linearisation (tfg.h): NULL pointers, uninitialised (zero / garbage) and
 * failed-init instances, the input classes NaN, +-Inf, 0, -1, denormal, huge, guard bytes;
 * and recovery after a bad stretch of input (NaN samples replaced, ADC saturation, samples so
 * large that the filter input would overflow). Matrix: tools/docs/robustness.md. */
#include <math.h>
#include <string.h>

#include "gyrokit/tfg.h"
#include "robust_common.h"
#include "unity.h"

void setUp(void) {}
void tearDown(void) {}

#define OK GK_OK
#define INV GK_E_INVALID
#define CFG GK_E_CONFIG
#define RNG GK_E_RANGE
#define NUM GK_E_NUMERIC

#include "tfg_calls.h"


static gk_tfg_demod_config base_cfg(void)
{
    gk_tfg_demod_config c;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_config_default(&c));
    c.fs_hz = GK_R(48000.0);
    c.f0_hz = GK_R(1000.0);
    c.cutoff_hz = GK_R(100.0);
    c.decim = 8u;
    return c;
}

static void test_init_matrix(void)
{
    /* columns: NaN +Inf -Inf 0 -1 denormal huge */
    static const gk_status want[5][RC_COUNT] = {
        {CFG, CFG, CFG, CFG, CFG, CFG, CFG}, /* fs (denormal/huge: f0 outside (0, fs/2)) */
        {CFG, CFG, CFG, CFG, CFG, CFG, CFG}, /* f0 (denormal: cutoff >= f0) */
        {CFG, CFG, CFG, OK, OK, OK, OK},     /* phase (any finite angle) */
        {CFG, CFG, CFG, CFG, CFG, CFG, CFG}, /* cutoff (denormal: filter design underflows) */
        {CFG, CFG, CFG, CFG, OK, CFG, OK},   /* scale (denormal: 2*scale/D underflows to 0;
                                                huge: float -> 2*scale overflows) */
    };
    gk_tfg_demod_config c = base_cfg();
    GUARDED(gk_tfg_demod) d;
    GUARDED(gk_tfg_demod_config) cg;
    int f, v;
    GUARD_SET(d);
    GUARD_SET(cg);
    expect_status(gk_tfg_demod_config_default(NULL), GK_E_NULL, "gk_tfg_demod_config_default",
                  "NULL");
    expect_status(gk_tfg_demod_init(NULL, &c), GK_E_NULL, "gk_tfg_demod_init", "NULL d");
    expect_status(gk_tfg_demod_init(&d.v, NULL), GK_E_NULL, "gk_tfg_demod_init", "NULL cfg");
    for (f = 0; f < 5; f++) {
        for (v = 0; v < RC_COUNT; v++) {
            gk_tfg_demod before;
            gk_status s, w = want[f][v];
            char what[64];
            gk_real *p;
            cg.v = c;
            p = f == 0   ? &cg.v.fs_hz
                : f == 1 ? &cg.v.f0_hz
                : f == 2 ? &cg.v.phase_rad
                : f == 3 ? &cg.v.cutoff_hz
                         : &cg.v.scale;
            *p = rc_value(v);
            /* float: 2*scale overflows for scale = 3e38 -> gain not finite */
            if (GK_REAL_IS_FLOAT && f == 4 && v == RC_HUGE) w = CFG;
            memset(&d.v, 0x5A, sizeof d.v);
            before = d.v;
            s = gk_tfg_demod_init(&d.v, &cg.v);
            snprintf(what, sizeof what, "field %d = %s", f, rc_name[v]);
            expect_status(s, w, "gk_tfg_demod_init", what);
            if (s != GK_OK) TEST_ASSERT_EQUAL_MEMORY(&before, &d.v, sizeof before);
            GUARD_CHECK(d);
            GUARD_CHECK(cg);
        }
    }
    {
        static const int orders[6] = {-1, 0, 1, 4, 9, 1000};
        static const gk_status wo[6] = {CFG, CFG, OK, OK, CFG, CFG};
        static const uint32_t decims[6] = {0u, 1u, 8u, 1000000u, 1000001u, 0xFFFFFFFFu};
        static const gk_status wd[6] = {CFG, OK, OK, CFG, CFG, CFG};
        int k;
        for (k = 0; k < 6; k++) {
            cg.v = c;
            cg.v.order = orders[k];
            expect_status(gk_tfg_demod_init(&d.v, &cg.v), wo[k], "gk_tfg_demod_init", "order");
            cg.v = c;
            cg.v.decim = decims[k];
            expect_status(gk_tfg_demod_init(&d.v, &cg.v), wd[k], "gk_tfg_demod_init", "decim");
        }
    }
    GUARD_CHECK(d);
}

static void test_uninitialised_and_null(void)
{
    int fill;
    gk_real x[4] = {1, 2, 3, 4}, r[4], q[4];
    size_t no = 9, nu = 9;
    for (fill = 0; fill < 3; fill++) {
        gk_tfg_demod d;
        gk_real a = 7, b = 7;
        int ready = 5;
        if (fill == 2) {
            gk_tfg_demod_config bad = base_cfg();
            bad.f0_hz = GK_R(30000.0);
            memset(&d, 0, sizeof d);
            TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_tfg_demod_init(&d, &bad)); /* failed init */
        } else {
            memset(&d, fill ? 0xA5 : 0x00, sizeof d);
        }
        expect_status(gk_tfg_demod_reset(&d), GK_E_NOT_INIT, "gk_tfg_demod_reset", "uninit");
        expect_status(samp(&d, 1, &a, &b, &ready), GK_E_NOT_INIT, "gk_tfg_demod_sample", "uninit");
        expect_status(proc8(&d, x, 4, r, q, 4, &no, &nu), GK_E_NOT_INIT, "gk_tfg_demod_process",
                      "uninit");
        expect_status(proc10(&d, x, x, x, 4, r, q, 4, &no, &nu), GK_E_NOT_INIT,
                      "gk_tfg_demod_process_ext", "uninit");
        expect_status(gk_tfg_demod_response(&d, 1, &a), GK_E_NOT_INIT, "gk_tfg_demod_response",
                      "uninit");
        expect_status(gk_tfg_demod_output_rate(&d, &a), GK_E_NOT_INIT, "gk_tfg_demod_output_rate",
                      "uninit");
        TEST_ASSERT_TRUE(a == 7 && b == 7 && ready == 5);
    }
    {
        gk_tfg_demod_config c = base_cfg();
        gk_tfg_demod d;
        gk_real a;
        int ready;
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
        expect_status(gk_tfg_demod_reset(NULL), GK_E_NULL, "gk_tfg_demod_reset", "NULL");
        expect_status(samp(NULL, 1, &a, &a, &ready), GK_E_NULL, "gk_tfg_demod_sample", "NULL d");
        expect_status(samp(&d, 1, &a, &a, NULL), GK_E_NULL, "gk_tfg_demod_sample", "NULL ready");
        {
            /* NULL rate or quad is GK_E_NULL on every call (with no output due too): nothing
             * written, nothing consumed; after D - 1 = 7 good calls the 8th completes an output */
            int k;
            for (k = 0; k < 8; k++) {
                const uint32_t bl0 = d.blk_left;
                ready = 5;
                expect_status(samp(&d, 1, k & 1 ? NULL : &a, k & 1 ? &a : NULL, &ready), GK_E_NULL,
                              "gk_tfg_demod_sample", "NULL rate/quad");
                TEST_ASSERT_EQUAL_INT(5, ready);
                TEST_ASSERT_EQUAL_UINT((unsigned)bl0, (unsigned)d.blk_left);
                if (k < 7) {
                    expect_status(samp(&d, 1, &a, &a, &ready), GK_OK, "gk_tfg_demod_sample",
                                  "no output due");
                    TEST_ASSERT_EQUAL_INT(0, ready);
                }
            }
            TEST_ASSERT_EQUAL_UINT(1u, (unsigned)d.blk_left);
            expect_status(samp(&d, 1, &a, &a, &ready), GK_OK, "gk_tfg_demod_sample", "output");
            TEST_ASSERT_EQUAL_INT(1, ready);
            TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_reset(&d));
        }
        expect_status(proc8(&d, NULL, 4, r, q, 4, &no, &nu), GK_E_NULL, "gk_tfg_demod_process",
                      "NULL x");
        expect_status(proc8(&d, x, 4, r, q, 4, NULL, &nu), GK_E_NULL, "gk_tfg_demod_process",
                      "NULL n_out");
        expect_status(proc8(&d, NULL, 0, NULL, NULL, 0, &no, NULL), GK_OK, "gk_tfg_demod_process",
                      "n = 0");
        expect_status(proc10(&d, x, NULL, NULL, 4, r, q, 4, &no, &nu), GK_E_NULL,
                      "gk_tfg_demod_process_ext", "NULL ri");
        expect_status(proc8(&d, x, 4, r, q, 0, &no, &nu), GK_OK, "gk_tfg_demod_process",
                      "cap 0, no output due");
        {
            gk_real big[16] = {0};
            expect_status(proc8(&d, big, 16, r, q, 1, &no, &nu), GK_E_BUFFER,
                          "gk_tfg_demod_process", "cap too small");
            TEST_ASSERT_TRUE(no == 0 && nu == 0);
        }
        expect_status(gk_tfg_demod_response(&d, 1, NULL), GK_E_NULL, "gk_tfg_demod_response",
                      "NULL mag");
        expect_status(gk_tfg_demod_output_rate(NULL, &a), GK_E_NULL, "gk_tfg_demod_output_rate",
                      "NULL");
    }
}

static void test_sample_and_response_classes(void)
{
    /* a single huge sample is accepted; the block it completes is what overflows */
    static const gk_status w_sample[RC_COUNT] = {INV, INV, INV, OK, OK, OK, OK};
    static const gk_status w_resp[RC_COUNT] = {INV, INV, INV, OK, RNG, OK, RNG};
    gk_tfg_demod_config c = base_cfg();
    GUARDED(gk_tfg_demod) d;
    int v;
    GUARD_SET(d);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d.v, &c));
    for (v = 0; v < RC_COUNT; v++) {
        GUARDED(gk_real) a;
        GUARDED(gk_real) b;
        gk_tfg_demod snap = d.v;
        int ready = 0;
        gk_status s;
        GUARD_SET(a);
        GUARD_SET(b);
        s = samp(&d.v, rc_value(v), &a.v, &b.v, &ready);
        expect_status(s, w_sample[v], "gk_tfg_demod_sample", rc_name[v]);
        if (s != GK_OK) TEST_ASSERT_EQUAL_MEMORY(&snap, &d.v, sizeof snap); /* not consumed */
        s = gk_tfg_demod_response(&d.v, rc_value(v), &a.v);
        expect_status(s, w_resp[v], "gk_tfg_demod_response", rc_name[v]);
        if (s == GK_OK) TEST_ASSERT_TRUE(all_finite(&a.v, 1) && a.v >= 0);
        GUARD_CHECK(a);
        GUARD_CHECK(b);
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_reset(&d.v));
    }
    GUARD_CHECK(d);
}

/* Run n samples of A cos(2 pi f0 t + phi) (phi = reference phase 0) through d; bad stretch
 * [n0, n1) handled per mode; returns the last rate output. */
static gk_real run_with_stretch(gk_tfg_demod *d, long n, long n0, long n1, int mode,
                                int *n_overflow)
{
    const double A = 0.25, w = 2.0 * 3.14159265358979323846 * 1000.0 / 48000.0;
    gk_real rate = 0, quad = 0, last = 0;
    long k;
    *n_overflow = 0;
    for (k = 0; k < n; k++) {
        gk_real x = (gk_real)(A * cos(w * (double)k));
        int ready = 0;
        gk_status s;
        if (k >= n0 && k < n1) {
            if (mode == 0) x = rc_value(RC_NAN);
            if (mode == 1) x = x > GK_R(0.05) ? GK_R(0.05) : (x < GK_R(-0.05) ? GK_R(-0.05) : x);
            /* beyond REAL_MAX / 2^20 per block: the block is dropped with GK_E_OVERFLOW
             * (smaller huge values such as 1e300 are filtered linearly and fade out at the
             * filter's decay rate, ln(1e300 / 1e-7) / 240 s = 3 s) */
            if (mode == 2) x = (k & 1) ? GK_REAL_MAX / 4 : -GK_REAL_MAX / 4;
        }
        s = samp(d, x, &rate, &quad, &ready);
        if (s == GK_E_INVALID) {
            /* documented: the sample is not consumed; replace it (keeps the time base) */
            TEST_ASSERT_EQUAL_INT(GK_OK, samp(d, 0, &rate, &quad, &ready));
        } else if (s == GK_E_OVERFLOW) {
            (*n_overflow)++;
        } else {
            TEST_ASSERT_EQUAL_INT(GK_OK, s);
        }
        if (ready) {
            TEST_ASSERT_TRUE(all_finite(&rate, 1) && all_finite(&quad, 1));
            last = rate;
        }
    }
    return last;
}

/* After a bad stretch (0.05 s of NaN, of ADC clipping at 20 % of the amplitude, of +-huge
 * samples) the rate returns to scale*A = 0.25 within 1e-6 relative 0.1 s after the stretch:
 * the slowest pole of the 4th-order 100 Hz Butterworth decays as exp(-2 pi 100 sin(pi/8) t),
 * exp(-24) = 4e-11 after 0.1 s; the 2 f0 image is attenuated by (2000/100)^4 = 1.6e5 and the
 * boxcar; the float build carries ~1e-7 relative rounding in the mixing sums. */
static void test_recovery_after_bad_stretch(void)
{
    gk_tfg_demod_config c = base_cfg();
    gk_tfg_demod d;
    int mode, nov;
    for (mode = 0; mode < 3; mode++) {
        gk_real r;
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&d, &c));
        r = run_with_stretch(&d, 48000L * 3 / 10, 4800, 7200, mode, &nov);
        TEST_ASSERT_DOUBLE_WITHIN(1e-6 * 0.25, 0.25, (double)r);
        if (mode == 2)
            TEST_ASSERT_TRUE_MESSAGE(nov > 0, "huge samples must report GK_E_OVERFLOW");
        else
            TEST_ASSERT_EQUAL_INT(0, nov);
    }
}

static void test_cap_matrix(void)
{
    static const gk_status w_chk[3][RC_COUNT] = {
        /* eps_as (denormal, double: d1^3/(4 eps_as) overflows; huge: the gain overflows) */
        {CFG, CFG, CFG, CFG, CFG, GK_REAL_IS_FLOAT ? OK : CFG, CFG},
        {CFG, CFG, CFG, CFG, CFG, CFG, CFG}, /* d1 (denormal: ratio > 100; huge: d2 <= d1) */
        {CFG, CFG, CFG, CFG, CFG, CFG, CFG}, /* d2 */
    };
    static const gk_status w_fwd[RC_COUNT] = {INV, INV, INV, OK, RNG, OK, RNG};
    static const gk_status w_inv[RC_COUNT] = {INV, INV, INV, OK, OK, OK, OK};
    gk_tfg_cap_config c = {GK_R(1e-17), GK_R(2e-6), GK_R(4e-6), GK_R(0.5)};
    GUARDED(gk_tfg_cap_config) cg;
    int f, v;
    gk_real out;
    GUARD_SET(cg);
    expect_status(cap_init_status(NULL), GK_E_NULL, "gk_tfg_cap_check", "NULL");
    expect_status(capx_forward(&c, 0, NULL), GK_E_NULL, "gk_tfg_cap_forward", "NULL out");
    expect_status(capx_invert(NULL, 0, &out), GK_E_NULL, "gk_tfg_cap_invert", "NULL cfg");
    expect_status(capx_gain(&c, NULL), GK_E_NULL, "gk_tfg_cap_gain", "NULL out");
    expect_status(capx_linearize(&c, 0, 0, NULL), GK_E_NULL, "gk_tfg_cap_linearize", "NULL out");
    for (f = 0; f < 3; f++) {
        for (v = 0; v < RC_COUNT; v++) {
            cg.v = c;
            ((gk_real *)&cg.v)[f] = rc_value(v);
            expect_status(cap_init_status(&cg.v), w_chk[f][v], "gk_tfg_cap_check", rc_name[v]);
            expect_status(capx_invert(&cg.v, GK_R(1e-12), &out), w_chk[f][v], "capx_invert(cfg)",
                          rc_name[v]);
            GUARD_CHECK(cg);
        }
    }
    for (v = 0; v < RC_COUNT; v++) {
        GUARDED(gk_real) o;
        gk_status s;
        GUARD_SET(o);
        s = capx_forward(&c, rc_value(v), &o.v);
        expect_status(s, w_fwd[v], "gk_tfg_cap_forward", rc_name[v]);
        if (s == GK_OK) TEST_ASSERT_TRUE(all_finite(&o.v, 1));
        s = capx_invert(&c, rc_value(v), &o.v);
        expect_status(s, w_inv[v], "gk_tfg_cap_invert", rc_name[v]);
        if (s == GK_OK) TEST_ASSERT_TRUE(all_finite(&o.v, 1) && fabs((double)o.v) < (double)c.d1_m);
        s = capx_linearize(&c, rc_value(v), 0, &o.v);
        expect_status(s, w_inv[v], "gk_tfg_cap_linearize", rc_name[v]);
        if (s == GK_OK) TEST_ASSERT_TRUE(all_finite(&o.v, 1));
        GUARD_CHECK(o);
    }
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_init_matrix);
    RUN_TEST(test_uninitialised_and_null);
    RUN_TEST(test_sample_and_response_classes);
    RUN_TEST(test_recovery_after_bad_stretch);
    RUN_TEST(test_cap_matrix);
    return UNITY_END();
}
