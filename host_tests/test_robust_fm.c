/* test_robust_fm.c - adversarial inputs for every public function of the FM estimator (fm.h):
 * NULL pointers, uninitialised (zero / garbage) and failed-init instances, and the input
 * classes NaN, +-Inf, 0, -1, denormal, huge for every real argument. Each call returns the
 * status in the matrix below (also tools/docs/robustness.md), the instance is never modified
 * (read-only after init), and nothing is written outside the caller's structs (guard bytes).
 * Also: measurements no rate explains are never answered with an OK status. */
#include <string.h>

#include "gyrokit/fm.h"
#include "robust_common.h"
#include "unity.h"

void setUp(void) {}
void tearDown(void) {}

#define OK GK_OK
#define INV GK_E_INVALID
#define CFG GK_E_CONFIG
#define RNG GK_E_RANGE
#define NOS GK_E_NO_SOLUTION
#define CRT GK_E_CRITICAL

/* a mismatched pair with a critical rate (c2 < 0), the typical test configuration */
static gk_fm_config base_cfg(void)
{
    gk_fm_config c;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_config_default(&c));
    c.omega1 = GK_R(10000.0);
    c.omega2 = GK_R(10010.0);
    c.c1 = GK_R(1.6);
    c.c3 = GK_R(1.6);
    c.c2 = GK_R(-0.5);
    c.c4 = GK_R(0.3);
    return c;
}

/* columns: NaN +Inf -Inf 0 -1 denormal huge */
static const gk_status want_init[12][RC_COUNT] = {
    {CFG, CFG, CFG, CFG, CFG, CFG, CFG}, /* omega1 (huge: 1e300 / 3e38 leaves no room) */
    {CFG, CFG, CFG, CFG, CFG, CFG, CFG}, /* omega2 */
    {CFG, CFG, CFG, CFG, CFG, CFG, CFG}, /* c1 (denormal: sqrt(c1 c3) below eps) */
    {CFG, CFG, CFG, OK, OK, OK, CFG},    /* c2 (huge: critical rate^2 underflows) */
    {CFG, CFG, CFG, CFG, CFG, CFG, CFG}, /* c3 */
    {CFG, CFG, CFG, OK, OK, OK, CFG},    /* c4 (huge: qa overflows) */
    {CFG, CFG, CFG, OK, OK, OK, OK},     /* c21 */
    {CFG, CFG, CFG, OK, OK, OK, OK},     /* c31 */
    {CFG, CFG, CFG, OK, OK, OK, OK},     /* c22 */
    {CFG, CFG, CFG, OK, OK, OK, OK},     /* c32 */
    {CFG, CFG, CFG, OK, CFG, OK, CFG},   /* dead_zone_ratio (0 selects the default) */
    {CFG, CFG, CFG, OK, CFG, OK, OK},    /* freq_tol */
};

static const gk_fm_amp amp0 = {0, 0};
static const gk_fm_amp amp1 = {GK_R(0.01), GK_R(0.01)};

static void test_init_matrix(void)
{
    gk_fm_config c = base_cfg();
    GUARDED(gk_fm) fm;
    GUARDED(gk_fm_config) cg;
    int f, v;
    GUARD_SET(fm);
    GUARD_SET(cg);
    expect_status(gk_fm_config_default(NULL), GK_E_NULL, "gk_fm_config_default", "NULL");
    expect_status(gk_fm_init(NULL, &c), GK_E_NULL, "gk_fm_init", "NULL fm");
    expect_status(gk_fm_init(&fm.v, NULL), GK_E_NULL, "gk_fm_init", "NULL cfg");
    for (f = 0; f < 12; f++) {
        for (v = 0; v < RC_COUNT; v++) {
            gk_fm before;
            gk_status s;
            char what[64];
            cg.v = c;
            ((gk_real *)&cg.v)[f] = rc_value(v);
            memset(&fm.v, 0x5A, sizeof fm.v);
            before = fm.v;
            s = gk_fm_init(&fm.v, &cg.v);
            snprintf(what, sizeof what, "field %d = %s", f, rc_name[v]);
            expect_status(s, want_init[f][v], "gk_fm_init", what);
            if (s != GK_OK) TEST_ASSERT_EQUAL_MEMORY(&before, &fm.v, sizeof before);
            GUARD_CHECK(fm);
            GUARD_CHECK(cg);
        }
    }
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_config_default(&cg.v));
    GUARD_CHECK(cg);
}

