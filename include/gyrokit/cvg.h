/**
 * @file cvg.h
 * @brief Ring-shaped Coriolis vibratory gyroscope: exact propagation over rate segments.
 *
 * Model (dimensionless time t, rates in rad per time unit), the component form
 *   x1'' + (w^2 - W^2) x1 + 2 K W x2' + K W' x2 = 0
 *   x2'' + (w^2 - W^2) x2 - 2 K W x1' - K W' x1 = 0
 * with natural frequency w (config omega) and coupling (Bryan) factor K.
 * With gamma(t) = (K/2) * integral of W and x = A(gamma) y, A = rotation by 2*gamma,
 *   y = A^T x,   y' = A^T (x' - K W J x),   J = [[0,-1],[1,0]],
 * each y_i obeys y'' + q(t) y = 0, q = w^2 - (1 - K^2) W(t)^2.
 * The state carries y, y' and gamma (mod pi, compensated) across segments, so rate steps are
 * exact: at a rate step the x-velocity jumps by K*(W_after - W_before)*J*x (impulse of the
 * K W' x term), y and y' are continuous.
 *
 * Per segment of length h the 2x2 transition matrix Phi of y'' + q y = 0
 * (columns: the solutions with u(0)=1,u'(0)=0 and v(0)=0,v'(0)=1; det Phi = 1) is computed
 *  - constant rate (B0): closed form cos/sin (q > 0), cosh/sinh (q < 0), even series (|q| h^2 small);
 *  - linear rate (B1), double build: Liouville-Green (WKB) phase-amplitude expansion (up to 9
 *    correction orders) on both sides of the turning points q = 0, joined across them by the
 *    Airy connection; an end inside a turning-point zone is joined to the zone edge by a centred
 *    Taylor series, short segments use the Taylor series alone. Float build: the centred Taylor
 *    series alone (more accurate there than the float WKB phase). Sub-steps per segment:
 *    at most GK_CVG_WCET_SUBSTEPS on the regime map of the WCET contract (tools/docs/cvg-c.md),
 *    GK_CVG_MAX_SUBSTEPS in any case (beyond that GK_E_RANGE, state unchanged).
 * No heap, bounded loops, float and double builds. See tools/docs/cvg-c.md.
 *
 * Call order: gk_cvg_config_default() -> gk_cvg_init() -> gk_cvg_set_state() ->
 * gk_cvg_step() / gk_cvg_step_linear() -> gk_cvg_get(), gk_cvg_eval(), gk_cvg_wave_params() ...;
 * gk_cvg_reset() returns to the state right after init.
 */
#ifndef GYROKIT_CVG_H
#define GYROKIT_CVG_H

#include <stdint.h>

#include "gyrokit/gk_common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Default coupling factor of the ring's second in-plane mode (n = 2): K = -2n/(n^2+1). */
#define GK_CVG_K_DEFAULT GK_R(-0.8)
/** Default natural frequency of that mode: 6/sqrt(5) (dimensionless). */
#define GK_CVG_OMEGA_DEFAULT GK_R(2.6832815729997476)
/** Maximum number of Taylor sub-steps per segment (bounds the cost of one call). */
#define GK_CVG_MAX_SUBSTEPS 2048u
/** Taylor sub-steps of one B1 segment on the regime map of the WCET contract (the largest
 *  counts measured per build and the commands that print them: tools/docs/cvg-c.md, "WCET
 *  contract"). Outside the map a segment can take up to GK_CVG_MAX_SUBSTEPS. */
#define GK_CVG_WCET_SUBSTEPS 64u

/** Method used for a segment (gk_cvg_info.method). */
typedef enum gk_cvg_method {
    GK_CVG_M_NONE = 0,   /**< no segment yet */
    GK_CVG_M_TRIG = 1,   /**< constant q > 0: cos/sin */
    GK_CVG_M_HYP = 2,    /**< constant q < 0: cosh/sinh */
    GK_CVG_M_SERIES = 3, /**< constant q with |q| h^2 < 1/16: even power series */
    GK_CVG_M_TAYLOR = 4, /**< linear rate: centred Taylor series on sub-steps */
    GK_CVG_M_WKB = 5,    /**< linear rate: Liouville-Green (WKB) expansion, turning points by
                              the Airy connection (double build) */
    GK_CVG_M_HYBRID = 6  /**< linear rate: Taylor pieces from the ends in a turning-point zone
                              to its edges, WKB between (substeps = Taylor sub-steps; double
                              build) */
} gk_cvg_method;

/** Velocity used by gk_cvg_wave_params(). */
typedef enum gk_cvg_wave_frame {
    GK_CVG_WAVE_PICKOFF = 0, /**< v = x' (what the pick-offs see) */
    GK_CVG_WAVE_COMOVING = 1 /**< v = x' - K W J x = A y' (Coriolis velocity removed); a
                                  standing wave then has theta = gamma + const exactly */
} gk_cvg_wave_frame;

/** Configuration: K with |K| <= 1, 1e-15 <= omega <= 1e15 (rad per time unit). */
typedef struct gk_cvg_config {
    gk_real K;     /**< coupling (Bryan) factor, |K| <= 1 (dimensionless) */
    gk_real omega; /**< natural frequency w, rad per time unit */
} gk_cvg_config;

