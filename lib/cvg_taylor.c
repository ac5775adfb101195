/*
 * cvg_taylor.c - centred Taylor series transition matrix of y'' + q(t) y = 0 for a linear
 * rate (the robust fallback of gki_cvg_phi_par; see cvg_phi.c for the method). In its own
 * translation unit so that its frame is not merged into, and nested below, the frames of
 * the WKB and closed-form paths (worst-case stack per public call).
 *
 * Taylor sub-step: with x the half length and s in [-1, 1] the scaled time from the sub-step
 * centre, d^2y/ds^2 = -(Q0 + Q1 s + Q2 s^2) y, Q0 = x^2 q_m, Q1 = x^3 q'_m, Q2 = x^4 q''/2.
 * The coefficients obey m(m-1) a_m = -(Q0 a_{m-2} + Q1 a_{m-3} + Q2 a_{m-4}) (a rolling
 * recurrence: only the last four coefficients are kept). The sub-step is chosen so that
 * M = |Q0| + |Q1| + |Q2| <= RHO^2; then |a_m| is majorised by the series of cosh(RHO s) and
 * the sums at s = +-1 lose at most a factor cosh(RHO) to cancellation.
 * Phi(sub-step) = Y(+1) Y(-1)^-1 with Y = [[u, v], [u', v']] (det Y = 1, so the inverse is the
 * adjugate).
 */
#include "cvg_int.h"

/* sub_at is inlined at both of its calls (one call per sub-step otherwise, under -Os) */
#if defined(__GNUC__)
#define CVG_INLINE static inline __attribute__((always_inline))
#else
#define CVG_INLINE static inline
#endif

#ifdef GK_REAL_FLOAT
#define CVG_TAYLOR_TOL GK_R(3e-8)
#else
#define CVG_TAYLOR_TOL GK_R(5e-17)
#endif

/* Majorant bound of one Taylor sub-step: M <= RHO2 (RHO = 4): the sums at s = +-1 lose at most
 * cosh(4) = 27 to cancellation (about 3e-15 in double), the series stops by m ~ 34. */
#define CVG_RHO2 GK_R(16.0)
#define CVG_RHO GK_R(4.0)
/* Largest series index + 2 (hard cap). Float: the stop test ends by m = 34 for any M <= 16
 * (slowest: Q2 = +-16), the coefficients at m = 40 are below 2e-13. Double: Q2-dominated
 * sub-steps reach the cap, where the coefficients are about 1e-17. */
#ifdef GK_REAL_FLOAT
#define CVG_MMAX 40
#else
#define CVG_MMAX 48
#endif
/* |entries| above this count as overflow of the transition matrix. */

#ifndef GK_REAL_FLOAT
/* -1/(m(m-1)) for m = 2..CVG_MMAX - 1 (negated: the recurrence needs no separate negation).
 * Double build only: the float build divides by -m(m-1), formed exactly from m in the loop
 * (flash; the quotient is correctly rounded) */
static const gk_real ninv_mm1[CVG_MMAX - 2] = {
    GK_R(-0.5),
    GK_R(-0.16666666666666666),
    GK_R(-0.083333333333333329),
    GK_R(-0.050000000000000003),
    GK_R(-0.033333333333333333),
    GK_R(-0.023809523809523808),
    GK_R(-0.017857142857142856),
    GK_R(-0.013888888888888888),
    GK_R(-0.011111111111111112),
    GK_R(-0.0090909090909090905),
    GK_R(-0.007575757575757576),
    GK_R(-0.00641025641025641),
    GK_R(-0.0054945054945054949),
    GK_R(-0.0047619047619047623),
    GK_R(-0.0041666666666666666),
    GK_R(-0.0036764705882352941),
    GK_R(-0.0032679738562091504),
    GK_R(-0.0029239766081871343),
    GK_R(-0.002631578947368421),
    GK_R(-0.0023809523809523812),
    GK_R(-0.0021645021645021645),
    GK_R(-0.001976284584980237),
    GK_R(-0.0018115942028985507),
    GK_R(-0.0016666666666666668),
    GK_R(-0.0015384615384615385),
    GK_R(-0.0014245014245014246),
    GK_R(-0.0013227513227513227),
    GK_R(-0.0012315270935960591),
    GK_R(-0.0011494252873563218),
    GK_R(-0.0010752688172043011),
    GK_R(-0.0010080645161290322),
    GK_R(-0.000946969696969697),
    GK_R(-0.00089126559714795004),
    GK_R(-0.00084033613445378156),
    GK_R(-0.00079365079365079365),
    GK_R(-0.00075075075075075074),
    GK_R(-0.00071123755334281653),
    GK_R(-0.00067476383265856947),
    GK_R(-0.00064102564102564103),
    GK_R(-0.00060975609756097561),
    GK_R(-0.00058072009291521487),
    GK_R(-0.00055370985603543741),
    GK_R(-0.00052854122621564484),
    GK_R(-0.00050505050505050505),
    GK_R(-0.00048309178743961351),
    GK_R(-0.00046253469010175765),
};
/* a_m from the recurrence sum x: even index m, odd index m + 1 (me = m) */
#define CVG_COEF_E(x) ((x)*ninv_mm1[m - 2])
#define CVG_COEF_O(x) ((x)*ninv_mm1[m - 1])
#else
/* -m(m-1) and -(m+1)m are exact in float for m < 4096 */
#define CVG_COEF_E(x) ((x) / (me - me * me))
#define CVG_COEF_O(x) ((x) / (-me - me * me))
#endif