/* a failed re-init leaves a working instance exactly as it was */
static void test_failed_reinit_keeps_instance(void)
{
    gk_fm_config c = base_cfg(), bad = base_cfg();
    gk_fm fm, snap;
    gk_real a, b, a2, b2;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
    snap = fm;
    bad.c1 = rc_value(RC_NAN);
    expect_status(gk_fm_init(&fm, &bad), GK_E_CONFIG, "gk_fm_init", "NaN c1 on a live instance");
    TEST_ASSERT_EQUAL_MEMORY(&snap, &fm, sizeof fm);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_forward(&fm, 20, &a, &b));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_forward(&snap, 20, &a2, &b2));
    TEST_ASSERT_TRUE(a == a2 && b == b2);
}

static void test_uninitialised_instances(void)
{
    int fill;
    for (fill = 0; fill < 3; fill++) {
        gk_fm fm;
        gk_real a = 7, b = 7;
        if (fill == 2) {
            gk_fm_config bad = base_cfg();
            bad.omega1 = 0;
            memset(&fm, 0, sizeof fm);
            TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_fm_init(&fm, &bad)); /* failed init */
        } else {
            memset(&fm, fill ? 0xA5 : 0x00, sizeof fm);
        }
        expect_status(gk_fm_forward(&fm, 1, &a, &b), GK_E_NOT_INIT, "gk_fm_forward", "uninit");
        expect_status(gk_fm_split(&fm, 1, &a, &b), GK_E_NOT_INIT, "gk_fm_split", "uninit");
        expect_status(gk_fm_forward_nl(&fm, 1, &amp0, &a, &b), GK_E_NOT_INIT, "gk_fm_forward_nl",
                      "uninit");
        expect_status(gk_fm_rate_from_freqs(&fm, 1, 2, &a, &b), GK_E_NOT_INIT,
                      "gk_fm_rate_from_freqs", "uninit");
        expect_status(gk_fm_rate_from_split(&fm, 1, &a, &b), GK_E_NOT_INIT, "gk_fm_rate_from_split",
                      "uninit");
        expect_status(gk_fm_rate_from_freqs_nl(&fm, 1, 2, &amp0, &a, &b), GK_E_NOT_INIT,
                      "gk_fm_rate_from_freqs_nl", "uninit");
        expect_status(gk_fm_critical_rate(&fm, &a), GK_E_NOT_INIT, "gk_fm_critical_rate", "uninit");
        expect_status(gk_fm_reset(&fm), GK_E_NOT_INIT, "gk_fm_reset", "uninit");
        TEST_ASSERT_TRUE(a == 7 && b == 7); /* outputs untouched */
    }
}

