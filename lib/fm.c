/*
 * fm.c - FM gyroscope: forward model of the two natural frequencies of the
 * gyroscopic 2-DOF reduced-order model and closed-form rate estimator.
 *
 * All internal arithmetic is done on frequencies divided by a power of two
 * close to max(omega1, omega2) ("scaled" units, exact scaling), so that the
 * fourth powers of frequencies that appear in the inversion stay far from
 * overflow and underflow in the float build.
 *
 * Forward (eq. 43 rewritten, see tools/docs/fm.md):
 *   k1 = w1^2 + c2 x, k2 = w2^2 + c4 x, x = W^2, g = c1 c3
 *   S  = k1 + k2 + g x
 *   D  = S^2 - 4 k1 k2 = (k1 - k2)^2 + g x (2 (k1 + k2) + g x)   (no cancellation)
 *   k1 - k2 = (w1 - w2)(w1 + w2) + (c2 - c4) x                    (no cancellation)
 *   wn2^2 = (S + sqrt D)/2,  wn1^2 = 2 k1 k2 / (S + sqrt D)      (Vieta)
 *   split = wn2 - wn1 = sqrt(D) / (wn1 + wn2)
 *
 * Inverse: split^2 = S - 2 sqrt(k1 k2); squaring gives a quadratic in x
 *   qa x^2 + (qb0 - 2 sigma s^2) x + (|dw| - s)(|dw| + s)(sw - s)(sw + s) = 0
 * solved with the cancellation-free pair of root formulas.
 */
#include <stddef.h>

#include "gyrokit/fm.h"
#include "gk_internal.h"

/* Rounding allowance (in units of the real type's epsilon) for the
 * consistency tests; the forward model and the inversion each carry a few
 * ulps, the measured frequencies one more. */
#define FM_ROUND_ULPS GK_R(32.0)
/* sqrt(FM_ROUND_ULPS * epsilon) of the real type */
#ifdef GK_REAL_FLOAT
#define FM_SQRT_ROUND GK_R(1.953e-3)
#else
#define FM_SQRT_ROUND GK_R(8.43e-8)
#endif

static gk_real fm_nan(void) { return (gk_real)NAN; }

static gk_real fm_fabs(gk_real x) { return GK_FABS(x); }

/* 1 when a and b are both finite, by one test: a * 0 is +-0 for a finite a and NaN otherwise,
 * and +-0 + b is b exactly */
static GK_NOINLINE int fm_finite2(gk_real a, gk_real b) { return gk_finite(a * GK_R(0.0) + b); }

/* 1 when the n reals at the byte offsets off[0..n) of the object at base are finite */
static GK_NOINLINE int fm_all_finite(const void *base, const unsigned char *off, unsigned n)
{
    unsigned i;

    for (i = 0; i < n; ++i) {
        if (!gk_finite(*(const gk_real *)(const void *)((const unsigned char *)base + off[i]))) {
            return 0;
        }
    }
    return 1;
}

/* 1 when the byte ranges [a, a + na) and [b, b + nb) overlap */
static int fm_overlap(const void *a, size_t na, const void *b, size_t nb)
{
    uintptr_t pa = (uintptr_t)a, pb = (uintptr_t)b;

    return pa < pb + nb && pb < pa + na;
}

gk_status gk_fm_config_default(gk_fm_config *cfg)
{
    if (cfg == NULL) {
        return GK_E_NULL;
    }
    cfg->omega1 = GK_R(0.0);
    cfg->omega2 = GK_R(0.0);
    cfg->c1 = GK_R(0.0);
    cfg->c2 = GK_R(0.0);
    cfg->c3 = GK_R(0.0);
    cfg->c4 = GK_R(0.0);
    cfg->c21 = GK_R(0.0);
    cfg->c31 = GK_R(0.0);
    cfg->c22 = GK_R(0.0);
    cfg->c32 = GK_R(0.0);
    cfg->dead_zone_ratio = GK_FM_DEFAULT_DEAD_ZONE_RATIO;
    cfg->freq_tol = GK_R(0.0);
    return GK_OK;
}