/* The loop body per lane i: the even index m, the odd m + 1 (history shifted by one), the
 * shift by two. Size-optimised builds (the firmware, -Os) write the two lanes out: with
 * constant indices the arrays become registers. Otherwise a loop over the lanes, which a
 * vectorising compiler runs in one pass of two-element vectors (GCC -O2 on x86-64: the
 * sub-step in about 3/4 of the scalar form's instructions). The values are the same either
 * way. */
#define CVG_EVEN(i)                                                                                \
    do {                                                                                           \
        ae[i] = CVG_COEF_E(Q0 * h2[i] + Q1 * h3[i] + Q2 * h4[i]);                                  \
        e[i] += ae[i];                                                                             \
        de[i] += me * ae[i];                                                                       \
    } while (0)
#define CVG_ODD(i)                                                                                 \
    do {                                                                                           \
        ao[i] = CVG_COEF_O(Q0 * h1[i] + Q1 * h2[i] + Q2 * h3[i]);                                  \
        o[i] += ao[i];                                                                             \
        dd[i] += mo * ao[i];                                                                       \
    } while (0)
#define CVG_SHIFT(i)                                                                               \
    do {                                                                                           \
        h4[i] = h2[i];                                                                             \
        h3[i] = h1[i];                                                                             \
        h2[i] = ae[i];                                                                             \
        h1[i] = ao[i];                                                                             \
    } while (0)

/* One centred Taylor sub-step in the scaled variable s: P = Phi_s(-1 -> +1). External
 * linkage so that it is not inlined: its 20 live reals then do not share a frame with the
 * set-up code that calls log/cbrt (worst-case stack). */
