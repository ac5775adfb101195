/* cvg_int.h - private interface between the CVG state code and the transition-matrix code. */
#ifndef GYROKIT_CVG_INT_H
#define GYROKIT_CVG_INT_H

#include <stddef.h>

#include "gk_internal.h"
#include "gyrokit/cvg.h"

/* Derived model constants (validated by the caller); the struct is in cvg.h (gk_cvg.par). */
typedef gk_cvg_par cvg_par;

/* Taylor fallback for a linear rate: rate wa at 0 with slope c over [0, len] (cvg_taylor.c).
 * GK_E_RANGE beyond GK_CVG_MAX_SUBSTEPS sub-steps, GK_E_OVERFLOW; *nsub = sub-steps used. */
gk_status gk_cvg_phi_taylor(const cvg_par *par, gk_real len, gk_real wa, gk_real c, gk_real phi[4],
                            unsigned *nsub);

/* Veltkamp split / Dekker product: a*b = p + e exactly (no fma needed). */
#ifdef GK_REAL_FLOAT
#define CVG_SPLIT GK_R(4097.0)
#define CVG_SPLIT_MAX GK_R(1e15)
#else
#define CVG_SPLIT GK_R(134217729.0)
#define CVG_SPLIT_MAX GK_R(1e140)
#endif
static inline void cvg_two_prod(gk_real a, gk_real b, gk_real *p, gk_real *e)
{
    gk_real t = CVG_SPLIT * a, ah = t - (t - a), al = a - ah;
    gk_real u = CVG_SPLIT * b, bh = u - (u - b), bl = b - bh;
    *p = a * b;
    *e = ((ah * bh - *p) + ah * bl + al * bh) + al * bl;
}

static inline void cvg_two_sum(gk_real a, gk_real b, gk_real *s, gk_real *e)
{
    gk_real z, bp;
    z = a + b;
    bp = z - a;
    *e = (a - (z - bp)) + (b - bp);
    *s = z;
}

/* q(W) = omega^2 - kappa W^2 with a relative (not only absolute) error of a few ulp. */
gk_real gk_cvg_q(const cvg_par *par, gk_real w);
/* the same for the rate w + wlo (unevaluated sum) */
gk_real gk_cvg_q2(const cvg_par *par, gk_real w, gk_real wlo);

/* Fills par from (K, omega); GK_E_INVALID / GK_E_CONFIG on bad values. */
gk_status gk_cvg_par_make(cvg_par *par, gk_real K, gk_real omega);

/* Transition matrix of y'' + q y = 0 on [0, h], rate linear w0 -> w1 (inputs validated:
 * finite, h > 0). phi = {P11, P12, P21, P22}. */
gk_status gk_cvg_phi_par(const cvg_par *par, gk_real h, gk_real w0, gk_real w1, gk_real phi[4],
                         gk_cvg_info *info);

/* sin and cos of x (any finite x) without libm's large-argument path: own Cody-Waite
 * reduction to |r| <= pi/4 and polynomials (cvg_phi.c). */
void gk_cvg_sincos(gk_real x, gk_real *sn, gk_real *cs);

/* Liouville-Green transition matrix for a linear rate (w0 != w1). Returns GK_OK when the
 * expansion's error estimate is below the threshold and phi was written, else a negative
 * status and phi is untouched (the caller falls back to Taylor). */
gk_status gk_cvg_wkb_phi(const cvg_par *par, gk_real h, gk_real w0, gk_real w1, gk_real phi[4]);

#endif
