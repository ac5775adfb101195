/* test_robust_cvg.c - adversarial inputs for every public function of the CVG propagator
 * (cvg.h) and its numerical robustness over random segments.
 *  - matrices: NaN, +-Inf, 0, -1, denormal, huge for every real argument; NULL pointers;
 *    uninitialised (zero / garbage) and failed-init states; guard bytes; a failed step leaves
 *    the state byte-for-byte unchanged and the next valid step matches a state that never
 *    saw the bad call;
 *  - random segments (c, h, rates below / near / across / above the critical rate): a
 *    segment whose exact solution is finite never gives NaN/Inf, one whose exact solution
 *    overflows is flagged. The count is 1e4 here; `test_robust_cvg N` runs N (make test-long
 *    runs 1e6 through host_tests/py/test_robust_long.py). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gyrokit/cvg.h"
#include "robust_common.h"
#include "unity.h"

void setUp(void) {}
void tearDown(void) {}

#define OK GK_OK
#define INV GK_E_INVALID
#define CFG GK_E_CONFIG
#define RNG GK_E_RANGE
#define OVF GK_E_OVERFLOW

static long n_random = 10000;

typedef struct vec4 {
    gk_real a[4];
} vec4;

static const gk_real x0_unit[4] = {GK_R(1.0), GK_R(0.0), GK_R(0.0), GK_R(0.0)};

/* init + set_state; the status of the first call that fails */
static gk_status start(gk_cvg *s, const gk_cvg_config *c, gk_real t0, const gk_real x0[4],
                       gk_real w0)
{
    gk_status st = gk_cvg_init(s, c);
    return st != GK_OK ? st : gk_cvg_set_state(s, t0, x0, w0);
}

static void test_init_matrix(void)
{
    static const gk_status w_K[RC_COUNT] = {CFG, CFG, CFG, OK, OK, OK, CFG};
    static const gk_status w_om[RC_COUNT] = {CFG, CFG, CFG, CFG, CFG, CFG, CFG};
    static const gk_status w_any[RC_COUNT] = {INV, INV, INV, OK, OK, OK, OK};
    gk_cvg_config c;
    GUARDED(gk_cvg) s;
    GUARDED(gk_cvg_config) cg;
    int v, i;
    GUARD_SET(s);
    GUARD_SET(cg);
    expect_status(gk_cvg_config_default(NULL), GK_E_NULL, "gk_cvg_config_default", "NULL");
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_config_default(&c));
    expect_status(gk_cvg_init(NULL, &c), GK_E_NULL, "gk_cvg_init", "NULL s");
    expect_status(gk_cvg_init(&s.v, NULL), GK_E_NULL, "gk_cvg_init", "NULL cfg");
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_init(&s.v, &c));
    expect_status(gk_cvg_set_state(&s.v, 0, NULL, 0), GK_E_NULL, "gk_cvg_set_state", "NULL x0");
    expect_status(gk_cvg_set_state(NULL, 0, x0_unit, 0), GK_E_NULL, "gk_cvg_set_state", "NULL s");
    for (v = 0; v < RC_COUNT; v++) {
        gk_cvg before;
        gk_real x[4];
        memset(&s.v, 0x5A, sizeof s.v);
        before = s.v;
        cg.v = c;
        cg.v.K = rc_value(v);
        expect_status(gk_cvg_init(&s.v, &cg.v), w_K[v], "gk_cvg_init(K)", rc_name[v]);
        if (w_K[v] != OK) TEST_ASSERT_EQUAL_MEMORY(&before, &s.v, sizeof before);
        memset(&s.v, 0x5A, sizeof s.v);
        cg.v = c;
        cg.v.omega = rc_value(v);
        expect_status(gk_cvg_init(&s.v, &cg.v), w_om[v], "gk_cvg_init(omega)", rc_name[v]);
        TEST_ASSERT_EQUAL_MEMORY(&before, &s.v, sizeof before);
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_init(&s.v, &c));
        before = s.v;
        expect_status(gk_cvg_set_state(&s.v, rc_value(v), x0_unit, 0), w_any[v],
                      "gk_cvg_set_state(t0)", rc_name[v]);
        if (w_any[v] != OK) TEST_ASSERT_EQUAL_MEMORY(&before, &s.v, sizeof before);
        expect_status(start(&s.v, &c, 0, x0_unit, rc_value(v)), w_any[v], "gk_cvg_set_state(w0)",
                      rc_name[v]);
        for (i = 0; i < 4; i++) {
            gk_real y[4] = {GK_R(1.0), GK_R(0.0), GK_R(0.0), GK_R(0.0)};
            y[i] = rc_value(v);
            expect_status(start(&s.v, &c, 0, y, 1), w_any[v], "gk_cvg_set_state(x0)", rc_name[v]);
            if (w_any[v] == OK) {
                gk_status g = gk_cvg_get(&s.v, x);
                TEST_ASSERT_TRUE(g == GK_OK || g == GK_E_OVERFLOW);
                if (g == GK_OK) TEST_ASSERT_TRUE(all_finite(x, 4));
            }
        }
        GUARD_CHECK(s);
        GUARD_CHECK(cg);
    }
    /* velocity K w0 x overflows: rejected before anything is written */
    {
        gk_real y[4] = {GK_R(1.0), rc_value(RC_HUGE), rc_value(RC_HUGE), GK_R(0.0)};
        gk_cvg before;
        TEST_ASSERT_EQUAL_INT(GK_OK, start(&s.v, &c, 0, x0_unit, 0));
        before = s.v;
        expect_status(gk_cvg_set_state(&s.v, 0, y, rc_value(RC_HUGE)), OVF, "gk_cvg_set_state",
                      "K w0 x1 overflows");
        TEST_ASSERT_EQUAL_MEMORY(&before, &s.v, sizeof before);
    }
}

