/*
 * cvg_phi.c - transition matrix of y'' + q(t) y = 0, q = w^2 - kappa W(t)^2, over one segment
 * with a constant (B0) or linear (B1) rate W. See include/gyrokit/cvg.h and tools/docs/cvg-c.md.
 *
 * Methods:
 *  - constant q: cos/sin, cosh/sinh, or the even series in a = q h^2 when |a| < 1/16;
 *  - linear rate: the Liouville-Green expansion (cvg_wkb.c) when its a-priori error estimate
 *    is small enough, otherwise a Taylor series centred on each of n uniform sub-steps.
 *
 * Taylor sub-step: with x the half length and s in [-1, 1] the scaled time from the sub-step
 * centre, d^2y/ds^2 = -(Q0 + Q1 s + Q2 s^2) y, Q0 = x^2 q_m, Q1 = x^3 q'_m, Q2 = x^4 q''/2.
 * The coefficients obey m(m-1) a_m = -(Q0 a_{m-2} + Q1 a_{m-3} + Q2 a_{m-4}). The sub-step is
 * chosen so that M = |Q0| + |Q1| + |Q2| <= RHO^2; then |a_m| is majorised by the series of
 * cosh(RHO s) and the sums at s = +-1 lose at most a factor cosh(RHO) to cancellation.
 * Phi(sub-step) = Y(+1) Y(-1)^-1 with Y = [[u, v], [u', v']] (det Y = 1, so the inverse is the
 * adjugate).
 */
#include "cvg_int.h"

/* q(W) = w^2 - kappa W^2 for the rate W = w + wlo given as an unevaluated sum (|wlo| <~
 * ulp(w)). Where |q| < w^2/2 the fast value has lost bits to cancellation and q is recomputed
 * from the double-length omega^2 and kappa: near the critical rate the segment solution is
 * sensitive to the ABSOLUTE error of q times h^2. */
/* cvg_two_prod out of line (flash: the cold callers share one copy) */
void gki_cvg_two_prod(gk_real a, gk_real b, gk_real *p, gk_real *e) { cvg_two_prod(a, b, p, e); }

gk_real gki_cvg_q2(const cvg_par *par, gk_real w, gk_real wlo)
{
    gk_real q = par->o2h - par->kh * (w * w);
    if (GK_FABS(q) < GK_R(0.5) * par->o2h && GK_FABS(w) < CVG_SPLIT_MAX) {
        gk_real w2, w2e, p, e;
        gki_cvg_two_prod(w, w, &w2, &w2e);
        w2e += GK_R(2.0) * w * wlo;
        gki_cvg_two_prod(par->kh, w2, &p, &e);
        e += par->kh * w2e + par->kl * w2;
        q = (par->o2h - p) + (par->o2l - e);
    }
    return q;
}


gk_status gki_cvg_par_make(cvg_par *par, gk_real K, gk_real omega)
{
    if (!(GK_FABS(K) <= GK_R(1.0)) || !(omega > GK_R(0.0))) return GK_E_CONFIG; /* NaN too */
    /* omega^2 must not overflow, and not underflow to 0 */
    if (omega > GK_R(1e15) || omega < GK_R(1e-15)) return GK_E_CONFIG;
    par->K = K;
    par->omega = omega;
    par->kappa = (GK_R(1.0) - K) * (GK_R(1.0) + K);
    if (par->kappa < GK_R(0.0)) par->kappa = GK_R(0.0);
    par->skappa = GK_SQRT(par->kappa);
    gki_cvg_two_prod(omega, omega, &par->o2h, &par->o2l);
    {
        gk_real k2, k2e, s1, s1e;
        gki_cvg_two_prod(K, K, &k2, &k2e);
        cvg_two_sum(GK_R(1.0), -k2, &s1, &s1e);
        s1e -= k2e;
        cvg_two_sum(s1, s1e, &par->kh, &par->kl);
    }
    return GK_OK;
}


/* sin and cos of x together, without libm: Cody-Waite reduction r = x - k pi/2 with a
 * three-part pi/2 (P1, P2 short so that k P1 and k P2 are exact for |k| < 2^20 (double) /
 * 2^12 (float); x - k P1 is then exact by Sterbenz), |r| <= pi/4 (+ rounding of k), then the
 * Taylor polynomials of sin r (to r^17; float r^9) and cos r (to r^16; float r^10), whose first
 * omitted terms are below 8e-20 / 2e-18 (float 2e-9 / 1e-10) at |r| = pi/4, and the quadrant
 * from k mod 4. Absolute error of r: below 2^-52 |r| + |k| 1e-37 (double) / 2^-23 |r| +
 * |k| 6e-18 (float). Arguments beyond the exact range are first reduced by fmod with the
 * rounded 2 pi: exact except for the representation error of 2 pi, an absolute error below
 * 4e-17 |x| (float 3e-8 |x|), less than the rounding already carried by such an argument
 * (eps |x|). No call can enter the huge-argument reduction of libm (and its 0.4-0.7 KB
 * stack frame); see tools/docs/cvg-c.md. */
