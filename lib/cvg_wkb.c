/*
 * cvg_wkb.c - Liouville-Green (WKB) transition matrix of y'' + q(t) y = 0 for a linear rate,
 * q = w^2 - kappa W(t)^2, in the oscillatory region (q > 0 on the whole segment).
 *
 * Dimensionless: tau = w t, V = W/w, p = 1 - kappa V^2 = q/w^2, C = c/w^2 (c = dW/dt),
 * z = kappa C^2, zeta = z/p^3 (the local adiabaticity parameter).
 * Two solutions y = A cos(phi), A sin(phi), A = wt^(-1/2), phi' = wt, with the phase
 * derivative wt (in tau units) solving wt^2 = p + 3/4 (wt'/wt)^2 - 1/2 wt''/wt; its
 * asymptotic series (derived symbolically; every term depends on p only because
 * p'^2 = 4 kappa C^2 (1 - p) and p'' = -2 kappa C^2) is
 *   wt = sqrt(p) (1 + sum_n zeta^n P_n(p)),   P_1 = (5 - 3p)/8, P_2 = ..., n <= 6,
 *   dwt/dp = (f + 2 sum_n zeta^n D_n(p)) / (2 sqrt(p)), D_n = p P_n' - 3n P_n.
 * The phase: phi = phi0 + F with phi0 = integral of sqrt(p) dtau, in closed form
 *   phi0(1) - phi0(0) = h~ B / (2 dr),  r = sqrt(kappa) V,  s = sqrt(p),
 *   B = (x - sin x) + (1 + cos S) sin x,  x = theta1 - theta0 = asin r1 - asin r0,
 * evaluated without cancellation (sin x, 1 + cos S as sums of positive terms), and the
 * correction, using  integral p^(-m-1/2) dV = [V p^(-m+1/2) + (2m-2) I_(m-1)]/(2m-1),
 *   F = kappa C V p^(-3/2) sum_n zeta^(n-1) T_n(p).
 * Phi = Y(h) Y(0)^-1 with Y = [[A cos, A sin], [A' cos - sin/A, A' sin + cos/A]] (det Y = 1),
 * which depends on phi only through the difference phi(h) - phi(0): no normalisation is needed
 * (the paper's Gamma(1/2 - mu) factors cancel in Phi and overflow for small |c|).
 *
 * Order selection: with CB_n = max over p in (0,1] of |P_n|, |D_n|, the smallest N <= 6 with
 * (1 + phase) * zeta^(N+1) * CB_(N+1) <= CVG_WKB_TOL at both ends is used; none -> rejected.
 */
#include "cvg_int.h"

#ifdef GK_REAL_FLOAT
#define CVG_WKB_TOL GK_R(2e-8)
#else
#define CVG_WKB_TOL GK_R(1e-15)
#endif
/* below this p the closed-form phase is still exact, but zeta grows like p^-3 anyway */
#define CVG_WKB_PMIN GK_R(0.01)
#define CVG_WKB_NMAX 6
/* CVG_WKB_ZMAX (zeta >= z: above it even N = 6 cannot meet the tolerance) is in cvg_int.h */
#ifdef GK_REAL_FLOAT
/* float: the phase h*w carries a relative rounding of a few eps; above ~25 rad the Taylor
 * product (errors add like a random walk) is the more accurate choice */
#define CVG_WKB_HTMAX GK_R(25.0)
#else
#define CVG_WKB_HTMAX GK_R(1e30)
#endif

