/*
 * cvg.c - CVG ring propagator state: initial conditions, segment steps, read-outs.
 *
 * State: y, y' (rotating frame x = A(gamma) y) and gamma = (K/2) * integral of W, reduced mod
 * pi and kept as an unevaluated sum g_hi + g_lo. Initial conditions from x = A y at gamma = 0:
 *   y = x,  y' = x' - K W J x,  i.e. y1' = x1' + K W x2,  y2' = x2' - K W x1.
 * Read-out: x = A y,  x' = A (y' + K W J y).
 */
#include "cvg_int.h"

/* pi split for exact reduction (Cody-Waite): PI1 has few significant bits so k*PI1 is exact. */
#ifdef GK_REAL_FLOAT
#define CVG_PI1 GK_R(3.140625)
#define CVG_PI2 GK_R(9.67502593994140625e-4)
#define CVG_PI3 GK_R(1.509958e-07)
#else
#define CVG_PI1 GK_R(3.141592651605606)
#define CVG_PI2 GK_R(1.9841871583270443e-09)
#define CVG_PI3 GK_R(1.034036596358821e-18)
#endif

static gk_status check(const gk_cvg *s)
{
    if (s == NULL) return GK_E_NULL;
    if (s->magic != GK_MAGIC_CVG) return GK_E_NOT_INIT;
    return GK_OK;
}

/* For processing: also re-checks (cheaply) the derived constants the transition code divides
 * by (omega^2) or takes square roots of (kappa); a corrupted instance is GK_E_NOT_INIT, never a
 * fault. */
static gk_status check_proc(const gk_cvg *s)
{
    gk_status st = check(s);
    if (st != GK_OK) return st;
    if (!(s->par.o2h >= GK_R(1e-30) && s->par.o2h <= GK_R(1e30) && s->par.kappa >= GK_R(0.0) &&
          s->par.kappa <= GK_R(1.0)))
        return GK_E_NOT_INIT;
    return GK_OK;
}

/* p[0, n) overlaps *s (one out-of-line copy of the test: flash) */
CVG_NOINLINE static int cvg_ovl(const gk_cvg *s, const void *p, size_t n)
{
    return cvg_overlaps(s, sizeof(gk_cvg), p, n);
}
#define CVG_OVL(s, p, n) cvg_ovl((s), (p), (n))

/* The checks of a call with one output p of n bytes, in the contract's order: the instance
 * (check, or check_proc when proc), p not NULL, p outside *s */
static gk_status check_out(const gk_cvg *s, int proc, const void *p, size_t n)
{
    gk_status st = proc ? check_proc(s) : check(s);
    if (st != GK_OK) return st;
    if (p == NULL) return GK_E_NULL;
    return CVG_OVL(s, p, n) ? GK_E_ALIAS : GK_OK;
}

/* (hi, lo) += d with renormalisation (hi = fl(hi + lo)). */
static void comp_add(gk_real *hi, gk_real *lo, gk_real d)
{
    gk_real s = *hi + d;
    gk_real bp = s - *hi;
    gk_real err = (*hi - (s - bp)) + (d - bp);
    gk_real l = *lo + err;
    *hi = s + l;
    *lo = l - (*hi - s);
}

/* (hi, lo) += d, then reduce mod pi so that |hi| <= GK_PI/2 (the rounded pi/2). */
static void gamma_add(gk_real *hi, gk_real *lo, gk_real d)
{
    int i;
    /* beyond k*PI1 exact (|k| < 2^15) and a small lo: reduce the increment first by fmod
     * (exact w.r.t. the rounded pi; the increment's own rounding is larger at that size) */
    if (GK_FABS(d) > GK_R(65536.0)) d = GK_FMOD(d, GK_PI);
    comp_add(hi, lo, d);
    /* k from the rounded quotient can be one off near the boundary (its rounding error grows
     * with |hi|): repeat on the small remainder, which needs k = +-1 at most. Two passes
     * suffice (|hi| <= 65536 + 2 pi after the add); the third is a margin. */
    for (i = 0; i < 3 && !(GK_FABS(*hi) <= GK_R(0.5) * GK_PI); i++) {
        gk_real k = GK_FLOOR(*hi / GK_PI + GK_R(0.5));
        gk_real r, l;
        if (k == GK_R(0.0)) k = *hi > GK_R(0.0) ? GK_R(1.0) : GK_R(-1.0);
        r = *hi - k * CVG_PI1; /* exact: k*PI1 exact and r small against hi */
        l = (*lo - k * CVG_PI2) - k * CVG_PI3;
        *hi = r;
        *lo = GK_R(0.0);
        comp_add(hi, lo, l);
    }
}

