/* test_fm.c - unit tests of the FM gyroscope forward model and rate estimator.
 *
 * Expected values are computed here from the model equations (eq. 41-44 of
 * the reduced-order model) in long double with the textbook formula, or are
 * exact identities (matched split = c1 * W, round trips, symmetries), never
 * values printed by the code under test. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "unity.h"
#include "gyrokit/fm.h"

void setUp(void) {}
void tearDown(void) {}

/* Relative tolerances per build. Round trip rate -> (wn1, wn2) -> rate: the
 * two frequencies are rounded to the real type (absolute error ~eps*w0 each),
 * so the split carries ~4 eps*w0 and the rate ~4 eps*w0/(c1*W): for
 * W >= W_LO_RT*Wc (Wc ~ w0) that is < 2e-13 (double, W_LO_RT = 1e-2... see the
 * ranges below) and < 1e-5 (float). */
#if GK_REAL_IS_FLOAT
#define REL_RT 1e-5
#define W_LO_RT 3e-2 /* 4*6e-8/(2*0.03) = 4e-6 < 1e-5 */
#define REL_FWD 2e-6 /* a few float ulps on each frequency */
#define REL_SPLIT 1e-5
#else
#define REL_RT 1e-12
#define W_LO_RT 2e-3 /* 4*1.1e-16/(2*2e-3) = 1.1e-13 < 1e-12 */
#define REL_FWD 1e-14
#define REL_SPLIT 1e-12
#endif

static void assert_rel(double expected, double actual, double rel, const char *msg)
{
    double tol = rel * fabs(expected);
    if (tol == 0.0) {
        tol = rel;
    }
    TEST_ASSERT_DOUBLE_WITHIN_MESSAGE(tol, expected, actual, msg);
}

/* Paper-like matched device: 10.45 kHz, c1 = c3 = 2 kappa, c2 = c4 < 0. */
static void cfg_matched(gk_fm_config *c)
{
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_config_default(c));
    c->omega1 = (gk_real)65650.0;
    c->omega2 = (gk_real)65650.0;
    c->c1 = (gk_real)1.99998;
    c->c3 = (gk_real)1.99998;
    c->c2 = (gk_real)-0.99;
    c->c4 = (gk_real)-0.99;
}

/* Mismatched device (unequal shape factors / DC voltages). */
static void cfg_mismatched(gk_fm_config *c)
{
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_config_default(c));
    c->omega1 = (gk_real)65650.0;
    c->omega2 = (gk_real)63700.0;
    c->c1 = (gk_real)1.99;
    c->c3 = (gk_real)1.97;
    c->c2 = (gk_real)-0.98;
    c->c4 = (gk_real)-1.01;
}

/* Textbook eq. (43) in long double (reference for the forward model). */
static void eq43(const gk_fm_config *c, long double w, long double *lo, long double *hi)
{
    long double k1 = (long double)c->omega1 * c->omega1 + (long double)c->c2 * w * w;
    long double k2 = (long double)c->omega2 * c->omega2 + (long double)c->c4 * w * w;
    long double s = k1 + k2 + (long double)c->c1 * c->c3 * w * w;
    long double d = sqrtl(s * s - 4.0L * k1 * k2);
    *lo = sqrtl((s - d) / 2.0L);
    *hi = sqrtl((s + d) / 2.0L);
}

static double crit_rate(const gk_fm_config *c)
{
    double a = (double)c->omega1 / sqrt(-(double)c->c2);
    double b = (double)c->omega2 / sqrt(-(double)c->c4);
    return a < b ? a : b;
}

static void test_init_validation(void)
{
    gk_fm fm;
    gk_fm_config c;
    gk_real w1 = 0, w2 = 0;

    cfg_matched(&c);
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_fm_init(NULL, &c));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_fm_init(&fm, NULL));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_fm_config_default(NULL));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));

    /* each bad field is rejected and the initialised instance stays usable */
    c.omega1 = (gk_real)NAN;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_fm_init(&fm, &c));
    cfg_matched(&c);
    c.c31 = (gk_real)INFINITY;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_fm_init(&fm, &c));
    cfg_matched(&c);
    c.omega2 = 0;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_fm_init(&fm, &c));
    cfg_matched(&c);
    c.omega1 = -1;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_fm_init(&fm, &c));
    cfg_matched(&c);
    c.c1 = 0;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_fm_init(&fm, &c));
    cfg_matched(&c);
    c.c3 = (gk_real)-2.0;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_fm_init(&fm, &c));
    cfg_matched(&c);
    c.dead_zone_ratio = 1;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_fm_init(&fm, &c));
    c.dead_zone_ratio = (gk_real)-0.1;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_fm_init(&fm, &c));
    cfg_matched(&c);
    c.freq_tol = (gk_real)-1e-3;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_fm_init(&fm, &c));

    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_forward(&fm, (gk_real)1000.0, &w1, &w2));
    TEST_ASSERT_TRUE(w1 < w2);
}

