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

/* |entries| above this count as overflow of the transition matrix. */
#define CVG_BIG (GK_REAL_MAX / GK_R(16.0))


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
    s = r + r * r2 *
                (GK_R(-1.0) / GK_R(6.0) +
                 r2 * (GK_R(1.0) / GK_R(120.0) +
                       r2 * (GK_R(-1.0) / GK_R(5040.0) +
                             r2 * (GK_R(1.0) / GK_R(362880.0) +
                                   r2 * (GK_R(-1.0) / GK_R(39916800.0) +
                                         r2 * (GK_R(1.0) / GK_R(6227020800.0) +
                                               r2 * (GK_R(-1.0) / GK_R(1307674368000.0) +
                                                     r2 * (GK_R(1.0) /
                                                           GK_R(355687428096000.0)))))))));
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
    case 0: *sn = s; *cs = c; break;
    case 1: *sn = c; *cs = -s; break;
    case 2: *sn = -s; *cs = -c; break;
    default: *sn = -c; *cs = s; break;
    }
}

static int phi_ok(const gk_real p[4])
{
    /* false for NaN and Inf too */
    return GK_FABS(p[0]) < CVG_BIG && GK_FABS(p[1]) < CVG_BIG && GK_FABS(p[2]) < CVG_BIG &&
           GK_FABS(p[3]) < CVG_BIG;
}