/* The state right after init: x = 0 at t = 0, rate 0, gamma 0, no segment. */
static void clear_state(gk_cvg *s)
{
    int i;
    s->t_hi = GK_R(0.0);
    s->t_lo = GK_R(0.0);
    for (i = 0; i < 2; i++) {
        s->y[i] = GK_R(0.0);
        s->yd[i] = GK_R(0.0);
        s->s_y[i] = GK_R(0.0);
        s->s_yd[i] = GK_R(0.0);
    }
    s->g_hi = GK_R(0.0);
    s->g_lo = GK_R(0.0);
    s->w = GK_R(0.0);
    s->s_ghi = GK_R(0.0);
    s->s_glo = GK_R(0.0);
    s->s_w0 = GK_R(0.0);
    s->s_w1 = GK_R(0.0);
    s->s_h = GK_R(0.0);
    s->has_seg = 0;
    s->info.method = GK_CVG_M_NONE;
    s->info.substeps = 0u;
}

gk_status gk_cvg_config_default(gk_cvg_config *cfg)
{
    if (cfg == NULL) return GK_E_NULL;
    cfg->K = GK_CVG_K_DEFAULT;
    cfg->omega = GK_CVG_OMEGA_DEFAULT;
    return GK_OK;
}

gk_status gk_cvg_init(gk_cvg *s, const gk_cvg_config *cfg)
{
    cvg_par p;
    gk_status st;
    if (s == NULL || cfg == NULL) return GK_E_NULL;
    if (CVG_OVL(s, cfg, sizeof(*cfg))) return GK_E_ALIAS;
    st = gki_cvg_par_make(&p, cfg->K, cfg->omega);
    if (st != GK_OK) return st;
    /* every check passed: first write to *s */
    s->par = p;
    clear_state(s);
    s->magic = GK_MAGIC_CVG;
    return GK_OK;
}

/* 1 when all four entries are finite */
static int fin4(const gk_real v[4])
{
    /* x - x is 0 for a finite x, NaN for Inf and NaN (no branch per entry) */
    gk_real a = v[0], b = v[1], c = v[2], d = v[3];
    return ((a - a) + (b - b)) + ((c - c) + (d - d)) == GK_R(0.0);
}

gk_status gk_cvg_set_state(gk_cvg *s, gk_real t0, const gk_real x0[4], gk_real w0)
{
    gk_real x1, x2, v1, v2, yd0, yd1, K;
    gk_status st = check_proc(s);
    if (st != GK_OK) return st;
    if (x0 == NULL) return GK_E_NULL;
    /* read x0 completely before *s is written (x0 may lie inside *s) */
    x1 = x0[0];
    x2 = x0[1];
    v1 = x0[2];
    v2 = x0[3];
    if (!CVG_FINITE(t0) || !CVG_FINITE(w0) || !fin4(x0)) return GK_E_INVALID;
    K = s->par.K;
    yd0 = v1 + K * w0 * x2;
    yd1 = v2 - K * w0 * x1;
    if (!CVG_FINITE(yd0) || !CVG_FINITE(yd1)) return GK_E_OVERFLOW;
    clear_state(s);
    s->t_hi = t0;
    s->y[0] = x1;
    s->y[1] = x2;
    s->yd[0] = yd0;
    s->yd[1] = yd1;
    s->w = w0;
    s->s_y[0] = x1;
    s->s_y[1] = x2;
    s->s_yd[0] = yd0;
    s->s_yd[1] = yd1;
    s->s_w0 = w0;
    s->s_w1 = w0;
    return GK_OK;
}

gk_status gk_cvg_reset(gk_cvg *s)
{
    gk_status st = check(s);
    if (st != GK_OK) return st;
    clear_state(s);
    return GK_OK;
}

/* o = {y1, y2, y1', y2'} = Phi applied to (y1, y1') and (y2, y2'); o may be phi (read first);
 * one copy for the step and gk_cvg_eval (flash) */
CVG_NOINLINE static void phi_apply(const gk_real phi[4], const gk_real y[2], const gk_real yd[2],
                                   gk_real o[4])
{
    gk_real p0 = phi[0], p1 = phi[1], p2 = phi[2], p3 = phi[3];
    gk_real y0 = y[0], y1 = y[1], d0 = yd[0], d1 = yd[1];
    o[0] = p0 * y0 + p1 * d0;
    o[1] = p0 * y1 + p1 * d1;
    o[2] = p2 * y0 + p3 * d0;
    o[3] = p2 * y1 + p3 * d1;
}