#ifdef GK_REAL_FLOAT
#define CVG_PIO2_1 GK_R(1.57080078125)
#define CVG_PIO2_2 GK_R(-4.45358455181121826171875e-06)
#define CVG_PIO2_3 GK_R(-8.70551575e-10)
#define CVG_RED_MAX GK_R(6000.0)
#else
#define CVG_PIO2_1 GK_R(1.5707963267341256)
#define CVG_PIO2_2 GK_R(6.077100506303966e-11)
#define CVG_PIO2_3 GK_R(2.0222662487959506e-21)
#define CVG_RED_MAX GK_R(1e6)
#endif
#define CVG_2OPI GK_R(0.63661977236758134308)
#define CVG_2PI GK_R(6.2831853071795864769)

void gki_cvg_sincos(gk_real x, gk_real *sn, gk_real *cs)
{
    gk_real k, r, r2, s, c;
    unsigned long q;
    if (!CVG_FIN(x)) { /* NaN out (the caller's finiteness check reports it); no (long)NaN */
        *sn = x - x;
        *cs = x - x;
        return;
    }
    if (!(GK_FABS(x) <= CVG_RED_MAX)) x = GK_FMOD(x, CVG_2PI);
    k = GK_FLOOR(x * CVG_2OPI + GK_R(0.5));
    r = ((x - k * CVG_PIO2_1) - k * CVG_PIO2_2) - k * CVG_PIO2_3;
    q = (unsigned long)(long)k & 3ul; /* k mod 4, also for k < 0 (modular conversion) */
    r2 = r * r;
#ifdef GK_REAL_FLOAT
    s = r + r * r2 *
                (GK_R(-1.0) / GK_R(6.0) +
                 r2 * (GK_R(1.0) / GK_R(120.0) +
                       r2 * (GK_R(-1.0) / GK_R(5040.0) + r2 * (GK_R(1.0) / GK_R(362880.0)))));
    c = GK_R(1.0) - GK_R(0.5) * r2 +
        r2 * r2 *
            (GK_R(1.0) / GK_R(24.0) +
             r2 * (GK_R(-1.0) / GK_R(720.0) +
                   r2 * (GK_R(1.0) / GK_R(40320.0) + r2 * (GK_R(-1.0) / GK_R(3628800.0)))));
#else
    s = r +
        r * r2 *
            (GK_R(-1.0) / GK_R(6.0) +
             r2 * (GK_R(1.0) / GK_R(120.0) +
                   r2 * (GK_R(-1.0) / GK_R(5040.0) +
                         r2 * (GK_R(1.0) / GK_R(362880.0) +
                               r2 * (GK_R(-1.0) / GK_R(39916800.0) +
                                     r2 * (GK_R(1.0) / GK_R(6227020800.0) +
                                           r2 * (GK_R(-1.0) / GK_R(1307674368000.0) +
                                                 r2 * (GK_R(1.0) / GK_R(355687428096000.0)))))))));
    c = GK_R(1.0) - GK_R(0.5) * r2 +
        r2 * r2 *
            (GK_R(1.0) / GK_R(24.0) +
             r2 * (GK_R(-1.0) / GK_R(720.0) +
                   r2 * (GK_R(1.0) / GK_R(40320.0) +
                         r2 * (GK_R(-1.0) / GK_R(3628800.0) +
                               r2 * (GK_R(1.0) / GK_R(479001600.0) +
                                     r2 * (GK_R(-1.0) / GK_R(87178291200.0) +
                                           r2 * (GK_R(1.0) / GK_R(20922789888000.0))))))));
#endif
    /* quadrant q: (sin, cos) rotated by q pi/2 (odd q: (c, -s); q >= 2: negated) */
    if (q & 1ul) {
        r = s;
        s = c;
        c = -r;
    }
    if (q & 2ul) {
        s = -s;
        c = -c;
    }
    *sn = s;
    *cs = c;
}