static void test_uninitialised_and_null(void)
{
    int fill;
    for (fill = 0; fill < 3; fill++) {
        gk_cvg s;
        gk_real x[4] = {7, 7, 7, 7}, g = 7;
        gk_cvg_wave w;
        gk_cvg_info info;
        if (fill == 2) {
            gk_cvg_config bad;
            TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_config_default(&bad));
            bad.K = GK_R(2.0);
            memset(&s, 0, sizeof s);
            TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_cvg_init(&s, &bad));
        } else {
            memset(&s, fill ? 0xA5 : 0x00, sizeof s);
        }
        expect_status(gk_cvg_step(&s, 1, 0), GK_E_NOT_INIT, "gk_cvg_step", "uninit");
        expect_status(gk_cvg_step_linear(&s, 1, 0, 1), GK_E_NOT_INIT, "gk_cvg_step_linear",
                      "uninit");
        expect_status(gk_cvg_get(&s, x), GK_E_NOT_INIT, "gk_cvg_get", "uninit");
        expect_status(gk_cvg_get_after(&s, 0, x), GK_E_NOT_INIT, "gk_cvg_get_after", "uninit");
        expect_status(gk_cvg_eval(&s, 0, x), GK_E_NOT_INIT, "gk_cvg_eval", "uninit");
        expect_status(gk_cvg_get_rotating(&s, x, &g), GK_E_NOT_INIT, "gk_cvg_get_rotating",
                      "uninit");
        expect_status(gk_cvg_time(&s, &g), GK_E_NOT_INIT, "gk_cvg_time", "uninit");
        expect_status(gk_cvg_wave_params(&s, GK_CVG_WAVE_PICKOFF, 0, &w), GK_E_NOT_INIT,
                      "gk_cvg_wave_params", "uninit");
        expect_status(gk_cvg_last_info(&s, &info), GK_E_NOT_INIT, "gk_cvg_last_info", "uninit");
        expect_status(gk_cvg_set_state(&s, 0, x0_unit, 0), GK_E_NOT_INIT, "gk_cvg_set_state",
                      "uninit");
        expect_status(gk_cvg_reset(&s), GK_E_NOT_INIT, "gk_cvg_reset", "uninit");
        expect_status(gk_cvg_phi(&s, 1, 0, 0, x, NULL), GK_E_NOT_INIT, "gk_cvg_phi", "uninit");
        TEST_ASSERT_TRUE(x[0] == 7 && g == 7);
    }
    {
        gk_cvg_config c;
        gk_cvg s;
        gk_real x[4], g, phi[4];
        gk_cvg_wave w;
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_config_default(&c));
        TEST_ASSERT_EQUAL_INT(GK_OK, start(&s, &c, 0, x0_unit, 0));
        expect_status(gk_cvg_eval(&s, 0, x), GK_E_NOT_INIT, "gk_cvg_eval", "no segment yet");
        expect_status(gk_cvg_step(NULL, 1, 0), GK_E_NULL, "gk_cvg_step", "NULL");
        expect_status(gk_cvg_get(&s, NULL), GK_E_NULL, "gk_cvg_get", "NULL x");
        expect_status(gk_cvg_get_after(&s, 0, NULL), GK_E_NULL, "gk_cvg_get_after", "NULL x");
        expect_status(gk_cvg_get_rotating(&s, NULL, &g), GK_E_NULL, "gk_cvg_get_rotating",
                      "NULL yy");
        expect_status(gk_cvg_get_rotating(&s, x, NULL), GK_E_NULL, "gk_cvg_get_rotating",
                      "NULL gamma");
        expect_status(gk_cvg_time(&s, NULL), GK_E_NULL, "gk_cvg_time", "NULL");
        expect_status(gk_cvg_wave_params(&s, GK_CVG_WAVE_PICKOFF, 0, NULL), GK_E_NULL,
                      "gk_cvg_wave_params", "NULL");
        expect_status(gk_cvg_wave_params(&s, (gk_cvg_wave_frame)2, 0, &w), RNG,
                      "gk_cvg_wave_params", "frame 2");
        expect_status(gk_cvg_wave_params(&s, (gk_cvg_wave_frame)-1, 0, &w), RNG,
                      "gk_cvg_wave_params", "frame -1");
        expect_status(gk_cvg_wave_of(NULL, 1, &w), GK_E_NULL, "gk_cvg_wave_of", "NULL x");
        expect_status(gk_cvg_wave_of(x0_unit, 1, NULL), GK_E_NULL, "gk_cvg_wave_of", "NULL out");
        expect_status(gk_cvg_phi(NULL, 1, 0, 0, phi, NULL), GK_E_NULL, "gk_cvg_phi", "NULL s");
        expect_status(gk_cvg_phi(&s, 1, 0, 0, NULL, NULL), GK_E_NULL, "gk_cvg_phi", "NULL phi");
        expect_status(gk_cvg_reset(NULL), GK_E_NULL, "gk_cvg_reset", "NULL");
        expect_status(gk_cvg_last_info(&s, NULL), GK_E_NULL, "gk_cvg_last_info", "NULL");
    }
}