/* Second half of a step: apply phi, check and commit. Not inlined into do_step: its
 * floating-point work would otherwise put callee-saved FP registers into do_step's frame, which
 * lies under the whole transition-matrix call tree (worst-case stack). */
CVG_NOINLINE static gk_status commit_step(gk_cvg *s, const cvg_seg *sg, const gk_real phi[4],
                                          const gk_cvg_info *info)
{
    gk_real n[4], dg, h = sg->h, w0 = sg->w0, w1 = sg->w1;
    phi_apply(phi, s->y, s->yd, n);
    if (!fin4(n)) return GK_E_OVERFLOW;
    dg = GK_R(0.25) * s->par.K * h * (w0 + w1);
    if (!CVG_FIN(dg) || !CVG_FIN(s->t_hi + h)) return GK_E_OVERFLOW; /* rotation or time */
    /* commit */
    s->s_y[0] = s->y[0];
    s->s_y[1] = s->y[1];
    s->s_yd[0] = s->yd[0];
    s->s_yd[1] = s->yd[1];
    s->y[0] = n[0];
    s->y[1] = n[1];
    s->yd[0] = n[2];
    s->yd[1] = n[3];
    s->s_ghi = s->g_hi;
    s->s_glo = s->g_lo;
    s->s_w0 = w0;
    s->s_w1 = w1;
    s->s_h = h;
    s->has_seg = 1;
    gamma_add(&s->g_hi, &s->g_lo, dg);
    comp_add(&s->t_hi, &s->t_lo, h);
    s->w = w1;
    s->info = *info;
    return GK_OK;
}

/* The segment arguments of a step or of gk_cvg_phi: finite (x - x is 0 for a finite x, NaN
 * for Inf and NaN), h > 0 */
CVG_ALWAYS_INLINE gk_status seg_check(gk_real h, gk_real w0, gk_real w1)
{
    if (!(((h - h) + (w0 - w0)) + (w1 - w1) == GK_R(0.0))) return GK_E_INVALID;
    return h > GK_R(0.0) ? GK_OK : GK_E_RANGE;
}

static gk_status do_step(gk_cvg *s, gk_real h, gk_real w0, gk_real w1)
{
    gk_real phi[4];
    gk_cvg_info info;
    cvg_seg sg;
    gk_status st = check_proc(s);
    if (st != GK_OK) return st;
    st = seg_check(h, w0, w1);
    if (st != GK_OK) return st;
    sg.h = h;
    sg.w0 = w0;
    sg.w1 = w1;
    st = w0 == w1 ? gki_cvg_phi_const(&s->par, h, w0, phi, &info)
                  : gki_cvg_phi_par(&s->par, &sg, phi, &info);
    if (st != GK_OK) return st;
    return commit_step(s, &sg, phi, &info);
}

gk_status gk_cvg_step(gk_cvg *s, gk_real h, gk_real w) { return do_step(s, h, w, w); }

gk_status gk_cvg_step_linear(gk_cvg *s, gk_real h, gk_real w0, gk_real w1)
{
    return do_step(s, h, w0, w1);
}

/* x = A(g) y, x' = A(g) (y' + K w J y) */
static void readout(gk_real K, gk_real ghi, gk_real glo, const gk_real y[2], const gk_real yd[2],
                    gk_real w, gk_real x[4])
{
    gk_real y0 = y[0], y1 = y[1], yd0 = yd[0], yd1 = yd[1];
    gk_real c, sn;
    gk_real d = GK_R(2.0) * glo;
    gk_real v1, v2, cc, ss;
    gki_cvg_sincos(GK_R(2.0) * ghi, &sn, &c); /* |2 ghi| <= pi */
    cc = c - d * sn;
    ss = sn + d * c; /* first-order correction for the low part */
    v1 = yd0 - K * w * y1;
    v2 = yd1 + K * w * y0;
    x[0] = cc * y0 - ss * y1;
    x[1] = ss * y0 + cc * y1;
    x[2] = cc * v1 - ss * v2;
    x[3] = ss * v1 + cc * v2;
}

gk_status gk_cvg_get(const gk_cvg *s, gk_real x[4])
{
    gk_status st = check(s);
    if (st != GK_OK) return st;
    if (!CVG_FINITE(s->w)) return GK_E_NOT_INIT; /* a corrupted state, not the caller's input */
    return gk_cvg_get_after(s, s->w, x);
}

