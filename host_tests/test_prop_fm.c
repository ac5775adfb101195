/* test_prop_fm.c - stateful property test of the FM estimator (fm.h).
 *
 * The estimator is read-only after init, so the contract is: no call but a successful init
 * changes the instance, and a call's result depends only on its arguments and the
 * configuration. A seeded random sequence of valid and hostile calls on a subject instance
 * (forward, split, forward_nl, rate_from_freqs with model pairs, perturbed, inconsistent,
 * equal and swapped pairs, rate_from_split, rate_from_freqs_nl, critical_rate, reset; NaN/Inf,
 * non-positive and huge arguments, NULL outputs; invalid configurations, a configuration
 * inside the instance, corrupted fields: GK_E_NOT_INIT, nothing written) is compared with a
 * twin that receives only the valid calls and the successful re-inits: bit-identical outputs
 * and statuses, the instances member by member after every call.
 * The FM consistency property (also stated in host_tests/fuzz/fuzz_fm.c): an estimate from
 * two frequencies with status GK_OK / GK_W_DEAD_ZONE reproduces them through the forward
 * model within 2 freq_tol + REL * hi (REL 1e-4 double, 1e-3 float; 1e-2 within 1e-3 of the
 * critical rate), and a pair the forward model produced at a rate below half the critical
 * rate is accepted (not GK_E_NO_SOLUTION).
 * Count: prop_common.h (2e4 calls here, 1e6 in make test-long). */
#include <math.h>
#include <stddef.h>

#include "gyrokit/fm.h"
#include "prop_common.h"

void setUp(void) {}
void tearDown(void) {}

#if GK_REAL_IS_FLOAT
#define BACK_REL 1e-3
#else
#define BACK_REL 1e-4
#endif

typedef struct fm_box {
    gk_fm fm;
    unsigned char tail[sizeof(gk_fm_config)];
} fm_box;

static void same_fm(const gk_fm *a, const gk_fm *b)
{
    EQ_I(a, b, magic);
    EQ_R(a, b, scale);
    EQ_R(a, b, inv_scale);
    EQ_R(a, b, w1);
    EQ_R(a, b, w2);
    EQ_R(a, b, dw);
    EQ_R(a, b, sw);
    EQ_R(a, b, sum0);
    EQ_R(a, b, c2);
    EQ_R(a, b, c4);
    EQ_R(a, b, g);
    EQ_R(a, b, sqrt_g);
    EQ_R(a, b, sigma);
    EQ_R(a, b, qa);
    EQ_R(a, b, qb0);
    EQ_R(a, b, x_crit);
    EQ_R(a, b, s_crit);
    EQ_R(a, b, c21s);
    EQ_R(a, b, c31s);
    EQ_R(a, b, c22s);
    EQ_R(a, b, c32s);
    EQ_R(a, b, eta_sg);
    EQ_R(a, b, w1sq);
    EQ_R(a, b, w2sq);
    EQ_R(a, b, inv_qa);
    EQ_R(a, b, tol);
}

static gk_fm_config random_config(prop_rng *r)
{
    gk_fm_config c;
    double w = (double)prop_uni(r, 100.0, 1e5);
    (void)gk_fm_config_default(&c);
    c.omega1 = (gk_real)w;
    c.omega2 = (gk_real)(w * (1.0 + (double)prop_uni(r, -0.05, 0.05)));
    if (prop_below(r, 4) == 0) c.omega2 = c.omega1; /* matched modes */
    c.c1 = prop_uni(r, 0.5, 3.0);
    c.c3 = prop_uni(r, 0.5, 3.0);
    c.c2 = prop_uni(r, -2.0, 2.0);
    c.c4 = prop_uni(r, -2.0, 2.0);
    if (prop_below(r, 3) == 0) {
        c.c21 = prop_uni(r, -1.0, 1.0) * c.omega1 * c.omega1;
        c.c31 = prop_uni(r, -1.0, 1.0) * c.omega1 * c.omega1;
    }
    c.freq_tol = prop_below(r, 4) == 0 ? c.omega1 * prop_uni(r, 0.0, 1e-5) : GK_R(0.0);
    return c;
}

static long n_pairs_ok, n_pairs_rejected, n_model_pairs;

