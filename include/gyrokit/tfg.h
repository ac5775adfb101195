/**
 * @file tfg.h
 * @brief Tuning-fork gyroscope (TFG) sense demodulator and exact linearisation of the
 *        differential parallel-plate sense capacitance.
 *
 * Demodulator (gk_tfg_demod_*)
 * ----------------------------
 * A caller-owned, fixed-size instance that turns the sense pickoff x[n] (sampled at fs) into
 * a rate (in-phase) and a quadrature output at fs/D.
 *
 *  1. Sample n is taken at t_n = n/fs, n = 0, 1, ... counted from init/reset.
 *  2. Reference (internal NCO): theta[n] = 2*pi*f0*n/fs + phase, r_i = cos(theta),
 *     r_q = sin(theta). The phase is an exact 64-bit fixed-point accumulator (turns), so it
 *     never drifts (frequency error below 2^-64 turns per sample: 3e-11 turns over 1e9
 *     samples). Samples are mixed in segments of at most GK_TFG_NCO_RESEED samples (a whole
 *     number of output blocks when D <= 64). Inside a segment the mixing sum is a complex
 *     Horner recursion T <- T e^{-jw} + x[n], rotated at each output/segment end by the
 *     phasor of that sample: libm cos/sin of the accumulator at the segment's first flush
 *     point, then (D <= 64) advanced from block end to block end by e^{jwD} (at most 63
 *     times before the next re-seed; D > 64: libm at every flush point). No rounding error
 *     is carried from one segment to the next, and results do not depend on how the caller
 *     splits its blocks.
 *  3. Mixing: p[n] = 2*x[n]*r_i[n], q[n] = 2*x[n]*r_q[n].
 *  4. Low-pass, two stages (see tools/docs/tfg-demod.md for the exact response):
 *     a. integrate-and-dump over D input samples (boxcar mean of samples kD .. kD+D-1);
 *     b. an order-N Butterworth low-pass running at fs/D, designed at init by the bilinear
 *        transform with pre-warping and realised as a cascade of trapezoidal (TPT)
 *        state-variable second-order sections (plus one first-order section when N is odd).
 *     The Butterworth corner is raised by the closed-form factor that cancels the boxcar droop
 *     at the cutoff, so the overall magnitude is exactly 1/sqrt(2) (-3.01 dB) at cutoff_hz and
 *     exactly 1 at DC. With D = 1 the filter is the plain digital Butterworth.
 *     Overall: H(f) = B(f) * W(exp(j*2*pi*f*D/fs)), B(f) = sin(pi f D/fs) / (D sin(pi f/fs)).
 *  5. Output k is produced when input sample n_k = (k+1)*D - 1 has been consumed:
 *     rate[k] = scale * LP(p)[k], quad[k] = scale * LP(q)[k].
 *  Hence x = A cos(theta) + B sin(theta) settles to rate = scale*A, quad = scale*B.
 *
 * External reference mode: gk_tfg_demod_process_ext() mixes with supplied reference samples
 * r_i[n] (the drive pickoff, normalised to unit amplitude by the caller, e.g. by the drive AGC)
 * and optionally r_q[n] (its quadrature, e.g. the drive velocity pickoff normalised the same
 * way). The references are used as supplied: a reference of amplitude a multiplies the
 * outputs by a. Without r_q the quadrature output is NaN. The NCO keeps running (so the
 * internal and external modes can be mixed call by call without a phase jump).
 *
 * Validation (init): see gk_tfg_demod_init().
 *
 * Non-finite input samples: processing stops at the first non-finite sample; the samples
 * before it are consumed normally (their outputs are valid and counted in *n_out), the bad
 * sample is NOT consumed, *n_used is its index and GK_E_INVALID is returned. The state is
 * exactly as if the block had ended just before the bad sample, so the caller can drop or
 * replace the sample and continue (no re-initialisation needed).
 *
 * Capacitance linearisation (gk_tfg_cap_*)
 * ----------------------------------------
 * Eqs. (A1)-(A2) of Fang et al. (2018): dC = 4*eps_as*v*(1/(d1^2 - v^2) - 1/(d2^2 - v^2))
 * with 0 < d1 < d2 the two initial gaps and eps_as = permittivity x overlap area of one
 * capacitor group (F*m). gk_tfg_cap_invert() returns the unique v in (-d1, d1) in closed form
 * (quartic solved by a resolvent cubic, one Newton polish); gk_tfg_cap_linearize() inverts both
 * gyros and returns G*(v_L - v_R), G = 4*eps_as*(1/d1^2 - 1/d2^2): the differential capacitance
 * a perfectly linear sensor of the same small-signal gain would give (no cubic term, eq. 10).
 */
