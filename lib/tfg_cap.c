/*
 * tfg_cap.c - exact inverse of the differential parallel-plate sense capacitance (eqs. A1-A2 of
 * Fang et al. 2018) and the linearised TFG output.
 *
 * dC = 4 e v (1/(d1^2 - v^2) - 1/(d2^2 - v^2)).  With x = v/d1, r = d2/d1 > 1 and
 * s = dC d1 / (4 e (r^2 - 1)) this is   s = x / ((1 - x^2)(r^2 - x^2)),   odd and strictly
 * increasing on (-1, 1), so the root is unique. For s > 0 it is the root in (0, 1) of the
 * depressed quartic  x^4 - (1 + r^2) x^2 - x/s + r^2 = 0.  Ferrari: x^4 + p x^2 + q x + r0 =
 * (x^2 + a x + b)(x^2 - a x + c) with a^2 = A a root of the resolvent cubic
 *     A (A + p)^2 - 4 r0 A = q^2,  which factors as  A (A - (r+1)^2)(A - (r-1)^2) = 1/s^2.
 * Its largest root A > (r+1)^2 (solved in trigonometric/hyperbolic form) gives
 *     b = (A + p - q/a)/2 > r  (no cancellation),  c = r^2/b,
 * and the wanted root is the smaller root of x^2 - a x + c:  x = 2c / (a + sqrt(A - 4c)).
 * Newton steps on s (1-x^2)(r^2-x^2) - x = 0 (at least two, at most eight, stopping after the
 * second once a step is below one ulp; evaluated without cancellation) remove the
 * rounding of the closed form (measured against a 60-digit bisection: <= 3.5 eps in both real
 * types for d2/d1 in [1.05, 100] and |v| in [1e-9, 0.9999] d1; see tools/docs/tfg-demod.md).
 * For s^2 r^2 (1 + r^2) < eps the series x = s r^2 (relative error < eps) is used instead.
 */
#include "gyrokit/tfg.h"

#include "gk_internal.h"
#include "tfg_int.h"

#define GK_MAGIC_TFG_CAP 0x47544643u /* "GTFC" */

gk_status gk_tfg_cap_config_default(gk_tfg_cap_config *cfg)
{
    if (!cfg) return GK_E_NULL;
    cfg->eps_as = GK_R(8.8541878128e-20);
    cfg->d1_m = GK_R(1e-6);
    cfg->d2_m = GK_R(2e-6);
    cfg->fast_range = (gk_real)GK_TFG_CAP_FAST_RANGE_DEFAULT;
    return GK_OK;
}

/* Nodes of the fast path's fit (more than the terms kept: the extra coefficients estimate the
 * truncation error). */
#define FAST_NODES (GK_TFG_CAP_FAST_NMAX + 6u)

static gk_real solve_unit(gk_real s, gk_real rm1);

/* Fit of the fast path: x(t)/t = sum_k a_k T_k(u), u = 2 t^2 - 1, t = s/s_max in (0, 1] (x the
 * exact root of s, s_max the s of x = xm), from the exact root at FAST_NODES Chebyshev nodes of
 * u (t > 0 at every node). a[0..GK_TFG_CAP_FAST_NMAX-1] out; returns the number of terms n, the
 * fewest whose estimated error bound (sum of |a_k|, k >= n, over all computed coefficients,
 * doubled for the aliasing of the uncomputed ones; |T_k| <= 1 and |t| <= 1) is below
 * GK_TFG_CAP_FAST_TOL, else GK_TFG_CAP_FAST_NMAX; *err the bound of that n. */
/* cos(pi m/q) for integers m >= 0, q > 0, from the argument reduced exactly to [0, pi/2] */
static gk_real cos_pi_ratio(uint32_t m, uint32_t q)
{
    const gk_real pi = GK_R(3.14159265358979323846);
    m %= 2u * q;
    if (m > q) m = 2u * q - m;
    if (2u * m > q) return -GK_COS(pi * (gk_real)(q - m) / (gk_real)q);
    return GK_COS(pi * (gk_real)m / (gk_real)q);
}