int gki_cvg_phi_ok(const gk_real p[4])
{
    /* |p_i| <= CVG_BIG = max/16 exactly when 16 p_i is finite (the product is exact below);
     * x - x is 0 for a finite x, NaN for Inf and NaN (no branch per entry) */
    gk_real a = GK_R(16.0) * p[0], b = GK_R(16.0) * p[1];
    gk_real c = GK_R(16.0) * p[2], d = GK_R(16.0) * p[3];
    return ((a - a) + (b - b)) + ((c - c) + (d - d)) == GK_R(0.0);
}

/* Constant q over length h: Phi = [[C, P12], [P21, C]]. */
gk_status gki_cvg_phi_const(const cvg_par *par, gk_real h, gk_real w, gk_real phi[4],
                            gk_cvg_info *info)
{
    gk_real q = cvg_q(par, w), a = q * h * h, C, p12, p21;
    if (GK_FABS(a) < GK_R(0.0625)) {
        /* C = sum (-a)^n/(2n)!, S = sum (-a)^n/(2n+1)!, n <= 7 (float: n <= 4): truncation
         * below 1e-19 (float 3e-13) */
#ifdef GK_REAL_FLOAT
        gk_real S;
        C = GK_R(1.0) -
            a * (GK_R(1.0) / GK_R(2.0)) *
                (GK_R(1.0) -
                 a / GK_R(12.0) * (GK_R(1.0) - a / GK_R(30.0) * (GK_R(1.0) - a / GK_R(56.0))));
        S = GK_R(1.0) -
            a / GK_R(6.0) *
                (GK_R(1.0) -
                 a / GK_R(20.0) * (GK_R(1.0) - a / GK_R(42.0) * (GK_R(1.0) - a / GK_R(72.0))));
#else
        gk_real S;
        C = GK_R(1.0) -
            a * (GK_R(1.0) / GK_R(2.0)) *
                (GK_R(1.0) -
                 a / GK_R(12.0) *
                     (GK_R(1.0) -
                      a / GK_R(30.0) *
                          (GK_R(1.0) -
                           a / GK_R(56.0) *
                               (GK_R(1.0) - a / GK_R(90.0) *
                                                (GK_R(1.0) - a / GK_R(132.0) *
                                                                 (GK_R(1.0) - a / GK_R(182.0)))))));
        S = GK_R(1.0) -
            a / GK_R(6.0) *
                (GK_R(1.0) -
                 a / GK_R(20.0) *
                     (GK_R(1.0) -
                      a / GK_R(42.0) *
                          (GK_R(1.0) -
                           a / GK_R(72.0) *
                               (GK_R(1.0) - a / GK_R(110.0) *
                                                (GK_R(1.0) - a / GK_R(156.0) *
                                                                 (GK_R(1.0) - a / GK_R(210.0)))))));
#endif
        p12 = h * S;
        p21 = -q * h * S;
        info->method = GK_CVG_M_SERIES;
    } else if (q > GK_R(0.0)) {
        gk_real nu = GK_SQRT(q);
        gk_real th = nu * h;
        gk_real sn, cs;
        gki_cvg_sincos(th, &sn, &cs);
        C = cs;
        p12 = sn / nu;
        p21 = -nu * sn;
        info->method = GK_CVG_M_TRIG;
    } else {
        gk_real la = GK_SQRT(-q);
        gk_real th = la * h;
        gk_real em, e, sh;
        if (th > GK_LOG(CVG_BIG)) return GK_E_OVERFLOW;
        em = GK_EXPM1(th);
        e = em + GK_R(1.0);
        C = GK_R(0.5) * (e + GK_R(1.0) / e);
        sh = GK_R(0.5) * (em + em / e);
        p12 = sh / la;
        p21 = la * sh;
        info->method = GK_CVG_M_HYP;
    }
    phi[0] = C;
    phi[1] = p12;
    phi[2] = p21;
    phi[3] = C;
    info->substeps = 0u;
    return gki_cvg_phi_ok(phi) ? GK_OK : GK_E_OVERFLOW;
}


#ifndef GK_REAL_FLOAT
/* B = A B */
static void mat_mul(const gk_real A[4], gk_real B[4])
{
    gk_real b0 = A[0] * B[0] + A[1] * B[2], b1 = A[0] * B[1] + A[1] * B[3];
    gk_real b2 = A[2] * B[0] + A[3] * B[2], b3 = A[2] * B[1] + A[3] * B[3];
    B[0] = b0;
    B[1] = b1;
    B[2] = b2;
    B[3] = b3;
}