static void test_not_initialised_and_null(void)
{
    gk_fm fm;
    gk_fm_config c;
    gk_real a = 0, b = 0;

    memset(&fm, 0, sizeof fm);
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_fm_forward(&fm, 1, &a, &b));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_fm_rate_from_freqs(&fm, 1, 2, &a, &b));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_fm_rate_from_split(&fm, 1, &a, &b));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_fm_forward(NULL, 1, &a, &b));
    cfg_matched(&c);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_fm_forward(&fm, 1, NULL, &b));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_fm_split(&fm, 1, NULL, NULL));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_fm_rate_from_freqs(&fm, 1, 2, NULL, &b));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_fm_rate_from_split(&fm, 1, NULL, NULL));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_fm_critical_rate(&fm, NULL));
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID, gk_fm_forward(&fm, (gk_real)NAN, &a, &b));
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID, gk_fm_rate_from_freqs(&fm, (gk_real)INFINITY, 2, &a, &b));
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID, gk_fm_rate_from_split(&fm, (gk_real)NAN, &a, &b));
    {
        gk_fm_amp bad = {(gk_real)NAN, 0}, neg = {0, -1};
        TEST_ASSERT_EQUAL_INT(GK_E_INVALID, gk_fm_forward_nl(&fm, 1, &bad, &a, &b));
        TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_fm_forward_nl(&fm, 1, &neg, &a, &b));
        TEST_ASSERT_EQUAL_INT(GK_E_RANGE,
                              gk_fm_rate_from_freqs_nl(&fm, 60000, 70000, &neg, &a, &b));
        TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_fm_forward_nl(&fm, 1, NULL, &a, &b));
        TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_fm_rate_from_freqs_nl(&fm, 60000, 70000, NULL, &a, &b));
    }
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_fm_rate_from_freqs(&fm, -1, 2, &a, &b));
}

static void test_forward_matches_eq43(void)
{
    gk_fm fm;
    gk_fm_config c;
    int k, m;
    for (m = 0; m < 2; ++m) {
        double wc;
        if (m == 0) {
            cfg_matched(&c);
        } else {
            cfg_mismatched(&c);
        }
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
        wc = crit_rate(&c);
        /* rates where the textbook formula is itself accurate in long double
         * (W >= 1e-3 Wc: its cancellation costs < 1e6 ulps of long double).
         * Where long double is no wider than double (ARM EABI), that cancellation
         * costs up to 1e6 ulps of double, ~2e-10: the reference, not the library,
         * then limits the comparison, so the tolerance is that bound (x5). */
        const double ref_tol = (LDBL_MANT_DIG > DBL_MANT_DIG || GK_REAL_IS_FLOAT) ? REL_FWD : 1e-9;
        for (k = 0; k <= 30; ++k) {
            double w = wc * 1e-3 * pow(950.0, k / 30.0);
            long double lo, hi;
            gk_real a = 0, b = 0;
            TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_forward(&fm, (gk_real)w, &a, &b));
            eq43(&c, (gk_real)w, &lo, &hi);
            assert_rel((double)lo, a, ref_tol, "wn1 vs eq. 43");
            assert_rel((double)hi, b, ref_tol, "wn2 vs eq. 43");
        }
    }
}

static void test_matched_split_is_c1_rate(void)
{
    gk_fm fm;
    gk_fm_config c;
    gk_real sp = 0, sens = 0;
    int k;
    cfg_matched(&c);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
    /* eq. 44: wn2 - wn1 = c1 W exactly for a matched device below Wc,
     * down to tiny rates (the split is computed without cancellation) */
    for (k = 0; k <= 40; ++k) {
        double w = crit_rate(&c) * 1e-9 * pow(0.95e9, k / 40.0);
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_split(&fm, (gk_real)w, &sp, &sens));
        assert_rel((double)c.c1 * (gk_real)w, sp, REL_SPLIT, "split = c1 W");
        assert_rel((double)c.c1, sens, REL_SPLIT, "sensitivity = c1");
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_split(&fm, -(gk_real)w, &sp, NULL));
        assert_rel(-(double)c.c1 * (gk_real)w, sp, REL_SPLIT, "signed split");
    }
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_split(&fm, 0, &sp, &sens));
    TEST_ASSERT_EQUAL_DOUBLE(0.0, (double)sp);
    assert_rel((double)c.c1, sens, REL_SPLIT, "sensitivity at rest");
}