gk_status gk_fm_init(gk_fm *fm, const gk_fm_config *cfg)
{
    gk_fm t;
    int e = 0;
    gk_real wmax, eta, dc, w1sq, w2sq, xc1, xc2;

    if (fm == NULL || cfg == NULL) {
        return GK_E_NULL;
    }
    if (fm_overlap(fm, sizeof *fm, cfg, sizeof *cfg)) {
        return GK_E_ALIAS; /* the configuration lives inside the instance */
    }
    {
        static const unsigned char off[12] = {offsetof(gk_fm_config, omega1),
                                              offsetof(gk_fm_config, omega2),
                                              offsetof(gk_fm_config, c1),
                                              offsetof(gk_fm_config, c2),
                                              offsetof(gk_fm_config, c3),
                                              offsetof(gk_fm_config, c4),
                                              offsetof(gk_fm_config, c21),
                                              offsetof(gk_fm_config, c31),
                                              offsetof(gk_fm_config, c22),
                                              offsetof(gk_fm_config, c32),
                                              offsetof(gk_fm_config, dead_zone_ratio),
                                              offsetof(gk_fm_config, freq_tol)};
        if (!fm_all_finite(cfg, off, 12u)) {
            return GK_E_CONFIG;
        }
    }
    if (!(cfg->omega1 > GK_R(0.0)) || !(cfg->omega2 > GK_R(0.0)) || !(cfg->c1 > GK_R(0.0)) ||
        !(cfg->c3 > GK_R(0.0)) || cfg->freq_tol < GK_R(0.0)) {
        return GK_E_CONFIG;
    }
    if (!(GK_FABS(cfg->c2) <= GK_FM_COEF_MAX) || !(GK_FABS(cfg->c4) <= GK_FM_COEF_MAX) ||
        !(cfg->c1 * cfg->c3 >= GK_FM_G_MIN) || !(cfg->c1 * cfg->c3 <= GK_FM_G_MAX) ||
        cfg->omega1 > GK_FM_RATIO_MAX * cfg->omega2 ||
        cfg->omega2 > GK_FM_RATIO_MAX * cfg->omega1) {
        return GK_E_CONFIG; /* outside the valid model range (fm.h) */
    }
    eta = cfg->dead_zone_ratio;
    if (eta == GK_R(0.0)) {
        eta = GK_FM_DEFAULT_DEAD_ZONE_RATIO; /* 0 selects the default */
    }
    if (!(eta > GK_R(0.0)) || !(eta < GK_R(1.0))) {
        return GK_E_CONFIG;
    }

    wmax = cfg->omega1 > cfg->omega2 ? cfg->omega1 : cfg->omega2;
    (void)GK_FREXP(wmax, &e); /* wmax = m * 2^e, m in [0.5, 1) */
    t.scale = GK_LDEXP(GK_R(1.0), e);
    t.inv_scale = GK_LDEXP(GK_R(1.0), -e);
    if (!fm_finite2(t.scale, t.inv_scale) || !(t.inv_scale > GK_R(0.0))) {
        return GK_E_CONFIG;
    }
    /* scaled rest frequencies in [0.5/GK_FM_RATIO_MAX, 1): no underflow */
    t.w1 = cfg->omega1 * t.inv_scale;
    t.w2 = cfg->omega2 * t.inv_scale;
    t.dw = t.w1 - t.w2;
    t.sw = t.w1 + t.w2;
    w1sq = t.w1 * t.w1;
    w2sq = t.w2 * t.w2;
    t.sum0 = w1sq + w2sq;
    t.c2 = cfg->c2;
    t.c4 = cfg->c4;
    t.g = cfg->c1 * cfg->c3; /* in [GK_FM_G_MIN, GK_FM_G_MAX]: sqrt(g) >> eps, resolvable split */
    t.sqrt_g = GK_SQRT(t.g);
    t.sigma = t.c2 + t.c4 + t.g;
    dc = t.c2 - t.c4;
    /* finite inside the valid model range (|c2|, |c4|, g bounded, w <= 1) */
    t.qa = dc * dc + t.g * (GK_R(2.0) * (t.c2 + t.c4) + t.g);
    t.qb0 = GK_R(2.0) * (t.dw * t.sw * dc + t.g * t.sum0);

    /* critical rate^2: the smallest x with k1 = 0 or k2 = 0, where wn1 = 0 and the split is
     * wn2 = sqrt(S) = sqrt(sum0 + sigma x); -1 when neither k reaches 0 */
    xc1 = (t.c2 < GK_R(0.0)) ? w1sq / (-t.c2) : GK_R(-1.0); /* > 0 when c2 < 0 */
    if (t.c4 < GK_R(0.0)) {
        xc2 = w2sq / (-t.c4);
        if (xc1 < GK_R(0.0) || xc2 < xc1) {
            xc1 = xc2;
        }
    }
    t.x_crit = xc1;
    t.s_crit = (t.x_crit >= GK_R(0.0)) ? GK_SQRT(t.sum0 + t.sigma * t.x_crit) : GK_R(-1.0);
    t.c1 = cfg->c1;
    t.c3 = cfg->c3;
    t.c21s = cfg->c21 * t.inv_scale * t.inv_scale;
    t.c31s = cfg->c31 * t.inv_scale * t.inv_scale;
    t.c22s = cfg->c22 * t.inv_scale * t.inv_scale;
    t.c32s = cfg->c32 * t.inv_scale * t.inv_scale;
    t.eta_sg = eta * t.sqrt_g;
    t.w1sq = w1sq;
    t.w2sq = w2sq;
    t.inv_qa = (t.qa != GK_R(0.0)) ? GK_R(1.0) / t.qa : GK_R(0.0);
    t.tol = cfg->freq_tol * t.inv_scale;
    {
        /* these can overflow: a subnormal c2 or c4, a large c21..c32 or freq_tol, a tiny qa */
        static const unsigned char off[8] = {offsetof(gk_fm, x_crit), offsetof(gk_fm, s_crit),
                                             offsetof(gk_fm, c21s),   offsetof(gk_fm, c31s),
                                             offsetof(gk_fm, c22s),   offsetof(gk_fm, c32s),
                                             offsetof(gk_fm, tol),    offsetof(gk_fm, inv_qa)};
        if (!fm_all_finite(&t, off, 8u)) {
            return GK_E_CONFIG;
        }
    }
    t.spare = 0u;
    t.magic = GK_MAGIC_FM;
    *fm = t;
    return GK_OK;
}

/* Instance check before every processing call: the magic, and cheaply the
 * invariants init proved that every result depends on (the exact power-of-two
 * scale pair, the scaled rest frequencies in (0, 1], the coupling c1 c3 inside
 * the valid model range, a non-negative tolerance): a corrupted field there
 * gives GK_E_NOT_INIT instead of a result in wrong units. Eight comparisons:
 * the hot paths' instruction budgets allow no more. */
static gk_status fm_check(const gk_fm *fm)
{
    if (fm == NULL) {
        return GK_E_NULL;
    }
    if (fm->magic != GK_MAGIC_FM || !(fm->scale * fm->inv_scale == GK_R(1.0)) ||
        !(fm->w1 > GK_R(0.0) && fm->w1 <= GK_R(1.0)) ||
        !(fm->w2 > GK_R(0.0) && fm->w2 <= GK_R(1.0)) ||
        !(fm->g >= GK_FM_G_MIN * GK_R(0.5) && fm->g <= GK_FM_G_MAX * GK_R(2.0)) ||
        !(fm->tol >= GK_R(0.0))) {
        return GK_E_NOT_INIT; /* never initialised, or fields no longer pass init's checks */
    }
    return GK_OK;
}

gk_status gk_fm_reset(gk_fm *fm)
{
    /* the estimator keeps no run-time state: reset only re-checks the instance */
    return fm_check(fm);
}

/* Forward model at scaled rate^2 x >= 0. Writes the scaled frequencies and
 * the split, plus sqrt(k1), sqrt(k2) on request (for the sensitivity). */