/* Per-argument matrices of the step, read-out and helper functions. A failed step leaves the
 * state unchanged, and the following valid step gives the same state as on a copy that never
 * saw the bad call. */
static void test_argument_matrix(void)
{
    static const gk_status w_h[RC_COUNT] = {INV, INV, INV, RNG, RNG, OK, OK};
    static const gk_status w_w[RC_COUNT] = {INV, INV, INV, OK, OK, OK, OVF};
    static const gk_status w_lin[RC_COUNT] = {INV, INV, INV, OK, OK, OK, RNG};
    static const gk_status w_tau[RC_COUNT] = {INV, INV, INV, OK, RNG, OK, RNG};
    static const gk_status w_after[RC_COUNT] = {INV, INV, INV, OK, OK, OK, OK};
    static const gk_status w_nu[RC_COUNT] = {INV, INV, INV, OK, RNG, OVF, OK};
    static const gk_status w_nu_of[RC_COUNT] = {INV, INV, INV, RNG, RNG, OK, OK};
    static const gk_status w_v_of[RC_COUNT] = {INV, INV, INV, OK, OK, OK, OVF};
    static const gk_status w_phi_h[RC_COUNT] = {INV, INV, INV, RNG, RNG, RNG, RNG};
    gk_cvg_config c;
    GUARDED(gk_cvg) s;
    gk_cvg ref;
    int v;
    GUARD_SET(s);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_config_default(&c));
    for (v = 0; v < RC_COUNT; v++) {
        gk_real x = rc_value(v), phi[4];
        GUARDED(gk_cvg_wave) w;
        GUARDED(vec4) xo;
        gk_cvg snap;
        gk_status st, wh = w_h[v];
        /* float: sqrt(q) h = 2.6 * 3e38 overflows the phase of cos/sin */
        if (GK_REAL_IS_FLOAT && v == RC_HUGE) wh = OVF;
        GUARD_SET(w);
        GUARD_SET(xo);
        TEST_ASSERT_EQUAL_INT(GK_OK, start(&s.v, &c, 0, x0_unit, 0));
        ref = s.v;
        snap = s.v;
#define STEP_CASE(call, want, name)                                                                \
    do {                                                                                           \
        st = (call);                                                                               \
        expect_status(st, (want), name, rc_name[v]);                                               \
        if (st < 0)                                                                                \
            TEST_ASSERT_EQUAL_MEMORY(&snap, &s.v, sizeof snap);                                    \
        else                                                                                       \
            TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_set_state(&s.v, 0, x0_unit, 0));                   \
    } while (0)
        STEP_CASE(gk_cvg_step(&s.v, x, 1), wh, "gk_cvg_step(h)");
        STEP_CASE(gk_cvg_step(&s.v, GK_R(0.1), x), w_w[v], "gk_cvg_step(w)");
        STEP_CASE(gk_cvg_step_linear(&s.v, GK_R(0.1), x, 1), w_lin[v], "gk_cvg_step_linear(w0)");
        STEP_CASE(gk_cvg_step_linear(&s.v, GK_R(0.1), 1, x), w_lin[v], "gk_cvg_step_linear(w1)");