static void round_trip(const gk_fm_config *c, double lo_frac, int skip_dead_zone)
{
    gk_fm fm;
    double wc = crit_rate(c);
    int k;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, c));
    for (k = 0; k <= 60; ++k) {
        double w = wc * lo_frac * pow(0.95 / lo_frac, k / 60.0);
        gk_real a = 0, b = 0, est = 0, sens = 0, sp = 0, est2 = 0;
        gk_status st;
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_forward(&fm, (gk_real)w, &a, &b));
        st = gk_fm_rate_from_freqs(&fm, a, b, &est, &sens);
        if (skip_dead_zone && st == GK_W_DEAD_ZONE) {
            continue;
        }
        TEST_ASSERT_EQUAL_INT(GK_OK, st);
        assert_rel((gk_real)w, est, REL_RT, "rate -> freqs -> rate");
        /* either order */
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_rate_from_freqs(&fm, b, a, &est2, NULL));
        TEST_ASSERT_EQUAL_DOUBLE((double)est, (double)est2);
        /* signed split path, both signs */
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_split(&fm, -(gk_real)w, &sp, NULL));
        TEST_ASSERT_TRUE(sp < 0);
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_rate_from_split(&fm, sp, &est, NULL));
        assert_rel(-(double)(gk_real)w, est, REL_RT, "rate -> split -> rate");
    }
}

static void test_round_trip_matched(void)
{
    gk_fm_config c;
    cfg_matched(&c);
    round_trip(&c, W_LO_RT, 0);
}

static void test_round_trip_mismatched(void)
{
    gk_fm_config c;
    cfg_mismatched(&c);
    round_trip(&c, W_LO_RT, 1);
    /* above the dead zone the estimate must be OK from 0.1 Wc on
     * (the dead zone ends near |w1-w2|/sqrt(3 c1 c3) ~ 0.009 Wc) */
    round_trip(&c, 0.1, 0);
}

static void test_split_round_trip_wide_range(void)
{
    gk_fm fm;
    gk_fm_config c;
    int k;
    cfg_matched(&c);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
    /* the split is cancellation-free, so the split path round-trips over
     * 9 decades of rate */
    for (k = 0; k <= 45; ++k) {
        double w = crit_rate(&c) * 1e-9 * pow(0.95e9, k / 45.0);
        gk_real sp = 0, est = 0;
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_split(&fm, (gk_real)w, &sp, NULL));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_rate_from_split(&fm, sp, &est, NULL));
        assert_rel((gk_real)w, est, REL_RT, "wide-range split round trip");
    }
}

static void test_critical_point(void)
{
    gk_fm fm;
    gk_fm_config c;
    gk_real wc = 0, a = 0, b = 0, est = 0, sp = 0;
    double wcd;

    cfg_matched(&c);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_critical_rate(&fm, &wc));
    wcd = crit_rate(&c);
    assert_rel(wcd, wc, REL_FWD * 4, "critical rate = w1/sqrt(-c2)");
    /* just above Wc (1e-6 relative: far above the rounding of Wc itself) */
    TEST_ASSERT_EQUAL_INT(GK_E_CRITICAL, gk_fm_forward(&fm, (gk_real)(wcd * (1.0 + 1e-6)), &a, &b));
    TEST_ASSERT_TRUE(a != a); /* NaN written */
    TEST_ASSERT_EQUAL_INT(GK_E_CRITICAL, gk_fm_forward(&fm, (gk_real)(1.2 * wcd), &a, &b));
    TEST_ASSERT_EQUAL_INT(GK_E_CRITICAL, gk_fm_split(&fm, (gk_real)(-1.5 * wcd), &sp, NULL));
    /* measured wn1 = 0, wn2 = sqrt(k2 + g x) at Wc: the critical point itself */
    b = (gk_real)sqrt((double)c.omega2 * c.omega2 + (c.c4 + (double)c.c1 * c.c3) * wcd * wcd);
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_fm_rate_from_freqs(&fm, 0, b, &est, NULL));
    TEST_ASSERT_EQUAL_INT(GK_E_CRITICAL,
                          gk_fm_rate_from_freqs(&fm, b * (gk_real)1e-7, b, &est, NULL));
    /* beyond: matched model wn1,2 = |sqrt(k + g W^2/4) -/+ sqrt(g) W/2| with k < 0 */
    {
        double w = 1.3 * wcd, k = (double)c.omega1 * c.omega1 + c.c2 * w * w;
        double r = sqrt(k + (double)c.c1 * c.c3 * w * w / 4.0),
               h = sqrt((double)c.c1 * c.c3) * w / 2.0;
        TEST_ASSERT_EQUAL_INT(GK_E_CRITICAL, gk_fm_rate_from_freqs(&fm, (gk_real)(h - r),
                                                                   (gk_real)(h + r), &est, NULL));
        TEST_ASSERT_EQUAL_INT(GK_E_CRITICAL,
                              gk_fm_rate_from_split(&fm, (gk_real)(2.0 * r), &est, NULL));
    }
    /* no critical point when c2, c4 >= 0 */
    c.c2 = (gk_real)0.1;
    c.c4 = 0;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_critical_rate(&fm, &wc));
    TEST_ASSERT_TRUE(wc == GK_REAL_MAX);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_forward(&fm, (gk_real)1e6, &a, &b));
}