/** What the last transition computation did. */
typedef struct gk_cvg_info {
    gk_cvg_method method; /**< how the segment's transition matrix was computed */
    unsigned substeps;    /**< Taylor sub-steps (0 for closed forms and WKB) */
} gk_cvg_info;

/** Lynch's standing-wave parameters of the n = 2 mode from displacement x and velocity v.
 *  With nu the normalising angular frequency:
 *   E = x1^2 + x2^2 + (v1^2 + v2^2)/nu^2          (energy-like, E^2 = R^2 + S^2 + Q^2)
 *   Q = 2 (x1 v2 - x2 v1)/nu                       (quadrature)
 *   R = x1^2 - x2^2 + (v1^2 - v2^2)/nu^2
 *   S = 2 (x1 x2 + v1 v2/nu^2)
 *   theta = atan2(S, R)/4  pattern angle ON THE RING (rad, in (-pi/4, pi/4]); the angle in the
 *           (x1, x2) mode plane is 2*theta. For x = a*(cos 2th, sin 2th)*cos(nu t) it is th.
 *   a = sqrt((E + sqrt(R^2+S^2))/2) principal amplitude, quad = Q/(2a) quadrature amplitude. */
typedef struct gk_cvg_wave {
    gk_real E;     /**< energy-like parameter (units of x squared) */
    gk_real Q;     /**< quadrature parameter (units of x squared) */
    gk_real R;     /**< R (units of x squared) */
    gk_real S;     /**< S (units of x squared) */
    gk_real theta; /**< rad, pattern angle on the ring */
    gk_real amp;   /**< principal amplitude a (units of x) */
    gk_real quad;  /**< quadrature amplitude (signed, units of x) */
} gk_cvg_wave;

/** Private: derived model constants, set by gk_cvg_init() and read by the library only.
 *  Kept inside the instance so that a step passes a pointer instead of copying them. */
typedef struct gk_cvg_private_par {
    /** @cond GK_PRIVATE */
    gk_real K, omega, kappa, skappa; /* kappa = 1 - K^2, skappa = sqrt(kappa) */
    gk_real o2h, o2l, kh, kl;        /* omega^2 and kappa as double-length sums */
    /** @endcond */
} gk_cvg_private_par;

/** Propagator instance. Caller-owned storage; every member is private (use the functions).
 *  Call order: gk_cvg_config_default() -> gk_cvg_init() -> gk_cvg_set_state() ->
 *  gk_cvg_step() / gk_cvg_step_linear() -> gk_cvg_get() and the other read-outs. */
typedef struct gk_cvg {
    /** @cond GK_PRIVATE */
    uint32_t magic;
    gk_cvg_private_par par;
    gk_real t_hi, t_lo;  /* time (compensated sum) */
    gk_real y[2], yd[2]; /* rotating-frame coordinates and their time derivatives */
    gk_real g_hi, g_lo;  /* gamma mod pi, compensated (g_hi in [-pi/2, pi/2]) */
    gk_real w;           /* rate at the current time (end of the last segment) */
    /* start of the last segment, for gk_cvg_eval() */
    gk_real s_y[2], s_yd[2], s_ghi, s_glo, s_w0, s_w1, s_h;
    int has_seg;
    gk_cvg_info info;
    /** @endcond */
} gk_cvg;

/** Fill cfg with K = -0.8, omega = 6/sqrt(5). Errors: GK_E_NULL. */
gk_status gk_cvg_config_default(gk_cvg_config *cfg);

/** Initialise from the configuration only (validated all-or-nothing: on error *s is unchanged).
 *  State after init: x = {0, 0, 0, 0}, t = 0, rate 0, gamma 0, no segment.
 *  Errors: GK_E_NULL, GK_E_ALIAS (cfg overlaps *s), GK_E_CONFIG (K or omega NaN/Inf, |K| > 1,
 *  omega outside [1e-15, 1e15]). */
gk_status gk_cvg_init(gk_cvg *s, const gk_cvg_config *cfg);

/** Set the initial condition: x0 = {x1, x2, v1, v2} (v = x', pick-off velocity) at time t0 with
 *  the rate w0 (rad per time unit) at t0; gamma(t0) = 0 and the last segment is forgotten.
 *  x0 may lie anywhere, also inside *s (it is read completely before *s is written).
 *  Errors: GK_E_NULL, GK_E_NOT_INIT, GK_E_INVALID (NaN/Inf), GK_E_OVERFLOW (the rotating-frame
 *  velocity x' + K W J x overflows). On error the state is unchanged. */
gk_status gk_cvg_set_state(gk_cvg *s, gk_real t0, const gk_real x0[4], gk_real w0);

/** Back to the state right after gk_cvg_init() (configuration kept).
 *  Errors: GK_E_NULL, GK_E_NOT_INIT. */
gk_status gk_cvg_reset(gk_cvg *s);

/** Propagate one segment of length h > 0 with the constant rate w (B0) on [t, t+h). */
gk_status gk_cvg_step(gk_cvg *s, gk_real h, gk_real w);