static uint32_t fast_fit(gk_real smax, gk_real rm1, gk_real *a, gk_real *err)
{
    gk_real g[FAST_NODES], tail = GK_R(0.0);
    uint32_t j, k, n = GK_TFG_CAP_FAST_NMAX;
    /* node j: u_j = cos(pi (2j + 1)/(2 FAST_NODES)) */
    for (j = 0; j < FAST_NODES; j++) {
        const gk_real u = cos_pi_ratio(2u * j + 1u, 2u * FAST_NODES);
        const gk_real t = GK_SQRT(GK_R(0.5) * (GK_R(1.0) + u));
        g[j] = solve_unit(t * smax, rm1) / t;
    }
    *err = GK_R(0.0);
    /* coefficients from the highest down; tail = sum of |a_i|, i > k */
    for (k = FAST_NODES; k-- > 0u;) {
        gk_real sum = GK_R(0.0);
        for (j = 0; j < FAST_NODES; j++)
            sum += g[j] * cos_pi_ratio(k * (2u * j + 1u), 2u * FAST_NODES);
        sum *= (k == 0u ? GK_R(1.0) : GK_R(2.0)) / (gk_real)FAST_NODES;
        if (k < GK_TFG_CAP_FAST_NMAX) {
            a[k] = sum;
            /* k + 1 terms: the error is at most the tail (doubled for aliasing) */
            if (k + 1u == GK_TFG_CAP_FAST_NMAX ||
                GK_R(2.0) * tail <= (gk_real)GK_TFG_CAP_FAST_TOL) {
                n = k + 1u;
                *err = GK_R(2.0) * tail;
            }
        }
        tail += GK_FABS(sum);
    }
    return n;
}