static const gk_real wkb_P[27] = {
    GK_R(0.625),
    GK_R(-0.375),
    GK_R(-8.6328125),
    GK_R(10.359375),
    GK_R(-2.3203125),
    GK_R(404.4189453125),
    GK_R(-727.9541015625),
    GK_R(377.4287109375),
    GK_R(-48.9638671875),
    GK_R(-39124.497222900391),
    GK_R(93898.793334960938),
    GK_R(-76681.432067871094),
    GK_R(23944.011108398438),
    GK_R(-2121.9908752441406),
    GK_R(6421968.9249992371),
    GK_R(-19265906.774997711),
    GK_R(21496648.874015808),
    GK_R(-10845488.010566711),
    GK_R(2350780.8708457947),
    GK_R(-155502.44594192505),
    GK_R(-1601920194.1311657),
    GK_R(5766912698.8721962),
    GK_R(-8162048438.0100527),
    GK_R(5715150795.7033911),
    GK_R(-2032094724.2404468),
    GK_R(331174389.48246431),
    GK_R(-17286447.871318102),
};
static const unsigned char wkb_P_off[7] = {0, 2, 5, 9, 14, 20, 27};
static const gk_real wkb_D[27] = {
    GK_R(-1.875),
    GK_R(0.75),
    GK_R(51.796875),
    GK_R(-51.796875),
    GK_R(9.28125),
    GK_R(-3639.7705078125),
    GK_R(5823.6328125),
    GK_R(-2642.0009765625),
    GK_R(293.783203125),
    GK_R(469493.96667480469),
    GK_R(-1032886.7266845703),
    GK_R(766814.32067871094),
    GK_R(-215496.09997558594),
    GK_R(16975.927001953125),
    GK_R(-96329533.874988556),
    GK_R(269722694.84996796),
    GK_R(-279456435.36220551),
    GK_R(130145856.12680054),
    GK_R(-25858589.579303741),
    GK_R(1555024.4594192505),
    GK_R(28834563494.360985),
    GK_R(-98037515880.827347),
    GK_R(130592775008.16084),
    GK_R(-85727261935.550873),
    GK_R(28449326139.366257),
    GK_R(-4305267063.2720356),
    GK_R(207437374.45581722),
};
static const unsigned char wkb_D_off[7] = {0, 2, 5, 9, 14, 20, 27};
static const gk_real wkb_T[57] = {
    GK_R(0.20833333333333334),    GK_R(0.041666666666666664),   GK_R(-0.95920138888888884),
    GK_R(0.38368055555555558),    GK_R(-0.0036458333333333334), GK_R(-0.0048611111111111112),
    GK_R(-0.0097222222222222224), GK_R(26.961263020833332),     GK_R(-26.961263020833332),
    GK_R(4.8994140625),           GK_R(0.003363715277777778),   GK_R(0.0038442460317460315),
    GK_R(0.0046130952380952382),  GK_R(0.0061507936507936506),  GK_R(0.012301587301587301),
    GK_R(-1863.0712963285901),    GK_R(2980.9140741257443),     GK_R(-1354.4105137416295),
    GK_R(151.56285923549106),     GK_R(-0.0085266113281249993), GK_R(-0.0093017578125000003),
    GK_R(-0.010335286458333334),  GK_R(-0.011811755952380952),  GK_R(-0.014174107142857143),
    GK_R(-0.018898809523809523),  GK_R(-0.037797619047619045),  GK_R(237850.70092589766),
    GK_R(-523271.54203697486),    GK_R(388614.42891862657),     GK_R(-109331.93211223462),
    GK_R(8639.0646632159205),     GK_R(0.042235056559244789),   GK_R(0.045050726996527776),
    GK_R(0.048516167534722224),   GK_R(0.052926728219696968),   GK_R(0.058807475799663299),
    GK_R(0.067208543771043766),   GK_R(0.080650252525252528),   GK_R(0.10753367003367004),
    GK_R(0.21506734006734007),    GK_R(-48543036.185792901),    GK_R(135920501.32022011),
    GK_R(-140842530.97942927),    GK_R(65613330.677013762),     GK_R(-13045925.065523559),
    GK_R(785747.30043038749),     GK_R(-0.34580236086769711),   GK_R(-0.36400248512389166),
    GK_R(-0.38541439601353239),   GK_R(-0.41110868908110121),   GK_R(-0.44273243439503207),
    GK_R(-0.48298083752185317),   GK_R(-0.53664537502428122),   GK_R(-0.61330900002775002),
    GK_R(-0.73597080003330007),   GK_R(-0.98129440004440005),   GK_R(-1.9625888000888001),
};
static const unsigned char wkb_T_off[7] = {0, 2, 7, 15, 26, 40, 57};

/* max over p in (0, 1] of |P_n(p)| and |D_n(p)|, n = 1..7 (rounded up) */
static const gk_real wkb_CB[7] = {
    GK_R(1.875),      GK_R(51.75),         GK_R(3634.0),           GK_R(468462.0),
    GK_R(96060091.0), GK_R(28736656486.0), GK_R(11820186113057.0),
};

static gk_real poly(const gk_real *c, unsigned n, gk_real p)
{
    gk_real r = c[n - 1];
    unsigned i;
    for (i = n - 1; i > 0; i--) r = r * p + c[i - 1];
    return r;
}

/* The series sums at one end (a leaf: no calls, so its frame does not stack on libm's):
 * o[0] = 1 + sum zeta^n P_n(p), o[1] = sum zeta^n D_n(p), o[2] = sum zeta^(n-1) T_n(p). */
static void wkb_sums(gk_real p, gk_real zeta, unsigned N, gk_real o[3])
{
    gk_real f = GK_R(0.0), g = GK_R(0.0), T = GK_R(0.0);
    unsigned n;
    for (n = N; n >= 1u; n--) {
        f = zeta *
            (f + poly(wkb_P + wkb_P_off[n - 1], (unsigned)(wkb_P_off[n] - wkb_P_off[n - 1]), p));
        g = zeta *
            (g + poly(wkb_D + wkb_D_off[n - 1], (unsigned)(wkb_D_off[n] - wkb_D_off[n - 1]), p));
        T = zeta * T +
            poly(wkb_T + wkb_T_off[n - 1], (unsigned)(wkb_T_off[n] - wkb_T_off[n - 1]), p);
    }
    o[0] = f + GK_R(1.0);
    o[1] = g;
    o[2] = T;
}

/* Amplitude A = wt^-1/2 (wt = sqrt(p) f), its tau derivative
 * dA/dtau = -1/2 wt^-3/2 dwt/dtau, dwt/dtau = (dp/dV)(dV/dtau) dwt/dp = -2 kappa V C dwt/dp,
 * and the phase correction F, from the sums o[] at one end (sp = sqrt(p)). Overwrites o[]
 * with {A, A', F}. External linkage so that it is not inlined: its temporaries (and its sqrt
 * call) then do not enlarge the frame of gki_cvg_wkb_phi, which also calls atan2 and sin/cos. */