/* Constant q over length h. */
static gk_status phi_const(gk_real h, gk_real q, gk_real phi[4], gk_cvg_info *info)
{
    gk_real a = q * h * h;
    if (GK_FABS(a) < GK_R(0.0625)) {
        /* C = sum (-a)^n/(2n)!, S = sum (-a)^n/(2n+1)!, n <= 7: truncation < 1e-19 */
        gk_real C = GK_R(1.0) -
                    a * (GK_R(1.0) / GK_R(2.0)) *
                        (GK_R(1.0) -
                         a / GK_R(12.0) *
                             (GK_R(1.0) -
                              a / GK_R(30.0) *
                                  (GK_R(1.0) -
                                   a / GK_R(56.0) *
                                       (GK_R(1.0) -
                                        a / GK_R(90.0) *
                                            (GK_R(1.0) - a / GK_R(132.0) *
                                                             (GK_R(1.0) - a / GK_R(182.0)))))));
        gk_real S = GK_R(1.0) -
                    a / GK_R(6.0) *
                        (GK_R(1.0) -
                         a / GK_R(20.0) *
                             (GK_R(1.0) -
                              a / GK_R(42.0) *
                                  (GK_R(1.0) -
                                   a / GK_R(72.0) *
                                       (GK_R(1.0) -
                                        a / GK_R(110.0) *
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
    return phi_ok(phi) ? GK_OK : GK_E_OVERFLOW;
}


/* Taylor piece between a segment end (rate w there) and an anchor t away from it (t > 0:
 * later). Start (at_end = 0): Phi(0 -> t); end (at_end = 1): Phi(h + t -> h). With
 * M = Taylor(w, sign(t) c, |t|) (for t < 0 the time-reversed problem, rate w - c s, whose
 * matrix is S Phi S with S = diag(1, -1)): Phi(0 -> t) = M (t > 0) or S M S (t < 0);
 * Phi(h + t -> h) = S adj(M) S (t < 0) or adj(M) (t > 0). */
static gk_status taylor_piece(const cvg_par *par, gk_real w, gk_real c, gk_real t, int at_end,
                              gk_real out[4], unsigned *n)
{
    gk_real M[4];
    gk_status st = gki_cvg_phi_taylor(par, GK_FABS(t), w, t > GK_R(0.0) ? c : -c, M, n);
    if (st != GK_OK) return st;
    if (!at_end) { /* M or S M S */
        gk_real sg = t > GK_R(0.0) ? GK_R(1.0) : GK_R(-1.0);
        out[0] = M[0];
        out[1] = sg * M[1];
        out[2] = sg * M[2];
        out[3] = M[3];
    } else { /* S adj(M) S or adj(M) */
        gk_real sg = t < GK_R(0.0) ? GK_R(1.0) : GK_R(-1.0), t0 = M[0];
        out[0] = M[3];
        out[1] = sg * M[1];
        out[2] = sg * M[2];
        out[3] = t0;
    }
    return GK_OK;
}

static void mat_mul(const gk_real A[4], gk_real B[4]) /* B = A B */
{
    gk_real b0 = A[0] * B[0] + A[1] * B[2], b1 = A[0] * B[1] + A[1] * B[3];
    gk_real b2 = A[2] * B[0] + A[3] * B[2], b3 = A[2] * B[1] + A[3] * B[3];
    B[0] = b0;
    B[1] = b1;
    B[2] = b2;
    B[3] = b3;
}

/* Anchors for the start r0 of a segment r0 -> r1 (reflected frame: r0 < r1) when r0 lies in a
 * turning-point zone: points at a zone edge (|p| = e[0] oscillatory, e[1] exponential for a WKB
 * piece across a turning point, e[2], e[3] for one within a region; negative: none). For each
 * kind the nearest edge point in (r0, r1] (a forward Taylor piece), and the oscillatory edge
 * behind an oscillatory start (no growth on the detour; an exponential detour is not allowed:
 * its growth would amplify the rounding of the Taylor piece). Returns the count (<= 4). */
static unsigned anchors(gk_real r0, gk_real p0, gk_real r1, const gk_real e[4], gk_real a[4])
{
    unsigned k = 0u, kind, i;
    for (kind = 0u; kind < 2u; kind++) {
        gk_real eo = e[2u * kind], ee = e[2u * kind + 1u];
        gk_real ro = eo > GK_R(0.0) && eo < GK_R(1.0) ? GK_SQRT(GK_R(1.0) - eo) : GK_R(-1.0);
        gk_real re = ee > GK_R(0.0) ? GK_SQRT(GK_R(1.0) + ee) : GK_R(-1.0);
        gk_real pts[4], best = GK_R(0.0);
        unsigned np = 0u, found = 0u;
        if (re >= GK_R(0.0)) pts[np++] = -re;
        if (ro >= GK_R(0.0)) {
            pts[np++] = -ro;
            pts[np++] = ro;
            if (p0 > GK_R(0.0) && r0 > ro) a[k++] = ro; /* behind, oscillatory */
        }
        if (re >= GK_R(0.0)) pts[np++] = re;
        for (i = 0u; i < np; i++) {
            if (pts[i] > r0 && pts[i] <= r1 && (!found || pts[i] < best)) {
                best = pts[i];
                found = 1u;
            }
        }
        if (found) a[k++] = best;
    }
    return k;
}

/* Assign dst = (hi, lo) of the rate w + c t as an unevaluated sum. */
static void rate_at(gk_real w, gk_real c, gk_real t, gk_real *hi, gk_real *lo)
{
    gk_real d, de, l;
    cvg_two_prod(c, t, &d, &de);
    cvg_two_sum(w, d, hi, &l);
    *lo = l + de;
}

/* Segment with an end in a turning-point zone: Taylor pieces from the ends to zone-edge anchors
 * and one WKB piece between the anchors, if that needs fewer sub-steps than nd (direct Taylor,
 * 0 = beyond the cap). GK_E_RANGE: no such path (the caller runs the direct Taylor). */
#define CVG_WKB_SUBSTEPS 2u /* cost of a WKB piece in Taylor sub-steps (for the choice only) */
static gk_status phi_hybrid(const cvg_par *par, gk_real h, gk_real w0, gk_real w1, gk_real c,
                            unsigned nd, gk_real phi[4], unsigned *nsub)
{
    gk_real om = par->omega, sk = par->skappa, sg = c > GK_R(0.0) ? GK_R(1.0) : GK_R(-1.0);
    gk_real g = sk * (GK_FABS(c) / om) / om, z = g * g, ts = om / (sk * GK_FABS(c));
    gk_real p0 = cvg_q(par, w0) / par->o2h, p1 = cvg_q(par, w1) / par->o2h;
    gk_real r0 = sg * sk * (w0 / om), r1 = sg * sk * (w1 / om);
    gk_real e[4], a0[5], a1[5], tc0[5], tc1[5], t0s[25], t1s[25];
    gk_real M[4], Wm[4], ah, al, bh, bl;
    unsigned cost[25], n0s[5], n1s[5], k0, k1, i, j, np = 0u, n0 = 0u, n1 = 0u, tries;
    gk_status st;
    {
        gk_real cz = GK_CBRT(z);
        e[0] = gki_cvg_wkb_edge(z, cz, 0, 0);
        e[1] = gki_cvg_wkb_edge(z, cz, 1, 0);
        e[2] = gki_cvg_wkb_edge(z, cz, 0, 1);
        e[3] = gki_cvg_wkb_edge(z, cz, 1, 1);
    }
    /* candidates: the end itself when admissible (for some piece), and zone-edge anchors */
    k0 = anchors(r0, p0, r1, e, a0);
    if (gki_cvg_wkb_adm(p0, z)) a0[k0++] = r0;
    k1 = anchors(-r1, p1, -r0, e, a1); /* the end is the start of the mirrored segment */
    for (j = 0u; j < k1; j++) a1[j] = -a1[j];
    if (gki_cvg_wkb_adm(p1, z)) a1[k1++] = r1;
    /* Taylor sub-steps from each end to each of its anchors (0: the end itself) */
    for (i = 0u; i < k0; i++) {
        gk_real t = (a0[i] - r0) * ts;
        tc0[i] = t;
        n0s[i] = t != GK_R(0.0) ? gki_cvg_taylor_count(par, GK_FABS(t), w0, t > 0 ? c : -c) : 0u;
        if (t != GK_R(0.0) && n0s[i] == 0u) n0s[i] = ~0u;
    }
    for (j = 0u; j < k1; j++) {
        gk_real t = (a1[j] - r1) * ts;
        tc1[j] = t;
        n1s[j] = t != GK_R(0.0) ? gki_cvg_taylor_count(par, GK_FABS(t), w1, t > 0 ? c : -c) : 0u;
        if (t != GK_R(0.0) && n1s[j] == 0u) n1s[j] = ~0u;
    }
    for (i = 0u; i < k0; i++) {
        for (j = 0u; j < k1; j++) {
            if (!(a1[j] > a0[i]) || n0s[i] == ~0u || n1s[j] == ~0u) continue;
            if (nd != 0u && n0s[i] + n1s[j] + CVG_WKB_SUBSTEPS >= nd) continue;
            t0s[np] = tc0[i];
            t1s[np] = tc1[j];
            cost[np++] = n0s[i] + n1s[j];
        }
    }
    /* cheapest first; a WKB piece that turns out not admissible (its own test at the rounded
     * anchor rates decides) gives way to the next candidate */
    for (tries = 0u; tries < np; tries++) {
        unsigned b = np;
        for (i = 0u; i < np; i++)
            if (cost[i] != ~0u && (b == np || cost[i] < cost[b])) b = i;
        if (b == np) break;
        cost[b] = ~0u;
        rate_at(w0, c, t0s[b], &ah, &al);
        rate_at(w1, c, t1s[b], &bh, &bl);
        st = gki_cvg_wkb_piece(par, (h - t0s[b]) + t1s[b], ah, al, bh, bl, c, Wm);
        if (st == GK_E_OVERFLOW) return st;
        if (st != GK_OK) continue;
        if (t0s[b] != GK_R(0.0)) {
            st = taylor_piece(par, w0, c, t0s[b], 0, M, &n0);
            if (st != GK_OK) return st;
            mat_mul(Wm, M); /* M = Wm M */
        } else {
            M[0] = Wm[0];
            M[1] = Wm[1];
            M[2] = Wm[2];
            M[3] = Wm[3];
        }
        if (t1s[b] != GK_R(0.0)) {
            st = taylor_piece(par, w1, c, t1s[b], 1, Wm, &n1);
            if (st != GK_OK) return st;
            mat_mul(Wm, M);
        }
        if (!phi_ok(M)) return GK_E_OVERFLOW;
        phi[0] = M[0];
        phi[1] = M[1];
        phi[2] = M[2];
        phi[3] = M[3];
        *nsub = n0 + n1;
        return GK_OK;
    }
    return GK_E_RANGE;
}

/* Nearest zone-edge point (|p| = eo oscillatory or ee exponential) in (r0, r1]; 0 if none. */
static int edge_ahead(gk_real r0, gk_real r1, gk_real eo, gk_real ee, gk_real *a)
{
    gk_real pts[4], ro = eo > GK_R(0.0) && eo < GK_R(1.0) ? GK_SQRT(GK_R(1.0) - eo) : GK_R(-1.0);
    gk_real re = ee > GK_R(0.0) ? GK_SQRT(GK_R(1.0) + ee) : GK_R(-1.0);
    unsigned np = 0u, i;
    int found = 0;
    if (re >= GK_R(0.0)) pts[np++] = -re;
    if (ro >= GK_R(0.0)) {
        pts[np++] = -ro;
        pts[np++] = ro;
    }
    if (re >= GK_R(0.0)) pts[np++] = re;
    for (i = 0u; i < np; i++) {
        if (pts[i] > r0 && pts[i] <= r1 && (!found || pts[i] < *a)) {
            *a = pts[i];
            found = 1;
        }
    }
    return found;
}

/* WKB - Taylor - WKB: both ends admissible, but no turning-point connection between them
 * (steep ramps: the zones of both turning points merge): WKB within the end regions up to the
 * nearest zone edges, one Taylor piece between those. GK_E_RANGE if not cheaper than nd. */
static gk_status phi_wtw(const cvg_par *par, gk_real h, gk_real w0, gk_real w1, gk_real c,
                         unsigned nd, gk_real phi[4], unsigned *nsub)
{
    gk_real om = par->omega, sk = par->skappa, sg = c > GK_R(0.0) ? GK_R(1.0) : GK_R(-1.0);
    gk_real g = sk * (GK_FABS(c) / om) / om, z = g * g, ts = om / (sk * GK_FABS(c));
    gk_real p0 = cvg_q(par, w0) / par->o2h, p1 = cvg_q(par, w1) / par->o2h;
    gk_real r0 = sg * sk * (w0 / om), r1 = sg * sk * (w1 / om), cz = GK_CBRT(z);
    gk_real eo = gki_cvg_wkb_edge(z, cz, 0, 1), ee = gki_cvg_wkb_edge(z, cz, 1, 1);
    gk_real m0, m1, t0, t1, ah, al, bh, bl, A[4], B[4];
    unsigned n, nt = 0u;
    gk_status st;
    if (!gki_cvg_wkb_adm(p0, z) || !gki_cvg_wkb_adm(p1, z)) return GK_E_RANGE;
    /* the edge on the end's own side of r = 0, or the end itself when it is beyond it */
    if (!edge_ahead(r0, r1, eo, ee, &m0) || (m0 > GK_R(0.0)) != (r0 > GK_R(0.0))) m0 = r0;
    if (!edge_ahead(-r1, -r0, eo, ee, &m1) || (m1 > GK_R(0.0)) != (-r1 > GK_R(0.0))) m1 = -r1;
    m1 = -m1;
    if (!(m1 > m0) || (m0 == r0 && m1 == r1)) return GK_E_RANGE;
    t0 = m0 == r0 ? GK_R(0.0) : (m0 - r0) * ts; /* time of the first edge */
    t1 = m1 == r1 ? h : h + (m1 - r1) * ts;     /* time of the second */
    rate_at(w0, c, t0, &ah, &al);
    rate_at(w1, c, t1 - h, &bh, &bl);
    n = gki_cvg_taylor_count(par, t1 - t0, ah, c);
    if (n == 0u || (nd != 0u && n + 2u * CVG_WKB_SUBSTEPS >= nd)) return GK_E_RANGE;
    A[0] = GK_R(1.0);
    A[1] = GK_R(0.0);
    A[2] = GK_R(0.0);
    A[3] = GK_R(1.0);
    if (t0 != GK_R(0.0)) {
        st = gki_cvg_wkb_piece(par, t0, w0, GK_R(0.0), ah, al, c, A);
        if (st != GK_OK) return st == GK_E_OVERFLOW ? st : GK_E_RANGE;
    }
    st = gki_cvg_phi_taylor(par, t1 - t0, ah, c, phi, &nt);
    if (st != GK_OK) return st;
    mat_mul(phi, A); /* A = T A */
    if (t1 != h) {
        st = gki_cvg_wkb_piece(par, h - t1, bh, bl, w1, GK_R(0.0), c, B);
        if (st != GK_OK) return st == GK_E_OVERFLOW ? st : GK_E_RANGE;
        mat_mul(B, A); /* A = B T A */
    }
    if (!phi_ok(A)) return GK_E_OVERFLOW;
    phi[0] = A[0];
    phi[1] = A[1];
    phi[2] = A[2];
    phi[3] = A[3];
    *nsub = nt;
    return GK_OK;
}

gk_status gki_cvg_phi_par(const cvg_par *par, gk_real h, gk_real w0, gk_real w1, gk_real phi[4],
                         gk_cvg_info *info)
{
    gk_cvg_info dummy;
    gk_real c;
    gk_status st;
    unsigned n = 0u, nd;
    if (info == NULL) info = &dummy;
    if (w0 == w1 || par->kappa == GK_R(0.0)) return phi_const(h, cvg_q(par, w0), phi, info);
    c = (w1 - w0) / h;
    if (!gk_finite(c)) return GK_E_RANGE;
    /* one Taylor sub-step (short segments, the usual case at h w <= 1): nothing is cheaper */
    nd = gki_cvg_taylor_count(par, h, w0, c);
    if (nd != 1u) {
        st = gki_cvg_wkb_piece(par, h, w0, GK_R(0.0), w1, GK_R(0.0), c, phi);
        if (st == GK_OK) {
            info->method = GK_CVG_M_WKB;
            info->substeps = 0u;
            return GK_OK;
        }
        if (st == GK_E_OVERFLOW) return st;
        st = phi_hybrid(par, h, w0, w1, c, nd, phi, &n);
        if (st == GK_E_RANGE) st = phi_wtw(par, h, w0, w1, c, nd, phi, &n);
        if (st == GK_OK) {
            info->method = GK_CVG_M_HYBRID;
            info->substeps = n;
            return GK_OK;
        }
        if (st == GK_E_OVERFLOW) return st;
    }
    st = gki_cvg_phi_taylor(par, h, w0, c, phi, &n);
    if (st != GK_OK) return st;
    info->method = GK_CVG_M_TAYLOR;
    info->substeps = n;
    return GK_OK;
}