/** Propagate one segment of length h > 0 with the rate linear from w0 at t to w1 at t+h (B1).
 *  If w0 differs from the current rate, the velocity jump at t is applied exactly. */
gk_status gk_cvg_step_linear(gk_cvg *s, gk_real h, gk_real w0, gk_real w1);
/* Both step functions: GK_E_NULL, GK_E_NOT_INIT, GK_E_INVALID (NaN/Inf), GK_E_RANGE (h <= 0,
 * or more than GK_CVG_MAX_SUBSTEPS Taylor sub-steps needed), GK_E_OVERFLOW (the exact
 * solution overflows gk_real). On any error the state is unchanged. */

/** x = {x1, x2, v1, v2} at the current time; the velocity uses the rate of the segment just
 *  finished (its end value), i.e. the left limit before any rate step at this time.
 *  Errors: GK_E_NULL, GK_E_NOT_INIT, GK_E_ALIAS (x overlaps *s), GK_E_OVERFLOW (the velocity
 *  overflows; x is then written but not usable). */
gk_status gk_cvg_get(const gk_cvg *s, gk_real x[4]);

/** As gk_cvg_get(), but the velocity after a rate step to w_next at the current time.
 *  Errors: those of gk_cvg_get() and GK_E_INVALID (w_next NaN/Inf). */
gk_status gk_cvg_get_after(const gk_cvg *s, gk_real w_next, gk_real x[4]);

/** x = {x1, x2, v1, v2} at time tau after the START of the last segment, 0 <= tau <= h_last
 *  (rate inside the segment). Does not change the state.
 *  Errors: GK_E_NULL, GK_E_NOT_INIT (also: no segment propagated since init/set_state/reset),
 *  GK_E_ALIAS (x overlaps *s), GK_E_INVALID (tau NaN/Inf), GK_E_RANGE (tau outside
 *  [0, h_last], or the sub-step bound of gk_cvg_step_linear()), GK_E_OVERFLOW. */
gk_status gk_cvg_eval(const gk_cvg *s, gk_real tau, gk_real x[4]);

/** Rotating-frame state {y1, y2, y1', y2'} and gamma (rad, reduced to [-pi/2, pi/2]).
 *  Errors: GK_E_NULL, GK_E_NOT_INIT, GK_E_ALIAS (yy or gamma overlaps *s). */
gk_status gk_cvg_get_rotating(const gk_cvg *s, gk_real yy[4], gk_real *gamma);

/** Current time (t0 + sum of h). Errors: GK_E_NULL, GK_E_NOT_INIT, GK_E_ALIAS. */
gk_status gk_cvg_time(const gk_cvg *s, gk_real *t);

/** Lynch's parameters (gk_cvg_wave) at the current time, the velocity per frame.
 *  nu > 0 is the normalising angular frequency; nu == 0 selects sqrt(q(W)) at the current
 *  rate if q > 0, else omega.
 *  Errors: GK_E_NULL, GK_E_NOT_INIT, GK_E_ALIAS (out overlaps *s), GK_E_RANGE (frame not a
 *  gk_cvg_wave_frame value, nu < 0), GK_E_INVALID (nu NaN/Inf), GK_E_OVERFLOW (as for
 *  gk_cvg_wave_of(), or the velocity overflows). */
gk_status gk_cvg_wave_params(const gk_cvg *s, gk_cvg_wave_frame frame, gk_real nu,
                             gk_cvg_wave *out);

/** Lynch's parameters of a given x = {x1,x2,v1,v2} with normalising frequency nu > 0.
 *  Computed on a power-of-two scaled copy: no intermediate overflows or underflows.
 *  Errors: GK_E_NULL, GK_E_INVALID (NaN/Inf), GK_E_RANGE (nu <= 0), GK_E_OVERFLOW (the exact
 *  E overflows gk_real; then *out is unchanged). */
gk_status gk_cvg_wave_of(const gk_real x[4], gk_real nu, gk_cvg_wave *out);

/** Transition matrix phi = {P11, P12, P21, P22} of y'' + q(t) y = 0 on [0, h] with
 *  q = omega^2 - (1-K^2) W(t)^2 for the configuration of s, W linear from w0 to w1 (w0 == w1:
 *  constant rate). Does not change the state. info may be NULL.
 *  Errors: GK_E_NULL, GK_E_NOT_INIT, GK_E_ALIAS (phi or info overlaps *s), GK_E_INVALID
 *  (NaN/Inf), GK_E_RANGE (h <= 0, or the sub-step bound), GK_E_OVERFLOW. */
gk_status gk_cvg_phi(const gk_cvg *s, gk_real h, gk_real w0, gk_real w1, gk_real phi[4],
                     gk_cvg_info *info);

/** Information on the last segment propagated (method GK_CVG_M_NONE before the first).
 *  Errors: GK_E_NULL, GK_E_NOT_INIT, GK_E_ALIAS (info overlaps *s). */
gk_status gk_cvg_last_info(const gk_cvg *s, gk_cvg_info *info);

#ifdef __cplusplus
}
#endif

#endif /* GYROKIT_CVG_H */