gk_status gk_tfg_cap_init(gk_tfg_cap *c, const gk_tfg_cap_config *cfg)
{
    gk_real e, d1, d2, e4, dd, inv_q, rm1, gain, r, xm, smax, kt, ferr;
    uint32_t n, k;
    if (!c || !cfg) return GK_E_NULL;
    if (gki_tfg_overlap(c, sizeof *c, cfg, sizeof *cfg)) return GK_E_ALIAS;
    e = cfg->eps_as;
    d1 = cfg->d1_m;
    d2 = cfg->d2_m;
    if (!gk_finite(e) || !gk_finite(d1) || !gk_finite(d2)) return GK_E_CONFIG;
    if (!(e > GK_R(0.0)) || !(d1 > GK_R(0.0)) || !(d2 > d1)) return GK_E_CONFIG;
    /* ratio limit with a few ulps of slack so that d2 = 100 d1 as typed is accepted */
    if (d2 > (gk_real)GK_TFG_GAP_RATIO_MAX * d1 * (GK_R(1.0) + GK_R(4.0) * GK_REAL_EPSILON))
        return GK_E_CONFIG;
    /* the gaps must differ: d2 >= GK_TFG_GAP_RATIO_MIN d1, with a few ulps of slack so that
     * d2 = 1.0001 d1 as typed is accepted */
    if (d2 - d1 < ((gk_real)GK_TFG_GAP_RATIO_MIN - GK_R(1.0)) * d1 * (GK_R(1.0) - GK_R(1e-3)))
        return GK_E_CONFIG;
    /* 1/(a-v2) - 1/(c-v2) = (c - a)/((a - v2)(c - v2)), with c - a formed as
     * (d2 - d1)(d2 + d1): d2 - d1 is exact for d2 <= 2 d1 (Sterbenz), whereas d2^2 - d1^2
     * loses eps/((d2-d1)/d1) relative when the gaps nearly agree (found by fuzz_tfg:
     * d2/d1 = 1 + 1.3e-11 gave a 7e-7 relative error) */
    e4 = GK_R(4.0) * e;
    dd = (d2 - d1) * (d2 + d1);
    rm1 = (d2 - d1) / d1;
    /* s = dC d1 / (4 e (r^2 - 1)), r^2 - 1 = (d2 - d1)(d2 + d1)/d1^2 */
    inv_q = (d1 / (d2 - d1)) * (d1 / (d2 + d1));
    inv_q = d1 * inv_q / (GK_R(4.0) * e);
    /* 4 e (1/d1^2 - 1/d2^2) = 4 e (1 - (d1/d2)^2) / d1^2 */
    r = d1 / d2;
    gain = GK_R(4.0) * e * ((GK_R(1.0) - r * r) / (d1 * d1));
    if (!gk_finite(e4) || !gk_finite(inv_q) || !gk_finite(gain) || !(inv_q > GK_R(0.0)) ||
        !(gain > GK_R(0.0)))
        return GK_E_CONFIG;
    xm = cfg->fast_range;
    if (!gk_finite(xm) || !(xm > GK_R(0.0)) || !(xm < GK_R(1.0))) return GK_E_CONFIG;
    /* s of x = xm, formed like solve_unit's Newton residual (no cancellation for d2 ~ d1) */
    smax = xm / (((GK_R(1.0) - xm) * (GK_R(1.0) + xm)) *
                 ((rm1 + (GK_R(1.0) - xm)) * (GK_R(2.0) + rm1 - (GK_R(1.0) - xm))));
    kt = GK_R(1.0) / smax;
    if (!gk_finite(smax) || !gk_finite(kt) || !(kt > GK_R(0.0))) return GK_E_CONFIG;
    /* the fit cannot fail: its node values x/t are below 1/t_min = 1/sin(pi/(4 FAST_NODES)) <
     * 64 (x < 1), so |a_k| < 128 and d1 a_k is finite when 256 d1 is; it is written straight
     * into the instance (no copy on the stack) once nothing can be refused any more */
    if (!gk_finite(GK_R(256.0) * d1)) return GK_E_CONFIG;
    c->magic = GK_MAGIC_TFG_CAP;
    c->pad_ = 0u;
    c->d1_m = d1;
    c->d2_m = d2;
    c->e4 = e4;
    c->dd = dd;
    c->inv_q = inv_q;
    c->rm1 = rm1;
    c->gain = gain;
    c->kt = kt;
    n = fast_fit(smax, rm1, c->cf, &ferr);
    for (k = 0; k < GK_TFG_CAP_FAST_NMAX; k++) c->cf[k] = k < n ? c->cf[k] * d1 : GK_R(0.0);
    c->ferr = ferr * d1;
    c->nfast = n;
    c->pad2_ = 0u;
    return GK_OK;
}

static int cap_valid(const gk_tfg_cap *c) { return c->magic == GK_MAGIC_TFG_CAP; }

gk_status gk_tfg_cap_reset(gk_tfg_cap *c)
{
    if (!c) return GK_E_NULL;
    if (!cap_valid(c)) return GK_E_NOT_INIT;
    return GK_OK;
}

gk_status gk_tfg_cap_forward(const gk_tfg_cap *c, gk_real v_m, gk_real *dc_f)
{
    gk_real v2, out;
    if (!c || !dc_f) return GK_E_NULL;
    if (!cap_valid(c)) return GK_E_NOT_INIT;
    if (!gk_finite(v_m)) return GK_E_INVALID;
    if (!(GK_FABS(v_m) < c->d1_m)) return GK_E_RANGE;
    v2 = v_m * v_m;
    /* the quotient first: e4 * dd alone can underflow (float, small eps_as and gap difference) */
    out = c->e4 * v_m * (c->dd / ((c->d1_m * c->d1_m - v2) * (c->d2_m * c->d2_m - v2)));
    if (!gk_finite(out)) return GK_E_OVERFLOW;
    *dc_f = out;
    return GK_OK;
}

/* Root x in [0, 1) of s = x/((1-x^2)(r^2-x^2)) for s >= 0, r = 1 + rm1 (rm1 = (d2-d1)/d1
 * passed separately so that r - 1 and r - x carry no cancellation error when d2 ~ d1). */