static void test_dead_zone(void)
{
    gk_fm fm;
    gk_fm_config c;
    gk_real a = 0, b = 0, est = 0, sens = 0, sp = 0;
    double dw, g, wdz;
    gk_status st;

    cfg_mismatched(&c);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
    dw = (double)c.omega1 - (double)c.omega2;
    g = (double)c.c1 * c.c3;
    /* small-rate model: split ~ sqrt(dw^2 + g W^2), sensitivity
     * g W / split = eta sqrt(g) at W = |dw| eta / sqrt(g (1 - eta^2)) */
    wdz = fabs(dw) * 0.5 / sqrt(g * 0.75);
    /* deep inside: W = 0.2 Wdz */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_forward(&fm, (gk_real)(0.2 * wdz), &a, &b));
    st = gk_fm_rate_from_freqs(&fm, a, b, &est, &sens);
    TEST_ASSERT_EQUAL_INT(GK_W_DEAD_ZONE, st);
    TEST_ASSERT_TRUE(sens < 0.5 * sqrt(g));
    /* the estimate is still written and close (tolerance: dead-zone error
     * amplification ~ split/(W sens) ~ 25 on top of the round-trip floor) */
    TEST_ASSERT_DOUBLE_WITHIN(1e-3 * wdz + 1e-4 * wdz * (GK_REAL_IS_FLOAT ? 1e3 : 1.0), 0.2 * wdz,
                              (double)est);
    /* at rest: wn = (w2, w1), split = |dw|, sensitivity 0, dead zone */
    st = gk_fm_rate_from_freqs(&fm, c.omega2, c.omega1, &est, &sens);
    TEST_ASSERT_EQUAL_INT(GK_W_DEAD_ZONE, st);
    TEST_ASSERT_EQUAL_DOUBLE(0.0, (double)est);
    TEST_ASSERT_EQUAL_DOUBLE(0.0, (double)sens);
    /* well outside: 3 Wdz (sensitivity sqrt(g)/sqrt(1 + 1/3) = 0.866 sqrt(g)
     * in the small-rate model) */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_split(&fm, (gk_real)(3.0 * wdz), &sp, &sens));
    TEST_ASSERT_TRUE(sens > 0.85 * sqrt(g));
    TEST_ASSERT_TRUE(sens < 0.88 * sqrt(g));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_rate_from_split(&fm, sp, &est, NULL));
    /* the boundary sits where the small-rate model puts it (within 5 %) */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_split(&fm, (gk_real)(0.95 * wdz), &sp, NULL));
    TEST_ASSERT_EQUAL_INT(GK_W_DEAD_ZONE, gk_fm_rate_from_split(&fm, sp, &est, NULL));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_split(&fm, (gk_real)(1.05 * wdz), &sp, NULL));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_rate_from_split(&fm, sp, &est, NULL));
    /* a larger eta widens the zone */
    c.dead_zone_ratio = (gk_real)0.9;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
    TEST_ASSERT_EQUAL_INT(GK_W_DEAD_ZONE, gk_fm_rate_from_split(&fm, sp, &est, NULL));
}

static void test_inconsistent_measurements(void)
{
    gk_fm fm;
    gk_fm_config c;
    gk_real a = 0, b = 0, est = 123, sens = 0;
    gk_status st;

    cfg_mismatched(&c);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
    /* split below the smallest possible split |w1 - w2| below the critical
     * point: no admissible rate (a split alone may still be matched by a rate
     * beyond the critical point, which is reported as such) */
    st = gk_fm_rate_from_split(&fm, (gk_real)1000.0, &est, &sens);
    TEST_ASSERT_TRUE(st == GK_E_NO_SOLUTION || st == GK_E_CRITICAL);
    st = gk_fm_rate_from_split(&fm, 0, &est, &sens);
    TEST_ASSERT_TRUE(st == GK_E_NO_SOLUTION || st == GK_E_CRITICAL);
    TEST_ASSERT_EQUAL_INT(GK_E_NO_SOLUTION, gk_fm_rate_from_freqs(&fm, 64000, 65000, &est, &sens));
    TEST_ASSERT_EQUAL_DOUBLE(123.0, (double)est); /* not written */
    /* a plausible split with a common mode 1 % off */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_forward(&fm, 5000, &a, &b));
    TEST_ASSERT_EQUAL_INT(GK_E_NO_SOLUTION, gk_fm_rate_from_freqs(&fm, a + (gk_real)650.0,
                                                                  b + (gk_real)650.0, &est, &sens));
    /* ... accepted once freq_tol covers it */
    c.freq_tol = 700;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
    TEST_ASSERT_EQUAL_INT(
        GK_OK, gk_fm_rate_from_freqs(&fm, a + (gk_real)650.0, b + (gk_real)650.0, &est, &sens));
    assert_rel(5000.0, est, GK_REAL_IS_FLOAT ? 1e-3 : 1e-9, "common mode ignored within freq_tol");
    /* matched device, equal frequencies that are not the rest frequency */
    cfg_matched(&c);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
    TEST_ASSERT_EQUAL_INT(GK_E_NO_SOLUTION, gk_fm_rate_from_freqs(&fm, 70000, 70000, &est, &sens));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_rate_from_freqs(&fm, c.omega1, c.omega1, &est, &sens));
    TEST_ASSERT_EQUAL_DOUBLE(0.0, (double)est);
}