static void test_null_outputs(void)
{
    gk_fm_config c = base_cfg();
    gk_fm fm;
    gk_real a;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
    expect_status(gk_fm_forward(NULL, 1, &a, &a), GK_E_NULL, "gk_fm_forward", "NULL fm");
    expect_status(gk_fm_forward(&fm, 1, NULL, &a), GK_E_NULL, "gk_fm_forward", "NULL wn1");
    expect_status(gk_fm_forward(&fm, 1, &a, NULL), GK_E_NULL, "gk_fm_forward", "NULL wn2");
    expect_status(gk_fm_split(&fm, 1, NULL, &a), GK_E_NULL, "gk_fm_split", "NULL split");
    expect_status(gk_fm_split(&fm, 1, &a, NULL), GK_OK, "gk_fm_split", "NULL sens (optional)");
    expect_status(gk_fm_forward_nl(&fm, 1, &amp0, NULL, &a), GK_E_NULL, "gk_fm_forward_nl",
                  "NULL wn1");
    expect_status(gk_fm_rate_from_freqs(&fm, 1, 2, NULL, &a), GK_E_NULL, "gk_fm_rate_from_freqs",
                  "NULL rate");
    expect_status(gk_fm_rate_from_split(&fm, 1, NULL, &a), GK_E_NULL, "gk_fm_rate_from_split",
                  "NULL rate");
    expect_status(gk_fm_rate_from_freqs_nl(&fm, 1, 2, &amp0, NULL, &a), GK_E_NULL,
                  "gk_fm_rate_from_freqs_nl", "NULL rate");
    expect_status(gk_fm_critical_rate(&fm, NULL), GK_E_NULL, "gk_fm_critical_rate", "NULL");
    expect_status(gk_fm_critical_rate(NULL, &a), GK_E_NULL, "gk_fm_critical_rate", "NULL fm");
}

/* per-argument matrices; the other arguments are valid (rate 10 rad/s, its frequencies) */
static void test_argument_matrix(void)
{
    static const gk_status w_fwd[RC_COUNT] = {INV, INV, INV, OK, OK, OK, CRT};
    static const gk_status w_nl_gamma[RC_COUNT] = {INV, INV, INV, OK, RNG, OK, RNG};
    static const gk_status w_freq[RC_COUNT] = {INV, INV, INV, RNG, RNG, NOS, RNG};
    static const gk_status w_split[RC_COUNT] = {INV, INV, INV, NOS, NOS, NOS, CRT};
    gk_fm_config c = base_cfg();
    GUARDED(gk_fm) fm;
    gk_fm snap;
    gk_real lo, hi, sp;
    gk_fm_amp ampx;
    int v;
    GUARD_SET(fm);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm.v, &c));
    snap = fm.v;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_forward(&fm.v, 10, &lo, &hi));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_split(&fm.v, 10, &sp, NULL));
    for (v = 0; v < RC_COUNT; v++) {
        gk_real x = rc_value(v);
        GUARDED(gk_real) a;
        GUARDED(gk_real) b;
        gk_status s;
        GUARD_SET(a);
        GUARD_SET(b);
        s = gk_fm_forward(&fm.v, x, &a.v, &b.v);
        expect_status(s, w_fwd[v], "gk_fm_forward", rc_name[v]);
        if (s == GK_OK) TEST_ASSERT_TRUE(all_finite(&a.v, 1) && all_finite(&b.v, 1) && a.v <= b.v);
        s = gk_fm_split(&fm.v, x, &a.v, &b.v);
        expect_status(s, w_fwd[v], "gk_fm_split", rc_name[v]);
        if (s == GK_OK) TEST_ASSERT_TRUE(all_finite(&a.v, 1) && all_finite(&b.v, 1));
        s = gk_fm_forward_nl(&fm.v, x, &amp1, &a.v, &b.v);
        expect_status(s, w_fwd[v], "gk_fm_forward_nl(rate)", rc_name[v]);
        s = (ampx.lo = x, ampx.hi = x, gk_fm_forward_nl(&fm.v, 10, &ampx, &a.v, &b.v));
        expect_status(s, w_nl_gamma[v], "gk_fm_forward_nl(gamma)", rc_name[v]);
        if (s == GK_OK) TEST_ASSERT_TRUE(all_finite(&a.v, 1) && all_finite(&b.v, 1));
        s = gk_fm_rate_from_freqs(&fm.v, x, hi, &a.v, &b.v);
        expect_status(s, w_freq[v], "gk_fm_rate_from_freqs(wa)", rc_name[v]);
        s = gk_fm_rate_from_freqs(&fm.v, lo, x, &a.v, &b.v);
        expect_status(s, w_freq[v], "gk_fm_rate_from_freqs(wb)", rc_name[v]);
        s = gk_fm_rate_from_split(&fm.v, x, &a.v, &b.v);
        expect_status(s, w_split[v], "gk_fm_rate_from_split", rc_name[v]);
        s = gk_fm_rate_from_freqs_nl(&fm.v, x, hi, &amp0, &a.v, &b.v);
        expect_status(s, w_freq[v], "gk_fm_rate_from_freqs_nl(wa)", rc_name[v]);
        s = (ampx.lo = x, ampx.hi = x, gk_fm_rate_from_freqs_nl(&fm.v, lo, hi, &ampx, &a.v, &b.v));
        expect_status(s, v < 3 ? INV : (v == RC_NEG ? RNG : (v == RC_HUGE ? RNG : OK)),
                      "gk_fm_rate_from_freqs_nl(gamma)", rc_name[v]);
        if (s == GK_OK) TEST_ASSERT_TRUE(all_finite(&a.v, 1) && all_finite(&b.v, 1));
        GUARD_CHECK(a);
        GUARD_CHECK(b);
        TEST_ASSERT_EQUAL_MEMORY(&snap, &fm.v, sizeof snap); /* read-only */
    }
    GUARD_CHECK(fm);
}