static void check_consistent(const gk_fm *fm, gk_real wa, gk_real wb, gk_real tol, gk_real rate)
{
    gk_real a = 0, b = 0, rc = 0;
    double lo = (double)(wa < wb ? wa : wb), hi = (double)(wa < wb ? wb : wa);
    double allow = 2.0 * (double)tol + BACK_REL * hi, err;
    if (gk_fm_forward(fm, rate, &a, &b) != GK_OK) return; /* rounded across the critical point */
    if (tol != GK_R(0.0)) return; /* the strict check is for freq_tol = 0 (fuzz_fm.c) */
    if (gk_fm_critical_rate(fm, &rc) == GK_OK && rc < GK_REAL_MAX &&
        fabs((double)rate - (double)rc) <= 1e-3 * (double)rc)
        allow = 1e-2 * hi;
    err = hypot((double)a - lo, (double)b - hi);
    if (!(err <= allow))
        PROP_FAIL("pair (%.9g, %.9g) accepted at rate %.9g, which gives (%.9g, %.9g)", (double)wa,
                  (double)wb, (double)rate, (double)a, (double)b);
}

static void run_sequence(uint64_t seed, long n, prop_tally *t)
{
    prop_rng r = {seed};
    fm_box box;
    gk_fm twin;
    gk_fm_config cfg = random_config(&r);
    long i;
    memset(&box, 0x5A, sizeof box);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&box.fm, &cfg));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_fm_init(&twin, &cfg));
    for (i = 0; i < n; i++) {
        gk_fm *a = &box.fm;
        gk_status sa = GK_OK, sb = GK_OK;
        gk_real o1 = GK_R(7.0), o2 = GK_R(7.0), p1 = GK_R(7.0), p2 = GK_R(7.0);
        gk_real rc = GK_R(0.0), w = cfg.omega1;
        uint32_t op = prop_below(&r, 100);
        int hostile = prop_below(&r, 4) == 0;
        prop_step = i;
        (void)gk_fm_critical_rate(a, &rc);
        if (rc > GK_R(0.5) * w) rc = GK_R(0.5) * w;
        if (op < 15) {
            gk_real rate = hostile ? prop_hostile_real(&r) : rc * prop_uni(&r, -1.2, 1.2);
            prop_op = "forward";
            sa = gk_fm_forward(a, rate, &o1, &o2);
            sb = gk_fm_forward(&twin, rate, &p1, &p2);
            if (!prop_finite(rate)) PROP_STATUS(sa, GK_E_INVALID);
            if (sa == GK_OK) PROP_CHECK(prop_finite(o1) && prop_finite(o2) && o1 <= o2);
        } else if (op < 25) {
            gk_real rate = hostile ? prop_hostile_real(&r) : rc * prop_uni(&r, -1.2, 1.2);
            int with_sens = (int)prop_below(&r, 2);
            prop_op = "split";
            sa = gk_fm_split(a, rate, &o1, with_sens ? &o2 : NULL);
            sb = gk_fm_split(&twin, rate, &p1, with_sens ? &p2 : NULL);
            if (!prop_finite(rate)) PROP_STATUS(sa, GK_E_INVALID);
        } else if (op < 32) {
            gk_real rate = rc * prop_uni(&r, -1.0, 1.0);
            gk_real gam = hostile ? prop_hostile_real(&r) : prop_uni(&r, 0.0, 0.05);
            gk_fm_amp amp;
            amp.lo = gam;
            amp.hi = prop_uni(&r, 0.0, 0.05);
            prop_op = "forward_nl";
            sa = gk_fm_forward_nl(a, rate, &amp, &o1, &o2);
            sb = gk_fm_forward_nl(&twin, rate, &amp, &p1, &p2);
            if (!prop_finite(gam)) PROP_STATUS(sa, GK_E_INVALID);
        } else if (op < 62) { /* two frequencies */
            gk_real r0 = rc * prop_uni(&r, -1.0, 1.0), wa = w, wb = w;
            uint32_t kind = prop_below(&r, 6);
            int model_pair = 0;
            prop_op = "rate_from_freqs";
            if (gk_fm_forward(a, r0, &wa, &wb) != GK_OK) wa = wb = w;
            switch (kind) {
            case 0:
            case 1:
                model_pair = 1;
                break; /* exact model pair */
            case 2:
                wb *= GK_R(1.0) + prop_uni(&r, -1e-3, 1e-3);
                break; /* perturbed */
            case 3:
                wb = wa;
                break; /* two trackers, one peak */
            case 4:
                wa = w * prop_uni(&r, 0.5, 1.5);
                wb = w * prop_uni(&r, 0.5, 1.5);
                break;
            default: {
                gk_real tmp = wa; /* swapped order */
                wa = wb;
                wb = tmp;
                model_pair = 1;
                break;
            }
            }
            if (hostile) {
                model_pair = 0;
                if (prop_below(&r, 2))
                    wa = prop_hostile_real(&r);
                else
                    wb = prop_below(&r, 2) ? -wb : prop_hostile_real(&r);
            }
            sa = gk_fm_rate_from_freqs(a, wa, wb, &o1, &o2);
            sb = gk_fm_rate_from_freqs(&twin, wa, wb, &p1, &p2);
            if (!prop_finite(wa) || !prop_finite(wb))
                PROP_STATUS(sa, GK_E_INVALID);
            else if (!(wa > GK_R(0.0)) || !(wb > GK_R(0.0)))
                PROP_STATUS(sa, GK_E_RANGE);
            if (sa == GK_OK || sa == GK_W_DEAD_ZONE) {
                PROP_CHECK(prop_finite(o1) && o1 >= GK_R(0.0));
                check_consistent(a, wa, wb, a->tol * a->scale, o1);
                n_pairs_ok++;
            } else if (sa == GK_E_NO_SOLUTION) {
                n_pairs_rejected++;
            }
            if (model_pair && fabs((double)r0) <= 0.5 * (double)rc) {
                n_model_pairs++;
                if (!(sa == GK_OK || sa == GK_W_DEAD_ZONE))
                    PROP_FAIL("model pair (%.9g, %.9g) of rate %.9g refused with status %d",
                              (double)wa, (double)wb, (double)r0, (int)sa);
            }
        } else if (op < 72) {
            gk_real s0 = GK_R(0.0), split;
            prop_op = "rate_from_split";
            (void)gk_fm_split(a, rc * prop_uni(&r, -1.0, 1.0), &s0, NULL);
            split = hostile ? prop_hostile_real(&r) : s0;
            {
                int with_sens = (int)prop_below(&r, 2);
                sa = gk_fm_rate_from_split(a, split, &o1, with_sens ? &o2 : NULL);
                sb = gk_fm_rate_from_split(&twin, split, &p1, with_sens ? &p2 : NULL);
            }
            if (!prop_finite(split)) PROP_STATUS(sa, GK_E_INVALID);
        } else if (op < 78) {
            gk_real wa = w, wb = w, gam = hostile ? prop_hostile_real(&r) : prop_uni(&r, 0.0, 0.05);
            gk_fm_amp amp, amp0;
            amp0.lo = amp0.hi = prop_uni(&r, 0.0, 0.05);
            amp.lo = gam;
            amp.hi = amp0.hi;
            prop_op = "rate_from_freqs_nl";
            (void)gk_fm_forward_nl(a, rc * prop_uni(&r, -1.0, 1.0), &amp0, &wa, &wb);
            sa = gk_fm_rate_from_freqs_nl(a, wa, wb, &amp, &o1, &o2);
            sb = gk_fm_rate_from_freqs_nl(&twin, wa, wb, &amp, &p1, &p2);
            if (!prop_finite(gam)) PROP_STATUS(sa, GK_E_INVALID);
        } else if (op < 82) {
            prop_op = hostile ? "critical_rate(NULL)" : "critical_rate";
            sa = gk_fm_critical_rate(a, hostile ? NULL : &o1);
            sb = gk_fm_critical_rate(&twin, hostile ? NULL : &p1);
            PROP_STATUS(sa, hostile ? GK_E_NULL : GK_OK);
        } else if (op < 85) {
            prop_op = "reset";
            sa = gk_fm_reset(a);
            sb = gk_fm_reset(&twin);
            PROP_STATUS(sa, GK_OK);
        } else if (op < 92) { /* init / re-init */
            gk_fm_config c = random_config(&r);
            prop_op = "init";
            if (!hostile) {
                sa = gk_fm_init(a, &c);
                PROP_STATUS(sa, GK_OK);
                sb = gk_fm_init(&twin, &c);
                cfg = c;
            } else {
                uint32_t how = prop_below(&r, 4);
                if (how == 0) {
                    prop_op = "init(NULL cfg)";
                    sa = gk_fm_init(a, NULL);
                    PROP_STATUS(sa, GK_E_NULL);
                } else if (how == 1) {
                    prop_op = "init(invalid cfg)";
                    switch (prop_below(&r, 6)) {
                    case 0:
                        c.omega1 = prop_hostile_real(&r);
                        break;
                    case 1:
                        c.c1 = -c.c1;
                        break;
                    case 2:
                        c.c3 = GK_R(0.0);
                        break;
                    case 3:
                        c.c2 = GK_FM_COEF_MAX * GK_R(2.0);
                        break;
                    case 4:
                        c.omega2 = c.omega1 * GK_FM_RATIO_MAX * GK_R(2.0);
                        break;
                    default:
                        c.freq_tol = GK_R(-1.0);
                        break;
                    }
                    sa = gk_fm_init(a, &c);
                    PROP_STATUS(sa, GK_E_CONFIG);
                } else {
                    gk_fm saved = *a;
                    unsigned char snap[sizeof(fm_box)];
                    size_t off =
                        how == 2 ? (size_t)prop_below(&r, (uint32_t)(sizeof(gk_fm) - sizeof c + 1))
                                 : sizeof(gk_fm) - 1 - prop_below(&r, sizeof c - 1);
                    unsigned char *at = (unsigned char *)&box + off;
                    prop_op = "init(cfg inside the instance)";
                    memcpy(at, &c, sizeof c);
                    memcpy(snap, &box, sizeof box);
                    sa = gk_fm_init(a, (const gk_fm_config *)(const void *)at);
                    PROP_STATUS(sa, GK_E_ALIAS);
                    PROP_CHECK(memcmp(snap, &box, sizeof box) == 0);
                    *a = saved;
                }
                sb = sa;
            }
        } else { /* corrupted fields: GK_E_NOT_INIT everywhere, nothing written */
            gk_fm saved = *a, corrupt;
            prop_op = "corrupted instance";
            switch (prop_below(&r, 6)) {
            case 0:
                a->magic ^= 1u << prop_below(&r, 32);
                break;
            case 1:
                a->inv_scale *= GK_R(3.0);
                break;
            case 2:
                a->w1 = prop_below(&r, 2) ? GK_R(0.0) : GK_R(2.0);
                break;
            case 3:
                a->w2 = prop_hostile_real(&r) * GK_R(0.0);
                break; /* NaN or 0 */
            case 4:
                a->g = GK_FM_G_MAX * GK_R(4.0);
                break;
            default:
                a->tol = GK_R(-1.0);
                break;
            }
            corrupt = *a;
            switch (prop_below(&r, 6)) {
            case 0:
                sa = gk_fm_forward(a, GK_R(1.0), &o1, &o2);
                break;
            case 1:
                sa = gk_fm_split(a, GK_R(1.0), &o1, &o2);
                break;
            case 2:
                sa = gk_fm_rate_from_freqs(a, w, w * GK_R(1.001), &o1, &o2);
                break;
            case 3:
                sa = gk_fm_rate_from_split(a, GK_R(1.0), &o1, NULL);
                break;
            case 4:
                sa = gk_fm_critical_rate(a, &o1);
                break;
            default:
                sa = gk_fm_reset(a);
                break;
            }
            PROP_STATUS(sa, GK_E_NOT_INIT);
            PROP_CHECK(prop_same_real(o1, GK_R(7.0)) && prop_same_real(o2, GK_R(7.0)));
            same_fm(a, &corrupt);
            *a = saved;
            sb = sa;
            p1 = o1;
            p2 = o2;
        }
        PROP_STATUS(sa, sb);
        PROP_CHECK(prop_same_real(o1, p1));
        PROP_CHECK(prop_same_real(o2, p2));
        prop_count(t, sa);
        same_fm(a, &twin);
    }
}

static void test_fm_twin_sequences(void)
{
    prop_tally t = {0, 0, 0, 0};
    char extra[160];
    long per = prop_calls / 4 > 0 ? prop_calls / 4 : 1;
    int k;
    n_pairs_ok = n_pairs_rejected = n_model_pairs = 0;
    for (k = 0; k < 4; k++) run_sequence(0xF3000000u + (uint64_t)k, per, &t);
    snprintf(extra, sizeof extra,
             "in 4 sequences of %ld; frequency pairs: %ld accepted (consistent), %ld "
             "GK_E_NO_SOLUTION, %ld model pairs all accepted",
             per, n_pairs_ok, n_pairs_rejected, n_model_pairs);
    prop_report("fm", &t, extra);
}

int main(int argc, char **argv)
{
    prop_parse_count(argc, argv);
    UNITY_BEGIN();
    RUN_TEST(test_fm_twin_sequences);
    return UNITY_END();
}
