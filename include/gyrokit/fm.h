/**
 * @file fm.h
 * @brief Frequency-modulated (FM) gyroscope: closed-form forward model of the
 *        two natural frequencies of a two-mode gyroscopic reduced-order model
 *        and a closed-form (non-iterative) rate estimator from the measured
 *        frequency split.
 *
 * Model (linear reduced-order model, 2 DOF, modal coordinates p (drive), q (sense)):
 *
 *     p'' + c1*W*q' + (omega1^2 + c2*W^2) p = 0
 *     q'' - c3*W*p' + (omega2^2 + c4*W^2) q = 0
 *
 * where W is the input angular rate (rad/s). Its natural frequencies are
 * wn1 <= wn2 with wn1^2 * wn2^2 = k1*k2 and wn1^2 + wn2^2 = k1 + k2 + c1*c3*W^2,
 * k1 = omega1^2 + c2*W^2, k2 = omega2^2 + c4*W^2.
 *
 * Optional weak nonlinearity c21*p^2 + c31*p^3 (drive) and c22*q^2 + c32*q^3
 * (sense) shifts each frequency with the squared vector amplitudes of BOTH modes:
 *     w_lo = wn1 + a_ll rho_lo^2 + a_lh rho_hi^2,  w_hi = wn2 + a_hl rho_lo^2 + a_hh rho_hi^2
 * (multiple scales on the linear modes of the gyroscopic pair, quadratic terms at
 * second order through the second-harmonic, sum, difference and DC responses;
 * derivation, validity range and the check against the time simulation in
 * tools/docs/fm.md, section 5). rho is the vector amplitude sqrt(P^2 + Q^2) of a
 * mode, P and Q its amplitudes in p and q (modal units).
 *
 * Signed split convention: split = w_ccw - w_cw, where the "ccw" mode is the
 * one whose (p, q) trajectory turns from +p towards +q (q lags p by 90 deg).
 * With c1, c3 > 0 the ccw mode is the upper one for W > 0, so
 * split = sign(W) * (wn2 - wn1).
 *
 * Configuration field names (also the JSON keys exported by the beam model):
 *   omega1, omega2  rad/s   natural frequencies of drive/sense mode at rest (> 0)
 *   c1, c3          1       gyroscopic coupling coefficients (> 0)
 *   c2, c4          1       rate-squared stiffness coefficients (any sign;
 *                           negative values give a critical rate)
 *   c21, c31        rad^2/s^2 per unit of p^(n-1): drive nonlinearity (optional, 0)
 *   c22, c32        same for the sense coordinate (optional, 0)
 *   dead_zone_ratio 1       eta in (0,1): the estimate is flagged GK_W_DEAD_ZONE
 *                           when d(split)/dW < eta * sqrt(c1*c3) (default 0.5)
 *   freq_tol        rad/s   >= 0: measurement tolerance for the consistency test
 *                           of two measured frequencies (default 0: rounding only)
 *
 * All functions are reentrant; the instance is read-only after gk_fm_init().
 * No heap, no iteration except the at most GK_FM_NL_STEPS correction steps.
 */
#ifndef GYROKIT_FM_H
#define GYROKIT_FM_H

#include <stdint.h>
#include "gyrokit/gk_common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Maximum number of fixed-point steps of the amplitude (nonlinear-shift)
 *  correction (each a closed-form split inversion and a backbone evaluation). */
#define GK_FM_NL_STEPS 8

/** Largest relative nonlinear shift |d w| / w accepted by the _nl calls
 *  (GK_E_RANGE beyond: far outside the expansion's validity). */
#define GK_FM_NL_SHIFT_MAX GK_R(0.05)

/** Default dead-zone ratio eta. */
#define GK_FM_DEFAULT_DEAD_ZONE_RATIO GK_R(0.5)

/** Valid model range, checked by gk_fm_init (GK_E_CONFIG outside it). The estimator's accuracy
 * and consistency guarantees are established inside this range; FM gyroscopes have
 * |c2|, |c4| ~ 1 (centrifugal stiffness), c1 c3 ~ (2 kappa)^2 ~ 4 and nearly matched modes.
 * Outside it (e.g. |c2| = 6e37 or sqrt(c1 c3) = 5e-10, found by fuzzing) the squared split
 * equation is so ill-conditioned that inconsistent frequency pairs could be accepted.
 *   |c2|, |c4| <= GK_FM_COEF_MAX;  GK_FM_G_MIN <= c1 c3 <= GK_FM_G_MAX;
 *   max(omega1, omega2) <= GK_FM_RATIO_MAX * min(omega1, omega2). */
#define GK_FM_COEF_MAX GK_R(1e3)
#define GK_FM_G_MIN GK_R(1e-6)    /**< smallest c1*c3 accepted by gk_fm_init() */
#define GK_FM_G_MAX GK_R(1e6)     /**< largest c1*c3 accepted by gk_fm_init() */
#define GK_FM_RATIO_MAX GK_R(1e3) /**< largest omega ratio accepted by gk_fm_init() */

