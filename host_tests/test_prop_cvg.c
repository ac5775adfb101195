/* test_prop_cvg.c - stateful property test of the CVG propagator (cvg.h).
 *
 * A seeded random sequence of valid and hostile calls on a subject instance; a twin instance
 * receives exactly the calls that succeeded (every failing CVG call consumes nothing: "on any
 * error the state is unchanged"). After every call both are compared member by member, and
 * every read-out of the subject is compared bit for bit with the twin's. Hostile calls: NaN/Inf
 * and out-of-range arguments, NULL pointers, outputs inside the instance (GK_E_ALIAS), x0
 * inside the instance (documented as allowed), invalid configurations, re-init with the
 * configuration inside the instance (at every offset class, also partly overlapping its end),
 * corrupted fields (magic, omega^2, kappa: GK_E_NOT_INIT, nothing written), states of large
 * magnitude for the wave parameters. Invariants after every successful call: gamma in
 * [-pi/2, pi/2], time and rotating state finite, GK_OK read-outs finite.
 * Count: prop_common.h (2e4 calls here, 1e6 in make test-long). */
#include <math.h>
#include <stddef.h>

#include "gyrokit/cvg.h"
#include "prop_common.h"

void setUp(void) {}
void tearDown(void) {}

/* the instance with room after it, so a config can overlap its end partly */
typedef struct cvg_box {
    gk_cvg s;
    unsigned char tail[sizeof(gk_cvg_config)];
} cvg_box;

static void same_cvg(const gk_cvg *a, const gk_cvg *b)
{
    int i;
    EQ_I(a, b, magic);
    EQ_R(a, b, par.K);
    EQ_R(a, b, par.omega);
    EQ_R(a, b, par.kappa);
    EQ_R(a, b, par.skappa);
    EQ_R(a, b, par.o2h);
    EQ_R(a, b, par.o2l);
    EQ_R(a, b, par.kh);
    EQ_R(a, b, par.kl);
    EQ_R(a, b, t_hi);
    EQ_R(a, b, t_lo);
    for (i = 0; i < 2; i++) {
        EQ_R(a, b, y[i]);
        EQ_R(a, b, yd[i]);
        EQ_R(a, b, s_y[i]);
        EQ_R(a, b, s_yd[i]);
    }
    EQ_R(a, b, g_hi);
    EQ_R(a, b, g_lo);
    EQ_R(a, b, w);
    EQ_R(a, b, s_ghi);
    EQ_R(a, b, s_glo);
    EQ_R(a, b, s_w0);
    EQ_R(a, b, s_w1);
    EQ_R(a, b, s_h);
    EQ_I(a, b, has_seg);
    EQ_I(a, b, info.method);
    EQ_I(a, b, info.substeps);
}

static int documented_step(gk_status st)
{
    return st == GK_OK || st == GK_E_INVALID || st == GK_E_RANGE || st == GK_E_OVERFLOW;
}

static void invariants(const gk_cvg *s)
{
    gk_real yy[4], g, t;
    PROP_STATUS(gk_cvg_get_rotating(s, yy, &g), GK_OK);
    PROP_CHECK(prop_finite(yy[0]) && prop_finite(yy[1]) && prop_finite(yy[2]) &&
               prop_finite(yy[3]));
    PROP_CHECK(g >= GK_R(-1.5707963267948966) && g <= GK_R(1.5707963267948966));
    PROP_STATUS(gk_cvg_time(s, &t), GK_OK);
    PROP_CHECK(prop_finite(t));
}

static gk_cvg_config random_config(prop_rng *r)
{
    gk_cvg_config c;
    (void)gk_cvg_config_default(&c);
    if (prop_below(r, 3) != 0) {
        c.K = prop_uni(r, -1.0, 1.0);
        c.omega = prop_uni(r, 0.3, 6.0);
    }
    return c;
}

static gk_real random_rate(prop_rng *r)
{
    /* mostly below the critical rate omega/sqrt(1-K^2), sometimes above */
    return prop_below(r, 8) == 0 ? prop_uni(r, -8.0, 8.0) : prop_uni(r, -2.5, 2.5);
}

