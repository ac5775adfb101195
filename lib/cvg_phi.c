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
gk_real gki_cvg_q2(const cvg_par *par, gk_real w, gk_real wlo)
{
    gk_real q = par->o2h - par->kh * (w * w);
    if (GK_FABS(q) < GK_R(0.5) * par->o2h && GK_FABS(w) < CVG_SPLIT_MAX) {
        gk_real w2, w2e, p, e;
        cvg_two_prod(w, w, &w2, &w2e);
        w2e += GK_R(2.0) * w * wlo;
        cvg_two_prod(par->kh, w2, &p, &e);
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
    cvg_two_prod(omega, omega, &par->o2h, &par->o2l);
    {
        gk_real k2, k2e, s1, s1e;
        cvg_two_prod(K, K, &k2, &k2e);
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
    long q;
    if (!CVG_FIN(x)) { /* NaN out (the caller's finiteness check reports it); no (long)NaN */
        *sn = x - x;
        *cs = x - x;
        return;
    }
    if (!(GK_FABS(x) <= CVG_RED_MAX)) x = GK_FMOD(x, CVG_2PI);
    k = GK_FLOOR(x * CVG_2OPI + GK_R(0.5));
    r = ((x - k * CVG_PIO2_1) - k * CVG_PIO2_2) - k * CVG_PIO2_3;
    q = (long)k % 4L;
    if (q < 0L) q += 4L;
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
    switch (q) {
    case 0:
        *sn = s;
        *cs = c;
        break;
    case 1:
        *sn = c;
        *cs = -s;
        break;
    case 2:
        *sn = -s;
        *cs = -c;
        break;
    default:
        *sn = -c;
        *cs = s;
        break;
    }
}

int gki_cvg_phi_ok(const gk_real p[4])
{
    /* false for NaN and Inf too */
    return GK_FABS(p[0]) < CVG_BIG && GK_FABS(p[1]) < CVG_BIG && GK_FABS(p[2]) < CVG_BIG &&
           GK_FABS(p[3]) < CVG_BIG;
}

/* Constant q over length h. */
gk_status gki_cvg_phi_const(const cvg_par *par, gk_real h, gk_real w, gk_real phi[4],
                            gk_cvg_info *info)
{
    gk_real q = cvg_q(par, w), a = q * h * h;
    if (GK_FABS(a) < GK_R(0.0625)) {
        /* C = sum (-a)^n/(2n)!, S = sum (-a)^n/(2n+1)!, n <= 7: truncation < 1e-19 */
        gk_real C =
            GK_R(1.0) -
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
        gk_real S =
            GK_R(1.0) -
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
        phi[0] = C;
        phi[1] = h * S;
        phi[2] = -q * h * S;
        phi[3] = C;
        info->method = GK_CVG_M_SERIES;
    } else if (q > GK_R(0.0)) {
        gk_real nu = GK_SQRT(q);
        gk_real th = nu * h;
        gk_real sn, cs;
        gki_cvg_sincos(th, &sn, &cs);
        phi[0] = cs;
        phi[1] = sn / nu;
        phi[2] = -nu * sn;
        phi[3] = cs;
        info->method = GK_CVG_M_TRIG;
    } else {
        gk_real la = GK_SQRT(-q);
        gk_real th = la * h;
        gk_real em, e, ch, sh;
        if (th > GK_LOG(CVG_BIG)) return GK_E_OVERFLOW;
        em = GK_EXPM1(th);
        e = em + GK_R(1.0);
        ch = GK_R(0.5) * (e + GK_R(1.0) / e);
        sh = GK_R(0.5) * (em + em / e);
        phi[0] = ch;
        phi[1] = sh / la;
        phi[2] = la * sh;
        phi[3] = ch;
        info->method = GK_CVG_M_HYP;
    }
    info->substeps = 0u;
    return gki_cvg_phi_ok(phi) ? GK_OK : GK_E_OVERFLOW;
}


gk_status gki_cvg_phi_par(const cvg_par *par, cvg_seg *sg, gk_real phi[4], gk_cvg_info *info)
{
    gk_status st;
    unsigned n = 0u;
    if (sg->w0 == sg->w1 || par->kappa == GK_R(0.0))
        return gki_cvg_phi_const(par, sg->h, sg->w0, phi, info);
    sg->c = (sg->w1 - sg->w0) / sg->h;
    if (!gk_finite(sg->c)) return GK_E_RANGE;
#ifndef GK_REAL_FLOAT
    /* one Taylor sub-step (short segments, the usual case at h w <= 1): nothing is cheaper */
    sg->nd = gki_cvg_taylor_count(par, sg->h, sg->w0, sg->c);
    if (sg->nd != 1u) {
        st = gki_cvg_wkb_piece(par, sg->h, sg->w0, GK_R(0.0), sg->w1, GK_R(0.0), sg->c, phi);
        if (st == GK_OK) {
            info->method = GK_CVG_M_WKB;
            info->substeps = 0u;
            return GK_OK;
        }
        if (st == GK_E_OVERFLOW) return st;
        st = gki_cvg_hybrid(par, sg, phi, &n);
        if (st == GK_E_RANGE) st = gki_cvg_wtw(par, sg, phi, &n);
        if (st == GK_OK) {
            info->method = GK_CVG_M_HYBRID;
            info->substeps = n;
            return GK_OK;
        }
        if (st == GK_E_OVERFLOW) return st;
    }
#endif
    /* float: the Taylor series alone (its phase rounding is smaller than the float WKB phase's,
     * and the float regime map needs at most 28 sub-steps) */
    st = gki_cvg_phi_taylor(par, sg->h, sg->w0, sg->c, phi, &n);
    if (st != GK_OK) return st;
    info->method = GK_CVG_M_TAYLOR;
    info->substeps = n;
    return GK_OK;
}