/** Reduced-order model coefficients (see the file comment for units). */
typedef struct gk_fm_config {
    gk_real omega1;          /**< rad/s, drive mode at rest, > 0 */
    gk_real omega2;          /**< rad/s, sense mode at rest, > 0 */
    gk_real c1;              /**< gyroscopic coupling in the drive equation, > 0 */
    gk_real c2;              /**< W^2 stiffness coefficient, drive */
    gk_real c3;              /**< gyroscopic coupling in the sense equation, > 0 */
    gk_real c4;              /**< W^2 stiffness coefficient, sense */
    gk_real c21;             /**< quadratic drive nonlinearity (optional, 0) */
    gk_real c31;             /**< cubic drive nonlinearity (optional, 0) */
    gk_real c22;             /**< quadratic sense nonlinearity (optional, 0) */
    gk_real c32;             /**< cubic sense nonlinearity (optional, 0) */
    gk_real dead_zone_ratio; /**< eta in (0,1), default 0.5 */
    gk_real freq_tol;        /**< rad/s, >= 0, default 0 */
} gk_fm_config;

/** Estimator instance (caller-owned; fill with gk_fm_init()). The fields are
 *  private: read them only through the calls below. */
typedef struct gk_fm {
    /** @cond GK_PRIVATE */
    uint32_t magic;    /* first member: set by gk_fm_init() */
    uint32_t spare;    /* 0: no padding bytes in the instance (init copies it whole) */
    gk_real scale;     /* power of two ~ max(omega1, omega2), rad/s */
    gk_real inv_scale; /* 1/scale (exact) */
    /* scaled (by 1/scale) quantities */
    gk_real w1, w2;    /* omega1, omega2 */
    gk_real dw;        /* w1 - w2 */
    gk_real sw;        /* w1 + w2 */
    gk_real sum0;      /* w1^2 + w2^2 */
    gk_real c2, c4, g; /* g = c1*c3 */
    gk_real sqrt_g;
    gk_real sigma;      /* c2 + c4 + g */
    gk_real qa;         /* quadratic coefficient of the split inversion */
    gk_real qb0;        /* its linear coefficient at split 0 */
    gk_real x_crit;     /* critical rate^2 (scaled), or -1 if none */
    gk_real s_crit;     /* split at the critical rate (scaled), or -1 */
    gk_real c21s, c31s; /* c21/scale^2, c31/scale^2 */
    gk_real c22s, c32s;
    gk_real c1, c3;     /* c1, c3 (the backbone needs them apart, not only g) */
    gk_real eta_sg;     /* eta * sqrt(g), eta the dead-zone ratio */
    gk_real w1sq, w2sq; /* w1^2, w2^2 */
    gk_real inv_qa;     /* 1/qa, or 0 */
    gk_real tol;        /* freq_tol / scale */
    /** @endcond */
} gk_fm;

/** Vector amplitudes sqrt(P^2 + Q^2) (modal units, >= 0) of the two modes, e.g. from the
 *  tracked pickoff amplitudes: lo of the lower frequency wn1, hi of the upper wn2. */
typedef struct gk_fm_amp {
    gk_real lo; /**< amplitude of the mode at the lower frequency */
    gk_real hi; /**< amplitude of the mode at the upper frequency */
} gk_fm_amp;

/** Fill @p cfg with zeros and the default dead_zone_ratio; the caller then
 *  sets omega1, omega2, c1..c4 (and optionally c21..c32).
 *  Returns GK_OK, GK_E_NULL. */
gk_status gk_fm_config_default(gk_fm_config *cfg);

/** Validate @p cfg and precompute, all-or-nothing: on any error @p fm is left
 *  byte-identical.
 *  Returns GK_OK; GK_E_NULL (@p fm or @p cfg NULL); GK_E_ALIAS (@p cfg overlaps
 *  the instance @p fm); GK_E_CONFIG (any rejected field: NaN/Inf, omega <= 0,
 *  c1 <= 0, c3 <= 0, eta outside (0,1) (0 selects the default), freq_tol < 0,
 *  outside the valid model range above, or a scale that would overflow or
 *  underflow the real type). */
gk_status gk_fm_init(gk_fm *fm, const gk_fm_config *cfg);

/** Back to the state right after gk_fm_init(). The estimator keeps no run-time
 *  state (every call is read-only on the instance), so this only checks it.
 *  Returns GK_OK, GK_E_NULL, GK_E_NOT_INIT. */
gk_status gk_fm_reset(gk_fm *fm);

/* Every processing call below returns GK_E_NULL for a NULL instance or required
 * output pointer, and GK_E_NOT_INIT for an instance never initialised or whose
 * fields no longer pass gk_fm_init()'s checks (corruption); the instance is never
 * written. */

/** Forward model, eq. (43): natural frequencies wn1 <= wn2 (rad/s) at rate
 *  @p rate (rad/s, any sign).
 *  Returns GK_OK; GK_E_INVALID (rate NaN/Inf); GK_E_CRITICAL (outputs NaN)
 *  when |rate| >= critical rate; GK_E_OVERFLOW (outputs NaN) when a frequency
 *  overflows the real type; GK_E_NULL, GK_E_NOT_INIT. */