void gki_cvg_taylor_sub(gk_real Q0, gk_real Q1, gk_real Q2, gk_real P[4])
{
    /* The two solutions u (lane 0: a_0, a_1 = 1, 0) and v (lane 1: 0, 1) run in lanes of
     * two-element arrays with the same operations per lane (a compiler may pair the lanes in
     * vector registers; the values are those of two scalar recurrences). e, o: even/odd sums of
     * a_m; de, dd: even/odd sums of m*a_m; h1..h4: the history a_{m-1..m-4}. */
    gk_real e[2], o[2], de[2], dd[2], h1[2], h2[2], h3[2], h4[2], me;
    int m;
#ifndef __OPTIMIZE_SIZE__
    int i;
#endif
#ifdef GK_REAL_FLOAT
    /* m = 2, 3 written out: the products with the zeros and ones of the start drop out */
    {
        gk_real u2 = Q0 * GK_R(-0.5), u3 = Q1 * GK_R(-0.16666666666666666),
                v3 = Q0 * GK_R(-0.16666666666666666); /* v_2 = 0 */
        e[0] = GK_R(1.0) + u2;
        o[0] = u3;
        de[0] = GK_R(2.0) * u2;
        dd[0] = GK_R(3.0) * u3;
        e[1] = GK_R(0.0);
        o[1] = GK_R(1.0) + v3;
        de[1] = GK_R(0.0);
        dd[1] = GK_R(1.0) + GK_R(3.0) * v3;
        h1[0] = u3;
        h2[0] = u2;
        h3[0] = GK_R(0.0);
        h4[0] = GK_R(1.0);
        h1[1] = v3;
        h2[1] = GK_R(0.0);
        h3[1] = GK_R(1.0);
        h4[1] = GK_R(0.0);
        me = GK_R(4.0);
        m = 4;
    }
#else
    /* m = 2..5 written out: the products with the zeros and ones of the start drop out (the
     * values and the order of the sums are those of the loop) */
    {
        gk_real u2 = Q0 * ninv_mm1[0], u3 = Q1 * ninv_mm1[1];
        gk_real u4 = (Q0 * u2 + Q2) * ninv_mm1[2], u5 = (Q0 * u3 + Q1 * u2) * ninv_mm1[3];
        gk_real v3 = Q0 * ninv_mm1[1], v4 = Q1 * ninv_mm1[2]; /* v_2 = 0 */
        gk_real v5 = (Q0 * v3 + Q2) * ninv_mm1[3];
        e[0] = (GK_R(1.0) + u2) + u4;
        o[0] = u3 + u5;
        de[0] = GK_R(2.0) * u2 + GK_R(4.0) * u4;
        dd[0] = GK_R(3.0) * u3 + GK_R(5.0) * u5;
        e[1] = v4;
        o[1] = (GK_R(1.0) + v3) + v5;
        de[1] = GK_R(4.0) * v4;
        dd[1] = (GK_R(1.0) + GK_R(3.0) * v3) + GK_R(5.0) * v5;
        h1[0] = u5;
        h2[0] = u4;
        h3[0] = u3;
        h4[0] = u2;
        h1[1] = v5;
        h2[1] = v4;
        h3[1] = v3;
        h4[1] = GK_R(0.0);
        me = GK_R(6.0);
        if (GK_R(5.0) * (GK_FABS(u5) + GK_FABS(u4) + GK_FABS(u3) + GK_FABS(v5) + GK_FABS(v4) +
                         GK_FABS(v3)) <
            CVG_TAYLOR_TOL)
            m = CVG_MMAX; /* the test of the loop at m = 4: done */
        else
            m = 6;
    }
#endif
    for (; m < CVG_MMAX; m += 2) {
        gk_real mo = me + GK_R(1.0), ae[2], ao[2];
#ifdef __OPTIMIZE_SIZE__
        CVG_EVEN(0);
        CVG_EVEN(1);
        CVG_ODD(0);
        CVG_ODD(1);
        CVG_SHIFT(0);
        CVG_SHIFT(1);
#else
        for (i = 0; i < 2; i++) {
            CVG_EVEN(i);
            CVG_ODD(i);
            CVG_SHIFT(i);
        }
#endif
        me += GK_R(2.0);
        /* the next three coefficients depend on a_{m+1}, a_m, a_{m-1}; all small => done
         * (M <= RHO^2 makes the remaining terms decrease at least by a factor M/((m+2)(m+1))) */
        if (mo * (GK_FABS(h1[0]) + GK_FABS(h2[0]) + GK_FABS(h3[0]) + GK_FABS(h1[1]) +
                  GK_FABS(h2[1]) + GK_FABS(h3[1])) <
            CVG_TAYLOR_TOL)
            break;
    }
    {
        gk_real up = e[0] + o[0], um = e[0] - o[0], usp = dd[0] + de[0], usm = dd[0] - de[0];
        gk_real vp = e[1] + o[1], vm = e[1] - o[1], vsp = dd[1] + de[1], vsm = dd[1] - de[1];
        P[0] = up * vsm - vp * usm;
        P[1] = vp * um - up * vm;
        P[2] = usp * vsm - vsp * usm;
        P[3] = vsp * um - usp * vm;
    }
}

/* G(u) = integral of sqrt(kappa u^2 - w^2) du for u >= wc = w/sqrt(kappa) (G(wc) = 0) */
static gk_real grow_G(const cvg_par *par, gk_real u)
{
    gk_real su = par->skappa * u, sq, o = par->omega;
    if (!(su > o)) return GK_R(0.0);
    sq = GK_SQRT((su - o) * (su + o));
    return GK_R(0.5) * (u * sq - o * o / par->skappa * GK_LOG((su + sq) / o));
}