gk_status gk_cvg_get_after(const gk_cvg *s, gk_real w_next, gk_real x[4])
{
    gk_status st = check_out(s, 0, x, 4u * sizeof(gk_real));
    if (st != GK_OK) return st;
    if (!CVG_FINITE(w_next)) return GK_E_INVALID;
    readout(s->par.K, s->g_hi, s->g_lo, s->y, s->yd, w_next, x);
    /* y, y' are finite; the velocity y' + K W J y can still overflow */
    return fin4(x) ? GK_OK : GK_E_OVERFLOW;
}

/* Second half of gk_cvg_eval: x holds Phi(0 -> tau); (y, y') at tau and the read-out. Not
 * inlined: its floating-point registers stay out of the frame that lies under the transition
 * matrix's call tree (worst-case stack). */
CVG_NOINLINE static gk_status eval_finish(const gk_cvg *s, gk_real tau, gk_real wt, gk_real x[4])
{
    gk_real ghi, glo;
    phi_apply(x, s->s_y, s->s_yd, x);
    ghi = s->s_ghi;
    glo = s->s_glo;
    gamma_add(&ghi, &glo, GK_R(0.25) * s->par.K * tau * (s->s_w0 + wt));
    readout(s->par.K, ghi, glo, x, x + 2, wt, x); /* readout loads y, y' before writing x */
    return fin4(x) ? GK_OK : GK_E_OVERFLOW;
}

gk_status gk_cvg_eval(const gk_cvg *s, gk_real tau, gk_real x[4])
{
    cvg_seg sg;
    gk_cvg_info info;
    gk_status st = check_out(s, 1, x, 4u * sizeof(gk_real));
    if (st != GK_OK) return st;
    if (!CVG_FINITE(tau)) return GK_E_INVALID;
    if (!s->has_seg) return GK_E_NOT_INIT;
    if (!(tau >= GK_R(0.0)) || !(tau <= s->s_h)) return GK_E_RANGE;
    if (tau == s->s_h) return gk_cvg_get(s, x);
    /* the output x[] holds Phi, then (y, y'): no local arrays; tau and the rate at tau are read
     * back from the segment after the call (worst-case stack) */
    sg.h = tau;
    sg.w0 = s->s_w0;
    sg.w1 = s->s_w0 + (s->s_w1 - s->s_w0) * (tau / s->s_h);
    if (tau == GK_R(0.0)) {
        x[0] = GK_R(1.0);
        x[1] = GK_R(0.0);
        x[2] = GK_R(0.0);
        x[3] = GK_R(1.0);
    } else {
        sg.c = GK_R(0.0); /* set by gki_cvg_phi_par */
        sg.nd = 0u;
        st = gki_cvg_phi_par(&s->par, &sg, x, &info);
        if (st != GK_OK) return st;
    }
    return eval_finish(s, sg.h, sg.w1, x);
}

gk_status gk_cvg_get_rotating(const gk_cvg *s, gk_real yy[4], gk_real *gamma)
{
    gk_status st = check(s);
    if (st != GK_OK) return st;
    if (yy == NULL || gamma == NULL) return GK_E_NULL;
    if (CVG_OVL(s, yy, 4u * sizeof(gk_real)) || CVG_OVL(s, gamma, sizeof(gk_real)))
        return GK_E_ALIAS;
    yy[0] = s->y[0];
    yy[1] = s->y[1];
    yy[2] = s->yd[0];
    yy[3] = s->yd[1];
    *gamma = s->g_hi + s->g_lo;
    return GK_OK;
}

gk_status gk_cvg_time(const gk_cvg *s, gk_real *t)
{
    gk_status st = check_out(s, 0, t, sizeof(gk_real));
    if (st != GK_OK) return st;
    *t = s->t_hi + s->t_lo;
    return GK_OK;
}