gk_status gk_fm_forward(const gk_fm *fm, gk_real rate, gk_real *wn1, gk_real *wn2);

/** Signed split sign(rate)*(wn2 - wn1) (rad/s), computed without cancellation,
 *  and optionally (sens may be NULL) the sensitivity d split / d rate (1).
 *  Returns GK_OK; GK_E_INVALID (rate NaN/Inf); GK_E_CRITICAL (|rate| >=
 *  critical rate); GK_E_OVERFLOW (split or sensitivity overflows);
 *  GK_E_NULL, GK_E_NOT_INIT. */
gk_status gk_fm_split(const gk_fm *fm, gk_real rate, gk_real *split, gk_real *sens);

/** Forward model with the amplitude-dependent shift of the coupled pair (file
 *  comment): natural frequencies wn1 <= wn2 (rad/s) at @p rate for the mode
 *  amplitudes @p amp.
 *  Returns GK_OK; GK_E_NULL (amp, wn1 or wn2 NULL); GK_E_INVALID (rate or an
 *  amplitude NaN/Inf); GK_E_RANGE (an amplitude < 0, a relative shift above
 *  GK_FM_NL_SHIFT_MAX, or an internal resonance 2 w_i = w_j where the
 *  backbone does not exist); GK_E_CRITICAL (outputs NaN); GK_E_OVERFLOW;
 *  GK_E_NOT_INIT. */
gk_status gk_fm_forward_nl(const gk_fm *fm, gk_real rate, const gk_fm_amp *amp, gk_real *wn1,
                           gk_real *wn2);

/** |rate| (rad/s) from two measured natural frequencies in either order (rad/s),
 *  and the sensitivity d split / d rate at the estimate (sens may be NULL).
 *
 *  Consistency: GK_OK / GK_W_DEAD_ZONE only when one rate explains both
 *  frequencies: the cancellation-free forward model meets the measured split
 *  wb - wa within 2 freq_tol + 32 eps (omega1 + omega2 + split) at a rate whose
 *  common mode wn1^2 + wn2^2 meets the measured one within
 *  2 (wa + wb) freq_tol + 32 eps (wa^2 + wb^2 + omega1^2 + omega2^2) (eps of
 *  the real type; rounding only when freq_tol = 0). Pairs no rate explains,
 *  e.g. two equal frequencies (two trackers locked on one peak) away from a
 *  matched pair at rest, give GK_E_NO_SOLUTION.
 *
 *  Returns GK_OK; GK_W_DEAD_ZONE (estimate written, sensitivity below
 *  eta*sqrt(c1*c3)); GK_E_INVALID (wa or wb NaN/Inf); GK_E_RANGE (wa or wb
 *  <= 0, or so large that the inversion's fourth powers overflow);
 *  GK_E_CRITICAL (at or beyond the critical point); GK_E_NO_SOLUTION (no rate
 *  explains both frequencies, see above); GK_E_OVERFLOW (the rate or the
 *  sensitivity overflows); GK_E_NULL, GK_E_NOT_INIT. */
gk_status gk_fm_rate_from_freqs(const gk_fm *fm, gk_real wa, gk_real wb, gk_real *abs_rate,
                                gk_real *sens);

/** Signed rate (rad/s) from a signed split (rad/s), sens as above (may be NULL).
 *  A split alone cannot be tested for common-mode consistency; it is
 *  GK_E_NO_SOLUTION when smaller than the smallest possible split.
 *  Returns GK_OK, GK_W_DEAD_ZONE; GK_E_INVALID (split NaN/Inf); GK_E_CRITICAL;
 *  GK_E_NO_SOLUTION; GK_E_OVERFLOW; GK_E_NULL, GK_E_NOT_INIT. */
gk_status gk_fm_rate_from_split(const gk_fm *fm, gk_real split, gk_real *rate, gk_real *sens);

/** As gk_fm_rate_from_freqs() after removing the amplitude-dependent shift of
 *  the coupled pair for the mode amplitudes @p amp (amp->lo belongs to the lower
 *  of wa, wb): at most GK_FM_NL_STEPS fixed-point steps on the rate, then the
 *  two-frequency inversion (with its consistency test) of the corrected pair.
 *  Returns the statuses of gk_fm_rate_from_freqs(), and GK_E_NULL (amp NULL),
 *  GK_E_INVALID (an amplitude NaN/Inf), GK_E_RANGE (an amplitude < 0, a relative
 *  shift above GK_FM_NL_SHIFT_MAX, an internal resonance). */
gk_status gk_fm_rate_from_freqs_nl(const gk_fm *fm, gk_real wa, gk_real wb, const gk_fm_amp *amp,
                                   gk_real *abs_rate, gk_real *sens);

/** Critical rate (rad/s) where wn1 reaches 0; GK_REAL_MAX if c2, c4 >= 0.
 *  Returns GK_OK, GK_E_NULL, GK_E_NOT_INIT. */
gk_status gk_fm_critical_rate(const gk_fm *fm, gk_real *rate_crit);

#ifdef __cplusplus
}
#endif

#endif /* GYROKIT_FM_H */