static gk_real solve_unit(gk_real s, gk_real rm1)
{
    const gk_real one = GK_R(1.0);
    gk_real r = one + rm1, r2 = r * r, x;
    gk_real a, b, ab, m2, m, r0, K, C, A, al, be, ga, disc;
    int it;
    if (s == GK_R(0.0)) return GK_R(0.0);
    if (s * s * r2 * (one + r2) < GK_REAL_EPSILON) return s * r2;
    if (s * rm1 * (rm1 + GK_R(2.0)) > one / GK_REAL_EPSILON) {
        /* asymptote 1 - x = 1/(2 s (r^2 - 1)) (next term is relatively O(1/s)) */
        x = one - GK_R(0.5) / (s * rm1 * (rm1 + GK_R(2.0)));
        return x < one ? x : one - GK_REAL_EPSILON * GK_R(0.5);
    }
    a = (r + one) * (r + one);
    b = rm1 * rm1;
    ab = a + b;
    /* A^3 - (a+b) A^2 + a b A - 1/s^2 = 0; A = t + (a+b)/3, t^3 + P t + R = 0,
     * m^2 = -P/3 = ((a+b)^2/3 - a b)/3, R = R0 - 1/s^2, t = 2 m C with 4C^3 - 3C = -R/(2 m^3). */
    m2 = (ab * ab / GK_R(3.0) - a * b) / GK_R(3.0);
    m = GK_SQRT(m2);
    r0 = -GK_R(2.0) * ab * ab * ab / GK_R(27.0) + ab * a * b / GK_R(3.0);
    K = (one / (s * s) - r0) / (GK_R(2.0) * m * m2);
    if (K <= one) {
        if (K < -one) K = -one;
        C = GK_COS(GK_ACOS(K) / GK_R(3.0));
    } else {
        gk_real y = GK_LOG(K) + GK_LOG1P(GK_SQRT((one - one / K) * (one + one / K)));
        C = GK_COSH(y / GK_R(3.0));
    }
    A = GK_R(2.0) * m * C + ab / GK_R(3.0);
    al = GK_SQRT(A);
    be = GK_R(0.5) * (A - (one + r2) + one / (s * al));
    ga = r2 / be;
    disc = A - GK_R(4.0) * ga;
    if (disc < GK_R(0.0)) disc = GK_R(0.0);
    x = GK_R(2.0) * ga / (al + GK_SQRT(disc));
    /* Newton polish: at least two steps, at most eight (more than two only for d2 very close
     * to d1 with |v| near d1, where the closed form's sqrt(A - 4c) cancels) */
    for (it = 0; it < 8; it++) {
        gk_real x2 = x * x, omx = one - x, dx;
        gk_real F = s * (omx * (one + x)) * ((rm1 + omx) * (r + x)) - x;
        gk_real dF = -GK_R(2.0) * s * x * ((one - x2) + (rm1 + omx) * (r + x)) - one;
        dx = F / dF;
        x = x - dx;
        if (x < GK_R(0.0)) x = GK_R(0.0);
        if (x >= one) x = one - GK_REAL_EPSILON * GK_R(0.5);
        if (it >= 1 && GK_FABS(dx) <= GK_REAL_EPSILON * x) break;
    }
    if (x < GK_R(0.0)) x = GK_R(0.0);
    if (x >= one) x = one - GK_REAL_EPSILON * GK_R(0.5);
    return x;
}

/* The inverse for a validated instance and a finite readout. */
static gk_real invert(const gk_tfg_cap *c, gk_real dc_f)
{
    const gk_real s = dc_f * c->inv_q;
    /* |s| overflowing means |v| is d1 to within the resolution of the real type */
    const gk_real x =
        gk_finite(s) ? solve_unit(GK_FABS(s), c->rm1) : GK_R(1.0) - GK_REAL_EPSILON * GK_R(0.5);
    return (s < GK_R(0.0) ? -x : x) * c->d1_m;
}