#undef STEP_CASE
        /* the next valid step matches a state that never saw the bad calls */
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_step_linear(&s.v, GK_R(0.5), 1, 2));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_step_linear(&ref, GK_R(0.5), 1, 2));
        TEST_ASSERT_EQUAL_MEMORY(&ref, &s.v, sizeof ref);
        snap = s.v;
        expect_status(gk_cvg_eval(&s.v, x, xo.v.a), w_tau[v], "gk_cvg_eval(tau)", rc_name[v]);
        expect_status(gk_cvg_get_after(&s.v, x, xo.v.a), w_after[v], "gk_cvg_get_after",
                      rc_name[v]);
        expect_status(gk_cvg_wave_params(&s.v, GK_CVG_WAVE_COMOVING, x, &w.v), w_nu[v],
                      "gk_cvg_wave_params(nu)", rc_name[v]);
        if (w_nu[v] == OK) TEST_ASSERT_TRUE(all_finite(&w.v.E, 7));
        expect_status(gk_cvg_wave_of(x0_unit, x, &w.v), w_nu_of[v], "gk_cvg_wave_of(nu)",
                      rc_name[v]);
        {
            gk_real y[4] = {GK_R(1.0), GK_R(0.0), GK_R(0.0), GK_R(0.0)};
            y[3] = x;
            expect_status(gk_cvg_wave_of(y, 1, &w.v), w_v_of[v], "gk_cvg_wave_of(v2)", rc_name[v]);
        }
        TEST_ASSERT_EQUAL_MEMORY(&snap, &s.v, sizeof snap); /* read-outs do not change the state */
        expect_status(gk_cvg_phi(&s.v, x, 1, 2, phi, NULL), w_phi_h[v], "gk_cvg_phi(h)",
                      rc_name[v]);
        TEST_ASSERT_EQUAL_MEMORY(&snap, &s.v, sizeof snap);
        GUARD_CHECK(s);
        GUARD_CHECK(w);
        GUARD_CHECK(xo);
    }
}

/* ---- random segments ---------------------------------------------------------------- */

static unsigned long long rng_state = 0x9E3779B97F4A7C15ull;
static double urand(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return (double)(rng_state >> 11) * (1.0 / 9007199254740992.0);
}

/* Growth exponent of the exact segment solution: L = integral over the segment of
 * sqrt(max(0, -q(t))), q = w^2 - kappa W(t)^2 (midpoint rule, 256 points; its error is far
 * below the margins used). In the oscillatory parts |y| stays within (q_max/q_min)^(1/4)
 * (Liouville-Green), so |Phi| <= e^L * P with a prefactor P <= 1 + h + sqrt(max|q|) + ...;
 * ln P < 40 for every segment drawn. */
static double growth_exponent(double om, double kap, double h, double w0, double w1)
{
    double L = 0.0;
    int k;
    for (k = 0; k < 256; k++) {
        double t = (k + 0.5) / 256.0, W = w0 + (w1 - w0) * t, q = om * om - kap * W * W;
        if (q < 0) L += sqrt(-q);
    }
    return L * h / 256.0;
}

