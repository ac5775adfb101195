/*
 * tfg_demod.c - synchronous sense demodulator of a tuning-fork gyroscope.
 *
 * Structure (see include/gyrokit/tfg.h and tools/docs/tfg-demod.md):
 *   exact 64-bit phase accumulator; NCO path: the weight re-seeded from it (cos/sin without
 *   libm) every GK_TFG_NCO_RESEED samples and rotated by e^{jw} per sample; table path: fixed
 *   weights of one phase period -> mixing by 2cos/2sin -> integrate-and-dump over D samples ->
 *   order-N Butterworth at fs/D (trapezoidal state-variable sections, corner raised to cancel
 *   the boxcar droop at cutoff). Hot loops: one block loop per table-path input kind with the
 *   mixing inline, one shared block loop calling a small mixing loop per path and input kind,
 *   and the run-by-run code for partial blocks, external references and errors.
 */
#include "gyrokit/tfg.h"

#include "gk_internal.h"
#include "tfg_int.h"

#define TFG_NSEC_MAX ((GK_TFG_MAX_ORDER + 1) / 2)
/* outputs evaluated one by one (or grid points) by the settling search */
#define TFG_SETTLE_SCAN 4096u

#define TFG_TWO32 GK_R(4294967296.0)

/* Magic of a table-path instance (GK_MAGIC_TFG: NCO path). 28 of its 32 bits differ from
 * GK_MAGIC_TFG (no flipped bit turns one path into the other), none of the usual fill patterns,
 * and it is an immediate operand on Thumb-2 (the single-sample call compares it without a load). */
#define TFG_MAGIC_TAB 0xB8B8B8B8u
#if (GK_TFG_TABLE_MAX & (GK_TFG_TABLE_MAX - 1u)) != 0u
#error "GK_TFG_TABLE_MAX must be a power of two (the single-sample call masks its index)"
#endif

int gki_tfg_overlap(const void *a, size_t na, const void *b, size_t nb)
{
    const uintptr_t ua = (uintptr_t)a, ub = (uintptr_t)b;
    if (na == 0u || nb == 0u) return 0;
    return ua <= ub ? (ub - ua < na) : (ua - ub < nb);
}

/* Phase offset phi (rad) as turns * 2^64. */
static uint64_t phase_offset(gk_real phi)
{
    gk_real t = phi / GK_TWO_PI;
    gk_real hi, lo;
    uint32_t h, l;
    t -= GK_FLOOR(t);
    if (!(t >= GK_R(0.0)) || t >= GK_R(1.0)) t = GK_R(0.0);
    hi = GK_FLOOR(t * TFG_TWO32);
    lo = (t * TFG_TWO32 - hi) * TFG_TWO32;
    if (hi >= TFG_TWO32) hi = TFG_TWO32 - GK_R(1.0);
    if (lo < GK_R(0.0)) lo = GK_R(0.0);
    if (lo >= TFG_TWO32) lo = TFG_TWO32 - GK_R(1.0);
    h = (uint32_t)hi;
    l = (uint32_t)lo;
    return ((uint64_t)h << 32) | (uint64_t)l;
}

static void sincos_turns(uint64_t u, gk_real *pc, gk_real *ps);

/* sin(pi h) for h in [0, 0.5] (the callers' range; clamped to it) by the exact-reduction series
 * of sincos_turns() (h/2 turns; a few ulps): no libm sin, a shallower stack for the alias
 * search and the response. */
static gk_real sin_pi(gk_real h)
{
    gk_real c, s;
    if (!(h > GK_R(0.0))) return GK_R(0.0);
    if (h > GK_R(0.5)) h = GK_R(0.5);
    sincos_turns((uint64_t)(h * GK_R(9223372036854775808.0)), &c, &s); /* h 2^63 = (h/2) 2^64 */
    return s;
}

/* sin(pi h)/(pi h), by its series where pi h is so small that sin and its argument round alike
 * (and where it is subnormal, so that the ratio of two tiny quotients does not carry their
 * rounding); h in [0, 0.5]. */
static gk_real sinc_pi(gk_real h)
{
    const gk_real x = GK_PI * h;
    if (GK_FABS(x) < GK_R(1e-3)) {
        const gk_real x2 = x * x;
        return GK_R(1.0) - x2 / GK_R(6.0) * (GK_R(1.0) - x2 / GK_R(20.0));
    }
    return sin_pi(h) / x;
}

/* Boxcar (integrate-and-dump) magnitude |sin(pi f D/fs) / (D sin(pi f/fs))| at frac_u =
 * frac(f D/fs) folded to [0, 0.5], and r = f/fs in [0, 0.5]. Below the first null (r D <=
 * 0.5, no folding) it is formed as sinc(pi r D)/sinc(pi r): no quotient of two tiny numbers
 * (at subnormal f/fs the plain form loses most of its digits). */
static gk_real box_mag(gk_real frac_u, gk_real r, uint32_t D)
{
    gk_real den;
    if (D == 1u) return GK_R(1.0);
    if (r * (gk_real)D <= GK_R(0.5)) return sinc_pi(r * (gk_real)D) / sinc_pi(r);
    den = (gk_real)D * sin_pi(r);
    if (den == GK_R(0.0)) return GK_R(1.0);
    return sin_pi(frac_u) / den;
}

/* v^(2N) for 0 <= v <= 1 by N multiplications (no libm pow: a shallower stack for the alias
 * search; N <= GK_TFG_ORDER_MAX, a few ulps). */
static gk_real pow2n(gk_real v, int order)
{
    const gk_real v2 = v * v;
    gk_real r = v2;
    int k;
    for (k = 1; k < order && k < GK_TFG_ORDER_MAX; k++) r *= v2;
    return r;
}

/* log of the Butterworth magnitude 1/sqrt(1 + w^(2N)), overflow-free. */
static gk_real log_bw(gk_real w, int order)
{
    if (w <= GK_R(1.0)) return GK_R(-0.5) * GK_LOG1P(pow2n(w, order));
    return -(gk_real)order * GK_LOG(w) - GK_R(0.5) * GK_LOG1P(pow2n(GK_R(1.0) / w, order));
}

/* log|H| of the designed filter (decimation D, integrator gain g, order n) given the folded
 * fraction u = frac(f D/fs) in [0, 0.5] and f/fs folded to [0, 0.5]. Returns -GK_REAL_MAX on
 * a boxcar null. */
static gk_real log_response(uint32_t D, gk_real g, int n, gk_real frac_u, gk_real f_over_fs)
{
    gk_real b = box_mag(frac_u, f_over_fs, D);
    gk_real om, w;
    if (!(b > GK_R(0.0))) return -GK_REAL_MAX;
    om = GK_TAN(GK_PI * frac_u);
    w = GK_FABS(om) / g;
    if (!gk_finite(w)) return -GK_REAL_MAX;
    return GK_LOG(b) + log_bw(w, n);
}

/* log|H| at any baseband frequency f >= 0 given as f/fs (|H| is periodic in fs and even). */
static gk_real log_response_at(uint32_t D, gk_real g, int n, gk_real r)
{
    gk_real u;
    r -= GK_FLOOR(r);
    if (r > GK_R(0.5)) r = GK_R(1.0) - r;
    u = r * (gk_real)D;
    u -= GK_FLOOR(u);
    if (u > GK_R(0.5)) u = GK_R(1.0) - u;
    return log_response(D, g, n, u, r);
}

/* Alias-rejection search (see gk_tfg_demod_alias_check in tfg.h). */
#define TFG_ALIAS_GRID 9
#define TFG_ALIAS_GOLDEN 16
#define TFG_ALIAS_KMAX 7

/* Largest log|H| over baseband frequencies [a, b] (units of fs) on which |H| rises then falls
 * (or is monotone): grid, then golden-section refinement around the best grid point. */