static gk_status fm_eval(const gk_fm *fm, gk_real x, gk_real *lo, gk_real *hi, gk_real *split)
{
    gk_real k1, k2, gx, dk, d, s, rd, hi2, lo2, p2, l, h;

    if (fm->x_crit >= GK_R(0.0) && x >= fm->x_crit) {
        return GK_E_CRITICAL;
    }
    k1 = fm->w1sq + fm->c2 * x;
    k2 = fm->w2sq + fm->c4 * x;
    if (!(k1 > GK_R(0.0)) || !(k2 > GK_R(0.0))) {
        return GK_E_CRITICAL; /* rounding at the critical point */
    }
    gx = fm->g * x;
    dk = fm->dw * fm->sw + (fm->c2 - fm->c4) * x;
    d = dk * dk + gx * (GK_R(2.0) * (k1 + k2) + gx);
    s = k1 + k2 + gx;
    p2 = (GK_R(2.0) * k1) * k2; /* (few values live across the square roots: stack) */
    rd = GK_SQRT(d);
    hi2 = GK_R(0.5) * (s + rd);
    lo2 = p2 / (s + rd);
    l = GK_SQRT(lo2);
    h = GK_SQRT(hi2);
    if (l > h) {
        l = h; /* lo2 <= hi2 exactly; equal modes can round the other way */
    }
    /* 0 <= l <= h <= sqrt(GK_REAL_MAX) or NaN: h + l overflows only from an infinite h */
    if (!fm_finite2(h + l, rd) || !(h > GK_R(0.0))) {
        return GK_E_OVERFLOW;
    }
    *lo = l;
    *hi = h;
    *split = rd / (l + h);
    return GK_OK;
}

/* d split / d W (dimensionless) at scaled rate^2 x >= 0, r = sqrt(x), where
 * the split is s and A = 2 sqrt(k1 k2) = 2 wn1 wn2 (caller supplies both).
 * F(x) = split^2 = (sqrt k1 - sqrt k2)^2 + g x, and with u2 = (sqrt k1 +
 * sqrt k2)^2 = k1 + k2 + A, dk = k1 - k2, dc = c2 - c4:
 *   F'(x) = g + dk (dc u2 - (c2 + c4) dk) / (u2 A)        (no square root;
 * exactly g for a matched pair), and d split / dW = r F'(x) / s. */
static gk_real fm_sens(const gk_fm *fm, gk_real x, gk_real r, gk_real s, gk_real a)
{
    gk_real k1, k2, dk, u2, dc;

    if (s == GK_R(0.0)) {
        /* only at rest on a matched pair: limit F'(0)/sqrt(g) with F'(0) = g */
        return fm->sqrt_g;
    }
    if (!(x > GK_R(0.0)) || !(a > GK_R(0.0))) {
        return GK_R(0.0); /* at rest with a mismatch: the split is stationary */
    }
    k1 = fm->w1sq + fm->c2 * x;
    k2 = fm->w2sq + fm->c4 * x;
    dc = fm->c2 - fm->c4;
    dk = fm->dw * fm->sw + dc * x;
    u2 = k1 + k2 + a;
    return r * (fm->g * u2 * a + dk * (dc * u2 - (fm->c2 + fm->c4) * dk)) / (u2 * a * s);
}

static gk_status fm_nl_shift(const gk_fm *fm, gk_real x, const gk_fm_amp *amp, gk_real v[5]);
static gk_status fm_amp_check(const gk_fm *fm, const gk_fm_amp *amp);

/* The forward calls: mode 0 gk_fm_forward, 1 gk_fm_forward_nl (amp), 2 gk_fm_split (o1 the
 * split, o2 the optional sensitivity); else o1, o2 = wn1, wn2. */
static gk_status fm_fwd(const gk_fm *fm, gk_real rate, const gk_fm_amp *amp, int mode, gk_real *o1,
                        gk_real *o2)
{
    gk_real r, x, v[5] = {GK_R(0.0), GK_R(0.0), GK_R(0.0), GK_R(0.0), GK_R(0.0)};
    gk_status st = fm_check(fm);

    if (st != GK_OK) {
        return st;
    }
    if (o1 == NULL || (mode != 2 && o2 == NULL)) {
        return GK_E_NULL;
    }
    if (mode == 1) {
        st = fm_amp_check(fm, amp);
        if (st != GK_OK) {
            return st;
        }
    }
    if (!gk_finite(rate)) {
        return GK_E_INVALID;
    }
    r = rate * fm->inv_scale;
    x = r * r;
    st = fm_eval(fm, x, &v[0], &v[1], &v[2]);
    if (st == GK_OK && mode == 1) {
        st = fm_nl_shift(fm, x, amp, v);
    }
    if (mode == 2) {
        if (st == GK_OK && !gk_finite(v[2] * fm->scale)) {
            st = GK_E_OVERFLOW; /* finite in scaled units, not in rad/s */
        }
        if (st != GK_OK) {
            return st;
        }
        *o1 = (rate < GK_R(0.0) ? -v[2] : v[2]) * fm->scale;
        if (o2 != NULL) {
            *o2 = fm_sens(fm, x, fm_fabs(r), v[2], GK_R(2.0) * v[0] * v[1]);
            if (!gk_finite(*o2)) {
                return GK_E_OVERFLOW; /* *sens is NaN/Inf: extreme rate */
            }
        }
        return GK_OK;
    }
    v[0] = (v[0] + v[3]) * fm->scale;
    v[1] = (v[1] + v[4]) * fm->scale;
    if (st == GK_OK && !gk_finite(v[1])) {
        st = GK_E_OVERFLOW; /* finite in scaled units, not in rad/s */
    }
    *o1 = (st == GK_OK) ? v[0] : fm_nan();
    *o2 = (st == GK_OK) ? v[1] : fm_nan();
    return st;
}

gk_status gk_fm_forward(const gk_fm *fm, gk_real rate, gk_real *wn1, gk_real *wn2)
{
    return fm_fwd(fm, rate, NULL, 0, wn1, wn2);
}

gk_status gk_fm_split(const gk_fm *fm, gk_real rate, gk_real *split, gk_real *sens)
{
    return fm_fwd(fm, rate, NULL, 2, split, sens);
}

gk_status gk_fm_forward_nl(const gk_fm *fm, gk_real rate, const gk_fm_amp *amp, gk_real *wn1,
                           gk_real *wn2)
{
    return fm_fwd(fm, rate, amp, 1, wn1, wn2);
}

gk_status gk_fm_critical_rate(const gk_fm *fm, gk_real *rate_crit)
{
    gk_status st = fm_check(fm);

    if (st != GK_OK) {
        return st;
    }
    if (rate_crit == NULL) {
        return GK_E_NULL;
    }
    *rate_crit = (fm->x_crit >= GK_R(0.0)) ? GK_SQRT(fm->x_crit) * fm->scale : GK_REAL_MAX;
    return GK_OK;
}

/* ---- inversion ---------------------------------------------------------- */

/* Absolute tolerance (scaled) on a split. */
static gk_real fm_split_tol(const gk_fm *fm, gk_real s)
{
    return GK_R(2.0) * fm->tol + FM_ROUND_ULPS * GK_REAL_EPSILON * (fm->sw + s);
}