#ifndef GYROKIT_TFG_H
#define GYROKIT_TFG_H

#include <stddef.h>
#include <stdint.h>

#include "gyrokit/gk_common.h"

#ifdef __cplusplus
extern "C" {
#endif

#define GK_TFG_ORDER_MIN 1
/** Largest order the filter code supports; GK_TFG_MAX_ORDER may be raised up to this. */
#define GK_TFG_ORDER_MAX 8
/** Compile-time maximum Butterworth order of this build (default 4). The instance holds
 *  (GK_TFG_MAX_ORDER + 1)/2 filter sections, so this sets sizeof(gk_tfg_demod): with the
 *  default 4, 152 B (float) / 248 B (double); with 8, 200 B / 344 B. Override for the whole
 *  build (library and every user of this header) with -DGK_TFG_MAX_ORDER=N, 1 <= N <= 8.
 *  Orders above it are rejected by gk_tfg_demod_init() with GK_E_CONFIG. */
#ifndef GK_TFG_MAX_ORDER
#define GK_TFG_MAX_ORDER 4
#endif
#if GK_TFG_MAX_ORDER < GK_TFG_ORDER_MIN || GK_TFG_MAX_ORDER > GK_TFG_ORDER_MAX
#error "GK_TFG_MAX_ORDER must be in 1..8"
#endif
#define GK_TFG_ORDER_DEFAULT 4
#if GK_TFG_MAX_ORDER < GK_TFG_ORDER_DEFAULT
#error "GK_TFG_MAX_ORDER below the default order 4"
#endif
#define GK_TFG_CUTOFF_DEFAULT_HZ 100
/** Largest decimation factor accepted. */
#define GK_TFG_DECIM_MAX 1000000u
/** Maximum number of input samples between two re-seeds of the NCO rotator. */
#define GK_TFG_NCO_RESEED 64u
/** Largest accepted gap ratio d2/d1 of the capacitance model. */
#define GK_TFG_GAP_RATIO_MAX 100
/** Smallest accepted gap ratio d2/d1 of the capacitance model (GK_E_CONFIG below it): the
 * inverse's accuracy (a few eps) is established for d2/d1 in [1.0001, 100]; with nearly equal
 * gaps (found by fuzzing: d2/d1 = 1 + 1e-12) the differential signal of an offset-free sensor
 * degenerates and the quartic root near the electrode was lost. */
#define GK_TFG_GAP_RATIO_MIN 1.0001

/** Demodulator configuration. Fill with gk_tfg_demod_config_default() and override. */
typedef struct gk_tfg_demod_config {
    gk_real fs_hz;     /**< input sample rate (Hz), > 0 */
    gk_real f0_hz;     /**< operating (reference) frequency (Hz), 0 < f0 < fs/2 */
    gk_real phase_rad; /**< reference phase phi (rad), finite */
    gk_real cutoff_hz; /**< low-pass -3 dB corner (Hz); default 100 */
    int order;         /**< Butterworth order 1..8; default 4 */
    uint32_t decim;    /**< decimation factor D >= 1; default 1 */
    gk_real scale;     /**< output scale factor (output units per input unit), finite, != 0 */
} gk_tfg_demod_config;

/** One filter section (private layout, do not touch). The integrator gain g is common to
 *  all sections and held once in gk_tfg_demod. */
typedef struct gk_tfg_section {
    gk_real k;     /**< 2R + g (second order); 0 for the first-order section */
    gk_real h;     /**< 1/(1 + 2Rg + g^2) (second order) or g/(1+g) (first order) */
    gk_real s1[2]; /**< first integrator state, [rate, quad] */
    gk_real s2[2]; /**< second integrator state, [rate, quad] (second order only) */
} gk_tfg_section;

/** Demodulator instance (caller-owned; contents private). Holds only what processing,
 *  reset, gk_tfg_demod_response() and gk_tfg_demod_output_rate() need; the configuration
 *  itself is not kept (phase is in ph0, f0 in inc, scale in gain). */
typedef struct gk_tfg_demod {
    uint64_t ph0;      /**< phase at n = 0, turns * 2^64 */
    uint64_t ph_seg;   /**< phase of the first sample of the current NCO segment */
    uint64_t inc;      /**< phase increment per sample, turns * 2^64 */
    gk_real fs_hz;     /**< input sample rate (Hz) */
    gk_real g;         /**< pre-warped Butterworth integrator gain tan(pi fc'/fout) */
    gk_real gain;      /**< 2*scale/D */
    gk_real cr, sr;    /**< cos/sin(2*pi*f0/fs): Horner step */
    gk_real pr, pi;    /**< cos/sin of the phase of the next flush point (block or segment end) */
    gk_real er, ei;    /**< cos/sin(2*pi*f0*D/fs): advance of pr/pi by one block (D <= 64) */
    gk_real tr, ti;    /**< Horner mixing sum since the last flush, anchored at its last sample */
    gk_real acc_i, acc_q; /**< integrate-and-dump accumulators */
    uint32_t magic;
    uint32_t decim;    /**< D */
    uint32_t blk_left; /**< samples missing to the next output */
    uint32_t seg_off;  /**< offset of the next sample in the current NCO segment */
    uint32_t seg_len;  /**< NCO segment length: D*floor(64/D) for D <= 64, else 64 */
    uint8_t order;     /**< Butterworth order N */
    uint8_t nsec;      /**< number of sections (second-order ones first) */
    uint8_t nsec2;     /**< number of second-order sections */
    uint8_t pad_;
    gk_tfg_section sec[(GK_TFG_MAX_ORDER + 1) / 2];
} gk_tfg_demod;

/** Defaults: cutoff 100 Hz, order 4, decim 1, scale 1, phase 0; fs and f0 set to 0 (must be
 *  filled in by the caller). */
gk_status gk_tfg_demod_config_default(gk_tfg_demod_config *cfg);

/**
 * Validate cfg and initialise d (phase n = 0, filter at rest).
 * Returns GK_E_NULL; GK_E_INVALID for a non-finite value; GK_E_RANGE for fs <= 0, f0 <= 0,
 * f0 >= fs/2, cutoff <= 0, order outside 1..8, decim 0 or > GK_TFG_DECIM_MAX, scale == 0;
 * GK_E_CONFIG when the order exceeds GK_TFG_MAX_ORDER of this build, when cutoff >= f0 or when the mixing image band does not lie below the output
 * Nyquist frequency: 2*f0 + cutoff >= fs/(2D) (output-rate aliasing guard; together they
 * imply cutoff < fs/(6D), so the boxcar droop at the cutoff stays above 0.95). Below the
 * output Nyquist frequency the designed response never exceeds the analog Butterworth promise
 * 1/sqrt(1 + (f/cutoff)^(2N)); above it the image of in-band content would fold back into
 * the passband attenuated only by the boxcar (about |f - 2 f0|/(2 f0)).
 * In place, no copy of the instance: every check (including the filter design, which is
 * computed into locals) is done before the first byte of *d is written, so on any error *d
 * is left exactly as it was (bytes unchanged; an instance that was usable stays usable with
 * its state, a never-initialised one stays uninitialised). On GK_OK *d is fully rewritten.
 */
gk_status gk_tfg_demod_init(gk_tfg_demod *d, const gk_tfg_demod_config *cfg);

/** Back to the state right after init (n = 0, filter at rest). */
gk_status gk_tfg_demod_reset(gk_tfg_demod *d);

/**
 * Process n input samples x[0..n-1] with the internal NCO. Writes one (rate, quad) pair per
 * completed output into rate[]/quad[] (capacity cap each; either may be NULL to discard that
 * output), *n_out = number written. n_used (may be NULL) receives the number of input samples
 * consumed (n, unless an error stopped early). GK_E_BUFFER (nothing consumed) when the block
 * would produce more than cap outputs. Non-finite sample: see the file comment (GK_E_INVALID).
 */
gk_status gk_tfg_demod_process(gk_tfg_demod *d, const gk_real *x, size_t n, gk_real *rate,
                               gk_real *quad, size_t cap, size_t *n_out, size_t *n_used);

/** As gk_tfg_demod_process() with supplied references ri[] (required) and rq[] (NULL: quad is
 *  NaN). Non-finite x, ri or rq samples are treated like non-finite x. */
gk_status gk_tfg_demod_process_ext(gk_tfg_demod *d, const gk_real *x, const gk_real *ri,
                                   const gk_real *rq, size_t n, gk_real *rate, gk_real *quad,
                                   size_t cap, size_t *n_out, size_t *n_used);

/** One sample. *ready = 1 and *rate and *quad written when an output completed, else 0. */
gk_status gk_tfg_demod_sample(gk_tfg_demod *d, gk_real x, gk_real *rate, gk_real *quad,
                              int *ready);

/** Designed low-pass magnitude |H(f)| (overall: boxcar x Butterworth, see the file comment)
 *  for a baseband (post-mixing) frequency f_hz in [0, fs/2]. */
gk_status gk_tfg_demod_response(const gk_tfg_demod *d, gk_real f_hz, gk_real *mag);

/** Output rate fs/D (Hz). */
gk_status gk_tfg_demod_output_rate(const gk_tfg_demod *d, gk_real *fout_hz);

/** Parallel-plate differential capacitance model of one gyro (eqs. A1-A2). */
typedef struct gk_tfg_cap_config {
    gk_real eps_as; /**< permittivity x overlap area of one capacitor group (F*m), > 0 */
    gk_real d1_m;   /**< smaller initial gap (m), > 0 */
    gk_real d2_m;   /**< larger initial gap (m), d1 < d2 <= 100*d1 */
} gk_tfg_cap_config;

/** Validate a capacitance configuration (GK_E_NULL, GK_E_INVALID, GK_E_RANGE, GK_E_CONFIG). */
gk_status gk_tfg_cap_check(const gk_tfg_cap_config *cfg);

/** Forward model dC(v) (F) for |v| < d1 (GK_E_RANGE otherwise). */
gk_status gk_tfg_cap_forward(const gk_tfg_cap_config *cfg, gk_real v_m, gk_real *dc_f);

/** Exact inverse: the v (m) in (-d1, d1) with dC(v) = dc_f. Any finite dc_f has a solution. */
gk_status gk_tfg_cap_invert(const gk_tfg_cap_config *cfg, gk_real dc_f, gk_real *v_m);

/** Small-signal gain G = 4*eps_as*(1/d1^2 - 1/d2^2) (F/m). */
gk_status gk_tfg_cap_gain(const gk_tfg_cap_config *cfg, gk_real *g_f_per_m);

/** Linearised TFG output G*(v_L - v_R) (F) from the two per-gyro readouts dC_L, dC_R (F). */
gk_status gk_tfg_cap_linearize(const gk_tfg_cap_config *cfg, gk_real dcl_f, gk_real dcr_f,
                               gk_real *c_lin_f);

#ifdef __cplusplus
}
#endif

#endif /* GYROKIT_TFG_H */