/* integral over the segment of sqrt(max(0, -q(t))) for W linear wa -> wb over len */
static gk_real growth_exponent(const cvg_par *par, gk_real wa, gk_real wb, gk_real len)
{
    gk_real dw = GK_FABS(wb - wa), ga, gb, g;
    if (par->kappa <= GK_R(0.0) || dw == GK_R(0.0)) return GK_R(0.0);
    ga = grow_G(par, GK_FABS(wa));
    gb = grow_G(par, GK_FABS(wb));
    /* |W| runs down to 0 and up again (an end at 0 has G = 0: either form) */
    if ((wa < GK_R(0.0)) != (wb < GK_R(0.0)))
        g = ga + gb;
    else
        g = GK_FABS(gb - ga);
    return g * (len / dw);
}

/* Sub-step count of gki_cvg_phi_taylor over [0, len] (rate wa at 0, slope c): the smallest n
 * with M = x^2 (max|q| + x (G1 + x G2)) <= RHO^2, x = len/(2n), first from the q term alone;
 * 0 when it exceeds GK_CVG_MAX_SUBSTEPS. */
unsigned gki_cvg_taylor_count(const cvg_par *par, gk_real len_s, gk_real wa, gk_real c)
{
    /* a piece may run backward (len_s < 0): the count depends on its length */
    const gk_real len = GK_FABS(len_s);
    gk_real wb = wa + c * len_s;
    /* |q| only sizes the sub-steps: the fast q (absolute error ~ eps omega^2) is enough, the
     * precise recomputation of gki_cvg_q2 near the critical rate is left to the sub-steps */
    gk_real qa = GK_FABS(par->o2h - par->kh * (wa * wa));
    gk_real qb = GK_FABS(par->o2h - par->kh * (wb * wb));
    gk_real maxq = qa > qb ? qa : qb;
    gk_real wmax = GK_FABS(wa) > GK_FABS(wb) ? GK_FABS(wa) : GK_FABS(wb);
    gk_real G1 = GK_R(2.0) * par->kappa * wmax * GK_FABS(c);
    gk_real G2 = par->kappa * c * c;
    gk_real nr, x, M;
    unsigned n;
    /* the rate crosses 0 (an end at 0 has q = omega^2 already: either form) */
    if ((wa < GK_R(0.0)) != (wb < GK_R(0.0))) {
        gk_real o2 = par->omega * par->omega;
        if (o2 > maxq) maxq = o2;
    }
    nr = GK_R(0.5) * len * GK_SQRT(GK_R(3.0) * maxq) / CVG_RHO;
    if (!(nr >= GK_R(0.0) && nr < (gk_real)GK_CVG_MAX_SUBSTEPS)) return 0u;
    n = (unsigned)nr + 1u;
    x = GK_R(0.5) * len / (gk_real)n;
    M = x * x * (maxq + x * (G1 + x * G2));
    if (M > CVG_RHO2) {
        gk_real n2 = GK_R(0.5) * len * GK_CBRT(GK_R(3.0) * G1 / CVG_RHO2);
        gk_real n3 = GK_R(0.5) * len * GK_SQRT(GK_SQRT(GK_R(3.0) * G2) / CVG_RHO);
        if (n2 > nr) nr = n2;
        if (n3 > nr) nr = n3;
        if (!(nr < (gk_real)GK_CVG_MAX_SUBSTEPS)) return 0u;
        n = (unsigned)nr + 1u;
    }
    return n;
}

/* Sub-step plan of gki_cvg_phi_taylor for a segment whose uniform count n
 * (gki_cvg_taylor_count, which the path choice uses) is at least CVG_SPLIT_MIN: CVG_PIECES
 * pieces of equal length with their own uniform counts if that needs fewer sub-steps in total
 * (|q| varies along the segment; the uniform count is sized by its largest |q|). Every sub-step
 * still has M <= RHO^2. Returns the total; *npc = pieces (1 or CVG_PIECES). */
#define CVG_PIECES 8u
#define CVG_SPLIT_MIN 12u
static unsigned taylor_split(const cvg_par *par, gk_real len, gk_real wa, gk_real c, unsigned n,
                             unsigned *npc)
{
    unsigned tot = 0u, i;
    gk_real L = len / (gk_real)CVG_PIECES;
    for (i = 0u; i < CVG_PIECES; i++) {
        unsigned k = gki_cvg_taylor_count(par, L, wa + c * (L * (gk_real)i), c);
        if (k == 0u) return n;
        tot += k;
    }
    if (tot >= n) return n;
    *npc = CVG_PIECES;
    return tot;
}

