/* cvg_int.h - private interface between the CVG state code and the transition-matrix code. */
#ifndef GYROKIT_CVG_INT_H
#define GYROKIT_CVG_INT_H

#include <stddef.h>

#include "gk_internal.h"
#include "gyrokit/cvg.h"

#include <stdint.h>

/* |entries| above this count as overflow of a transition matrix. */
#define CVG_BIG (GK_REAL_MAX / GK_R(16.0))

/* All four |entries| at most CVG_BIG (false for NaN and Inf too). */
int gki_cvg_phi_ok(const gk_real p[4]);

/* Derived model constants (validated by init); the struct is in cvg.h (gk_cvg.par). */
typedef gk_cvg_private_par cvg_par;

/* Keeps a helper out of its callers' frames (worst-case stack: GCC would otherwise merge the
 * frames of a static function called once, or place its FP registers in the caller's). */
#if defined(__GNUC__)
#define CVG_NOINLINE __attribute__((noinline))
#else
#define CVG_NOINLINE
#endif

/* Non-zero when the byte ranges [a, a+na) and [b, b+nb) overlap (addresses compared as
 * integers: the objects need not be parts of one array). */
static inline int cvg_overlaps(const void *a, size_t na, const void *b, size_t nb)
{
    uintptr_t pa = (uintptr_t)a, pb = (uintptr_t)b;
    return pa < pb + nb && pb < pa + na;
}

/* One Taylor sub-step of d^2y/ds^2 = -(Q0 + Q1 s + Q2 s^2) y from s = -1 to +1 (internal). */
void gki_cvg_taylor_sub(gk_real Q0, gk_real Q1, gk_real Q2, gk_real P[4]);

/* Taylor fallback for a linear rate: rate wa at 0 with slope c over [0, len] (cvg_taylor.c);
 * n = gki_cvg_taylor_count(par, len, wa, c) when the caller has it, else 0 (counted here).
 * GK_E_RANGE beyond GK_CVG_MAX_SUBSTEPS sub-steps, GK_E_OVERFLOW; *nsub = sub-steps used. */
gk_status gki_cvg_phi_taylor(const cvg_par *par, gk_real len, gk_real wa, gk_real c, unsigned n,
                             gk_real phi[4], unsigned *nsub);

/* Forces inlining (GCC and clang; plain inline elsewhere): small helpers whose pointer outputs
 * would otherwise keep their callers' values in memory and frames. */
#if defined(__GNUC__)
#define CVG_ALWAYS_INLINE static inline __attribute__((always_inline))
#else
#define CVG_ALWAYS_INLINE static inline
#endif

/* Veltkamp split / Dekker product: a*b = p + e exactly (no fma needed). */
#ifdef GK_REAL_FLOAT
#define CVG_SPLIT GK_R(4097.0)
#define CVG_SPLIT_MAX GK_R(1e15)
#else
#define CVG_SPLIT GK_R(134217729.0)
#define CVG_SPLIT_MAX GK_R(1e140)
#endif
CVG_ALWAYS_INLINE void cvg_two_prod(gk_real a, gk_real b, gk_real *p, gk_real *e)
{
    gk_real t = CVG_SPLIT * a, ah = t - (t - a), al = a - ah;
    gk_real u = CVG_SPLIT * b, bh = u - (u - b), bl = b - bh;
    *p = a * b;
    *e = ((ah * bh - *p) + ah * bl + al * bh) + al * bl;
}

/* the same, out of line (cold paths) */
void gki_cvg_two_prod(gk_real a, gk_real b, gk_real *p, gk_real *e);

CVG_ALWAYS_INLINE void cvg_two_sum(gk_real a, gk_real b, gk_real *s, gk_real *e)
{
    gk_real z, bp;
    z = a + b;
    bp = z - a;
    *e = (a - (z - bp)) + (b - bp);
    *s = z;
}

/* q(W) = omega^2 - kappa W^2 for W = w + wlo (unevaluated sum) with a relative (not only
 * absolute) error of a few ulp. */
gk_real gki_cvg_q2(const cvg_par *par, gk_real w, gk_real wlo);

/* gki_cvg_q2(par, w, 0) with its common branch inline (same value): the precise recomputation is
 * called only near the critical rate. */
static inline gk_real cvg_q(const cvg_par *par, gk_real w)
{
    gk_real q = par->o2h - par->kh * (w * w);
    return GK_FABS(q) < GK_R(0.5) * par->o2h ? gki_cvg_q2(par, w, GK_R(0.0)) : q;
}

/* Fills par from (K, omega); GK_E_CONFIG on bad values (NaN/Inf included), par untouched. */
gk_status gki_cvg_par_make(cvg_par *par, gk_real K, gk_real omega);

/* A segment: length, end rates, slope (w1 - w0) / h, and the sub-step count of the direct
 * Taylor path (0: beyond the cap). */
typedef struct cvg_seg {
    gk_real h, w0, w1, c; /* length, end rates, slope (w1 - w0) / h */
    unsigned nd;          /* sub-steps of the direct Taylor path (0: beyond the cap) */
} cvg_seg;

/* Transition matrix of y'' + q y = 0 on [0, sg->h], rate linear sg->w0 -> sg->w1 (inputs
 * validated: finite, h > 0; the caller fills h, w0, w1, the call sets c and nd). phi = {P11, P12,
 * P21, P22}; info must not be NULL. The segment lives in the caller's frame and is read back
 * from memory after every call (no callee-saved FP registers down the call tree: worst-case
 * stack). */