/* one read-out on both instances, outputs compared bit for bit */
static void readout(prop_rng *r, gk_cvg *a, gk_cvg *b, prop_tally *t)
{
    gk_real xa[4], xb[4];
    gk_status sa, sb;
    uint32_t k = prop_below(r, 9);
    memset(xa, 0x3C, sizeof xa);
    memset(xb, 0x3C, sizeof xb);
    switch (k) {
    case 0:
        prop_op = "get";
        sa = gk_cvg_get(a, xa);
        sb = gk_cvg_get(b, xb);
        break;
    case 1: {
        gk_real w = prop_below(r, 4) == 0 ? prop_hostile_real(r) : random_rate(r);
        prop_op = "get_after";
        sa = gk_cvg_get_after(a, w, xa);
        sb = gk_cvg_get_after(b, w, xb);
        if (!prop_finite(w)) PROP_STATUS(sa, GK_E_INVALID);
        break;
    }
    case 2: {
        gk_real tau =
            prop_below(r, 4) == 0 ? prop_hostile_real(r) : a->s_h * prop_uni(r, -0.1, 1.1);
        prop_op = "eval";
        sa = gk_cvg_eval(a, tau, xa);
        sb = gk_cvg_eval(b, tau, xb);
        if (!prop_finite(tau)) PROP_STATUS(sa, GK_E_INVALID);
        break;
    }
    case 3: {
        gk_real g1 = 0, g2 = 0;
        prop_op = "get_rotating";
        sa = gk_cvg_get_rotating(a, xa, &g1);
        sb = gk_cvg_get_rotating(b, xb, &g2);
        PROP_CHECK(prop_same_real(g1, g2));
        break;
    }
    case 4: {
        gk_real t1 = 0, t2 = 0;
        prop_op = "time";
        sa = gk_cvg_time(a, &t1);
        sb = gk_cvg_time(b, &t2);
        PROP_CHECK(prop_same_real(t1, t2));
        break;
    }
    case 5: {
        gk_cvg_wave wa, wb;
        int fr = (int)prop_below(r, 3); /* 2: not a gk_cvg_wave_frame value */
        gk_real nu = prop_below(r, 3) == 0   ? GK_R(0.0)
                     : prop_below(r, 4) == 0 ? prop_hostile_real(r)
                                             : prop_uni(r, 0.1, 5.0);
        prop_op = "wave_params";
        memset(&wa, 0x3C, sizeof wa);
        memset(&wb, 0x3C, sizeof wb);
        sa = gk_cvg_wave_params(a, (gk_cvg_wave_frame)fr, nu, &wa);
        sb = gk_cvg_wave_params(b, (gk_cvg_wave_frame)fr, nu, &wb);
        if (fr == 2) PROP_STATUS(sa, GK_E_RANGE);
        prop_same_reals(&wa.E, &wb.E, 1, "E");
        prop_same_reals(&wa.theta, &wb.theta, 1, "theta");
        prop_same_reals(&wa.amp, &wb.amp, 1, "amp");
        prop_same_reals(&wa.quad, &wb.quad, 1, "quad");
        if (sa == GK_OK)
            PROP_CHECK(prop_finite(wa.E) && prop_finite(wa.amp) && prop_finite(wa.quad) &&
                       prop_finite(wa.theta));
        break;
    }
    case 6: {
        gk_cvg_info ia, ib;
        gk_real h = prop_below(r, 4) == 0 ? prop_hostile_real(r) : prop_uni(r, 0.01, 2.0);
        gk_real w0 = random_rate(r), w1 = prop_below(r, 2) ? w0 : random_rate(r);
        prop_op = "phi";
        memset(&ia, 0, sizeof ia);
        memset(&ib, 0, sizeof ib);
        sa = gk_cvg_phi(a, h, w0, w1, xa, &ia);
        sb = gk_cvg_phi(b, h, w0, w1, xb, &ib);
        if (sa == GK_OK) PROP_CHECK(ia.method == ib.method && ia.substeps == ib.substeps);
        break;
    }
    case 7: {
        gk_cvg_info ia, ib;
        prop_op = "last_info";
        sa = gk_cvg_last_info(a, &ia);
        sb = gk_cvg_last_info(b, &ib);
        PROP_CHECK(ia.method == ib.method && ia.substeps == ib.substeps);
        break;
    }
    default: {
        /* an output inside the instance: GK_E_ALIAS, nothing written */
        gk_real *in = (gk_real *)(void *)((unsigned char *)a + offsetof(gk_cvg, y));
        gk_cvg_wave *wv = (gk_cvg_wave *)(void *)((unsigned char *)a + offsetof(gk_cvg, t_hi));
        gk_cvg_info *inf = (gk_cvg_info *)(void *)&a->info;
        prop_op = "read-out into the instance";
        switch (prop_below(r, 6)) {
        case 0:
            sa = gk_cvg_get(a, in);
            break;
        case 1:
            sa = gk_cvg_get_after(a, GK_R(0.5), in);
            break;
        case 2:
            sa = gk_cvg_eval(a, GK_R(0.0), in);
            break;
        case 3:
            sa = gk_cvg_wave_params(a, GK_CVG_WAVE_PICKOFF, GK_R(1.0), wv);
            break;
        case 4:
            sa = gk_cvg_last_info(a, inf);
            break;
        default:
            sa = gk_cvg_get_rotating(a, in, &xa[0]);
            break;
        }
        PROP_STATUS(sa, GK_E_ALIAS);
        sb = GK_E_ALIAS;
        memset(xb, 0x3C, sizeof xb);
        break;
    }
    }
    PROP_STATUS(sa, sb);
    prop_same_reals(xa, xb, 4, "read-out");
    if (sa == GK_OK && k <= 2)
        PROP_CHECK(prop_finite(xa[0]) && prop_finite(xa[1]) && prop_finite(xa[2]) &&
                   prop_finite(xa[3]));
    prop_count(t, sa);
}