/* Roots of P(x) = qa x^2 + b x + c0 = 0 for the scaled split s >= 0 (q[] gets b, c0 and
 * sqrt(disc)). Returns the number of real roots written to xr[0..1], the small root c0/q
 * first; *sep = 1 when the two roots are well separated (|P'| at them >= 2^-4 |b|), the
 * condition of the fast path. */
#define FM_FAST_MARGIN GK_R(0.00390625) /* 2^-8 */
static int fm_roots(const gk_fm *fm, gk_real s, gk_real xr[2], gk_real q[3], int *sep)
{
    gk_real s2 = s * s;
    gk_real adw = fm_fabs(fm->dw);
    gk_real b = fm->qb0 - GK_R(2.0) * fm->sigma * s2;
    gk_real c0 = ((adw - s) * (adw + s)) * ((fm->sw - s) * (fm->sw + s));
    gk_real disc = b * b - GK_R(4.0) * fm->qa * c0, rq, h;

    q[0] = b;
    q[1] = c0;
    q[2] = GK_R(0.0);
    *sep = 0;
    if (disc < GK_R(0.0)) {
        if (disc < -FM_ROUND_ULPS * GK_REAL_EPSILON * (b * b + fm_fabs(GK_R(4.0) * fm->qa * c0))) {
            return 0;
        }
        disc = GK_R(0.0);
    }
    rq = GK_SQRT(disc); /* = |b| when qa = 0 (linear case: single root -c0/b) */
    q[2] = rq;
    *sep = disc > GK_R(0.0) && !(rq < GK_R(16.0) * FM_FAST_MARGIN * fm_fabs(b));
    h = GK_R(-0.5) * (b + GK_COPYSIGN(rq, b));
    if (h == GK_R(0.0)) {
        xr[0] = GK_R(0.0); /* b = 0 and disc = 0: c0 = 0, double root 0 (or none if qa = 0) */
        return fm->qa != GK_R(0.0);
    }
    xr[0] = c0 / h;
    xr[1] = h * fm->inv_qa;
    return (fm->qa != GK_R(0.0)) ? 2 : 1;
}

/* Error bound dx[] of the roots xr[0..n), in place of fm_roots' q[]: the split tolerance and the
 * rounding of P propagated through dP/dx (which vanishes where the two roots merge, at the
 * critical point). */
static void fm_root_err(const gk_fm *fm, gk_real s, const gk_real xr[2], int n, gk_real dx[3])
{
    gk_real s2 = s * s, adw = fm_fabs(fm->dw), b = dx[0], c0 = dx[1];
    gk_real ds = fm_split_tol(fm, s);
    gk_real dcds = fm_fabs(GK_R(2.0) * s * (fm->sw * fm->sw + adw * adw - GK_R(2.0) * s2));
    /* |P'(root)| = sqrt(disc) for both roots (|b| for qa = 0); floor ~ sqrt of the rounding
     * of disc, sqrt(32 eps) (|b| + 2 sqrt|qa c0|) <= that, bounded below by sqrt(32 eps) |b|
     * (no extra square root) */
    gk_real tiny = FM_SQRT_ROUND * fm_fabs(b);
    gk_real dpdx = (fm->qa == GK_R(0.0)) ? fm_fabs(b) : (dx[2] > tiny ? dx[2] : tiny);
    int i;

    for (i = 0; i < n; ++i) {
        gk_real x = fm_fabs(xr[i]);
        gk_real dpds = fm_fabs(GK_R(4.0) * fm->sigma * s * x) + dcds;
        gk_real perr = FM_ROUND_ULPS * GK_REAL_EPSILON *
                       (fm_fabs(fm->qa) * x * x + fm_fabs(b) * x + fm_fabs(c0));
        dx[i] = (dpdx > GK_R(0.0)) ? (dpds * ds + perr) / dpdx : GK_REAL_MAX;
    }
}

/* Candidate classification for a root x of the squared equation. */
#define FM_CAND_BAD 0  /* negative x or spurious root of the squaring */
#define FM_CAND_OK 1   /* below the critical point */
#define FM_CAND_CRIT 2 /* at or beyond the critical point (k1, k2 <= 0) */

static int fm_classify(const gk_fm *fm, gk_real s, gk_real x, gk_real dx)
{
    gk_real s2 = s * s, k1, k2, a, tola;

    if (!gk_finite(x) || !(x >= -dx)) {
        return FM_CAND_BAD;
    }
    if (x < GK_R(0.0)) {
        x = GK_R(0.0); /* within its error bound of rest */
    }
    /* A = sum0 - s^2 + sigma x must equal +2 sqrt(k1 k2) (not -) */
    a = fm->sum0 - s2 + fm->sigma * x;
    tola = FM_ROUND_ULPS * GK_REAL_EPSILON * (fm->sum0 + s2 + fm_fabs(fm->sigma * x)) +
           fm_fabs(fm->sigma) * dx;
    if (a < -tola) {
        return FM_CAND_BAD;
    }
    k1 = fm->w1sq + fm->c2 * x;
    k2 = fm->w2sq + fm->c4 * x;
    if (fm->x_crit >= GK_R(0.0) && x + dx >= fm->x_crit && x - dx <= fm->x_crit) {
        return FM_CAND_CRIT; /* not resolved from the critical point */
    }
    if (k1 > GK_R(0.0) && k2 > GK_R(0.0) && (fm->x_crit < GK_R(0.0) || x < fm->x_crit)) {
        return FM_CAND_OK;
    }
    if (k1 <= GK_R(0.0) && k2 <= GK_R(0.0)) {
        return FM_CAND_CRIT; /* gyroscopically stabilised branch */
    }
    /* one k within rounding of zero counts as the critical point itself */
    return (fm_fabs(a) <= tola) ? FM_CAND_CRIT : FM_CAND_BAD;
}

/* Rate and sensitivity outputs of the inversion at scaled rate^2 x and scaled split s (the rate
 * negated when neg); nothing written on an error. */
