/* cvg_int.h - private interface between the CVG state code and the transition-matrix code. */
#ifndef GYROKIT_CVG_INT_H
#define GYROKIT_CVG_INT_H

#include <stddef.h>

#include "gk_internal.h"
#include "gyrokit/cvg.h"

/* Derived model constants (validated by the caller). */
typedef struct cvg_par {
    gk_real K;      /* coupling factor, |K| <= 1 */
    gk_real omega;  /* natural frequency > 0 */
    gk_real kappa;  /* 1 - K^2 = (1-K)(1+K), in [0, 1] */
    gk_real skappa; /* sqrt(kappa) */
    gk_real o2h, o2l; /* omega^2 as an unevaluated sum (double-length) */
    gk_real kh, kl;   /* kappa = 1 - K^2 as an unevaluated sum */
} cvg_par;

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

/* Liouville-Green transition matrix for a linear rate (w0 != w1). Returns GK_OK when the
 * expansion's error estimate is below the threshold and phi was written, else a negative
 * status and phi is untouched (the caller falls back to Taylor). */
gk_status gk_cvg_wkb_phi(const cvg_par *par, gk_real h, gk_real w0, gk_real w1, gk_real phi[4]);

#endif