static gk_real seg_max(uint32_t D, gk_real g, int n, gk_real a, gk_real b)
{
    const gk_real invphi = GK_R(0.6180339887498949);
    const gk_real h = (b - a) / (gk_real)(TFG_ALIAS_GRID - 1);
    gk_real best = -GK_REAL_MAX, lo, hi, x1, x2, f1, f2;
    int i, ib = 0;
    for (i = 0; i < TFG_ALIAS_GRID; i++) {
        const gk_real x = (i == TFG_ALIAS_GRID - 1) ? b : a + h * (gk_real)i;
        const gk_real l = log_response_at(D, g, n, x);
        if (l > best) {
            best = l;
            ib = i;
        }
    }
    lo = ib > 0 ? a + h * (gk_real)(ib - 1) : a;
    hi = ib < TFG_ALIAS_GRID - 1 ? a + h * (gk_real)(ib + 1) : b;
    x1 = hi - invphi * (hi - lo);
    x2 = lo + invphi * (hi - lo);
    f1 = log_response_at(D, g, n, x1);
    f2 = log_response_at(D, g, n, x2);
    for (i = 0; i < TFG_ALIAS_GOLDEN; i++) {
        if (f1 > best) best = f1;
        if (f2 > best) best = f2;
        if (f1 >= f2) {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - invphi * (hi - lo);
            f1 = log_response_at(D, g, n, x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + invphi * (hi - lo);
            f2 = log_response_at(D, g, n, x2);
        }
    }
    if (f1 > best) best = f1;
    if (f2 > best) best = f2;
    return best;
}

/* Candidate alias order i of 7: the two lowest and highest of the band's range, D - 1..D + 1. */
static gk_real alias_k(int i, gk_real klo, gk_real khi, uint32_t D)
{
    if (i < 2) return klo + (gk_real)i;
    if (i < 4) return khi - (gk_real)(3 - i);
    return (gk_real)D + (gk_real)(i - 5);
}

/* Alias-rejection figure (dB, capped at GK_TFG_ALIAS_DB_MAX) of the product bands
 * [c - bw - band rt, c + bw + band rt], c = band f0 (band 1, 2; rt the retune range); all
 * frequencies in units of fs. */
static GK_NOINLINE gk_real alias_db(uint32_t D, gk_real g, int n, gk_real f0, gk_real fc,
                                    gk_real bw, gk_real rt)
{
    const gk_real fo = GK_R(1.0) / (gk_real)D; /* output rate / fs */
    gk_real worst = -GK_REAL_MAX, db;
    int band;
    for (band = 1; band <= 2; band++) {
        const gk_real c = (gk_real)band * f0, hw = bw + (gk_real)band * rt;
        const gk_real lo = c - hw, hi = c + hw;
        const gk_real klo_r = GK_CEIL((lo - fc) / fo), khi_r = GK_FLOOR((hi + fc) / fo);
        int i, j;
        if (!(khi_r >= klo_r)) continue;
        /* the boxcar is weakest next to the ends of the k range and next to fs (k = D) */
        for (i = 0; i < TFG_ALIAS_KMAX; i++) {
            const gk_real k = alias_k(i, klo_r, khi_r, D), kf = k * fo;
            gk_real a = kf - fc, b = kf + fc;
            int dup = 0;
            if (k < klo_r || k > khi_r || k < GK_R(0.0)) continue;
            for (j = 0; j < i; j++) dup |= (alias_k(j, klo_r, khi_r, D) == k);
            if (dup) continue;
            if (a < lo) a = lo;
            if (b > hi) b = hi;
            if (!(b >= a)) continue;
            /* each side of k fout: boxcar rising from its null, Butterworth falling */
            if (a < kf) {
                const gk_real e = b < kf ? b : kf, l = seg_max(D, g, n, a, e);
                if (l > worst) worst = l;
            }
            if (b > kf) {
                const gk_real s0 = a > kf ? a : kf, l = seg_max(D, g, n, s0, b);
                if (l > worst) worst = l;
            }
        }
    }
    if (worst <= -GK_REAL_MAX) return (gk_real)GK_TFG_ALIAS_DB_MAX;
    db = GK_R(-8.685889638065036) * worst; /* -20 log10 e * ln|H| */
    if (!(db < (gk_real)GK_TFG_ALIAS_DB_MAX)) db = (gk_real)GK_TFG_ALIAS_DB_MAX;
    if (db < GK_R(0.0)) db = GK_R(0.0);
    return db;
}

/* Sine and cosine terms of the series on [0, pi/4]: the first left out is below 2^-30 (float)
 * and 2^-62 (double) relative. */
#ifdef GK_REAL_FLOAT
#define TFG_SC_TERMS 5
#define TFG_MANT_DIG 24
#else
#define TFG_SC_TERMS 9
#define TFG_MANT_DIG 53
#endif

/* cos and sin of the phase u (turns * 2^64). The reduction is exact (the octant is the top three
 * bits, the angle within it measured from its nearer end), then the series of cos and sin on
 * [0, pi/4] in nested form, x (1 - x^2/(2 3) (1 - x^2/(4 5) (...))) and 1 - x^2/(1 2) (1 - ...);
 * a few ulps. Bounded, no libm. */
static void sincos_turns(uint64_t u, gk_real *pc, gk_real *ps)
{
    const uint64_t eighth = (uint64_t)1 << 61;
    const uint32_t oct = (uint32_t)(u >> 61);
    uint64_t f = u & (eighth - 1u);
    gk_real x, x2, tc = GK_R(1.0), ts = GK_R(1.0), c, s;
    int k;
    if (oct & 1u) f = eighth - f;
    /* x = f pi/4 / 2^61 */
    x = ((gk_real)(uint32_t)(f >> 32) * GK_R(4294967296.0) + (gk_real)(uint32_t)f) *
        GK_R(3.4061215800865545e-19);
    x2 = x * x;
    for (k = TFG_SC_TERMS; k >= 1; k--) {
        ts = GK_R(1.0) - x2 * ts / (gk_real)((2 * k) * (2 * k + 1));
        tc = GK_R(1.0) - x2 * tc / (gk_real)((2 * k - 1) * (2 * k));
    }
    s = x * ts;
    c = tc;
    if ((oct + 1u) & 2u) {
        /* octants 1, 2, 5, 6: cos and sin swap */
        const gk_real t = c;
        c = s;
        s = t;
    }
    *pc = (oct - 2u) < 4u ? -c : c; /* octants 2..5 */
    *ps = oct >= 4u ? -s : s;       /* octants 4..7 */
}

/* c^2 + s^2 - 1 to the rounding of the result, for |c|, |s| <= 1 near the unit circle: exact
 * squares by Veltkamp splitting and Dekker's product, sums exact by Sterbenz's lemma. */
static gk_real norm_err(gk_real c, gk_real s)
{
#ifdef GK_REAL_FLOAT
    const gk_real split = GK_R(4097.0);
#else
    const gk_real split = GK_R(134217729.0);
#endif
    gk_real v[2], p[2], e[2];
    int k;
    v[0] = c;
    v[1] = s;
    for (k = 0; k < 2; k++) {
        const gk_real t = split * v[k], hi = t - (t - v[k]), lo = v[k] - hi;
        p[k] = v[k] * v[k];
        e[k] = ((hi * hi - p[k]) + GK_R(2.0) * hi * lo) + lo * lo;
    }
    k = p[0] >= p[1] ? 0 : 1;
    return ((p[k] - GK_R(1.0)) + p[1 - k]) + (e[0] + e[1]);
}

/* NCO path: the factor the gain is divided by so that the mean magnitude of the weights over a
 * segment is 1. The rotation (cr, sr) is rounded, of magnitude m = 1 + O(ulp); the weight
 * j samples after a re-seed has magnitude m^j, whose mean over j = 0 .. L-1 is
 * 1 + (L - 1)/2 (m - 1) to O((m - 1)^2) (for float, up to ~1e-6). */
static gk_real nco_mean_gain(gk_real cr, gk_real sr)
{
    return GK_R(1.0) + GK_R(0.25) * (gk_real)(GK_TFG_NCO_RESEED - 1u) * norm_err(cr, sr);
}

/* NCO path: the weight of the first sample of the current segment, from the exact accumulator. */
static void nco_seed(const gk_tfg_demod *d, gk_real *c, gk_real *s)
{
    sincos_turns(d->seg.ph, c, s);
}

/* Pre-warped integrator gain of the droop-compensated Butterworth (all sections share it):
 * |B(fc)|^2 / (1 + (g/g')^(2N)) = 1/2  =>  g' = g * (2 b^2 - 1)^(-1/(2N)). */
static gk_real corner_gain(gk_real fs, gk_real fc, uint32_t D, int n)
{
    gk_real fout = fs / (gk_real)D;
    gk_real g = GK_TAN(GK_PI * fc / fout);
    if (D > 1u) {
        gk_real b = box_mag(fc / fout, fc / fs, D);
        g = g * GK_POW(GK_R(2.0) * b * b - GK_R(1.0), GK_R(-1.0) / (gk_real)(2 * n));
    }
    return g;
}

/* Section coefficients for order n and gain g (validated by the caller). */
static void design(gk_tfg_demod *d, int n, gk_real g)
{
    int k, ns = 0;
    for (k = 1; k <= n / 2; k++) {
        gk_real r = GK_SIN((gk_real)(2 * k - 1) * GK_PI / (gk_real)(2 * n)); /* damping */
        gk_tfg_section *s = &d->sec[ns++];
        s->k = GK_R(2.0) * r + g;
        s->h = GK_R(1.0) / (GK_R(1.0) + GK_R(2.0) * r * g + g * g);
    }
    d->nsec2 = (uint8_t)ns;
    if (n % 2) {
        gk_tfg_section *s = &d->sec[ns++];
        s->k = GK_R(0.0);
        s->h = g / (GK_R(1.0) + g);
    }
    d->nsec = (uint8_t)ns;
}

/* Settling search (see tfg.h). One pole per conjugate pair (imaginary part >= 0), its
 * residue times its multiplicity, log of the z-plane pole. */
typedef struct tfg_settle {
    gk_real lr[TFG_NSEC_MAX], li[TFG_NSEC_MAX]; /* log p_i */
    gk_real rr[TFG_NSEC_MAX], ri[TFG_NSEC_MAX]; /* m_i R_i */
    int np;
} tfg_settle;

/* y[k] - 1 = sum_i Re(m_i R_i exp(k log p_i)) in closed form. */
static gk_real settle_err(const tfg_settle *t, gk_real k)
{
    gk_real e = GK_R(0.0);
    int i;
    for (i = 0; i < t->np; i++) {
        const gk_real m = GK_EXP(k * t->lr[i]), a = k * t->li[i];
        e += m * (t->rr[i] * GK_COS(a) - t->ri[i] * GK_SIN(a));
    }
    return e;
}

/* Pole j (0 .. n-1) of the normalised analog Butterworth of order n: the pairs
 * -sin(th) +- i cos(th), th = (2q + 1) pi/(2n), q = j/2 (+ for even j), then -1 for odd n. */
static void bw_pole(int n, int j, gk_real *re, gk_real *im)
{
    const gk_real th = (gk_real)(2 * (j / 2) + 1) * GK_PI / (gk_real)(2 * n);
    if (j >= 2 * (n / 2)) {
        *re = GK_R(-1.0);
        *im = GK_R(0.0);
        return;
    }
    *re = -GK_SIN(th);
    *im = (j & 1) ? -GK_COS(th) : GK_COS(th);
}

/* Number of outputs K after which the designed step response stays within tol of 1 (see
 * tfg.h). Returns 0 when the search bound exceeds GK_TFG_SETTLE_MAX (or is not finite). */
static GK_NOINLINE int settle_count(gk_real g, int n, gk_real tol, uint32_t *k_out)
{
    gk_real env = GK_R(0.0), lam = -GK_REAL_MAX, kup_r;
    tfg_settle t;
    uint32_t kup, stride, npts, m, last = 0u, lo, hi;
    int i, j, found = 0;
    t.np = 0;
    for (i = 0; i < n; i++) {
        gk_real sr, si, pr, pim, den, mult, x1, x2;
        bw_pole(n, i, &sr, &si);
        if (si < GK_R(0.0)) continue; /* the conjugate of the previous pole */
        /* P = s (1 - g s) prod_{j != i} (s - s_j) */
        pr = sr * (GK_R(1.0) - g * sr) + g * si * si;
        pim = si * (GK_R(1.0) - g * sr) - g * sr * si;
        for (j = 0; j < n; j++) {
            gk_real qr, qi, nr;
            if (j == i) continue;
            bw_pole(n, j, &qr, &qi);
            qr = sr - qr;
            qi = si - qi;
            nr = pr * qr - pim * qi;
            pim = pr * qi + pim * qr;
            pr = nr;
        }
        den = pr * pr + pim * pim;
        if (!(den > GK_R(0.0)) || !gk_finite(den)) return 0;
        mult = si > GK_R(0.0) ? GK_R(2.0) : GK_R(1.0);
        t.rr[t.np] = mult * pr / den;
        t.ri[t.np] = -mult * pim / den;
        /* log p = log(1 + g s) - log(1 - g s) */
        x1 = GK_R(2.0) * g * sr + g * g * (sr * sr + si * si);
        x2 = GK_R(-2.0) * g * sr + g * g * (sr * sr + si * si);
        t.lr[t.np] = x1 > GK_R(-1.0) ? GK_R(0.5) * (GK_LOG1P(x1) - GK_LOG1P(x2)) : GK_R(-80.0);
        t.li[t.np] = GK_ATAN2(g * si, GK_R(1.0) + g * sr) + GK_ATAN2(g * si, GK_R(1.0) - g * sr);
        if (!gk_finite(t.rr[t.np]) || !gk_finite(t.ri[t.np]) || !(t.lr[t.np] < GK_R(0.0))) return 0;
        env += GK_HYPOT(t.rr[t.np], t.ri[t.np]);
        if (t.lr[t.np] > lam) lam = t.lr[t.np];
        t.np++;
    }
    *k_out = 0u;
    /* |y[k] - 1| <= env exp(k lam) <= tol for k >= kup */
    if (env <= tol) return 1;
    kup_r = GK_CEIL(GK_LOG(env / tol) / -lam);
    if (!(kup_r <= (gk_real)GK_TFG_SETTLE_MAX)) return 0;
    kup = kup_r < GK_R(1.0) ? 1u : (uint32_t)kup_r;
    stride = kup <= TFG_SETTLE_SCAN ? 1u : (kup + TFG_SETTLE_SCAN - 1u) / TFG_SETTLE_SCAN;
    npts = (kup + stride - 1u) / stride; /* grid points 0, stride, .. below kup */
    for (m = 0u; m < npts; m++) {
        if (GK_FABS(settle_err(&t, (gk_real)m * (gk_real)stride)) > tol) {
            last = m;
            found = 1;
        }
    }
    if (!found) return 1;
    /* |e| > tol at lo, <= tol at hi (hi = kup is within the envelope bound) */
    lo = last * stride;
    hi = lo + stride < kup ? lo + stride : kup;
    while (hi - lo > 1u) {
        const uint32_t mid = lo + (hi - lo) / 2u;
        if (GK_FABS(settle_err(&t, (gk_real)mid)) > tol)
            lo = mid;
        else
            hi = mid;
    }
    *k_out = hi;
    return 1;
}

/* The magic tells the path too (the single-sample call's one test): GK_MAGIC_TFG on the NCO
 * path, TFG_MAGIC_TAB on the table path. */
static uint32_t path_magic(uint8_t path)
{
    return path == (uint8_t)GK_TFG_PATH_TABLE ? TFG_MAGIC_TAB : GK_MAGIC_TFG;
}

static void clear_state(gk_tfg_demod *d)
{
    int k;
    d->acc_i = GK_R(0.0);
    d->acc_q = GK_R(0.0);
    d->blk_left = d->decim;
    d->seg_off = 0u;
    d->n_done = 0u;
    if (d->path == (uint8_t)GK_TFG_PATH_NCO) {
        d->seg.ph = d->ph0;
        nco_seed(d, &d->pr, &d->pi);
    }
    for (k = 0; k < (int)d->nsec; k++) {
        d->sec[k].s1[0] = d->sec[k].s1[1] = GK_R(0.0);
        d->sec[k].s2[0] = d->sec[k].s2[1] = GK_R(0.0);
    }
}

gk_status gk_tfg_demod_config_default(gk_tfg_demod_config *cfg)
{
    if (!cfg) return GK_E_NULL;
    cfg->fs_hz = GK_R(0.0);
    cfg->f0_hz = GK_R(0.0);
    cfg->phase_rad = GK_R(0.0);
    cfg->cutoff_hz = (gk_real)GK_TFG_CUTOFF_DEFAULT_HZ;
    cfg->order = GK_TFG_ORDER_DEFAULT;
    cfg->decim = 1u;
    cfg->scale = GK_R(1.0);
    cfg->settle_tol = (gk_real)GK_TFG_SETTLE_TOL_DEFAULT;
    cfg->input_bw_hz = GK_R(0.0);
    cfg->retune_hz = GK_R(0.0);
    cfg->alias_floor_db = (gk_real)GK_TFG_ALIAS_FLOOR_DEFAULT_DB;
    cfg->work = NULL;
    cfg->work_len = 0u;
    return GK_OK;
}

/* What init derives from a configuration. */
typedef struct tfg_derived {
    gk_real g, gain, atten_db;
    uint64_t inc, inc_lo, inc_hi;
    uint32_t nset;
    uint32_t tab_T; /* table period (samples), 0: none */
} tfg_derived;

/* Smallest multiple T of D, T <= GK_TFG_TABLE_MAX, with T inc a whole number of turns within
 * the accumulator's resolution (|T inc mod 2^64| <= T/2 + 1: the exact f0/fs is K/T), or 0. */
static uint32_t table_period(uint64_t inc, uint32_t D)
{
    uint32_t T;
    if (D > GK_TFG_TABLE_MAX) return 0u;
    for (T = D; T <= GK_TFG_TABLE_MAX; T += D) {
        const uint64_t r = inc * (uint64_t)T;
        const uint64_t dev = (r & ((uint64_t)1 << 63)) ? (~r) + 1u : r;
        if (dev <= (uint64_t)(T / 2u + 1u)) return T;
    }
    return 0u;
}

/* Every check of init; on success the derived values. atten_db is set whenever the fields the
 * alias figure needs are valid (NaN before). Returns GK_OK or GK_E_CONFIG. */
/* The field checks and the filter design of check_config() (its own frame, so that the alias
 * and settling searches below do not stack on it). Sets *bw_out, the input bandwidth. */
static GK_NOINLINE gk_status check_fields(const gk_tfg_demod_config *cfg, tfg_derived *o,
                                          gk_real *bw_out)
{
    gk_real fout, bw;
    uint32_t D;
    /* every field finite: v - v is 0 for a finite v and NaN otherwise, and a sum with a NaN
     * is NaN (no term overflows) */
    if (!((cfg->fs_hz - cfg->fs_hz) + (cfg->f0_hz - cfg->f0_hz) +
              (cfg->phase_rad - cfg->phase_rad) + (cfg->cutoff_hz - cfg->cutoff_hz) +
              (cfg->scale - cfg->scale) + (cfg->settle_tol - cfg->settle_tol) +
              (cfg->input_bw_hz - cfg->input_bw_hz) + (cfg->alias_floor_db - cfg->alias_floor_db) +
              (cfg->retune_hz - cfg->retune_hz) ==
          GK_R(0.0)))
        return GK_E_CONFIG;
    if (!(cfg->fs_hz > GK_R(0.0)) || !(cfg->f0_hz > GK_R(0.0)) ||
        !(cfg->f0_hz < GK_R(0.5) * cfg->fs_hz) || !(cfg->cutoff_hz > GK_R(0.0)))
        return GK_E_CONFIG;
    if (cfg->order < GK_TFG_ORDER_MIN || cfg->order > GK_TFG_MAX_ORDER) return GK_E_CONFIG;
    if (cfg->decim < 1u || cfg->decim > GK_TFG_DECIM_MAX) return GK_E_CONFIG;
    if (cfg->scale == GK_R(0.0)) return GK_E_CONFIG;
    if (!(cfg->settle_tol > GK_R(0.0)) || !(cfg->settle_tol <= (gk_real)GK_TFG_SETTLE_TOL_MAX))
        return GK_E_CONFIG;
    if (!(cfg->alias_floor_db >= GK_R(0.0)) ||
        !(cfg->alias_floor_db <= (gk_real)GK_TFG_ALIAS_DB_MAX))
        return GK_E_CONFIG;
    D = cfg->decim;
    fout = cfg->fs_hz / (gk_real)D;
    if (!(cfg->cutoff_hz < cfg->f0_hz)) return GK_E_CONFIG;
    /* passband in the lower half of the output band: boxcar droop at the cutoff >= 0.9 */
    if (!(cfg->cutoff_hz < GK_R(0.25) * fout)) return GK_E_CONFIG;
    bw = cfg->input_bw_hz == GK_R(0.0) ? cfg->cutoff_hz : cfg->input_bw_hz;
    if (!(bw > GK_R(0.0)) || !(bw < cfg->f0_hz)) return GK_E_CONFIG;
    /* the retune range keeps the reference above the input band and below fs/2 */
    if (!(cfg->retune_hz >= GK_R(0.0)) || !(cfg->f0_hz - cfg->retune_hz > bw) ||
        !(cfg->f0_hz + cfg->retune_hz < GK_R(0.5) * cfg->fs_hz))
        return GK_E_CONFIG;
    o->inc = gki_phase_increment(cfg->f0_hz, cfg->fs_hz);
    o->inc_lo = gki_phase_increment(cfg->f0_hz - cfg->retune_hz, cfg->fs_hz);
    o->inc_hi = gki_phase_increment(cfg->f0_hz + cfg->retune_hz, cfg->fs_hz);
    if (o->inc == 0u || o->inc_lo == 0u) return GK_E_CONFIG;
    o->g = corner_gain(cfg->fs_hz, cfg->cutoff_hz, D, cfg->order);
    o->gain = GK_R(2.0) * cfg->scale / (gk_real)D;
    if (!gk_finite(o->g) || !(o->g > GK_R(0.0)) || !gk_finite(o->gain) || !(o->gain != GK_R(0.0)))
        return GK_E_CONFIG;
    *bw_out = bw;
    return GK_OK;
}

static gk_status check_config(const gk_tfg_demod_config *cfg, tfg_derived *o)
{
    gk_real bw = GK_R(0.0);
    gk_status st;
    o->atten_db = (gk_real)NAN;
    st = check_fields(cfg, o, &bw);
    if (st != GK_OK) return st;
    /* the alias rule: every mixing product that folds into the passband is attenuated by at
     * least alias_floor_db by the designed response */
    o->atten_db =
        alias_db(cfg->decim, o->g, cfg->order, cfg->f0_hz / cfg->fs_hz, cfg->cutoff_hz / cfg->fs_hz,
                 bw / cfg->fs_hz, cfg->retune_hz / cfg->fs_hz);
    if (!(o->atten_db >= cfg->alias_floor_db)) return GK_E_CONFIG;
    if (!settle_count(o->g, cfg->order, cfg->settle_tol, &o->nset)) return GK_E_CONFIG;
    if (cfg->work_len > 0u && !cfg->work) return GK_E_CONFIG;
    o->tab_T = table_period(o->inc, cfg->decim);
    return GK_OK;
}

gk_status gk_tfg_demod_work_len(const gk_tfg_demod_config *cfg, size_t *len)
{
    tfg_derived o;
    gk_status st;
    if (!cfg || !len) return GK_E_NULL;
    st = check_config(cfg, &o);
    if (st != GK_OK) return st;
    *len = o.tab_T ? (size_t)GK_TFG_WORK_LEN(o.tab_T, cfg->decim) : 0u;
    return GK_OK;
}

/* Fill the mixing table (T (cos, sin) pairs of the phase ph0 + j inc) and the per-block sums
 * (summed in sample order, as the offset correction of the integer calls uses them). */
static void fill_table(gk_real *w, uint32_t T, uint32_t D, uint64_t ph0, uint64_t inc)
{
    uint32_t j, b;
    for (j = 0; j < T; j++) {
        sincos_turns(ph0 + inc * (uint64_t)j, &w[2u * j], &w[2u * j + 1u]);
    }
    for (b = 0; b < T / D; b++) {
        gk_real sc = GK_R(0.0), ss = GK_R(0.0);
        for (j = b * D; j < (b + 1u) * D; j++) {
            sc += w[2u * j];
            ss += w[2u * j + 1u];
        }
        w[2u * T + 2u * b] = sc;
        w[2u * T + 2u * b + 1u] = ss;
    }
}

gk_status gk_tfg_demod_alias_check(const gk_tfg_demod_config *cfg, gk_real *atten_db)
{
    tfg_derived o;
    gk_status st;
    if (!cfg || !atten_db) return GK_E_NULL;
    st = check_config(cfg, &o);
    *atten_db = o.atten_db;
    return st;
}

/* Build the instance in place from a validated configuration (its own frame: init's stays
 * small while the searches of check_config() run below it). wneed: the work buffer's length
 * (table path) or 0. */
static GK_NOINLINE void build(gk_tfg_demod *d, const gk_tfg_demod_config *cfg,
                              const tfg_derived *po, size_t wneed)
{
    const tfg_derived o = *po;
    uint64_t inc;
    uint32_t D;
    gk_real g, gain;
    D = cfg->decim;
    inc = o.inc;
    g = o.g;
    gain = o.gain;

    /* everything validated: build the instance in place */
    d->fs_hz = cfg->fs_hz;
    d->decim = D;
    d->order = (uint8_t)cfg->order;
    d->path = (uint8_t)(wneed ? GK_TFG_PATH_TABLE : GK_TFG_PATH_NCO);
    d->settle_n = o.nset;
    d->inc = inc;
    d->inc_lo = o.inc_lo;
    d->inc_hi = o.inc_hi;
    d->ph0 = phase_offset(cfg->phase_rad);
    sincos_turns(inc, &d->cr, &d->sr);
    d->g = g;
    d->gain0 = gain;
    d->gain = gain;
    if (!wneed) {
        const gk_real gc = gain / nco_mean_gain(d->cr, d->sr);
        if (gk_finite(gc) && gc != GK_R(0.0)) d->gain = gc;
    }
    d->seg_len = GK_TFG_NCO_RESEED;
    d->pr = d->pi = GK_R(0.0);
    if (wneed) {
        /* table path: the segment is the table period */
        fill_table(cfg->work, o.tab_T, D, d->ph0, inc);
        d->seg.tab = cfg->work;
        d->seg_len = o.tab_T;
    }
    {
        /* sections beyond the designed ones are unused, but *d is fully rewritten */
        int k;
        for (k = 0; k < (GK_TFG_MAX_ORDER + 1) / 2; k++) {
            d->sec[k].k = d->sec[k].h = GK_R(0.0);
            d->sec[k].s1[0] = d->sec[k].s1[1] = GK_R(0.0);
            d->sec[k].s2[0] = d->sec[k].s2[1] = GK_R(0.0);
        }
    }
    design(d, cfg->order, g);
    d->magic = path_magic(d->path);
    clear_state(d);
}

gk_status gk_tfg_demod_init(gk_tfg_demod *d, const gk_tfg_demod_config *cfg)
{
    tfg_derived o;
    gk_status st;
    size_t wneed = 0u;
    if (!d || !cfg) return GK_E_NULL;
    if (gki_tfg_overlap(d, sizeof *d, cfg, sizeof *cfg)) return GK_E_ALIAS;
    st = check_config(cfg, &o);
    if (st != GK_OK) return st;
    if (o.tab_T) wneed = (size_t)GK_TFG_WORK_LEN(o.tab_T, cfg->decim);
    if (cfg->work && wneed > 0u && cfg->work_len >= wneed) {
        /* the table path: the work buffer must not overlap the instance or the config */
        const size_t wb = wneed * sizeof(gk_real);
        if (gki_tfg_overlap(cfg->work, wb, d, sizeof *d) ||
            gki_tfg_overlap(cfg->work, wb, cfg, sizeof *cfg))
            return GK_E_ALIAS;
    } else {
        wneed = 0u;
    }
    /* everything validated */
    build(d, cfg, &o, wneed);
    return GK_OK;
}

static int valid(const gk_tfg_demod *d)
{
    return d->magic == GK_MAGIC_TFG || d->magic == TFG_MAGIC_TAB;
}

/* valid() plus what processing divides by and indexes with, as init left it. */
static int intact(const gk_tfg_demod *d)
{
    const uint32_t D = d->decim;
    if (!valid(d) || d->magic != path_magic(d->path) || D < 1u || D > GK_TFG_DECIM_MAX) return 0;
    if (d->blk_left < 1u || d->blk_left > D || d->seg_off >= d->seg_len) return 0;
    if (d->nsec > TFG_NSEC_MAX || d->nsec2 > d->nsec || d->n_done > d->settle_n) return 0;
    if (d->path == (uint8_t)GK_TFG_PATH_TABLE)
        return d->seg.tab != NULL && d->seg_len <= GK_TFG_TABLE_MAX && d->seg_len % D == 0u &&
               d->seg_off % D == D - d->blk_left;
    return d->path == (uint8_t)GK_TFG_PATH_NCO && d->seg_len == GK_TFG_NCO_RESEED;
}

gk_status gk_tfg_demod_reset(gk_tfg_demod *d)
{
    if (!d) return GK_E_NULL;
    if (!intact(d)) return GK_E_NOT_INIT;
    clear_state(d);
    return GK_OK;
}

gk_status gk_tfg_demod_mode(const gk_tfg_demod *d, gk_tfg_demod_path *path)
{
    if (!d || !path) return GK_E_NULL;
    if (!valid(d) || d->path > (uint8_t)GK_TFG_PATH_TABLE) return GK_E_NOT_INIT;
    *path = (gk_tfg_demod_path)d->path;
    return GK_OK;
}

/* Retune to f0_hz; the phase of the next sample is *ph_next, or (NULL) the current one. */
static gk_status retune(gk_tfg_demod *d, gk_real f0_hz, const uint64_t *ph_next)
{
    uint64_t inc, ph;
    gk_real cr, sr, gc;
    if (!(f0_hz > GK_R(0.0)) || !(f0_hz < GK_R(0.5) * d->fs_hz)) return GK_E_RANGE;
    inc = gki_phase_increment(f0_hz, d->fs_hz);
    if (inc < d->inc_lo || inc > d->inc_hi) return GK_E_RANGE;
    /* the phase of the next sample (table path: the table's phase at its offset) */
    ph = (d->path == (uint8_t)GK_TFG_PATH_TABLE ? d->ph0 : d->seg.ph) +
         d->inc * (uint64_t)d->seg_off;
    if (ph_next == NULL && inc == d->inc) return GK_OK;
    if (ph_next != NULL) ph = *ph_next;
    sincos_turns(inc, &cr, &sr);
    gc = d->gain0 / nco_mean_gain(cr, sr);
    if (!gk_finite(gc) || gc == GK_R(0.0)) return GK_E_RANGE;
    d->inc = inc;
    d->cr = cr;
    d->sr = sr;
    d->gain = gc;
    d->path = (uint8_t)GK_TFG_PATH_NCO;
    d->magic = GK_MAGIC_TFG;
    d->seg_len = GK_TFG_NCO_RESEED;
    d->seg_off = 0u;
    d->seg.ph = ph;
    nco_seed(d, &d->pr, &d->pi);
    return GK_OK;
}

gk_status gk_tfg_demod_retune(gk_tfg_demod *d, gk_real f0_hz)
{
    if (!d) return GK_E_NULL;
    if (!intact(d)) return GK_E_NOT_INIT;
    if (!gk_finite(f0_hz)) return GK_E_INVALID;
    return retune(d, f0_hz, NULL);
}

gk_status gk_tfg_demod_retune_phase(gk_tfg_demod *d, gk_real f0_hz, gk_real turns)
{
    uint64_t ph;
    gk_real fr;
    if (!d) return GK_E_NULL;
    if (!intact(d)) return GK_E_NOT_INIT;
    if (!gk_finite(f0_hz) || !gk_finite(turns)) return GK_E_INVALID;
    fr = turns - GK_FLOOR(turns); /* [0, 1]; 1 only by rounding of a tiny negative turns */
    ph = (fr < GK_R(1.0)) ? (uint64_t)(fr * GKI_TWO64) : 0u;
    return retune(d, f0_hz, &ph);
}

gk_status gk_tfg_adc_default(gk_tfg_adc *adc)
{
    if (!adc) return GK_E_NULL;
    adc->scale = GK_R(1.0);
    adc->offset = GK_R(0.0);
    adc->code_min = -32768;
    adc->code_max = 32767;
    adc->count_clip = 1;
    return GK_OK;
}

gk_status gk_tfg_demod_settling(const gk_tfg_demod *d, uint32_t *n_outputs)
{
    if (!d || !n_outputs) return GK_E_NULL;
    if (!valid(d)) return GK_E_NOT_INIT;
    *n_outputs = d->settle_n;
    return GK_OK;
}

gk_status gk_tfg_demod_output_rate(const gk_tfg_demod *d, gk_real *fout_hz)
{
    if (!d || !fout_hz) return GK_E_NULL;
    if (!valid(d) || d->decim < 1u) return GK_E_NOT_INIT;
    *fout_hz = d->fs_hz / (gk_real)d->decim;
    return GK_OK;
}

gk_status gk_tfg_demod_response(const gk_tfg_demod *d, gk_real f_hz, gk_real *mag)
{
    gk_real u, l;
    if (!d || !mag) return GK_E_NULL;
    if (!valid(d) || d->decim < 1u || d->order < GK_TFG_ORDER_MIN || d->order > GK_TFG_MAX_ORDER ||
        !(d->fs_hz > GK_R(0.0)))
        return GK_E_NOT_INIT;
    if (!gk_finite(f_hz)) return GK_E_INVALID;
    if (f_hz < GK_R(0.0) || f_hz > GK_R(0.5) * d->fs_hz) return GK_E_RANGE;
    u = f_hz * (gk_real)d->decim / d->fs_hz;
    u -= GK_FLOOR(u);
    if (u > GK_R(0.5)) u = GK_R(1.0) - u;
    l = log_response(d->decim, d->g, (int)d->order, u, f_hz / d->fs_hz);
    *mag = (l <= -GK_REAL_MAX) ? GK_R(0.0) : GK_EXP(l);
    return GK_OK;
}

/* A (rate, quad) pair: passed and returned in FPU registers by the hard-float ABIs. */
typedef struct tfg_pair {
    gk_real i, q;
} tfg_pair;

/* Butterworth cascade on one decimated (rate, quad) pair, both channels per section in
 * registers: second-order TPT state-variable sections, then the first-order one when the
 * order is odd. */
static GK_NOINLINE tfg_pair lowpass(gk_tfg_demod *d, tfg_pair u)
{
    gk_tfg_section *s = d->sec;
    gk_tfg_section *const end2 = d->sec + d->nsec2;
    const gk_real g = d->g;
    gk_real ui = u.i, uq = u.q;
    for (; s < end2; s++) {
        const gk_real kk = s->k, h = s->h;
        const gk_real a1 = s->s1[0], a2 = s->s2[0], b1 = s->s1[1], b2 = s->s2[1];
        const gk_real hp = (ui - kk * a1 - a2) * h, hq = (uq - kk * b1 - b2) * h;
        const gk_real vp = g * hp, vq = g * hq;
        const gk_real bp = vp + a1, bq = vq + b1;
        const gk_real wp = g * bp, wq = g * bq;
        ui = wp + a2;
        uq = wq + b2;
        s->s1[0] = bp + vp;
        s->s1[1] = bq + vq;
        s->s2[0] = ui + wp;
        s->s2[1] = uq + wq;
    }
    if (d->nsec > d->nsec2) {
        const gk_real h = s->h, a1 = s->s1[0], b1 = s->s1[1];
        const gk_real vp = (ui - a1) * h, vq = (uq - b1) * h;
        ui = vp + a1;
        uq = vq + b1;
        s->s1[0] = ui + vp;
        s->s1[1] = uq + vq;
    }
    u.i = ui;
    u.q = uq;
    return u;
}

/* Filter-input limit: keeps the Butterworth states far from overflow. */
#define TFG_U_MAX (GK_REAL_MAX / GK_R(1048576.0))
/* The one test of a block's filter input: false for NaN/Inf and for |ui| + |uq| above the
 * limit. */
#define TFG_U_OK(ui, uq) (GK_FABS(ui) + GK_FABS(uq) <= TFG_U_MAX)
/* Filter input of a block from its mixing sum a: times the gain gs, less offb times the block's
 * weight sum sm (integer input on the table path; offb 0 otherwise, and then not formed). */
#define TFG_FLUSH(a, offb, sm, gs) ((offb) == GK_R(0.0) ? (a) * (gs) : ((a) - (offb) * (sm)) * (gs))
/* (a - a) + (b - b) is 0 for finite a, b and NaN otherwise (never overflows) */
#define TFG_FINITE2(a, b) (((a) - (a)) + ((b) - (b)) == GK_R(0.0))

/* The samples of a block call and how they are mixed: one small mixing loop per path and input
 * kind (fn), shared block, filter and bookkeeping code. A mixing loop adds m samples x[] times
 * the weights (table path: w[], (cos, sin) pairs; NCO path: the weight mx->c, mx->s rotated by
 * one sample after each) to (ai, aq), in sample order. */
typedef struct tfg_mix tfg_mix;
typedef tfg_pair (*tfg_mix_fn)(tfg_mix *mx, const void *x, const gk_real *w, uint32_t m, gk_real ai,
                               gk_real aq);
struct tfg_mix {
    tfg_mix_fn fn;
    const void *x;   /* gk_real, int16_t or int32_t samples */
    size_t esz;      /* bytes per sample */
    gk_real c, s;    /* NCO path: weight of the next sample */
    gk_real cr, sr;  /* NCO path: rotation by one sample */
    gk_real off;     /* NCO path, integer input: offset (codes), subtracted per sample */
    gk_real offb;    /* table path, integer input: offset, applied at the block end with the
                        block's weight sums; else 0 */
    gk_real gs;      /* filter-input gain 2 scale/D (times the ADC scale) */
    uint32_t lo1;    /* code_min + 1 */
    uint32_t span;   /* code_max - code_min - 1: clipped iff (code - lo1) mod 2^32 >= span */
    uint32_t nc;     /* clipped codes mixed so far */
    int clip;        /* the clip count is wanted (int16 on the table path without it: the
                        inline loop, and partial blocks count into nc, unreported) */
    gk_real *po[2];  /* blocks(): where the next rate and quad outputs go */
    size_t ps[2];    /* blocks(): their strides (0: into sink[]) */
    gk_real sink[2]; /* the outputs the caller discards */
};

/* The block weight sums of the NCO path (its offb is 0). */
static const gk_real tfg_zero2[2] = {GK_R(0.0), GK_R(0.0)};

/* Table path, real samples: 4, 2, 1 per step. */
static tfg_pair mix_tab_r(tfg_mix *mx, const void *xv, const gk_real *w, uint32_t m, gk_real ai,
                          gk_real aq)
{
    const gk_real *x = (const gk_real *)xv;
    tfg_pair a;
    uint32_t j;
    (void)mx;
    for (j = m >> 2; j != 0u; j--) {
        const gk_real x0 = x[0], x1 = x[1], x2 = x[2], x3 = x[3];
        ai += x0 * w[0];
        aq += x0 * w[1];
        ai += x1 * w[2];
        aq += x1 * w[3];
        ai += x2 * w[4];
        aq += x2 * w[5];
        ai += x3 * w[6];
        aq += x3 * w[7];
        x += 4;
        w += 8;
    }
    if (m & 2u) {
        const gk_real x0 = x[0], x1 = x[1];
        ai += x0 * w[0];
        aq += x0 * w[1];
        ai += x1 * w[2];
        aq += x1 * w[3];
        x += 2;
        w += 4;
    }
    if (m & 1u) {
        ai += x[0] * w[0];
        aq += x[0] * w[1];
    }
    a.i = ai;
    a.q = aq;
    return a;
}

/* Table path, integer codes (the offset is applied at the block end): 2, 1 per step. CLIP adds
 * the codes at or beyond the limits to mx->nc. */
#define TFG_MIX_TAB_INT(NAME, TYPE, CLIP)                                                          \
    static tfg_pair NAME(tfg_mix *mx, const void *xv, const gk_real *w, uint32_t m, gk_real ai,    \
                         gk_real aq)                                                               \
    {                                                                                              \
        const TYPE *x = (const TYPE *)xv;                                                          \
        const uint32_t lo1 = mx->lo1, span = mx->span;                                             \
        tfg_pair a;                                                                                \
        uint32_t j, nc = 0u;                                                                       \
        (void)lo1;                                                                                 \
        (void)span;                                                                                \
        for (j = m >> 1; j != 0u; j--) {                                                           \
            const int32_t c0 = x[0], c1 = x[1];                                                    \
            const gk_real x0 = (gk_real)c0, x1 = (gk_real)c1;                                      \
            if (CLIP) nc += (uint32_t)((uint32_t)c0 - lo1 >= span);                                \
            if (CLIP) nc += (uint32_t)((uint32_t)c1 - lo1 >= span);                                \
            ai += x0 * w[0];                                                                       \
            aq += x0 * w[1];                                                                       \
            ai += x1 * w[2];                                                                       \
            aq += x1 * w[3];                                                                       \
            x += 2;                                                                                \
            w += 4;                                                                                \
        }                                                                                          \
        if (m & 1u) {                                                                              \
            const int32_t c0 = x[0];                                                               \
            const gk_real x0 = (gk_real)c0;                                                        \
            if (CLIP) nc += (uint32_t)((uint32_t)c0 - lo1 >= span);                                \
            ai += x0 * w[0];                                                                       \
            aq += x0 * w[1];                                                                       \
        }                                                                                          \
        if (CLIP) mx->nc += nc;                                                                    \
        a.i = ai;                                                                                  \
        a.q = aq;                                                                                  \
        return a;                                                                                  \
    }

TFG_MIX_TAB_INT(mix_tab_i16c, int16_t, 1)
TFG_MIX_TAB_INT(mix_tab_i32c, int32_t, 1)

/* NCO path: the weight rotated by e^{jw} once per sample; LOAD gives sample j as a gk_real
 * (integer codes minus the offset). Two per step. */
#define TFG_NCO_STEP(v, c, s, c2, s2)                                                              \
    do {                                                                                           \
        ai += (v) * (c);                                                                           \
        aq += (v) * (s);                                                                           \
        c2 = (c)*cr - (s)*sr;                                                                      \
        s2 = (s)*cr + (c)*sr;                                                                      \
    } while (0)
#define TFG_MIX_NCO(NAME, TYPE, LOAD, CLIP)                                                        \
    static tfg_pair NAME(tfg_mix *mx, const void *xv, const gk_real *w, uint32_t m, gk_real ai,    \
                         gk_real aq)                                                               \
    {                                                                                              \
        const TYPE *x = (const TYPE *)xv;                                                          \
        const gk_real cr = mx->cr, sr = mx->sr, off = mx->off;                                     \
        const uint32_t lo1 = mx->lo1, span = mx->span;                                             \
        gk_real c = mx->c, s = mx->s, c2, s2;                                                      \
        tfg_pair a;                                                                                \
        uint32_t j, nc = 0u;                                                                       \
        (void)w;                                                                                   \
        (void)off;                                                                                 \
        (void)lo1;                                                                                 \
        (void)span;                                                                                \
        for (j = m >> 1; j != 0u; j--) {                                                           \
            if (CLIP) nc += (uint32_t)((uint32_t)x[0] - lo1 >= span);                              \
            if (CLIP) nc += (uint32_t)((uint32_t)x[1] - lo1 >= span);                              \
            TFG_NCO_STEP(LOAD(x[0]), c, s, c2, s2);                                                \
            TFG_NCO_STEP(LOAD(x[1]), c2, s2, c, s);                                                \
            x += 2;                                                                                \
        }                                                                                          \
        if (m & 1u) {                                                                              \
            if (CLIP) nc += (uint32_t)((uint32_t)x[0] - lo1 >= span);                              \
            TFG_NCO_STEP(LOAD(x[0]), c, s, c2, s2);                                                \
            c = c2;                                                                                \
            s = s2;                                                                                \
        }                                                                                          \
        mx->c = c;                                                                                 \
        mx->s = s;                                                                                 \
        if (CLIP) mx->nc += nc;                                                                    \
        a.i = ai;                                                                                  \
        a.q = aq;                                                                                  \
        return a;                                                                                  \
    }
#define TFG_LOAD_R(v) (v)
#define TFG_LOAD_I(v) ((gk_real)(v)-off)
TFG_MIX_NCO(mix_nco_r, gk_real, TFG_LOAD_R, 0)

/* NCO path, int16 or int32 codes (mx->esz) minus the offset, with the clip count: one loop for
 * both widths (the code read per sample by its width; not a firmware hot loop). */
static tfg_pair mix_nco_int(tfg_mix *mx, const void *xv, const gk_real *w, uint32_t m, gk_real ai,
                            gk_real aq)
{
    const int16_t *x16 = (const int16_t *)xv;
    const int32_t *x32 = (const int32_t *)xv;
    const int wide = mx->esz == sizeof(int32_t);
    const gk_real cr = mx->cr, sr = mx->sr, off = mx->off;
    const uint32_t lo1 = mx->lo1, span = mx->span;
    gk_real c = mx->c, s = mx->s, c2, s2;
    tfg_pair a;
    uint32_t j, nc = 0u;
    (void)w;
    for (j = 0; j < m; j++) {
        const int32_t code = wide ? x32[j] : (int32_t)x16[j];
        nc += (uint32_t)((uint32_t)code - lo1 >= span);
        TFG_NCO_STEP(TFG_LOAD_I(code), c, s, c2, s2);
        c = c2;
        s = s2;
    }
    mx->c = c;
    mx->s = s;
    mx->nc += nc;
    a.i = ai;
    a.q = aq;
    return a;
}

/* NCO path: the next segment starts (seg_off reached seg_len). */
static void nco_next(gk_tfg_demod *d, tfg_mix *mx)
{
    d->seg.ph += d->inc * (uint64_t)d->seg_len;
    d->seg_off = 0u;
    nco_seed(d, &mx->c, &mx->s);
}

#if TFG_NSEC_MAX >= 2
/* Order 4 (the default): both sections' states and coefficients in registers of blocks(), the
 * expressions of lowpass() in its order. One section: coefficient k, gain h, states p1, p2
 * (in-phase) and q1, q2 (quadrature), applied in place to ui, uq. */
#define TFG_LP_SEC(ui, uq, k, h, p1, p2, q1, q2)                                                   \
    do {                                                                                           \
        const gk_real hp = (ui - k * p1 - p2) * h, hq = (uq - k * q1 - q2) * h;                    \
        const gk_real vp = g * hp, vq = g * hq;                                                    \
        const gk_real bp = vp + p1, bq = vq + q1;                                                  \
        const gk_real wp = g * bp, wq = g * bq;                                                    \
        ui = wp + p2;                                                                              \
        uq = wq + q2;                                                                              \
        p1 = bp + vp;                                                                              \
        q1 = bq + vq;                                                                              \
        p2 = ui + wp;                                                                              \
        q2 = uq + wq;                                                                              \
    } while (0)
#define TFG_LP4(ui, uq)                                                                            \
    do {                                                                                           \
        TFG_LP_SEC(ui, uq, k1, h1, a1, a2, b1, b2);                                                \
        TFG_LP_SEC(ui, uq, k2, h2, c1, c2, e1, e2);                                                \
    } while (0)

/* Fast path of order 4 (the default), called at a block start (accumulators 0) without
 * external references: up to nblk complete blocks, each mixed straight to its end (NCO path:
 * in several runs when segments end inside it), one test on the filter input (a non-finite
 * sample propagates into it), the low-pass with both sections in registers, one output. Stops
 * before the first block failing the test (the caller redoes it the careful way). The same
 * operations in the same order as run(), so results do not depend on which code ran. The
 * outputs go to mx->po[0] (rate) and mx->po[1] (quad), advanced by their strides mx->ps[]. */
static GK_NOINLINE size_t blocks(gk_tfg_demod *d, tfg_mix *mx, size_t i, size_t nblk)
{
    const uint32_t D = d->decim, L = d->seg_len;
    const gk_real gs = mx->gs;
    const size_t step = mx->esz * D;
    const unsigned char *x = (const unsigned char *)mx->x + mx->esz * i;
    gk_real *pr = mx->po[0], *pq = mx->po[1];
    const size_t sr_ = mx->ps[0], sq_ = mx->ps[1];
    uint32_t pos = d->seg_off;
    size_t k;
    gk_tfg_section *const s0 = &d->sec[0], *const s1 = &d->sec[1];
    const gk_real g = d->g, k1 = s0->k, h1 = s0->h, k2 = s1->k, h2 = s1->h;
    gk_real a1 = s0->s1[0], a2 = s0->s2[0], b1 = s0->s1[1], b2 = s0->s2[1];
    gk_real c1 = s1->s1[0], c2 = s1->s2[0], e1 = s1->s1[1], e2 = s1->s2[1];
    if (d->path == (uint8_t)GK_TFG_PATH_TABLE) {
        const gk_real offb = mx->offb;
        const gk_real *const t0 = d->seg.tab, *const sm0 = t0 + 2u * L;
        const gk_real *w = t0 + 2u * pos, *sm = sm0 + 2u * (pos / D);
        for (k = 0; k < nblk; k++) {
            const uint32_t ncs = mx->nc;
            tfg_pair a = mx->fn(mx, x, w, D, GK_R(0.0), GK_R(0.0));
            gk_real ui = TFG_FLUSH(a.i, offb, sm[0], gs), uq = TFG_FLUSH(a.q, offb, sm[1], gs);
            if (!TFG_U_OK(ui, uq)) {
                mx->nc = ncs; /* undone: the caller runs this block the careful way */
                break;
            }
            x += step;
            w += 2u * D;
            sm += 2;
            if (w == sm0) {
                w = t0;
                sm = sm0;
            }
            TFG_LP4(ui, uq);
            *pr = ui;
            *pq = uq;
            pr += sr_;
            pq += sq_;
        }
        pos = (uint32_t)(w - t0) / 2u;
    } else {
        for (k = 0; k < nblk; k++) {
            const gk_real cs = mx->c, ss = mx->s;
            const uint32_t ncs = mx->nc, pos0 = pos;
            uint32_t wraps = 0u, at = 0u;
            tfg_pair a = {GK_R(0.0), GK_R(0.0)};
            gk_real ui, uq;
            if (L - pos > D) {
                a = mx->fn(mx, x, NULL, D, a.i, a.q);
                pos += D;
            } else {
                /* the block reaches one or more segment ends */
                while (at < D) {
                    const uint32_t m = L - pos < D - at ? L - pos : D - at;
                    a = mx->fn(mx, x + mx->esz * at, NULL, m, a.i, a.q);
                    at += m;
                    pos += m;
                    if (pos == L) {
                        nco_next(d, mx);
                        pos = 0u;
                        wraps++;
                    }
                }
            }
            ui = a.i * gs;
            uq = a.q * gs;
            if (!TFG_U_OK(ui, uq)) {
                /* undone: the caller runs this block the careful way */
                mx->c = cs;
                mx->s = ss;
                mx->nc = ncs;
                d->seg.ph -= d->inc * (uint64_t)L * (uint64_t)wraps;
                pos = pos0;
                break;
            }
            x += step;
            TFG_LP4(ui, uq);
            *pr = ui;
            *pq = uq;
            pr += sr_;
            pq += sq_;
        }
    }
    s0->s1[0] = a1;
    s0->s2[0] = a2;
    s0->s1[1] = b1;
    s0->s2[1] = b2;
    s1->s1[0] = c1;
    s1->s2[0] = c2;
    s1->s1[1] = e1;
    s1->s2[1] = e2;
    d->seg_off = pos;
    return k;
}

/* Table path, the mixing inlined (real samples and int16 codes without the clip count, the
 * firmware's hot loops): as blocks(), the same operations in the same order. */
#define TFG_BLOCKS_TAB(NAME, TYPE, MIXSTEP, OFFB)                                                  \
    static GK_NOINLINE size_t NAME(gk_tfg_demod *d, tfg_mix *mx, size_t i, size_t nblk)            \
    {                                                                                              \
        const uint32_t D = d->decim, L = d->seg_len;                                               \
        const gk_real gs = mx->gs, offb = OFFB ? mx->offb : GK_R(0.0);                             \
        const TYPE *x = (const TYPE *)mx->x + i;                                                   \
        const gk_real *const t0 = d->seg.tab, *const tend = t0 + 2u * L;                           \
        /* the block's weight sums sm[], read with offset 0 too: 0 * sm is +-0, a - (+-0) is a  */ \
        /* as run() forms it (a is summed from +0 in round-to-nearest, so it is never -0) */       \
        const gk_real *w = t0 + 2u * d->seg_off, *sm = tend + 2u * (d->seg_off / D);               \
        gk_real *pr = mx->po[0], *pq = mx->po[1];                                                  \
        const size_t sr_ = mx->ps[0], sq_ = mx->ps[1];                                             \
        size_t k;                                                                                  \
        gk_tfg_section *const s0 = &d->sec[0], *const s1 = &d->sec[1];                             \
        const gk_real g = d->g, k1 = s0->k, h1 = s0->h, k2 = s1->k, h2 = s1->h;                    \
        gk_real a1 = s0->s1[0], a2 = s0->s2[0], b1 = s0->s1[1], b2 = s0->s2[1];                    \
        gk_real c1 = s1->s1[0], c2 = s1->s2[0], e1 = s1->s1[1], e2 = s1->s2[1];                    \
        (void)offb;                                                                                \
        for (k = 0; k < nblk; k++) {                                                               \
            gk_real ai = GK_R(0.0), aq = GK_R(0.0), ui, uq;                                        \
            const TYPE *xb = x;                                                                    \
            const gk_real *wb = w;                                                                 \
            /* the end of the 4-sample steps (no counter to keep); tested at the step's end */     \
            const TYPE *const xe = xb + (D & ~3u);                                                 \
            if (xb != xe) {                                                                        \
                do {                                                                               \
                    MIXSTEP(0);                                                                    \
                    MIXSTEP(1);                                                                    \
                    MIXSTEP(2);                                                                    \
                    MIXSTEP(3);                                                                    \
                    xb += 4;                                                                       \
                    wb += 8;                                                                       \
                } while (xb != xe);                                                                \
            }                                                                                      \
            if (D & 2u) {                                                                          \
                MIXSTEP(0);                                                                        \
                MIXSTEP(1);                                                                        \
                xb += 2;                                                                           \
                wb += 4;                                                                           \
            }                                                                                      \
            if (D & 1u) {                                                                          \
                MIXSTEP(0);                                                                        \
                xb += 1;                                                                           \
                wb += 2;                                                                           \
            }                                                                                      \
            ui = OFFB ? (ai - offb * sm[0]) * gs : ai * gs;                                        \
            uq = OFFB ? (aq - offb * sm[1]) * gs : aq * gs;                                        \
            if (!TFG_U_OK(ui, uq)) break; /* the caller runs this block the careful way */         \
            x = xb;                                                                                \
            w = wb;                                                                                \
            sm += 2;                                                                               \
            if (w == tend) {                                                                       \
                w = t0;                                                                            \
                sm = tend;                                                                         \
            }                                                                                      \
            TFG_LP4(ui, uq);                                                                       \
            *pr = ui;                                                                              \
            *pq = uq;                                                                              \
            pr += sr_;                                                                             \
            pq += sq_;                                                                             \
        }                                                                                          \
        s0->s1[0] = a1;                                                                            \
        s0->s2[0] = a2;                                                                            \
        s0->s1[1] = b1;                                                                            \
        s0->s2[1] = b2;                                                                            \
        s1->s1[0] = c1;                                                                            \
        s1->s2[0] = c2;                                                                            \
        s1->s1[1] = e1;                                                                            \
        s1->s2[1] = e2;                                                                            \
        d->seg_off = (uint32_t)(w - t0) / 2u;                                                      \
        return k;                                                                                  \
    }
#define TFG_STEP_R(j)                                                                              \
    do {                                                                                           \
        const gk_real xj_ = xb[j];                                                                 \
        ai += xj_ * wb[2 * (j)];                                                                   \
        aq += xj_ * wb[2 * (j) + 1];                                                               \
    } while (0)
#define TFG_STEP_I(j)                                                                              \
    do {                                                                                           \
        const gk_real xj_ = (gk_real)(int32_t)xb[j];                                               \
        ai += xj_ * wb[2 * (j)];                                                                   \
        aq += xj_ * wb[2 * (j) + 1];                                                               \
    } while (0)
TFG_BLOCKS_TAB(blocks_tab_r, gk_real, TFG_STEP_R, 0)
TFG_BLOCKS_TAB(blocks_tab_i16, int16_t, TFG_STEP_I, 1)
#endif

static int sample_ok(const gk_real *x, const gk_real *ri, const gk_real *rq, uint32_t j)
{
    if (!gk_finite(x[j])) return 0;
    if (ri && !gk_finite(ri[j])) return 0;
    if (rq && !gk_finite(rq[j])) return 0;
    return 1;
}

/* External-reference mixing of m samples into a. */
static tfg_pair mix_ext(const gk_real *x, const gk_real *ri, const gk_real *rq, uint32_t m,
                        tfg_pair a)
{
    uint32_t j;
    for (j = 0; j < m; j++) a.i += x[j] * ri[j];
    if (rq)
        for (j = 0; j < m; j++) a.q += x[j] * rq[j];
    return a;
}

/* One run of m samples from index i (up to the next block end, NCO path also the segment end):
 * the mixing, and on a non-finite result the prefix before a non-finite sample (GK_E_INVALID)
 * or nothing (GK_E_OVERFLOW). Sets *pm to the samples consumed. */
static GK_NOINLINE gk_status mix_run(gk_tfg_demod *d, tfg_mix *mx, const gk_real *ri,
                                     const gk_real *rq, size_t i, uint32_t *pm, tfg_pair *pa)
{
    const tfg_pair a0 = *pa;
    const gk_real c0 = mx->c, s0 = mx->s;
    const uint32_t nc0 = mx->nc;
    const gk_real *const w =
        d->path == (uint8_t)GK_TFG_PATH_TABLE ? d->seg.tab + 2u * d->seg_off : NULL;
    const void *const x = (const unsigned char *)mx->x + mx->esz * i;
    const gk_real *const rqi = rq ? rq + i : NULL;
    uint32_t m = *pm, j = 0;
    gk_status st = GK_OK;
    tfg_pair a =
        ri ? mix_ext((const gk_real *)x, ri + i, rqi, m, a0) : mx->fn(mx, x, w, m, a0.i, a0.q);
    if (!TFG_FINITE2(a.i, a.q)) {
        if (mx->fn == mix_tab_r || mx->fn == mix_nco_r) {
            while (j < m && sample_ok((const gk_real *)x, ri ? ri + i : NULL, rqi, j)) j++;
        } else {
            j = m; /* codes are finite */
        }
        st = j < m ? GK_E_INVALID : GK_E_OVERFLOW;
        m = st == GK_E_OVERFLOW ? 0u : j;
        mx->c = c0;
        mx->s = s0;
        mx->nc = nc0;
        a = ri ? mix_ext((const gk_real *)x, ri + i, rqi, m, a0) : mx->fn(mx, x, w, m, a0.i, a0.q);
        if (!TFG_FINITE2(a.i, a.q)) {
            st = GK_E_OVERFLOW; /* the finite prefix itself overflows: consume nothing */
            m = 0u;
            a = a0;
            mx->c = c0;
            mx->s = s0;
            mx->nc = nc0;
        }
    }
    if (ri && !w) {
        /* the NCO runs on under external references */
        for (j = 0; j < m; j++) {
            const gk_real c = mx->c, s = mx->s;
            mx->c = c * mx->cr - s * mx->sr;
            mx->s = s * mx->cr + c * mx->sr;
        }
    }
    *pm = m;
    *pa = a;
    return st;
}

/* Block processing, both paths, every input kind: whole blocks through blocks(), the rest
 * (block starts and ends inside the call, external references, errors) run by run. A
 * non-finite sample (consumed up to it: GK_E_INVALID) or an overflowing sum (the run not
 * consumed: GK_E_OVERFLOW) stops the call; so does a block whose filter input would overflow
 * (consumed and dropped, the filter state kept: GK_E_OVERFLOW). */
static gk_status run(gk_tfg_demod *d, tfg_mix *mx, const gk_real *ri, const gk_real *rq, size_t i,
                     size_t n, gk_real *rate, gk_real *quad, size_t *n_out, size_t *n_used)
{
    size_t nout = 0;
    const size_t i0 = i, end = i + n;
    gk_status st = GK_OK;
    const uint32_t D = d->decim;
    const int tab = d->path == (uint8_t)GK_TFG_PATH_TABLE;
    while (i < end) {
        uint32_t m = d->blk_left;
        tfg_pair a;
        a.i = d->acc_i;
        a.q = d->acc_q;
        if (!tab && m > d->seg_len - d->seg_off) m = d->seg_len - d->seg_off;
        if ((size_t)m > end - i) m = (uint32_t)(end - i);
        st = mix_run(d, mx, ri, rq, i, &m, &a);
        i += m;
        d->blk_left -= m;
        d->seg_off += m;
        d->acc_i = a.i;
        d->acc_q = a.q;
        if (d->seg_off == d->seg_len) {
            if (tab)
                d->seg_off = 0u;
            else
                nco_next(d, mx);
        }
        if (st != GK_OK) break;
        if (d->blk_left == 0u) {
            const gk_real *sm = tab ? d->seg.tab + 2u * d->seg_len +
                                          2u * ((d->seg_off ? d->seg_off : d->seg_len) / D - 1u)
                                    : tfg_zero2;
            a.i = TFG_FLUSH(a.i, mx->offb, sm[0], mx->gs);
            a.q = TFG_FLUSH(a.q, mx->offb, sm[1], mx->gs);
            d->acc_i = GK_R(0.0);
            d->acc_q = GK_R(0.0);
            d->blk_left = D;
            if (!TFG_U_OK(a.i, a.q)) {
                /* the filter input would overflow (saturated input or huge scale): drop
                 * this block's sum, keep the filter state, report GK_E_OVERFLOW */
                st = GK_E_OVERFLOW;
                break;
            }
            a = lowpass(d, a);
            if (ri && !rq) a.q = (gk_real)NAN;
            if (rate) rate[nout] = a.i;
            if (quad) quad[nout] = a.q;
            nout++;
        }
    }
    *n_out = nout;
    *n_used = i - i0;
    return st;
}

/* The NCO state of a call's mixing, from the instance (and back to it: mix_end()). */
static void mix_begin(const gk_tfg_demod *d, tfg_mix *mx)
{
    mx->c = d->pr;
    mx->s = d->pi;
    mx->cr = d->cr;
    mx->sr = d->sr;
}

static void mix_end(gk_tfg_demod *d, const tfg_mix *mx)
{
    d->pr = mx->c;
    d->pi = mx->s;
}

/* The processing of a block call: run by run up to the first block start, the complete blocks
 * through a fast loop (order 4, internal reference), the rest run by run (also from a block the
 * fast loop refused). Called from process(), so that the fast loops do not stack on run(). */
static gk_status run_call(gk_tfg_demod *d, tfg_mix *mx, const gk_real *ri, const gk_real *rq,
                          size_t n, gk_real *rate, gk_real *quad, size_t *n_out, size_t *n_used)
{
    size_t used = 0, nout = 0, head = n;
    gk_status st = GK_OK;
    mix_begin(d, mx);
#if TFG_NSEC_MAX >= 2
    if (!ri && d->nsec == 2u && d->nsec2 == 2u) head = d->blk_left == d->decim ? 0u : d->blk_left;
    if (head > n) head = n;
#endif
    if (head > 0u) st = run(d, mx, ri, rq, 0u, head, rate, quad, &nout, &used);
#if TFG_NSEC_MAX >= 2
    if (st == GK_OK && used == head && n - used >= d->decim && d->blk_left == d->decim) {
        const size_t nb = (n - used) / d->decim;
        size_t k;
        mx->po[0] = rate ? rate + nout : &mx->sink[0];
        mx->po[1] = quad ? quad + nout : &mx->sink[1];
        mx->ps[0] = rate ? 1u : 0u;
        mx->ps[1] = quad ? 1u : 0u;
        if (mx->fn == mix_tab_r)
            k = blocks_tab_r(d, mx, used, nb);
        else if (mx->fn == mix_tab_i16c && !mx->clip)
            k = blocks_tab_i16(d, mx, used, nb);
        else
            k = blocks(d, mx, used, nb);
        used += k * d->decim;
        nout += k;
    }
#endif
    if (st == GK_OK && used < n) {
        size_t no = 0, nu = 0;
        st = run(d, mx, ri, rq, used, n - used, rate ? rate + nout : NULL,
                 quad ? quad + nout : NULL, &no, &nu);
        used += nu;
        nout += no;
    }
    mix_end(d, mx);
    *n_out = nout;
    *n_used = used;
    return st;
}

/* Outputs this call would complete, for the buffer and alias checks. */
static size_t outputs_due(const gk_tfg_demod *d, size_t n)
{
    return (n >= d->blk_left) ? 1u + (n - d->blk_left) / d->decim : 0u;
}

/* Bytes of `cnt` reals, saturated. */
static size_t real_bytes(size_t cnt)
{
    return cnt > (size_t)-1 / sizeof(gk_real) ? (size_t)-1 : cnt * sizeof(gk_real);
}

/* Input kinds of the block calls. */
enum { TFG_IN_REAL, TFG_IN_EXT, TFG_IN_I16, TFG_IN_I32 };

/* The mixing of real samples x (block calls and the single-sample call). */
static void real_src(const gk_tfg_demod *d, tfg_mix *mx, const gk_real *x)
{
    mx->fn = d->path == (uint8_t)GK_TFG_PATH_TABLE ? mix_tab_r : mix_nco_r;
    mx->x = x;
    mx->esz = sizeof *x;
    mx->off = GK_R(0.0);
    mx->offb = GK_R(0.0);
    mx->gs = d->gain;
    mx->lo1 = 0u;
    mx->span = 0u;
    mx->nc = 0u;
    mx->clip = 0;
}

/* Common entry of the block calls: checks (the ADC mapping of integer input: nothing consumed
 * on an error), run, settling bookkeeping. */
static gk_status process(gk_tfg_demod *d, int kind, const void *x, const gk_tfg_adc *adc,
                         const gk_real *ri, const gk_real *rq, size_t n, gk_tfg_demod_out *out)
{
    size_t due, nout = 0, used = 0, unsettled;
    gk_status st;
    tfg_mix mx;
    const int codes = kind == TFG_IN_I16 || kind == TFG_IN_I32;
    if (!d || !out || (!x && n > 0u) || (codes && !adc) || (kind == TFG_IN_EXT && !ri && n > 0u))
        return GK_E_NULL;
    if (!intact(d)) return GK_E_NOT_INIT;
    real_src(d, &mx, (const gk_real *)x);
    if (codes) {
        const int tab = d->path == (uint8_t)GK_TFG_PATH_TABLE, wide = kind == TFG_IN_I32;
        if (!gk_finite(adc->scale) || !gk_finite(adc->offset)) return GK_E_INVALID;
        if (adc->scale == GK_R(0.0) || adc->code_min >= adc->code_max) return GK_E_RANGE;
        mx.esz = wide ? sizeof(int32_t) : sizeof(int16_t);
        mx.off = adc->offset;
        mx.gs = d->gain * adc->scale;
        mx.clip = adc->count_clip != 0;
        mx.lo1 = (uint32_t)adc->code_min + 1u;
        mx.span = (uint32_t)adc->code_max - (uint32_t)adc->code_min - 1u;
        if (tab) {
            mx.offb = adc->offset;
            mx.fn = wide ? mix_tab_i32c : mix_tab_i16c;
        } else {
            mx.fn = mix_nco_int;
        }
    }
    due = outputs_due(d, n);
    if (gki_tfg_overlap(d, sizeof *d, out, sizeof *out) ||
        (out->rate && gki_tfg_overlap(d, sizeof *d, out->rate, real_bytes(due))) ||
        (out->quad && gki_tfg_overlap(d, sizeof *d, out->quad, real_bytes(due))))
        return GK_E_ALIAS;
    out->n_out = 0;
    out->n_used = 0;
    out->settled_from = 0;
    out->n_clip = 0;
    if (n == 0u) return GK_OK;
    if (due > out->cap) return GK_E_BUFFER;
    st = run_call(d, &mx, ri, rq, n, out->rate, out->quad, &nout, &used);
    unsettled = d->settle_n - d->n_done;
    if (unsettled > nout) unsettled = nout;
    d->n_done += (uint32_t)unsettled;
    out->n_out = nout;
    out->n_used = used;
    out->settled_from = unsettled;
    out->n_clip = codes && adc->count_clip ? mx.nc : 0u;
    if (st == GK_OK && unsettled > 0u) st = GK_W_NOT_SETTLED;
    return st;
}

gk_status gk_tfg_demod_process(gk_tfg_demod *d, const gk_real *x, size_t n, gk_tfg_demod_out *out)
{
    return process(d, TFG_IN_REAL, x, NULL, NULL, NULL, n, out);
}

gk_status gk_tfg_demod_process_ext(gk_tfg_demod *d, const gk_real *x, const gk_real *ri,
                                   const gk_real *rq, size_t n, gk_tfg_demod_out *out)
{
    return process(d, TFG_IN_EXT, x, NULL, ri, rq, n, out);
}

gk_status gk_tfg_demod_process_i16(gk_tfg_demod *d, const int16_t *x, size_t n,
                                   const gk_tfg_adc *adc, gk_tfg_demod_out *out)
{
    return process(d, TFG_IN_I16, x, adc, NULL, NULL, n, out);
}

gk_status gk_tfg_demod_process_i32(gk_tfg_demod *d, const int32_t *x, size_t n,
                                   const gk_tfg_adc *adc, gk_tfg_demod_out *out)
{
    return process(d, TFG_IN_I32, x, adc, NULL, NULL, n, out);
}

/* The single-sample call at a flush point (block or segment end), on a non-finite sample, an
 * overflow or a counter out of its bounds: through the block code (its frame kept out of the
 * fast path's). */
static GK_NOINLINE gk_status sample_slow(gk_tfg_demod *d, gk_real x, gk_real *rate, gk_real *quad,
                                         int *ready)
{
    gk_real r = GK_R(0.0), q = GK_R(0.0);
    size_t no = 0, used = 0;
    tfg_mix mx;
    gk_status st;
    if (!rate || !quad) return GK_E_NULL;
    if (!intact(d)) return GK_E_NOT_INIT;
    *ready = 0;
    if (!gk_finite(x)) return GK_E_INVALID;
    real_src(d, &mx, &x);
    mix_begin(d, &mx);
    st = run(d, &mx, NULL, NULL, 0u, 1u, &r, &q, &no, &used);
    mix_end(d, &mx);
    if (st == GK_OK && no == 1u) {
        *rate = r;
        *quad = q;
        *ready = 1;
        if (d->n_done < d->settle_n) {
            d->n_done++;
            st = GK_W_NOT_SETTLED;
        }
    }
    return st;
}

/* The single-sample call on the NCO path (and every call the table path's fast path does not
 * take): the mixing step of gk_tfg_demod_sample() with the rotated weight, or the slow path
 * (which checks the magic with everything else). */
static GK_NOINLINE gk_status sample_nco(gk_tfg_demod *d, gk_real x, gk_real *rate, gk_real *quad,
                                        int *ready)
{
    const uint32_t bl = d->blk_left, p = d->seg_off + 1u;
    if (d->magic == GK_MAGIC_TFG && bl >= 2u && bl <= d->decim && p < GK_TFG_NCO_RESEED) {
        const gk_real c = d->pr, s = d->pi;
        const gk_real ai = d->acc_i + x * c, aq = d->acc_q + x * s, t = ai + aq;
        if (t - t == GK_R(0.0)) {
            /* the next sample's weight (as the NCO mixing loops rotate it) */
            const gk_real cr = d->cr, sr = d->sr;
            d->blk_left = bl - 1u;
            d->seg_off = p;
            d->acc_i = ai;
            d->acc_q = aq;
            d->pr = c * cr - s * sr;
            d->pi = s * cr + c * sr;
            *ready = 0;
            return GK_OK;
        }
    }
    return sample_slow(d, x, rate, quad, ready);
}

gk_status gk_tfg_demod_sample(gk_tfg_demod *d, gk_real x, gk_real *rate, gk_real *quad, int *ready)
{
    uint32_t bl, off, p;
    if (!d || !rate || !quad || !ready) return GK_E_NULL;
    bl = d->blk_left;
    off = d->seg_off;
    p = off + 1u;
    /* not a flush point (block or segment end): one mixing step (the operation the block code
     * does), no output. It checks its arguments and what it uses: the magic (which also tells
     * the path), the block counter it decrements (1 < blk_left <= decim: no output due) and
     * the offset it indexes the table with (off + 1 < seg_len, the table's length, and masked
     * to GK_TFG_TABLE_MAX; a block end always comes before the segment end, the period being
     * a multiple of D; NCO path: off + 1 < GK_TFG_NCO_RESEED), so a flush point comes within
     * seg_len samples; intact() is checked there, so a corrupted field is GK_E_NOT_INIT then.
     * A non-finite x makes the sums non-finite (its weights are never
     * both 0), as does an overflowing sum: the one test on ai + aq sends both to the slow path
     * (so does an ai + aq that overflows with both finite: the slow path mixes it the careful
     * way). */
    bl--; /* 1 < blk_left <= decim as 0 < blk_left - 1 < decim (0 wraps to above decim) */
    if (d->magic == TFG_MAGIC_TAB && bl != 0u && bl < d->decim && p < d->seg_len) {
        const gk_real *w = d->seg.tab + 2u * (off & (GK_TFG_TABLE_MAX - 1u));
        const gk_real ai = d->acc_i + x * w[0], aq = d->acc_q + x * w[1], t = ai + aq;
        if (t - t == GK_R(0.0)) {
            d->blk_left = bl;
            d->seg_off = p;
            d->acc_i = ai;
            d->acc_q = aq;
            *ready = 0;
            return GK_OK;
        }
    }
    return sample_nco(d, x, rate, quad, ready);
}