static void test_sensitivity_vs_difference(void)
{
    gk_fm fm;
    gk_fm_config c;
    double fr[] = {0.02, 0.1, 0.3, 0.6, 0.9};
    size_t i;
    cfg_mismatched(&c);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
    for (i = 0; i < sizeof fr / sizeof fr[0]; ++i) {
        /* central difference of eq. 43 in long double, h = 1e-4 W:
         * truncation ~ h^2 s'''/6 ~ 1e-8 relative */
        double w = fr[i] * crit_rate(&c), h = 1e-4 * w;
        long double l1, h1, l2, h2;
        gk_real sens = 0, sp = 0;
        double fd;
        eq43(&c, w + h, &l1, &h1);
        eq43(&c, w - h, &l2, &h2);
        fd = (double)(((h1 - l1) - (h2 - l2)) / (2.0L * h));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_split(&fm, (gk_real)w, &sp, &sens));
        assert_rel(fd, sens, GK_REAL_IS_FLOAT ? 1e-4 : 1e-6, "d split / d W");
    }
}

static void test_nonlinear_correction(void)
{
    gk_fm fm;
    gk_fm_config c;
    gk_fm_amp amp, zero = {0, 0};
    gk_real a = 0, b = 0, la = 0, lb = 0, est = 0, sens = 0;
    double c21 = 0.3, c31 = -0.05, c22 = -0.2, c32 = 0.04, rho = 0.1, w = 1e-3;
    double k1, k2, exp_lo, exp_hi;

    /* Nearly uncoupled pair (c1 = c3 = 1e-3, omega 1 and 1.7): each mode is one
     * coordinate, and the backbone is the textbook single-DOF one,
     * d w = rho^2 (9 c3 k - 10 c2^2) / (24 k^{3/2}) (quadratic at second order). */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_config_default(&c));
    c.omega1 = 1;
    c.omega2 = (gk_real)1.7;
    c.c1 = c.c3 = (gk_real)1e-3;
    c.c21 = (gk_real)c21;
    c.c31 = (gk_real)c31;
    c.c22 = (gk_real)c22;
    c.c32 = (gk_real)c32;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
    /* zero amplitudes: the linear model */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_forward_nl(&fm, (gk_real)w, &zero, &a, &b));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_forward(&fm, (gk_real)w, &la, &lb));
    TEST_ASSERT_EQUAL_DOUBLE((double)la, (double)a);
    TEST_ASSERT_EQUAL_DOUBLE((double)lb, (double)b);
    k1 = 1.0;
    k2 = 1.7 * 1.7;
    exp_lo = rho * rho * (9.0 * c31 * k1 - 10.0 * c21 * c21) / (24.0 * k1 * sqrt(k1));
    exp_hi = rho * rho * (9.0 * c32 * k2 - 10.0 * c22 * c22) / (24.0 * k2 * sqrt(k2));
    amp.lo = (gk_real)rho;
    amp.hi = 0;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_forward_nl(&fm, (gk_real)w, &amp, &a, &b));
    assert_rel(exp_lo, (double)a - (double)la, GK_REAL_IS_FLOAT ? 2e-2 : 1e-5, "p-mode backbone");
    TEST_ASSERT_TRUE(fabs((double)b - (double)lb) <
                     1e-6 * fabs(exp_lo) + 4 * GK_REAL_EPSILON * 1.7);
    amp.lo = 0;
    amp.hi = (gk_real)rho;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_forward_nl(&fm, (gk_real)w, &amp, &a, &b));
    assert_rel(exp_hi, (double)b - (double)lb, GK_REAL_IS_FLOAT ? 2e-2 : 1e-5, "q-mode backbone");
    /* round trip on the tapered-beam-like matched pair: without the correction
     * the shifted pair is rejected (common mode), with it the rate and the
     * linear sensitivity are recovered */
    cfg_matched(&c);
    c.c21 = (gk_real)-1.2e9; /* softening, (rad/s)^2 per unit p */
    c.c31 = (gk_real)-2.0e9;
    c.c22 = (gk_real)-1.1e9;
    c.c32 = (gk_real)-1.9e9;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
    amp.lo = (gk_real)0.2;
    amp.hi = (gk_real)0.15;
    {
        double ws[] = {5000.0, 12000.0, 40000.0};
        size_t i;
        for (i = 0; i < 3; ++i) {
            TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_forward_nl(&fm, (gk_real)ws[i], &amp, &a, &b));
            TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_forward(&fm, (gk_real)ws[i], &la, &lb));
            TEST_ASSERT_TRUE(a < la && b < lb); /* softening */
            if (i == 0) {
                TEST_ASSERT_EQUAL_INT(GK_E_NO_SOLUTION,
                                      gk_fm_rate_from_freqs(&fm, a, b, &est, &sens));
            }
            TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_rate_from_freqs_nl(&fm, b, a, &amp, &est, &sens));
            assert_rel(ws[i], est, GK_REAL_IS_FLOAT ? 5e-5 : 1e-11,
                       "rate after amplitude correction");
        }
        assert_rel((double)c.c1, sens, GK_REAL_IS_FLOAT ? 1e-4 : 1e-10,
                   "linear sensitivity recovered");
    }
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_forward(&fm, 20000, &la, &lb));
    /* zero amplitudes: identical to the linear inversion */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_rate_from_freqs_nl(&fm, la, lb, &zero, &est, &sens));
    assert_rel(20000.0, est, REL_RT, "nl path with zero amplitudes");
}