/* One sub-step of half length x centred at time tm from the start (rate wa there, slope c):
 * o = its transition matrix in t. q at the centre from q(wa) and the rate increment d: rounding
 * of wm itself (eps*|W|) would perturb q by 2 kappa W eps |W|, too much near the critical rate. */
CVG_INLINE void sub_at(const cvg_par *par, gk_real wa, gk_real c, gk_real tm, gk_real x, gk_real q2,
                       gk_real o[4])
{
    gk_real d = c * tm, wm = wa + d;
    gk_real qm = par->o2h - par->kh * (wm * wm);
    gk_real x2 = x * x, q1;
    if (GK_FABS(qm) < GK_R(0.5) * par->o2h) {
        /* near the critical rate: rate at the centre as an unevaluated sum, q from it */
        gk_real de, wl;
        gki_cvg_two_prod(c, tm, &d, &de);
        cvg_two_sum(wa, d, &wm, &wl);
        qm = gki_cvg_q2(par, wm, wl + de);
    }
    q1 = GK_R(-2.0) * par->kappa * wm * c;
    gki_cvg_taylor_sub(x2 * qm, x2 * x * q1, x2 * x2 * q2, o);
    o[1] *= x;
    o[2] /= x;
}

/* Taylor transition over [0, len], rate wa at 0 with slope c: uniform sub-steps per piece
 * (taylor_split); n = the uniform count when the caller has it (gki_cvg_taylor_count of the same
 * arguments), 0 to count here. */
gk_status gki_cvg_phi_taylor(const cvg_par *par, gk_real len, gk_real wa, gk_real c, unsigned n,
                             gk_real phi[4], unsigned *nsub)
{
    gk_real q2, L;
    unsigned npc = 1u, ip, j, first = 1u;
    if (n == 0u) n = gki_cvg_taylor_count(par, len, wa, c);
    if (n != 1u) {
        /* the exact solution grows like exp(integral of sqrt(-q) where q < 0): overflow. The
         * upper bound len*sqrt(-min q) first (free of the cancellation of G(wb) - G(wa) at
         * wa ~ wb). One sub-step has len*sqrt|q| <= 8 at both ends (M <= RHO^2): no test. */
        gk_real wb = wa + c * len; /* the fast q suffices for this pre-test */
        gk_real qas = par->o2h - par->kh * (wa * wa), qbs = par->o2h - par->kh * (wb * wb);
        gk_real qmin = qas < qbs ? qas : qbs;
        if (qmin < GK_R(0.0) && len * GK_SQRT(-qmin) > GK_LOG(CVG_BIG) + GK_R(2.0) &&
            growth_exponent(par, wa, wb, len) > GK_LOG(CVG_BIG) + GK_R(2.0))
            return GK_E_OVERFLOW;
        if (n == 0u) return GK_E_RANGE;
        if (n >= CVG_SPLIT_MIN) n = taylor_split(par, len, wa, c, n, &npc);
    }
    q2 = -par->kappa * c * c;
    *nsub = n;
    L = npc == 1u ? len : len / (gk_real)npc;
    for (ip = 0u; ip < npc; ip++) {
        gk_real t0 = L * (gk_real)ip, x;
        unsigned m = npc == 1u ? n : gki_cvg_taylor_count(par, L, wa + c * t0, c);
        x = GK_R(0.5) * L / (gk_real)m;
        for (j = 0u; j < m; j++) {
            gk_real P[4], t1, t2, t3, t4;
            sub_at(par, wa, c, t0 + x * (gk_real)(2u * j + 1u), x, q2, P);
            if (first) { /* P times the identity, exactly */
                t1 = P[0];
                t2 = P[1];
                t3 = P[2];
                t4 = P[3];
                first = 0u;
            } else {
                t1 = P[0] * phi[0] + P[1] * phi[2];
                t2 = P[0] * phi[1] + P[1] * phi[3];
                t3 = P[2] * phi[0] + P[3] * phi[2];
                t4 = P[2] * phi[1] + P[3] * phi[3];
            }
            phi[0] = t1;
            phi[1] = t2;
            phi[2] = t3;
            phi[3] = t4;
            if (!gki_cvg_phi_ok(phi)) return GK_E_OVERFLOW;
        }
    }
    return GK_OK;
}