static gk_status fm_finish(const gk_fm *fm, gk_real x, gk_real s, int neg, gk_real *rate,
                           gk_real *sens)
{
    gk_real r = GK_SQRT(x);
    gk_real sv = fm_sens(fm, x, r, s, fm->sum0 - s * s + fm->sigma * x);

    if (!fm_finite2(sv, r * fm->scale)) {
        return GK_E_OVERFLOW; /* the sensitivity overflows at extreme rates */
    }
    *rate = (neg ? -r : r) * fm->scale;
    if (sens != NULL) {
        *sens = sv;
    }
    return (sv < fm->eta_sg) ? GK_W_DEAD_ZONE : GK_OK;
}

static gk_status fm_solve(const gk_fm *fm, gk_real lo, gk_real hi, unsigned skip, gk_real o[2],
                          int *pick);

/* Split-only inversion (fm_solve with no common mode): scaled rate^2 of the scaled split s. */
static GK_NOINLINE gk_status fm_solve_split(const gk_fm *fm, gk_real s, gk_real *xout)
{
    gk_real o[2];
    int pick;
    gk_status st = fm_solve(fm, GK_R(-1.0), s, 0u, o, &pick);

    if (st == GK_OK) {
        *xout = o[0];
    }
    return st;
}

gk_status gk_fm_rate_from_split(const gk_fm *fm, gk_real split, gk_real *rate, gk_real *sens)
{
    gk_real x = GK_R(0.0), s;
    gk_status st = fm_check(fm);

    if (st != GK_OK) {
        return st;
    }
    if (rate == NULL) {
        return GK_E_NULL;
    }
    if (!gk_finite(split)) {
        return GK_E_INVALID;
    }
    s = fm_fabs(split) * fm->inv_scale;
    st = fm_solve_split(fm, s, &x);
    return (st != GK_OK) ? st : fm_finish(fm, x, s, split < GK_R(0.0), rate, sens);
}

/* Backward check of a root x (error bound dx) of the squared split equation
 * against the measured scaled split s and common mode cm (allowance base).
 * The squared equation loses the split where its two roots nearly merge (its
 * rounding is then amplified to sqrt(eps) in x, and in float that admitted
 * pairs 10 % away from every model pair), so the root is only a bracket: the
 * rates left are those within dx of x AND within the common-mode allowance of
 * the rate that cm alone gives, xcm = (cm - sum0) / sigma. Accepted when the
 * cancellation-free forward split (fm_eval) meets s within the split tolerance
 * on that interval (at an end point or the middle, or s lies between their
 * values). */
#if defined(__GNUC__)
#define FM_NOINLINE __attribute__((noinline)) /* keeps its frame off fm_solve's */
#else
#define FM_NOINLINE
#endif

/* ---- amplitude-dependent frequencies of the coupled pair ----------------- */

/* Linear mode at scaled frequency w from the detunings t1 = k1 - w^2, t2 = k2 - w^2: of the
 * rows (w ca, t1) and (t2, w cb) of L(w) the one of larger norm, normalised with unit (the
 * right vector (a, i b), |.| = 1: ca = c11, cb = c12), else as it is (the left vector
 * (e, -i f), nu^T L(w) = 0: ca = c12, cb = c11). c11 = c1 W, c12 = c3 W (scaled). A matched
 * pair at rest (both rows 0): any basis; p for the lower mode, q for the upper (up). */
static GK_NOINLINE void fm_modevec(gk_real w, gk_real t1, gk_real t2, gk_real ca, gk_real cb,
                                   int unit, int up, gk_real v[2])
{
    gk_real a0 = w * ca, b1 = w * cb, n0 = a0 * a0 + t1 * t1, n1 = t2 * t2 + b1 * b1;
    int r1 = !(n0 >= n1 && n0 > GK_R(0.0));
    gk_real n = r1 ? n1 : n0, sc;

    if (!(n > GK_R(0.0))) {
        v[0] = up ? GK_R(0.0) : GK_R(1.0);
        v[1] = up ? GK_R(1.0) : GK_R(0.0);
        return;
    }
    sc = unit ? GK_R(1.0) / GK_SQRT(n) : GK_R(1.0);
    v[0] = (r1 ? t2 : a0) * sc;
    v[1] = (r1 ? b1 : t1) * sc;
}

/* R_j(om), the real diagonal response of coordinate j at om (fm_nl_shift). */
static GK_NOINLINE gk_real fm_rdiag(gk_real k1, gk_real k2, gk_real gx, gk_real om, int j)
{
    gk_real o2 = om * om, a1 = k1 - o2, a2 = k2 - o2;
    gk_real det = a1 * a2 - o2 * gx;

    return (j ? a1 : a2) / det;
}

/* Amplitude shifts at scaled rate^2 x for the squared amplitudes r2[] = {amp->lo^2,
 * amp->hi^2}: v = {lo, hi, split, dlo, dhi}, v[0..2] from fm_eval (its callers evaluate it
 * first: the two frames are not stacked). The shift of mode m (0 lower, 1 upper) is the
 * backbone of the coupled pair, d w_m = a_mm r2[m] + a_mo r2[o] (scaled rad/s per amplitude^2).
 * Multiple scales on the linear modes (derivation: tools/docs/fm.md, sec. 5): the quadratic
 * terms through the responses at DC, 2 w_m and w_m +/- w_o, the cubic ones directly,
 * projected on the left vector. With the mode vectors (a_0, i a_1) of mode m and (o_0, i o_1)
 * of the other, the resonant forcing of coordinate j (0 = p: c21, c31; 1 = q: c22, c32) is
 *   own:   a_j^3     (3 c3j - 2 c2j^2 (2 R_j(0) + R_j(2 w_m)))
 *   cross: a_j o_j^2 (6 c3j - 4 c2j^2 (R_j(0) + R_j(w_m + w_o) + R_j(w_m - w_o)))
 * with R_j(om) the real response (L(om)^-1)_jj, R_0 = (k2 - om^2)/det,
 * R_1 = (k1 - om^2)/det, det = (k1 - om^2)(k2 - om^2) - om^2 g x.
 * GK_E_RANGE at an internal resonance (2 w_m = w_o: no backbone) and when a shift is outside
 * the expansion's validity (relative shift above GK_FM_NL_SHIFT_MAX, or not finite). */