/* Taylor piece between a segment end (rate w there) and an anchor t away from it (t > 0:
 * later), in o, its sub-steps added to *n: start (at_end = 0) Phi(0 -> t), end (at_end = 1) Phi(h + t -> h). With
 * M = Taylor(w, sign(t) c, |t|) (for t < 0 the time-reversed problem, rate w - c s, whose
 * matrix is S Phi S with S = diag(1, -1)): Phi(0 -> t) = M (t > 0) or S M S (t < 0);
 * Phi(h + t -> h) = S adj(M) S (t < 0) or adj(M) (t > 0). o is written in place after the
 * Taylor call (no matrix of this level lives across it). */
CVG_NOINLINE static gk_status taylor_piece(const cvg_par *par, gk_real w, gk_real c,
                                           const gk_real *t, int at_end, gk_real o[4], unsigned *n)
{
    unsigned k = 0u;
    gk_status st = gki_cvg_phi_taylor(par, GK_FABS(*t), w, *t > GK_R(0.0) ? c : -c, 0u, o, &k);
    if (st != GK_OK) return st;
    *n += k;
    if (!at_end) { /* M or S M S */
        gk_real sg = *t > GK_R(0.0) ? GK_R(1.0) : GK_R(-1.0);
        o[1] = sg * o[1];
        o[2] = sg * o[2];
    } else { /* S adj(M) S or adj(M) */
        gk_real sg = *t < GK_R(0.0) ? GK_R(1.0) : GK_R(-1.0), t0 = o[0];
        o[0] = o[3];
        o[1] = sg * o[1];
        o[2] = sg * o[2];
        o[3] = t0;
    }
    return GK_OK;
}

/* The end rates of a piece as two unevaluated sums o = {hi0, lo0, hi1, lo1}, written into the
 * matrix the piece then overwrites; its own frame, and the plan times read from T, so that the
 * double-length arithmetic puts no callee-saved registers into the composing frame. which:
 * CVG_R_SEG the segment (w0, w1 exactly), CVG_R_TWT between the anchors (w0 + c T0, w1 + c T1),
 * CVG_R_W0 the first WKB piece of WKB-Taylor-WKB (w0, w0 + c T0; also the Taylor piece's start),
 * CVG_R_W1 its last (w1 + c (T1 - h), w1). */
#define CVG_R_SEG 0
#define CVG_R_TWT 1
#define CVG_R_W0 2
#define CVG_R_W1 3
CVG_NOINLINE static void rates_at(const cvg_seg *sg, const gk_real T[2], int which, gk_real o[4])
{
    gk_real w0 = sg->w0, w1 = sg->w1, c = sg->c;
    if (which == CVG_R_SEG) {
        o[0] = w0;
        o[1] = GK_R(0.0);
        o[2] = w1;
        o[3] = GK_R(0.0);
    } else if (which == CVG_R_TWT) {
        cvg_rate_at(w0, c, T[0], &o[0], &o[1]);
        cvg_rate_at(w1, c, T[1], &o[2], &o[3]);
    } else if (which == CVG_R_W0) {
        cvg_rate_at(w0, c, GK_R(0.0), &o[0], &o[1]);
        cvg_rate_at(w0, c, T[0], &o[2], &o[3]);
    } else {
        cvg_rate_at(w1, c, T[1] - sg->h, &o[0], &o[1]);
        cvg_rate_at(w1, c, GK_R(0.0), &o[2], &o[3]);
    }
}

/* WKB piece of length l between the rates o[0] + o[1] and o[2] + o[3]; o is overwritten */
#define WKB_OVER(l, o) gki_cvg_wkb_piece(par, (l), (o)[0], (o)[1], (o)[2], (o)[3], sg->c, (o))

static void copy4(const gk_real a[4], gk_real b[4])
{
    b[0] = a[0];
    b[1] = a[1];
    b[2] = a[2];
    b[3] = a[3];
}

/* Segment with an end in a turning-point zone, composed from a plan (times T, cvg_hyb.c) with
 * the matrices in phi and S: Taylor - WKB - Taylor through the anchors of gki_cvg_hyb_pick
 * (cheapest first; a WKB piece that turns out not admissible at the rounded anchor rates gives
 * way to the next pair, at most 16), else WKB - Taylor - WKB (gki_cvg_wtw_plan). GK_E_RANGE: no
 * such path (the caller runs the direct Taylor). */