gk_status gki_cvg_phi_par(const cvg_par *par, cvg_seg *sg, gk_real phi[4], gk_cvg_info *info);

/* The constant-rate (B0) closed forms for the rate w over h (external linkage: its FP
 * registers stay out of the callers' frames; gk_cvg_step calls it directly). */
gk_status gki_cvg_phi_const(const cvg_par *par, gk_real h, gk_real w, gk_real phi[4],
                            gk_cvg_info *info);

/* x finite (not NaN, not +-Inf): one compare (both false for NaN), cheaper than gk_finite()
 * on the hot paths. */
#define CVG_FIN(x) (GK_FABS(x) <= GK_REAL_MAX)

/* The same test without a constant: x - x is 0 for a finite x, NaN for Inf and NaN (x must be
 * an expression without side effects; it is evaluated twice). */
#define CVG_FINITE(x) ((x) - (x) == GK_R(0.0))

/* sin and cos of x (any finite x) without libm's large-argument path: own Cody-Waite
 * reduction to |r| <= pi/4 and polynomials (cvg_phi.c). */
void gki_cvg_sincos(gk_real x, gk_real *sn, gk_real *cs);

/* WKB amplitude, its tau derivative and the phase correction at one end (cvg_wkb.c). */
void gki_cvg_wkb_end(gk_real p, gk_real sp, gk_real r, gk_real g, unsigned N, int far,
                     gk_real o[4]);

/* 1 when an end at p (signed, q/w^2) is admissible for the WKB expansion at z = g^2
 * (g = sqrt(kappa) c/w^2), for a turning-point connection or for a piece within one region of
 * phase <= 1023 (the piece's own test decides) */
int gki_cvg_wkb_adm(gk_real p, gk_real z);

/* |p| of the edge of the turning-point zone (smallest |p| admissible at the largest order) on the
 * oscillatory (side 0) or exponential (side 1) side, for a piece that crosses a turning point
 * (within = 0) or stays in one region (within = 1); cz = cbrt(z); negative when there is none */
gk_real gki_cvg_wkb_edge(gk_real z, gk_real cz, int side, int within);

/* WKB transition over a piece of length h from the rate wa + wal to wb + wbl (unevaluated
 * sums), slope c != 0: within one region or across one or two turning points. GK_OK (phi
 * written), GK_E_RANGE (not admissible; phi may be overwritten), GK_E_OVERFLOW. */
gk_status gki_cvg_wkb_piece(const cvg_par *par, gk_real h, gk_real wa, gk_real wal, gk_real wb,
                            gk_real wbl, gk_real c, gk_real phi[4]);

/* Segments with an end in a turning-point zone (cvg_hyb.c), composed by gki_cvg_phi_par from
 * these plans (two times; the pieces are computed by gki_cvg_phi_par itself, so that no plan
 * frame lies under a piece: worst-case stack). gki_cvg_hyb_pick: the k-th cheapest pair of
 * zone-edge anchors (Taylor pieces from the ends to the anchors t[0] from 0 and t[1] from h,
 * one WKB piece between them), 0 when there is none (or none cheaper than sg->nd, the direct
 * Taylor count; 0 = beyond the cap); a0, a1: scratch of 4 reals each (overwritten).
 * gki_cvg_wtw_plan: WKB - Taylor - WKB for steep ramps
 * through both turning points, edge times t[0], t[1] from 0; GK_E_RANGE when there is no such
 * path. */
int gki_cvg_hyb_pick(const cvg_par *par, const cvg_seg *sg, unsigned k, gk_real t[2], gk_real a0[4],
                     gk_real a1[4]);
gk_status gki_cvg_wtw_plan(const cvg_par *par, const cvg_seg *sg, gk_real t[2]);

/* (hi, lo) of the rate w + c t as an unevaluated sum */
CVG_ALWAYS_INLINE void cvg_rate_at(gk_real w, gk_real c, gk_real t, gk_real *hi, gk_real *lo)
{
    gk_real d, de, l;
    cvg_two_prod(c, t, &d, &de);
    cvg_two_sum(w, d, hi, &l);
    *lo = l + de;
}

/* WKB helpers kept out of gki_cvg_wkb_piece's frame (cvg_wkb.c): the phase correction by
 * quadrature (far exponential ends, steep ramps) and the leading phase within one region. */
gk_real gki_cvg_wkb_quad(gk_real ra, gk_real rb, gk_real g, unsigned N);
gk_real gki_cvg_wkb_lead(int osc, gk_real r0, gk_real r1, gk_real p0, gk_real p1, gk_real s0,
                         gk_real s1, gk_real dr, gk_real H, gk_real x);
gk_real gki_cvg_wkb_lead_d(gk_real r0, gk_real r1, gk_real s0, gk_real s1, gk_real dr);
void gki_cvg_wkb_lead_x(gk_real r0, gk_real r1, gk_real s0, gk_real s1, gk_real dr, gk_real *nn,
                        gk_real *dd);

/* Sub-step count of gki_cvg_phi_taylor (0: beyond GK_CVG_MAX_SUBSTEPS). */
unsigned gki_cvg_taylor_count(const cvg_par *par, gk_real len, gk_real wa, gk_real c);


#endif