static FM_NOINLINE gk_status fm_nl_shift(const gk_fm *fm, gk_real x, const gk_fm_amp *amp,
                                         gk_real v[5])
{
    gk_real k1, k2, gx, d, p, rr, c11, c12, ad, c, h;
    gk_real t[4] = {GK_R(0.0), GK_R(0.0), GK_R(0.0), GK_R(0.0)}, mv[2][4];
    int m, j;

    c12 = GK_SQRT(x);
    c11 = fm->c1 * c12;
    c12 = fm->c3 * c12;
    k1 = fm->w1sq + fm->c2 * x;
    k2 = fm->w2sq + fm->c4 * x;
    gx = fm->g * x;
    d = fm->dw * fm->sw + (fm->c2 - fm->c4) * x;
    p = gx * (GK_R(2.0) * (k1 + k2) + gx);
    rr = GK_SQRT(d * d + p);
    /* detunings t = {lower mode k1 - w^2, k2 - w^2, upper mode k1 - w^2, k2 - w^2} without
     * cancellation, d = k1 - k2, R = sqrt(d^2 + p): w_hi^2 = (k1 + k2 + g x + R)/2, so
     * k1 - w_hi^2 = (d - g x - R)/2 and k2 - w_hi^2 = (-d - g x - R)/2, both <= 0 (where R and
     * |d| nearly cancel, R - |d| = p/(R + |d|)); the lower mode from the products
     * (k_j - w_lo^2)(k_j - w_hi^2) = -k_j g x */
    ad = fm_fabs(d);
    c = p / (rr + ad);
    for (j = 0; j < 2; ++j) {
        h = ((j ? -d : d) <= GK_R(0.0)) ? GK_R(-0.5) * (ad + gx + rr) : GK_R(-0.5) * (c + gx);
        t[2 + j] = h;
        t[j] = (h < GK_R(0.0)) ? -(j ? k2 : k1) * gx / h : GK_R(0.5) * (ad + rr);
    }
    for (j = 0; j < 4; ++j) { /* mode j/2: right vector (j even), left vector (j odd) */
        m = j >> 1;
        fm_modevec(v[m], t[2 * m], t[2 * m + 1], (j & 1) ? c12 : c11, (j & 1) ? c11 : c12, !(j & 1),
                   m, mv[m] + 2 * (j & 1));
    }
    for (m = 0; m < 2; ++m) {
        const int o = 1 - m;
        gk_real ns = GK_R(0.0), nc = GK_R(0.0), den;

        for (j = 0; j < 2; ++j) { /* projected on the left vector (e, -i f) = mv[m][2..3] */
            const gk_real aj = mv[m][j], oj = mv[o][j];
            const gk_real cq = j ? fm->c22s : fm->c21s, cc = j ? fm->c32s : fm->c31s;
            const gk_real r0 = fm_rdiag(k1, k2, gx, GK_R(0.0), j);
            const gk_real own = GK_R(2.0) * r0 + fm_rdiag(k1, k2, gx, GK_R(2.0) * v[m], j);
            const gk_real crs =
                (r0 + fm_rdiag(k1, k2, gx, v[m] + v[o], j)) + fm_rdiag(k1, k2, gx, v[m] - v[o], j);
            ns += mv[m][2 + j] * aj * aj * aj * (GK_R(3.0) * cc - GK_R(2.0) * (cq * cq) * own);
            nc += mv[m][2 + j] * aj * oj * oj * (GK_R(6.0) * cc - GK_R(4.0) * (cq * cq) * crs);
        }
        /* nu^T (2 i w + G) mu = i den */
        den = GK_R(4.0) * (mv[m][2] * (GK_R(2.0) * v[m] * mv[m][0] + c11 * mv[m][1]) +
                           mv[m][3] * (GK_R(2.0) * v[m] * mv[m][1] + c12 * mv[m][0]));
        ns = ns / den;
        nc = nc / den;
        if (!fm_finite2(ns, nc)) {
            return GK_E_RANGE; /* internal resonance (2 w_m = w_o): no backbone */
        }
        v[3 + m] = ns * (m ? amp->hi * amp->hi : amp->lo * amp->lo) +
                   nc * (m ? amp->lo * amp->lo : amp->hi * amp->hi);
        if (!(fm_fabs(v[3 + m]) <= GK_FM_NL_SHIFT_MAX * v[m])) {
            return GK_E_RANGE;
        }
    }
    return GK_OK;
}

/* Validates an amplitude pair. */
static gk_status fm_amp_check(const gk_fm *fm, const gk_fm_amp *amp)
{
    if (amp == NULL) {
        return GK_E_NULL;
    }
    if (!fm_finite2(amp->lo, amp->hi)) {
        return GK_E_INVALID;
    }
    if (amp->lo < GK_R(0.0) || amp->hi < GK_R(0.0)) {
        return GK_E_RANGE;
    }
    if (!(fm->c1 > GK_R(0.0)) || !(fm->c3 > GK_R(0.0)) || !gk_finite(fm->c1 * fm->c3)) {
        return GK_E_NOT_INIT; /* corrupted coupling coefficients */
    }
    return GK_OK;
}

static FM_NOINLINE int fm_backward_ok(const gk_fm *fm, gk_real lo, gk_real hi, gk_real x,
                                      gk_real dx, gk_real *xref)
{
    /* split, common mode and its allowance as in fm_solve */
    gk_real s = hi - lo, cm = lo * lo + hi * hi;
    gk_real base =
        GK_R(2.0) * (lo + hi) * fm->tol + FM_ROUND_ULPS * GK_REAL_EPSILON * (cm + fm->sum0);
    gk_real xl = x - dx, xh = x + dx, xcm, ecm, xi;
    gk_real tol = fm_split_tol(fm, s), w = GK_R(0.0), sm = GK_R(0.0), ebest = GK_REAL_MAX;
    int i, n = 0, below = 0, above = 0;

    *xref = x;

    if (fm->sigma != GK_R(0.0)) {
        xcm = (cm - fm->sum0) / fm->sigma;
        ecm =
            (base + FM_ROUND_ULPS * GK_REAL_EPSILON * fm_fabs(fm->sigma * x)) / fm_fabs(fm->sigma);
        if (!fm_finite2(xcm, ecm)) {
            return 1; /* common mode uninformative: the split root stands */
        }
        if (xcm - ecm > xl) {
            xl = xcm - ecm;
        }
        if (xcm + ecm < xh) {
            xh = xcm + ecm;
        }
        if (xl > xh) { /* the intervals touch only within rounding */
            xl = (xcm < x - dx) ? x - dx : (xcm > x + dx) ? x + dx : xcm;
            xh = xl;
        }
    } else if (!(dx < GK_REAL_MAX)) {
        return 1; /* degenerate root and no common mode: nothing to bracket */
    }
    if (xl < GK_R(0.0)) {
        xl = GK_R(0.0);
    }
    if (xh < xl) {
        xh = xl;
    }
    for (i = 0; i < 3; ++i) { /* the ends and the middle of the interval */
        xi = (i == 0) ? xl : (i == 1) ? GK_R(0.5) * (xl + xh) : xh;
        if (fm_eval(fm, xi, &w, &w, &sm) != GK_OK) {
            continue; /* at or beyond the critical point */
        }
        ++n;
        if (fm_fabs(sm - s) < ebest) {
            ebest = fm_fabs(sm - s);
            *xref = xi; /* the rate of the interval closest to the split */
        }
        below |= sm <= s;
        above |= sm >= s;
    }
    return n == 0 || ebest <= tol || (below && above);
}