gk_status gk_tfg_cap_invert(const gk_tfg_cap *c, gk_real dc_f, gk_real *v_m)
{
    if (!c || !v_m) return GK_E_NULL;
    if (!cap_valid(c)) return GK_E_NOT_INIT;
    if (!gk_finite(dc_f)) return GK_E_INVALID;
    *v_m = invert(c, dc_f);
    return GK_OK;
}

gk_status gk_tfg_cap_gain(const gk_tfg_cap *c, gk_real *g_f_per_m)
{
    if (!c || !g_f_per_m) return GK_E_NULL;
    if (!cap_valid(c)) return GK_E_NOT_INIT;
    *g_f_per_m = c->gain;
    return GK_OK;
}

gk_status gk_tfg_cap_fast_info(const gk_tfg_cap *c, uint32_t *n_terms, gk_real *err_m)
{
    if (!c || !n_terms || !err_m) return GK_E_NULL;
    if (!cap_valid(c)) return GK_E_NOT_INIT;
    *n_terms = c->nfast;
    *err_m = c->ferr;
    return GK_OK;
}

/* The fast path: inside the fitted range (|t| <= 1) the fit v = t sum_k cf[k] T_k(2t^2 - 1),
 * summed by Clenshaw's recurrence (n terms, validated by the caller) for both readouts in one
 * pass; a readout outside the range is inverted exactly. Returns v_L - v_R. */
static gk_real fast_diff(const gk_tfg_cap *c, uint32_t n, gk_real dcl_f, gk_real dcr_f)
{
    /* t = s/s_max (inv_q/s_max alone can overflow in float for a denormal eps_as) */
    const gk_real tl = (dcl_f * c->inv_q) * c->kt, tr = (dcr_f * c->inv_q) * c->kt;
    const gk_real *cf = c->cf;
    gk_real ul, ur, l1 = GK_R(0.0), l2 = GK_R(0.0), r1 = GK_R(0.0), r2 = GK_R(0.0);
    uint32_t k;
    if (!(GK_FABS(tl) <= GK_R(1.0)) || !(GK_FABS(tr) <= GK_R(1.0)))
        return invert(c, dcl_f) - invert(c, dcr_f);
    ul = GK_R(4.0) * tl * tl - GK_R(2.0);
    ur = GK_R(4.0) * tr * tr - GK_R(2.0);
    /* b_k = cf[k] + 2u b_{k+1} - b_{k+2}, k = n-1 .. 1, two steps per pass (b1 the latest,
     * b2 the one before; no register moves) */
    k = n - 1u;
    if (k & 1u) {
        l1 = cf[k];
        r1 = cf[k];
        k--;
    }
    for (; k > 0u; k -= 2u) {
        l2 = cf[k] + ul * l1 - l2;
        r2 = cf[k] + ur * r1 - r2;
        l1 = cf[k - 1u] + ul * l2 - l1;
        r1 = cf[k - 1u] + ur * r2 - r1;
    }
    return tl * (cf[0] + GK_R(0.5) * ul * l1 - l2) - tr * (cf[0] + GK_R(0.5) * ur * r1 - r2);
}

gk_status gk_tfg_cap_linearize(const gk_tfg_cap *c, gk_real dcl_f, gk_real dcr_f, gk_real *c_lin_f)
{
    gk_real out;
    uint32_t n;
    if (!c || !c_lin_f) return GK_E_NULL;
    if (!cap_valid(c)) return GK_E_NOT_INIT;
    n = c->nfast;
    if (n == 0u || n > GK_TFG_CAP_FAST_NMAX) return GK_E_NOT_INIT;
    /* both readouts finite exactly when h = dcl/2 - dcr/2 is (it cannot overflow); a real x
     * is finite exactly when x - x == 0 (one test each, no call) */
    {
        const gk_real h = GK_R(0.5) * dcl_f - GK_R(0.5) * dcr_f;
        if (!(h - h == GK_R(0.0))) return GK_E_INVALID;
    }
    out = c->gain * fast_diff(c, n, dcl_f, dcr_f);
    if (!(out - out == GK_R(0.0))) return GK_E_OVERFLOW;
    *c_lin_f = out;
    return GK_OK;
}