static void test_scale_invariance(void)
{
    /* the same device in other frequency units gives the same estimate in
     * those units (tests the internal power-of-two scaling) */
    gk_fm fm;
    gk_fm_config c;
    double f[] = {1e-3, 1.0, 1e3};
    size_t i;
    for (i = 0; i < 3; ++i) {
        gk_real a = 0, b = 0, est = 0;
        cfg_mismatched(&c);
        c.omega1 = (gk_real)(c.omega1 * f[i]);
        c.omega2 = (gk_real)(c.omega2 * f[i]);
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_forward(&fm, (gk_real)(20000.0 * f[i]), &a, &b));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_rate_from_freqs(&fm, a, b, &est, NULL));
        assert_rel(20000.0 * f[i], est, REL_RT, "scaled units");
    }
}

static void test_beam_model_exact_coefficients(void)
{
    /* the tapered-beam ROM gives exactly c1 = c3 = 2, c2 = c4 = -1 for a square
     * section: the inversion quadratic degenerates to a linear equation */
    gk_fm fm;
    gk_fm_config c;
    gk_real sp = 0, est = 0, a = 0, b = 0, wc = 0;
    int k;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_config_default(&c));
    c.omega1 = c.omega2 = (gk_real)65228.9;
    c.c1 = c.c3 = 2;
    c.c2 = c.c4 = -1;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_critical_rate(&fm, &wc));
    assert_rel(65228.9, wc, REL_FWD, "Wc = omega1");
    for (k = 0; k <= 30; ++k) {
        double w = 65228.9 * W_LO_RT * pow(0.99 / W_LO_RT, k / 30.0);
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_split(&fm, (gk_real)w, &sp, NULL));
        assert_rel(2.0 * (gk_real)w, sp, REL_SPLIT, "split = 2 W");
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_rate_from_split(&fm, sp, &est, NULL));
        assert_rel((gk_real)w, est, REL_RT, "split round trip");
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_forward(&fm, (gk_real)w, &a, &b));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_rate_from_freqs(&fm, a, b, &est, NULL));
        assert_rel((gk_real)w, est, REL_RT, "freqs round trip");
    }
    /* beyond Wc the split stays 2 omega1 (Fig. 9b): no admissible rate below Wc */
    TEST_ASSERT_EQUAL_INT(GK_E_CRITICAL,
                          gk_fm_rate_from_split(&fm, (gk_real)(2.0 * 65228.9 * 1.001), &est, NULL));
}

static void test_near_critical_general_path(void)
{
    /* within 2^-8 of Wc the fast path hands over to the general path with
     * error bounds: OK with an accurate rate, or GK_E_CRITICAL when the two
     * roots are not resolved; never a wrong OK */
    gk_fm fm;
    gk_fm_config c;
    double wc;
    int k;
    cfg_matched(&c);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
    wc = crit_rate(&c);
    for (k = 2; k <= 7; ++k) {
        double w = wc * (1.0 - pow(10.0, -k));
        gk_real a = 0, b = 0, est = 0;
        gk_status st;
        if (gk_fm_forward(&fm, (gk_real)w, &a, &b) != GK_OK) {
            continue; /* float: w rounds onto Wc */
        }
        st = gk_fm_rate_from_freqs(&fm, a, b, &est, NULL);
        TEST_ASSERT_TRUE(st == GK_OK || st == GK_E_CRITICAL);
        if (st == GK_OK) {
            /* conditioning: roots separated by ~2 (1 - W/Wc) x: error ~eps/(1 - W/Wc) */
            TEST_ASSERT_DOUBLE_WITHIN(
                1e3 * (GK_REAL_IS_FLOAT ? 1.2e-7 : 2.2e-16) / pow(10.0, -k) * w + 1e-9 * w,
                (double)(gk_real)w, (double)est);
        }
    }
}