void gki_cvg_wkb_end(gk_real kappa, gk_real V, gk_real p, gk_real sp, gk_real C, unsigned N,
                     gk_real o[3])
{
    gk_real A = GK_R(1.0) / GK_SQRT(sp * o[0]);
    gk_real Ad = kappa * V * C * (o[0] + GK_R(2.0) * o[1]) / (GK_R(2.0) * sp) * A * A * A;
    o[2] = N > 0u ? kappa * C * V / (p * sp) * o[2] : GK_R(0.0);
    o[0] = A;
    o[1] = Ad;
}

/* x - sin x without cancellation */
static gk_real x_minus_sin(gk_real x, gk_real sinx)
{
    gk_real x2 = x * x, r;
    int k;
    if (GK_FABS(x) >= GK_R(1.5)) return x - sinx;
    /* x^3/3! (1 - x^2/(4*5) (1 - x^2/(6*7) (...))) */
    r = GK_R(1.0);
    for (k = 23; k >= 5; k -= 2) r = GK_R(1.0) - x2 / ((gk_real)(k - 1) * (gk_real)k) * r;
    return x * x2 / GK_R(6.0) * r;
}

gk_status gki_cvg_wkb_phi(const cvg_par *par, gk_real h, gk_real w0, gk_real w1, gk_real phi[4])
{
    gk_real om = par->omega, kap = par->kappa, sk = par->skappa;
    gk_real V0, V1, C, z, p0, p1, s0, s1, r0, r1, dr, Nn, Dd, x, B, ht, dphi, z0, z1, zm;
    gk_real cs, sn, A0, A1, A0d, A1d;
    gk_real e0[3], e1[3];
    unsigned N;
    if (!(kap > GK_R(0.0))) return GK_E_RANGE;
    ht = om * h;
    C = (w1 - w0) / (om * ht);
    z = kap * C * C;
    if (!(z <= CVG_WKB_ZMAX) || !(ht <= CVG_WKB_HTMAX)) return GK_E_RANGE;
    p0 = cvg_q(par, w0) / par->o2h;
    p1 = cvg_q(par, w1) / par->o2h;
    if (!(p0 >= CVG_WKB_PMIN) || !(p1 >= CVG_WKB_PMIN)) return GK_E_RANGE;
    V0 = w0 / om;
    V1 = w1 / om;
    z0 = z / (p0 * p0 * p0);
    z1 = z / (p1 * p1 * p1);
    zm = z0 > z1 ? z0 : z1;
    /* order: first omitted term below the tolerance, over the whole phase (phase <= h~ since
     * p <= 1); decided before any transcendental function is evaluated */
    {
        gk_real zp = zm, lim = CVG_WKB_TOL / (GK_R(1.0) + ht);
        for (N = 0u; N <= (unsigned)CVG_WKB_NMAX; N++) {
            if (zp * wkb_CB[N] <= lim) break;
            zp *= zm;
        }
        if (N > (unsigned)CVG_WKB_NMAX) return GK_E_RANGE;
    }
    s0 = GK_SQRT(p0);
    s1 = GK_SQRT(p1);
    r0 = sk * V0;
    r1 = sk * V1;
    dr = sk * ((w1 - w0) / om);
    /* leading phase */
    Nn = GK_R(0.5) * dr * ((s0 + s1) + (r0 + r1) * (r0 + r1) / (s0 + s1));
    Dd = s0 * s1 + r0 * r1;
    x = GK_ATAN2(Nn, Dd);
    B = x_minus_sin(x, Nn) + (GK_R(0.5) * (p0 + p1 + dr * dr) + s0 * s1) * Nn;
    /* dr == 0 (rate change below the underflow threshold): the mean of sqrt(p) */
    dphi = dr != GK_R(0.0) ? ht * B / (GK_R(2.0) * dr) : ht * GK_R(0.5) * (s0 + s1);
    wkb_sums(p0, z0, N, e0);
    gki_cvg_wkb_end(kap, V0, p0, s0, C, N, e0);
    wkb_sums(p1, z1, N, e1);
    gki_cvg_wkb_end(kap, V1, p1, s1, C, N, e1);
    dphi += e1[2] - e0[2];
    gki_cvg_sincos(dphi, &sn, &cs);
    A0 = e0[0];
    A1 = e1[0];
    A0d = e0[1];
    A1d = e1[1];
    phi[0] = A1 / A0 * cs - A1 * A0d * sn;
    phi[1] = A1 * A0 * sn / om;
    phi[2] = om * (-A1d * A0d * sn + (A1d / A0 - A0d / A1) * cs - sn / (A1 * A0));
    phi[3] = A1d * A0 * sn + A0 / A1 * cs;
    if (!CVG_FIN(phi[0]) || !CVG_FIN(phi[1]) || !CVG_FIN(phi[2]) || !CVG_FIN(phi[3]))
        return GK_E_RANGE; /* caller falls back to Taylor */
    return GK_OK;
}