gk_status gk_cvg_wave_of(const gk_real x[4], gk_real nu, gk_cvg_wave *out)
{
    gk_real v[4], o[4], m = GK_R(0.0), rs, amp; /* v = {x1, x2, v1/nu, v2/nu}, o = {E, Q, R, S} */
    int i, e;
    if (x == NULL || out == NULL) return GK_E_NULL;
    if (!fin4(x) || !CVG_FINITE(nu)) return GK_E_INVALID;
    if (!(nu > GK_R(0.0))) return GK_E_RANGE;
    for (i = 0; i < 4; i++) {
        v[i] = i < 2 ? x[i] : x[i] / nu;
        /* v/nu itself overflowing: E >= (v/nu)^2 overflows as well */
        if (!CVG_FIN(v[i])) return GK_E_OVERFLOW;
        if (GK_FABS(v[i]) > m) m = GK_FABS(v[i]);
    }
    /* scale by 2^-e (exact) so that the largest component is in [0.5, 1): the quadratic
     * sums below then neither overflow nor underflow; scale back at the end (m = 0: e = 0,
     * all parameters 0) */
    (void)GK_FREXP(m, &e);
    for (i = 0; i < 4; i++) v[i] = GK_LDEXP(v[i], -e);
    o[0] = v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]; /* in [0.25, 4) */
    o[1] = GK_R(2.0) * (v[0] * v[3] - v[1] * v[2]);
    o[2] = v[0] * v[0] - v[1] * v[1] + v[2] * v[2] - v[3] * v[3];
    o[3] = GK_R(2.0) * (v[0] * v[1] + v[2] * v[3]);
    rs = GK_HYPOT(o[2], o[3]);
    amp = GK_SQRT(GK_R(0.5) * (o[0] + rs)); /* >= sqrt(E/2) > 0.35, or 0 when m = 0 */
    /* |R|, |S|, |Q| <= E: only E decides whether the true result overflows */
    rs = GK_LDEXP(o[0], 2 * e);
    if (!CVG_FIN(rs)) return GK_E_OVERFLOW;
    out->E = rs;
    out->Q = GK_LDEXP(o[1], 2 * e);
    out->R = GK_LDEXP(o[2], 2 * e);
    out->S = GK_LDEXP(o[3], 2 * e);
    out->theta = GK_R(0.25) * GK_ATAN2(o[3], o[2]);
    out->amp = GK_LDEXP(amp, e);
    out->quad = amp > GK_R(0.0) ? GK_LDEXP(o[1] / (GK_R(2.0) * amp), e) : GK_R(0.0);
    return GK_OK;
}

gk_status gk_cvg_wave_params(const gk_cvg *s, gk_cvg_wave_frame frame, gk_real nu, gk_cvg_wave *out)
{
    gk_real x[4];
    gk_status st = check_out(s, 0, out, sizeof(*out));
    if (st != GK_OK) return st;
    if (frame != GK_CVG_WAVE_PICKOFF && frame != GK_CVG_WAVE_COMOVING) return GK_E_RANGE;
    if (!CVG_FINITE(nu)) return GK_E_INVALID;
    if (nu < GK_R(0.0)) return GK_E_RANGE;
    if (nu == GK_R(0.0)) {
        gk_real a = s->par.skappa * s->w;
        gk_real q = (s->par.omega - a) * (s->par.omega + a);
        nu = q > GK_R(0.0) ? GK_SQRT(q) : s->par.omega;
        if (!(nu > GK_R(0.0))) return GK_E_NOT_INIT; /* corrupted omega */
    }
    /* comoving: v = A y' = x' - K W J x, i.e. readout with W = 0 for the velocity */
    readout(s->par.K, s->g_hi, s->g_lo, s->y, s->yd,
            frame == GK_CVG_WAVE_COMOVING ? GK_R(0.0) : s->w, x);
    if (!fin4(x)) return GK_E_OVERFLOW;
    return gk_cvg_wave_of(x, nu, out);
}

gk_status gk_cvg_phi(const gk_cvg *s, gk_real h, gk_real w0, gk_real w1, gk_real phi[4],
                     gk_cvg_info *info)
{
    gk_status st = check_out(s, 1, phi, 4u * sizeof(gk_real));
    if (st != GK_OK) return st;
    if (info != NULL && CVG_OVL(s, info, sizeof(*info))) return GK_E_ALIAS;
    st = seg_check(h, w0, w1);
    if (st != GK_OK) return st;
    {
        cvg_seg sg;
        gk_cvg_info dummy;
        sg.h = h;
        sg.w0 = w0;
        sg.w1 = w1;
        sg.c = GK_R(0.0); /* set by gki_cvg_phi_par */
        sg.nd = 0u;
        return gki_cvg_phi_par(&s->par, &sg, phi, info != NULL ? info : &dummy);
    }
}

gk_status gk_cvg_last_info(const gk_cvg *s, gk_cvg_info *info)
{
    gk_status st = check_out(s, 0, info, sizeof(*info));
    if (st != GK_OK) return st;
    *info = s->info;
    return GK_OK;
}