static void test_nonlinear_bad_inputs(void)
{
    gk_fm fm;
    gk_fm_config c;
    gk_real a = 0, b = 0, est = 7, sens = 0;
    cfg_matched(&c);
    c.c31 = (gk_real)-2.0e9;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
    {
        gk_fm_amp big = {100, 100}, small = {(gk_real)0.1, (gk_real)0.1},
                  inf = {0, (gk_real)INFINITY};
        /* a relative shift above GK_FM_NL_SHIFT_MAX is outside the expansion */
        TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_fm_forward_nl(&fm, 1000, &big, &a, &b));
        /* inconsistent pair stays inconsistent after the correction */
        TEST_ASSERT_EQUAL_INT(GK_E_NO_SOLUTION,
                              gk_fm_rate_from_freqs_nl(&fm, 70000, 70010, &small, &est, &sens));
        TEST_ASSERT_EQUAL_DOUBLE(7.0, (double)est);
        TEST_ASSERT_EQUAL_INT(GK_E_INVALID,
                              gk_fm_rate_from_freqs_nl(&fm, 6e4, 7e4, &inf, &est, &sens));
        TEST_ASSERT_EQUAL_INT(GK_E_NULL,
                              gk_fm_rate_from_freqs_nl(&fm, 6e4, 7e4, &small, NULL, &sens));
        TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_fm_forward_nl(&fm, 1, &small, &a, NULL));
    }
}

/* A configuration stored inside the instance it initialises (a union or pool reused as the
 * instance) is refused before any byte of the instance is written. */
static void test_init_alias(void)
{
    union {
        gk_fm fm;
        gk_fm_config cfg;
    } u;
    gk_fm fm, ref;
    gk_fm_config c;
    unsigned char before[sizeof(gk_fm)];
    gk_real w1 = 0, w2 = 0;

    cfg_matched(&c);
    memset(&u, 0, sizeof u);
    u.cfg = c;
    memcpy(before, &u.fm, sizeof before);
    TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_fm_init(&u.fm, &u.cfg));
    TEST_ASSERT_EQUAL_MEMORY(before, &u.fm, sizeof before);
    /* also a live instance whose tail holds the configuration */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
    ref = fm;
    TEST_ASSERT_EQUAL_INT(
        GK_E_ALIAS,
        gk_fm_init(&fm, (const gk_fm_config *)(const void *)((unsigned char *)&fm + 8)));
    TEST_ASSERT_EQUAL_MEMORY(&ref, &fm, sizeof fm);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_forward(&fm, (gk_real)1000.0, &w1, &w2));
    /* the same configuration copied out of the instance is accepted */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&ref, &c));
    TEST_ASSERT_EQUAL_MEMORY(&ref, &fm, sizeof fm);
}

/* reset: back to the state right after init (the estimator has no run-time state) */
static void test_reset(void)
{
    gk_fm fm, ref;
    gk_fm_config c;

    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_fm_reset(NULL));
    memset(&fm, 0, sizeof fm);
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_fm_reset(&fm));
    cfg_mismatched(&c);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
    ref = fm;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_reset(&fm));
    TEST_ASSERT_EQUAL_MEMORY(&ref, &fm, sizeof fm);
}

/* A valid magic with a corrupted field: every call says GK_E_NOT_INIT, none crashes or
 * returns a value computed from the corrupted field. */