/* Fast acceptance of the small root x = xr[0] in the well-conditioned common case (roots well
 * separated, fm_roots' *sep): A clearly positive, clearly below the critical point and, with
 * cm >= 0, the common mode matching within the rounding allowance alone and better than the
 * other root x2 (split only, cm < 0: x2 not the smaller valid root). 0 hands over to the
 * general path, which would select the same root in the accepted cases. */
static int fm_fast(const gk_fm *fm, int two, gk_real s, gk_real cm, gk_real base, gk_real x,
                   gk_real x2)
{
    gk_real a = fm->sum0 - s * s + fm->sigma * x, res;

    if (!(x >= GK_R(0.0)) || !(a > FM_FAST_MARGIN * fm->sum0) ||
        (fm->x_crit >= GK_R(0.0) && !(x < fm->x_crit * (GK_R(1.0) - FM_FAST_MARGIN))) ||
        !(fm->w1sq + fm->c2 * x > GK_R(0.0)) || !(fm->w2sq + fm->c4 * x > GK_R(0.0))) {
        return 0;
    }
    if (!two) {
        return fm->qa == GK_R(0.0) || !(x2 >= GK_R(0.0) && x2 <= x);
    }
    res = fm_fabs(cm - (fm->sum0 + fm->sigma * x));
    return res <= base &&
           (fm->qa == GK_R(0.0) || !(fm_fabs(cm - (fm->sum0 + fm->sigma * x2)) <= res));
}

/* Inversion on scaled frequencies lo <= hi: the rate^2 x explaining the split hi - lo and the
 * common mode lo^2 + hi^2 (the candidate of smallest common-mode residual that passes the
 * classification and the backward check). lo < 0: split s = hi only, the smallest
 * below-critical x (the rest in the mismatch dead zone when no root is). */
static gk_status fm_solve(const gk_fm *fm, gk_real lo, gk_real hi, unsigned skip, gk_real o[2],
                          int *pick)
{
    const int two = lo >= GK_R(0.0); /* two frequencies (else the split hi only) */
    gk_real s = two ? hi - lo : hi;
    gk_real cm = two ? lo * lo + hi * hi : GK_R(-1.0);
    gk_real cand[3] = {GK_R(0.0), GK_R(0.0), GK_R(0.0)}, dx[3]; /* filled in [0, n) */
    int n, nr, i, best = -1, bcls = FM_CAND_BAD, c, crit = 0, sep = 0;
    gk_real res, allowed, bres = GK_R(0.0), x;
    gk_real base =
        GK_R(2.0) * (lo + hi) * fm->tol + FM_ROUND_ULPS * GK_REAL_EPSILON * (cm + fm->sum0);

    *pick = -1;
    n = nr = fm_roots(fm, s, cand, dx, &sep);
    if (sep && fm_fast(fm, two, s, cm, base, cand[0], cand[1])) {
        o[0] = cand[0];
        return GK_OK;
    }
    fm_root_err(fm, s, cand, n, dx);
    /* at rest in the mismatch dead zone (split within tolerance of |dw|) */
    if (fm_fabs(s - fm_fabs(fm->dw)) <= fm_split_tol(fm, s)) {
        cand[n] = GK_R(0.0);
        dx[n] = GK_R(0.0);
        ++n;
    }
    for (i = 0; i < n; ++i) {
        if ((skip >> i) & 1u) {
            continue; /* failed the backward check (fm_solve_pair) */
        }
        x = cand[i] < GK_R(0.0) ? GK_R(0.0) : cand[i];
        if (two) {
            /* common-mode test first (cheap): wn1^2 + wn2^2 = sum0 + sigma x */
            res = fm_fabs(cm - (fm->sum0 + fm->sigma * x));
            allowed = base + fm_fabs(fm->sigma) * (FM_ROUND_ULPS * GK_REAL_EPSILON * x + dx[i]);
            if (!(res <= allowed) || !gk_finite(allowed)) {
                continue;
            }
        } else {
            res = (i < nr) ? x : GK_REAL_MAX; /* the rest only when no root is valid */
        }
        if (best >= 0 && res >= bres) {
            continue;
        }
        /* split only: the rest is taken as it is */
        c = (!two && i >= nr) ? FM_CAND_OK : fm_classify(fm, s, cand[i], dx[i]);
        if (c == FM_CAND_BAD) {
            continue;
        }
        if (!two && c == FM_CAND_CRIT) {
            crit = 1; /* split only: a critical root counts only when no root is valid */
            continue;
        }
        best = i;
        bres = res;
        bcls = c;
    }
    if (best < 0) {
        /* split only: at or beyond the critical split. Two frequencies: wn1 measured at 0,
         * the critical point itself, where the two roots of the quadratic merge and are only
         * resolved to sqrt(eps) */
        if ((!two && (crit || (fm->s_crit >= GK_R(0.0) && s >= fm->s_crit))) ||
            (two && fm->x_crit >= GK_R(0.0) && lo <= fm_split_tol(fm, s) &&
             fm_fabs(hi - fm->s_crit) <= fm_split_tol(fm, s) + GK_SQRT(GK_REAL_EPSILON) * hi)) {
            return GK_E_CRITICAL;
        }
        return GK_E_NO_SOLUTION;
    }
    if (bcls == FM_CAND_CRIT) {
        return GK_E_CRITICAL;
    }
    o[0] = cand[best] < GK_R(0.0) ? GK_R(0.0) : cand[best];
    if (two) {
        /* two frequencies: the root is only a bracket, checked by the caller */
        *pick = best;
        o[1] = dx[best];
    }
    return GK_OK;
}