static void run_sequence(uint64_t seed, long n, prop_tally *t)
{
    prop_rng r = {seed};
    cvg_box box;
    gk_cvg twin;
    gk_cvg_config cfg;
    long i;
    const gk_real x0[4] = {GK_R(1.0), GK_R(0.0), GK_R(0.0), GK_R(0.0)};

    memset(&box, 0x5A, sizeof box);
    cfg = random_config(&r);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_init(&box.s, &cfg));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_init(&twin, &cfg));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_set_state(&box.s, 0, x0, 0));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_set_state(&twin, 0, x0, 0));
    for (i = 0; i < n; i++) {
        gk_cvg *a = &box.s;
        gk_status sa = GK_OK, sb;
        uint32_t op = prop_below(&r, 100);
        int hostile = prop_below(&r, 3) == 0;
        prop_step = i;
        if (op < 40) { /* step / step_linear */
            gk_real h = hostile ? prop_hostile_real(&r) : prop_uni(&r, 1e-3, 1.5);
            gk_real w0 = random_rate(&r), w1 = random_rate(&r);
            int lin = (int)prop_below(&r, 2);
            if (hostile && prop_below(&r, 2)) {
                h = prop_uni(&r, 1e-3, 1.5);
                if (lin && prop_below(&r, 2))
                    w1 = prop_hostile_real(&r);
                else
                    w0 = prop_hostile_real(&r);
            }
            prop_op = lin ? "step_linear" : "step";
            sa = lin ? gk_cvg_step_linear(a, h, w0, w1) : gk_cvg_step(a, h, w0);
            PROP_CHECK(documented_step(sa));
            if (!prop_finite(h) || !prop_finite(w0) || (lin && !prop_finite(w1)))
                PROP_STATUS(sa, GK_E_INVALID);
            else if (!(h > GK_R(0.0)))
                PROP_STATUS(sa, GK_E_RANGE);
            if (sa >= 0) {
                sb = lin ? gk_cvg_step_linear(&twin, h, w0, w1) : gk_cvg_step(&twin, h, w0);
                PROP_STATUS(sb, sa);
            }
        } else if (op < 70) {
            readout(&r, a, &twin, t);
            same_cvg(a, &twin);
            continue;
        } else if (op < 78) { /* set_state: x0 random, hostile, or inside the instance */
            gk_real x[4], tt = prop_uni(&r, -10.0, 10.0), w = random_rate(&r);
            int k;
            prop_op = "set_state";
            for (k = 0; k < 4; k++) x[k] = prop_uni(&r, -2.0, 2.0);
            if (hostile) {
                switch (prop_below(&r, 4)) {
                case 0:
                    x[prop_below(&r, 4)] = prop_hostile_real(&r);
                    break;
                case 1:
                    tt = prop_hostile_real(&r);
                    break;
                case 2:
                    w = prop_hostile_real(&r);
                    break;
                default:
                    break;
                }
                if (prop_below(&r, 5) == 0) {
                    PROP_STATUS(gk_cvg_set_state(a, tt, NULL, w), GK_E_NULL);
                    prop_count(t, GK_E_NULL);
                    same_cvg(a, &twin);
                    continue;
                }
            }
            if (!hostile && prop_below(&r, 3) == 0) {
                /* x0 = the instance's own y[0], y[1], yd[0], yd[1] (allowed) */
                const gk_real *in =
                    (const gk_real *)(const void *)((const unsigned char *)a + offsetof(gk_cvg, y));
                memcpy(x, in, sizeof x);
                prop_op = "set_state(x0 inside the instance)";
                sa = gk_cvg_set_state(a, tt, in, w);
            } else {
                sa = gk_cvg_set_state(a, tt, x, w);
            }
            if (!(prop_finite(tt) && prop_finite(w) && prop_finite(x[0]) && prop_finite(x[1]) &&
                  prop_finite(x[2]) && prop_finite(x[3])))
                PROP_STATUS(sa, GK_E_INVALID);
            if (sa >= 0) PROP_STATUS(gk_cvg_set_state(&twin, tt, x, w), sa);
        } else if (op < 82) {
            prop_op = "reset";
            sa = gk_cvg_reset(a);
            PROP_STATUS(sa, GK_OK);
            PROP_STATUS(gk_cvg_reset(&twin), GK_OK);
            PROP_STATUS(gk_cvg_set_state(a, 0, x0, 0), GK_OK);
            PROP_STATUS(gk_cvg_set_state(&twin, 0, x0, 0), GK_OK);
        } else if (op < 90) { /* init / re-init */
            gk_cvg_config c = random_config(&r);
            prop_op = "init";
            if (!hostile) {
                sa = gk_cvg_init(a, &c);
                PROP_STATUS(sa, GK_OK);
                PROP_STATUS(gk_cvg_init(&twin, &c), GK_OK);
                PROP_STATUS(gk_cvg_set_state(a, 0, x0, GK_R(0.5)), GK_OK);
                PROP_STATUS(gk_cvg_set_state(&twin, 0, x0, GK_R(0.5)), GK_OK);
            } else {
                uint32_t how = prop_below(&r, 4);
                if (how == 0) {
                    prop_op = "init(NULL cfg)";
                    sa = gk_cvg_init(a, NULL);
                    PROP_STATUS(sa, GK_E_NULL);
                } else if (how == 1) {
                    prop_op = "init(invalid cfg)";
                    if (prop_below(&r, 2))
                        c.K = prop_below(&r, 2) ? prop_hostile_real(&r) : prop_uni(&r, 1.01, 3.0);
                    else
                        c.omega = prop_below(&r, 2) ? prop_hostile_real(&r) : GK_R(-2.0);
                    sa = gk_cvg_init(a, &c);
                    if (!(c.K >= GK_R(-1.0) && c.K <= GK_R(1.0)) ||
                        !(c.omega >= GK_R(1e-15) && c.omega <= GK_R(1e15)))
                        PROP_STATUS(sa, GK_E_CONFIG);
                    if (sa == GK_OK) { /* a hostile value that is valid (e.g. K = 0) */
                        PROP_STATUS(gk_cvg_init(&twin, &c), GK_OK);
                        PROP_STATUS(gk_cvg_set_state(a, 0, x0, 0), GK_OK);
                        PROP_STATUS(gk_cvg_set_state(&twin, 0, x0, 0), GK_OK);
                    }
                } else {
                    /* the config inside the instance (or overlapping its end): GK_E_ALIAS,
                     * instance byte-identical */
                    gk_cvg saved = *a;
                    unsigned char snap[sizeof(cvg_box)];
                    size_t off =
                        how == 2 ? (size_t)prop_below(&r, (uint32_t)(sizeof(gk_cvg) - sizeof c + 1))
                                 : sizeof(gk_cvg) - 1 - prop_below(&r, sizeof c - 1);
                    unsigned char *at = (unsigned char *)&box + off;
                    prop_op = "init(cfg inside the instance)";
                    memcpy(at, &c, sizeof c);
                    memcpy(snap, &box, sizeof box);
                    sa = gk_cvg_init(a, (const gk_cvg_config *)(const void *)at);
                    PROP_STATUS(sa, GK_E_ALIAS);
                    PROP_CHECK(memcmp(snap, &box, sizeof box) == 0);
                    *a = saved;
                }
            }
        } else if (op < 95) { /* corrupted field: GK_E_NOT_INIT, nothing written, restored */
            gk_cvg saved = *a;
            uint32_t which = prop_below(&r, 3);
            gk_real x[4];
            prop_op = "corrupted instance";
            if (which == 0)
                a->magic ^= 1u << prop_below(&r, 32);
            else if (which == 1)
                a->par.o2h = prop_below(&r, 2) ? prop_hostile_real(&r) : GK_R(0.0);
            else
                a->par.kappa = prop_below(&r, 2) ? GK_R(-0.5) : GK_R(1.5);
            {
                gk_cvg corrupt = *a;
                switch (prop_below(&r, 5)) {
                case 0:
                    sa = gk_cvg_step(a, GK_R(0.1), GK_R(0.2));
                    break;
                case 1:
                    sa = gk_cvg_step_linear(a, GK_R(0.1), GK_R(0.2), GK_R(0.3));
                    break;
                case 2:
                    sa = gk_cvg_set_state(a, 0, x0, 0);
                    break;
                case 3:
                    sa = gk_cvg_phi(a, GK_R(0.1), 0, 0, x, NULL);
                    break;
                default:
                    sa = gk_cvg_eval(a, GK_R(0.0), x);
                    break;
                }
                PROP_STATUS(sa, GK_E_NOT_INIT);
                if (which == 0) PROP_STATUS(gk_cvg_reset(a), GK_E_NOT_INIT);
                same_cvg(a, &corrupt);
            }
            *a = saved;
        } else { /* wave parameters of arbitrary (also huge) states */
            gk_real x[4];
            gk_cvg_wave w1, w2;
            gk_real nu = prop_below(&r, 5) == 0 ? prop_hostile_real(&r) : prop_uni(&r, 0.1, 4.0);
            int k;
            double mag = prop_below(&r, 2) ? 1.0 : (double)GK_REAL_MAX * 0.25;
            prop_op = "wave_of";
            for (k = 0; k < 4; k++) x[k] = prop_uni(&r, -mag, mag);
            if (prop_below(&r, 4) == 0) x[prop_below(&r, 4)] = prop_hostile_real(&r);
            sa = gk_cvg_wave_of(x, nu, &w1);
            sb = gk_cvg_wave_of(x, nu, &w2);
            PROP_STATUS(sa, sb);
            PROP_CHECK(sa == GK_OK || sa == GK_E_INVALID || sa == GK_E_RANGE ||
                       sa == GK_E_OVERFLOW);
            if (sa == GK_OK) {
                PROP_CHECK(prop_finite(w1.E) && prop_finite(w1.Q) && prop_finite(w1.R) &&
                           prop_finite(w1.S) && prop_finite(w1.theta) && prop_finite(w1.amp) &&
                           prop_finite(w1.quad));
                PROP_CHECK(prop_same_real(w1.amp, w2.amp) && prop_same_real(w1.E, w2.E));
            }
        }
        prop_count(t, sa);
        same_cvg(a, &twin);
        invariants(a);
    }
}

static void test_cvg_twin_sequences(void)
{
    prop_tally t = {0, 0, 0, 0};
    char extra[64];
    long per = prop_calls / 4 > 0 ? prop_calls / 4 : 1;
    int k;
    for (k = 0; k < 4; k++) run_sequence(0xC0FFEE00u + (uint64_t)k, per, &t);
    snprintf(extra, sizeof extra, "in 4 sequences of %ld", per);
    prop_report("cvg", &t, extra);
}

int main(int argc, char **argv)
{
    prop_parse_count(argc, argv);
    UNITY_BEGIN();
    RUN_TEST(test_cvg_twin_sequences);
    return UNITY_END();
}
