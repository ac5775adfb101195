/* tfg_calls.h - call shapes shared by the TFG C tests: the block calls with the outputs passed
 * separately, the single-sample call, and the capacitance calls on a configuration. */
#ifndef GYROKIT_HOST_TESTS_TFG_CALLS_H
#define GYROKIT_HOST_TESTS_TFG_CALLS_H

#include <stddef.h>

#include "gyrokit/tfg.h"

/* The block calls with the outputs passed separately (as most tests need them).
 * GK_W_NOT_SETTLED is reported as GK_OK: these tests are about the steady state, settling
 * has its own tests (test_settling_*). no == NULL passes a NULL descriptor. */
static inline gk_status settled_ok(gk_status st) { return st == GK_W_NOT_SETTLED ? GK_OK : st; }

static inline gk_status proc8(gk_tfg_demod *d, const gk_real *x, size_t n, gk_real *r, gk_real *q,
                              size_t cap, size_t *no, size_t *nu)
{
    gk_tfg_demod_out o;
    gk_status st;
    if (!no) return gk_tfg_demod_process(d, x, n, NULL);
    o.rate = r;
    o.quad = q;
    o.cap = cap;
    st = gk_tfg_demod_process(d, x, n, &o);
    *no = o.n_out;
    if (nu) *nu = o.n_used;
    return settled_ok(st);
}

static inline gk_status proc10(gk_tfg_demod *d, const gk_real *x, const gk_real *ri,
                               const gk_real *rq, size_t n, gk_real *r, gk_real *q, size_t cap,
                               size_t *no, size_t *nu)
{
    gk_tfg_demod_out o;
    gk_status st;
    if (!no) return gk_tfg_demod_process_ext(d, x, ri, rq, n, NULL);
    o.rate = r;
    o.quad = q;
    o.cap = cap;
    st = gk_tfg_demod_process_ext(d, x, ri, rq, n, &o);
    *no = o.n_out;
    if (nu) *nu = o.n_used;
    return settled_ok(st);
}

static inline gk_status samp(gk_tfg_demod *d, gk_real x, gk_real *r, gk_real *q, int *ready)
{
    return settled_ok(gk_tfg_demod_sample(d, x, r, q, ready));
}

/* The capacitance calls on a configuration (an instance initialised for each call). */
static inline gk_status cap_init_status(const gk_tfg_cap_config *cfg)
{
    gk_tfg_cap c;
    return gk_tfg_cap_init(&c, cfg);
}

static inline gk_status capx_invert(const gk_tfg_cap_config *cfg, gk_real dc, gk_real *v)
{
    gk_tfg_cap c;
    gk_status st = gk_tfg_cap_init(&c, cfg);
    return st != GK_OK ? st : gk_tfg_cap_invert(&c, dc, v);
}

static inline gk_status capx_forward(const gk_tfg_cap_config *cfg, gk_real v, gk_real *dc)
{
    gk_tfg_cap c;
    gk_status st = gk_tfg_cap_init(&c, cfg);
    return st != GK_OK ? st : gk_tfg_cap_forward(&c, v, dc);
}

static inline gk_status capx_gain(const gk_tfg_cap_config *cfg, gk_real *g)
{
    gk_tfg_cap c;
    gk_status st = gk_tfg_cap_init(&c, cfg);
    return st != GK_OK ? st : gk_tfg_cap_gain(&c, g);
}

static inline gk_status capx_linearize(const gk_tfg_cap_config *cfg, gk_real a, gk_real b,
                                       gk_real *o)
{
    gk_tfg_cap c;
    gk_status st = gk_tfg_cap_init(&c, cfg);
    return st != GK_OK ? st : gk_tfg_cap_linearize(&c, a, b, o);
}

#endif /* GYROKIT_HOST_TESTS_TFG_CALLS_H */