static void test_corrupted_instance(void)
{
    gk_fm fm, good;
    gk_fm_config c;
    gk_real a = 0, b = 0, r = 0;
    size_t off;

    cfg_mismatched(&c);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&good, &c));
    {
        /* the fields fm_check re-checks (scale pair, rest frequencies, coupling, tolerance) */
        gk_real *fields[] = {&fm.scale, &fm.inv_scale, &fm.w1, &fm.w2, &fm.g, &fm.tol};
        const char *names[] = {"scale", "inv_scale", "w1", "w2", "g", "tol"};
        gk_real bad[] = {0, (gk_real)NAN, -1};
        size_t i, j;
        for (i = 0; i < sizeof fields / sizeof fields[0]; ++i) {
            for (j = 0; j < sizeof bad / sizeof bad[0]; ++j) {
                fm = good;
                off = (size_t)((unsigned char *)fields[i] - (unsigned char *)&fm);
                *fields[i] = bad[j];
                if (bad[j] == 0 && fields[i] == &fm.tol) {
                    continue; /* tol = 0 is valid */
                }
                TEST_ASSERT_EQUAL_INT_MESSAGE(GK_E_NOT_INIT, gk_fm_forward(&fm, 100, &a, &b),
                                              names[i]);
                TEST_ASSERT_EQUAL_INT_MESSAGE(
                    GK_E_NOT_INIT, gk_fm_rate_from_freqs(&fm, 6e4, 6.1e4, &r, NULL), "freqs");
                TEST_ASSERT_EQUAL_INT_MESSAGE(GK_E_NOT_INIT,
                                              gk_fm_rate_from_split(&fm, 100, &r, NULL), "split");
                TEST_ASSERT_EQUAL_INT_MESSAGE(GK_E_NOT_INIT, gk_fm_reset(&fm), "reset");
                (void)off;
            }
        }
    }
}

/* Two equal frequencies (two trackers locked on one peak) that no rate explains: the float
 * build accepted this pair with a rate whose model pair is 11-18 % away, because the
 * squared split equation has a near-double root there whose rounding (sqrt(eps) in the
 * rate) widened the common-mode test. The expected answer follows from the model alone:
 * the smallest split of this model below its critical rate is far above 0 (checked here in
 * long double on a fine grid), so no rate gives wn1 = wn2. */
static void test_equal_pair_no_solution(void)
{
    gk_fm fm;
    gk_fm_config c;
    gk_real r = 0, sens = 0;
    gk_status st;
    long double smin = 1e30L, wc;
    int i;

    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_config_default(&c));
    c.omega1 = (gk_real)53247.6367;
    c.omega2 = (gk_real)3320.7373;
    c.c1 = (gk_real)0.0100637656;
    c.c2 = (gk_real)-53.4887657;
    c.c3 = (gk_real)0.140315667;
    c.c4 = (gk_real)0.215829596;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&fm, &c));
    wc = (long double)c.omega1 / sqrtl(-(long double)c.c2);
    for (i = 0; i < 20000; ++i) {
        long double w = wc * (long double)i / 20000.0L, x = w * w;
        long double k1 = (long double)c.omega1 * c.omega1 + c.c2 * x;
        long double k2 = (long double)c.omega2 * c.omega2 + c.c4 * x;
        long double gx = (long double)c.c1 * c.c3 * x, dk = k1 - k2;
        long double d = dk * dk + gx * (2.0L * (k1 + k2) + gx), sum = k1 + k2 + gx;
        long double sp =
            sqrtl(d) / (sqrtl(0.5L * (sum + sqrtl(d))) + sqrtl(2.0L * k1 * k2 / (sum + sqrtl(d))));
        if (sp < smin) {
            smin = sp;
        }
    }
    TEST_ASSERT_TRUE(smin > 100.0L); /* rad/s: no rate gives an equal pair */
    st = gk_fm_rate_from_freqs(&fm, (gk_real)4129.97314, (gk_real)4129.97314, &r, &sens);
    TEST_ASSERT_EQUAL_INT(GK_E_NO_SOLUTION, st);
    /* the consistent pair at 7000 rad/s is still accepted */
    {
        gk_real a = 0, b = 0;
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_forward(&fm, (gk_real)7000.0, &a, &b));
        st = gk_fm_rate_from_freqs(&fm, a, b, &r, &sens);
        TEST_ASSERT_TRUE(st == GK_OK || st == GK_W_DEAD_ZONE);
        assert_rel(7000.0, (double)r, 1e-3, "rate of a consistent pair near the veering");
    }
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_init_validation);
    RUN_TEST(test_not_initialised_and_null);
    RUN_TEST(test_forward_matches_eq43);
    RUN_TEST(test_matched_split_is_c1_rate);
    RUN_TEST(test_round_trip_matched);
    RUN_TEST(test_round_trip_mismatched);
    RUN_TEST(test_split_round_trip_wide_range);
    RUN_TEST(test_critical_point);
    RUN_TEST(test_dead_zone);
    RUN_TEST(test_inconsistent_measurements);
    RUN_TEST(test_sensitivity_vs_difference);
    RUN_TEST(test_nonlinear_correction);
    RUN_TEST(test_scale_invariance);
    RUN_TEST(test_beam_model_exact_coefficients);
    RUN_TEST(test_near_critical_general_path);
    RUN_TEST(test_nonlinear_bad_inputs);
    RUN_TEST(test_init_alias);
    RUN_TEST(test_reset);
    RUN_TEST(test_corrupted_instance);
    RUN_TEST(test_equal_pair_no_solution);
    return UNITY_END();
}