static void run_random_segments(long n)
{
    /* thresholds on L: ln(REAL_MAX) = 709.8 (double) / 88.7 (float); a solution with
     * L < ln(REAL_MAX) - 100 (double) / - 48 (float) is finite (prefactor below e^40 and
     * the unit initial state); one with L > ln(REAL_MAX) + 20 overflows (the growing
     * Liouville-Green solution is e^L times a prefactor >= e^-20 for these draws) */
#if GK_REAL_IS_FLOAT
    const double l_fin = 40.0, l_ovf = 110.0;
#else
    const double l_fin = 600.0, l_ovf = 730.0;
#endif
    gk_cvg_config c;
    long i, n_ok = 0, n_ovf = 0, n_range = 0, n_fin = 0, n_big = 0, n_mid = 0;
    char msg[256];
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_config_default(&c));
    for (i = 0; i < n; i++) {
        gk_cvg s;
        gk_real x[4], phi[4];
        double K = -0.999 + 1.998 * urand(), om = pow(10.0, -1.0 + 3.0 * urand());
        double kap = 1.0 - K * K, wc = om / sqrt(kap);
        double hw = pow(10.0, -3.0 + 5.0 * urand()), h = hw / om;
        double regime = urand(), w0, w1, cc;
        gk_status st, sp;
        double L;
        /* rates: below (|W| < 0.9 Wc), near, across and above (up to 4 Wc) the critical rate */
        w0 = wc * (regime < 0.25  ? 0.9 * (2 * urand() - 1)
                   : regime < 0.5 ? (0.95 + 0.1 * urand()) * (urand() < 0.5 ? -1 : 1)
                                  : 4.0 * (2 * urand() - 1));
        cc = urand() < 0.1 ? 0.0 : (urand() < 0.5 ? -1 : 1) * pow(10.0, -12.0 + 14.0 * urand());
        w1 = (regime >= 0.25 && regime < 0.5 && urand() < 0.5) ? -w0 : w0 + cc * h; /* across */
        c.K = (gk_real)K;
        c.omega = (gk_real)om;
        L = growth_exponent((double)(gk_real)om, 1.0 - (double)(gk_real)K * (double)(gk_real)K,
                            (double)(gk_real)h, (double)(gk_real)w0, (double)(gk_real)w1);
        TEST_ASSERT_EQUAL_INT(GK_OK, start(&s, &c, 0, x0_unit, (gk_real)w0));
        sp = gk_cvg_phi(&s, (gk_real)h, (gk_real)w0, (gk_real)w1, phi, NULL);
        st = gk_cvg_step_linear(&s, (gk_real)h, (gk_real)w0, (gk_real)w1);
        if (st == GK_OK) {
            gk_real yy[4], g;
            TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_get_rotating(&s, yy, &g));
            if (!all_finite(yy, 4)) {
                snprintf(msg, sizeof msg,
                         "segment %ld: OK with non-finite state (K %.17g w %.17g h %.17g W "
                         "%.17g..%.17g)",
                         i, K, om, h, w0, w1);
                TEST_FAIL_MESSAGE(msg);
            }
            if (gk_cvg_get(&s, x) == GK_OK) TEST_ASSERT_TRUE(all_finite(x, 4));
        }
        if (sp == GK_OK) TEST_ASSERT_TRUE(all_finite(phi, 4));
        if (L < l_fin) {
            n_fin++;
            /* exact solution finite: OK, or the documented cost bound (GK_E_RANGE) */
            if (!(st == GK_OK || st == GK_E_RANGE)) {
                snprintf(msg, sizeof msg,
                         "segment %ld (L = %.3g, finite): status %d (K %.17g w %.17g h %.17g W "
                         "%.17g..%.17g)",
                         i, L, (int)st, K, om, h, w0, w1);
                TEST_FAIL_MESSAGE(msg);
            }
        } else if (L > l_ovf) {
            n_big++;
            if (!(st == GK_E_OVERFLOW || st == GK_E_RANGE)) {
                snprintf(msg, sizeof msg,
                         "segment %ld (L = %.3g, overflows): status %d (K %.17g w %.17g h %.17g W "
                         "%.17g..%.17g)",
                         i, L, (int)st, K, om, h, w0, w1);
                TEST_FAIL_MESSAGE(msg);
            }
        } else {
            n_mid++;
        }
        if (st == GK_OK) n_ok++;
        if (st == GK_E_OVERFLOW) n_ovf++;
        if (st == GK_E_RANGE) n_range++;
    }
    snprintf(msg, sizeof msg,
             "%ld random segments: %ld finite-solution, %ld overflowing, %ld in between; "
             "status OK %ld, GK_E_OVERFLOW %ld, GK_E_RANGE (sub-step bound) %ld",
             n, n_fin, n_big, n_mid, n_ok, n_ovf, n_range);
    TEST_MESSAGE(msg);
}

static void test_random_segments(void) { run_random_segments(n_random); }

int main(int argc, char **argv)
{
    if (argc > 1) n_random = atol(argv[1]);
    UNITY_BEGIN();
    RUN_TEST(test_init_matrix);
    RUN_TEST(test_uninitialised_and_null);
    RUN_TEST(test_argument_matrix);
    RUN_TEST(test_random_segments);
    return UNITY_END();
}