CVG_ALWAYS_INLINE gk_status zone_paths(const cvg_par *par, const cvg_seg *sg, gk_real phi[4],
                                       unsigned *nsub)
{
    gk_real T[2], S[4];
    unsigned k;
    gk_status st = GK_E_RANGE;
    for (k = 0u; k < 16u; k++) {
        if (!gki_cvg_hyb_pick(par, sg, k, T, phi, S)) break; /* phi, S: its scratch */
        *nsub = 0u;
        rates_at(sg, T, CVG_R_TWT, phi);
        st = WKB_OVER((sg->h - T[0]) + T[1], phi);
        if (st == GK_E_OVERFLOW) return st;
        if (st != GK_OK) continue;
        if (T[0] != GK_R(0.0)) {
            st = taylor_piece(par, sg->w0, sg->c, &T[0], 0, S, nsub);
            if (st != GK_OK) break;
            mat_mul(phi, S); /* S = W T0 */
        } else {
            copy4(phi, S);
        }
        if (T[1] != GK_R(0.0)) {
            st = taylor_piece(par, sg->w1, sg->c, &T[1], 1, phi, nsub);
            if (st != GK_OK) break;
            mat_mul(phi, S); /* S = T1 W T0 */
        }
        if (!gki_cvg_phi_ok(S)) return GK_E_OVERFLOW;
        copy4(S, phi);
        return GK_OK;
    }
    if (k < 16u && st != GK_OK && st != GK_E_RANGE) return st; /* a Taylor piece overflowed */
    /* WKB - Taylor - WKB */
    st = gki_cvg_wtw_plan(par, sg, T);
    if (st != GK_OK) return st;
    S[0] = GK_R(1.0);
    S[1] = GK_R(0.0);
    S[2] = GK_R(0.0);
    S[3] = GK_R(1.0);
    if (T[0] != GK_R(0.0)) {
        rates_at(sg, T, CVG_R_W0, S);
        st = WKB_OVER(T[0], S);
        if (st != GK_OK) return st == GK_E_OVERFLOW ? st : GK_E_RANGE;
    }
    rates_at(sg, T, CVG_R_W0, phi);
    st = gki_cvg_phi_taylor(par, T[1] - T[0], phi[2], sg->c, 0u, phi, nsub);
    if (st != GK_OK) return st;
    mat_mul(phi, S); /* S = T S */
    if (T[1] != sg->h) {
        rates_at(sg, T, CVG_R_W1, phi);
        st = WKB_OVER(sg->h - T[1], phi);
        if (st != GK_OK) return st == GK_E_OVERFLOW ? st : GK_E_RANGE;
        mat_mul(phi, S); /* S = B T S */
    }
    if (!gki_cvg_phi_ok(S)) return GK_E_OVERFLOW;
    copy4(S, phi);
    return GK_OK;
}
#endif

gk_status gki_cvg_phi_par(const cvg_par *par, cvg_seg *sg, gk_real phi[4], gk_cvg_info *info)
{
    gk_status st;
    if (sg->w0 == sg->w1 || par->kappa == GK_R(0.0))
        return gki_cvg_phi_const(par, sg->h, sg->w0, phi, info);
    sg->c = (sg->w1 - sg->w0) / sg->h;
    if (!CVG_FINITE(sg->c)) return GK_E_RANGE;
    info->substeps = 0u;
#ifdef GK_REAL_FLOAT
    sg->nd = 0u; /* counted by gki_cvg_phi_taylor */
#else
    /* one Taylor sub-step (short segments, the usual case at h w <= 1): nothing is cheaper */
    sg->nd = gki_cvg_taylor_count(par, sg->h, sg->w0, sg->c);
    if (sg->nd != 1u) {
        rates_at(sg, NULL, CVG_R_SEG, phi);
        st = WKB_OVER(sg->h, phi);
        if (st == GK_OK) {
            info->method = GK_CVG_M_WKB;
            return GK_OK;
        }
        if (st == GK_E_OVERFLOW) return st;
        st = zone_paths(par, sg, phi, &info->substeps);
        if (st == GK_OK) {
            info->method = GK_CVG_M_HYBRID;
            return GK_OK;
        }
        if (st == GK_E_OVERFLOW) return st;
    }
#endif
    /* float: the Taylor series alone (its phase rounding is smaller than the float WKB phase's,
     * and the float regime map needs at most 28 sub-steps); double: the count of the direct
     * path is known (sg->nd), not computed again */
    st = gki_cvg_phi_taylor(par, sg->h, sg->w0, sg->c, sg->nd, phi, &info->substeps);
    if (st != GK_OK) return st;
    info->method = GK_CVG_M_TAYLOR;
    return GK_OK;
}