/* Inconsistent measurements: the common mode moved by more than the rounding allowance
 * (32 ulps of the squared frequencies: 7e-15 relative in double, 3.8e-6 in float) or a pair
 * below the model's smallest split is never answered with GK_OK / GK_W_DEAD_ZONE. */
static void test_inconsistent_measurements(void)
{
#if GK_REAL_IS_FLOAT
    const gk_real rel[3] = {GK_R(1e-4), GK_R(1e-3), GK_R(1e-2)};
#else
    const gk_real rel[3] = {GK_R(1e-9), GK_R(1e-6), GK_R(1e-3)};
#endif
    gk_fm_config c = base_cfg();
    gk_fm fm;
    gk_real lo, hi, r, sens;
    int k, sgn;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_forward(&fm, 20, &lo, &hi));
    expect_status(gk_fm_rate_from_freqs(&fm, lo, hi, &r, &sens), GK_OK, "gk_fm_rate_from_freqs",
                  "consistent");
    expect_status(gk_fm_rate_from_freqs(&fm, hi, lo, &r, &sens), GK_OK, "gk_fm_rate_from_freqs",
                  "swapped");
    for (k = 0; k < 3; k++) {
        for (sgn = -1; sgn <= 1; sgn += 2) {
            gk_real f = GK_R(1.0) + (gk_real)sgn * rel[k];
            gk_status s = gk_fm_rate_from_freqs(&fm, lo * f, hi * f, &r, &sens);
            TEST_ASSERT_TRUE_MESSAGE(s < 0, "common-mode shift accepted as a rate");
        }
    }
    /* split smaller than at rest (10 rad/s mismatch): no rate gives it */
    expect_status(gk_fm_rate_from_freqs(&fm, 10002, 10007, &r, &sens), NOS, "gk_fm_rate_from_freqs",
                  "split below rest");
    expect_status(gk_fm_rate_from_split(&fm, 5, &r, &sens), NOS, "gk_fm_rate_from_split",
                  "split below rest");
    /* equal frequencies on a mismatched pair */
    expect_status(gk_fm_rate_from_freqs(&fm, 10005, 10005, &r, &sens), NOS, "gk_fm_rate_from_freqs",
                  "equal");
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_init_matrix);
    RUN_TEST(test_failed_reinit_keeps_instance);
    RUN_TEST(test_uninitialised_instances);
    RUN_TEST(test_null_outputs);
    RUN_TEST(test_argument_matrix);
    RUN_TEST(test_inconsistent_measurements);
    return UNITY_END();
}