/* Two-frequency inversion of the scaled pair lo <= hi (*xout): fm_solve's candidate of smallest
 * common-mode residual that also passes the backward check, refined inside its bracket (or
 * fm_solve's fast acceptance as it is); one that fails is excluded and the selection repeated
 * (at most once per candidate): the same selection as checking each candidate in turn, with
 * the check's frame off fm_solve's. */
static GK_NOINLINE gk_status fm_solve_pair(const gk_fm *fm, gk_real lo, gk_real hi, gk_real *xout)
{
    gk_real o[2] = {GK_R(0.0), GK_R(0.0)};
    unsigned skip = 0u, k;
    int pick = -1;
    gk_status st;

    for (k = 0u; k < 4u; ++k) { /* at most three candidates */
        st = fm_solve(fm, lo, hi, skip, o, &pick);
        if (st != GK_OK || pick < 0) {
            *xout = o[0];
            return st;
        }
        if (fm_backward_ok(fm, lo, hi, o[0], o[1], xout)) {
            return GK_OK;
        }
        skip |= 1u << (unsigned)pick;
    }
    return GK_E_NO_SOLUTION; /* not reached: every candidate excluded stops above */
}

static gk_status fm_freqs_prep(const gk_fm *fm, gk_real wa, gk_real wb, gk_real *lo, gk_real *hi)
{
    gk_status st = fm_check(fm);

    if (st != GK_OK) {
        return st;
    }
    if (!fm_finite2(wa, wb)) {
        return GK_E_INVALID;
    }
    if (!(wa > GK_R(0.0)) || !(wb > GK_R(0.0))) {
        return GK_E_RANGE; /* a natural frequency is positive */
    }
    if (wa <= wb) {
        *lo = wa * fm->inv_scale;
        *hi = wb * fm->inv_scale;
    } else {
        *lo = wb * fm->inv_scale;
        *hi = wa * fm->inv_scale;
    }
    /* the inversion forms split^4 and sigma^2 split^4: keep them finite */
    if (!gk_finite((*hi * *hi) * (*hi * *hi) * (GK_R(64.0) + fm->sigma * fm->sigma))) {
        return GK_E_RANGE;
    }
    return GK_OK;
}

/* gk_fm_rate_from_freqs_nl. Solves g(r) = split(r) + dhi(r) - dlo(r) - (hi - lo) = 0 for the
 * scaled |rate| r by forward evaluations: step 0 the rate of the uncorrected split, step 1 the
 * rate of the split corrected by the shifts of step 0, then secant steps; the shifts of the
 * step of smallest |g| are removed and the common mode, shifted by the nonlinearity, is tested
 * only at the end on the corrected pair. */
static gk_status fm_rate_pair(const gk_fm *fm, gk_real wa, gk_real wb, const gk_fm_amp *amp,
                              gk_real *abs_rate, gk_real *sens)
{
    gk_real lo = GK_R(0.0), hi = GK_R(0.0), x = GK_R(0.0), s, rmax;
    gk_real dlo = GK_R(0.0), dhi = GK_R(0.0);
    gk_real v[5] = {GK_R(0.0), GK_R(0.0), GK_R(0.0), GK_R(0.0), GK_R(0.0)};
    gk_real ra = GK_R(0.0), rb = GK_R(0.0), ga = GK_R(0.0), gb = GK_R(0.0), gbest = GK_REAL_MAX;
    gk_real rn, den;
    gk_status st;
    int i;

    if (abs_rate == NULL) {
        return GK_E_NULL;
    }
    st = fm_freqs_prep(fm, wa, wb, &lo, &hi);
    if (st == GK_OK) {
        st = fm_amp_check(fm, amp);
    }
    if (st != GK_OK) {
        return st;
    }
    s = hi - lo;
    rmax = (fm->x_crit >= GK_R(0.0))
               ? GK_SQRT(fm->x_crit) * (GK_R(1.0) - GK_REAL_EPSILON * GK_R(64.0))
               : GK_REAL_MAX;
    for (i = 0; i < GK_FM_NL_STEPS; ++i) {
        if (i < 2) {
            /* the split minus the shifts of the step before (none before the first) */
            rn = (fm_solve_split(fm, s - (v[4] - v[3]), &x) == GK_OK) ? GK_SQRT(x) : rb;
            if (i == 1 && rn == rb) {
                break;
            }
        } else {
            den = gb - ga;
            if (gb == GK_R(0.0) || rb == ra || den == GK_R(0.0)) {
                break;
            }
            rn = rb - gb * (rb - ra) / den;
            if (!(rn >= GK_R(0.0))) {
                rn = GK_R(0.5) * rb; /* keep the rate non-negative */
            }
            if (rn > rmax) {
                rn = GK_R(0.5) * (rb + rmax);
            }
        }
        st = fm_eval(fm, rn * rn, &v[0], &v[1], &v[2]);
        if (st == GK_OK) {
            st = fm_nl_shift(fm, rn * rn, amp, v);
        }
        if (st != GK_OK) {
            return st;
        }
        ra = rb;
        ga = gb;
        rb = rn;
        gb = v[2] + (v[4] - v[3]) - s;
        if (fm_fabs(gb) <= gbest) { /* keep the best step */
            gbest = fm_fabs(gb);
            dlo = v[3];
            dhi = v[4];
        }
    }
    st = fm_solve_pair(fm, lo - dlo, hi - dhi, &x);
    return (st != GK_OK) ? st : fm_finish(fm, x, (hi - dhi) - (lo - dlo), 0, abs_rate, sens);
}

gk_status gk_fm_rate_from_freqs(const gk_fm *fm, gk_real wa, gk_real wb, gk_real *abs_rate,
                                gk_real *sens)
{
    gk_real lo = GK_R(0.0), hi = GK_R(0.0), x = GK_R(0.0);
    gk_status st;

    if (abs_rate == NULL) {
        return GK_E_NULL;
    }
    st = fm_freqs_prep(fm, wa, wb, &lo, &hi);
    if (st == GK_OK) {
        st = fm_solve_pair(fm, lo, hi, &x);
    }
    return (st != GK_OK) ? st : fm_finish(fm, x, hi - lo, 0, abs_rate, sens);
}

gk_status gk_fm_rate_from_freqs_nl(const gk_fm *fm, gk_real wa, gk_real wb, const gk_fm_amp *amp,
                                   gk_real *abs_rate, gk_real *sens)
{
    return fm_rate_pair(fm, wa, wb, amp, abs_rate, sens);
}
