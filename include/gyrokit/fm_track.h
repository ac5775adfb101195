/**
 * @file fm_track.h
 * @brief Mode-frequency tracker: one phase-locked loop per mode, from the pickoff samples of
 *        an FM (or TFG drive) gyroscope to the natural frequencies and amplitudes at fs/D.
 *
 * Signal path of mode i (i = 0 uses pickoff x[], i = 1 uses pickoff y[]); the design
 * derivation is in tools/docs/fm-track-design.md, the user guide in tools/docs/fm-track.md.
 *
 *  1. Reference. Sample n (counted from init/reset) of block k (block k = samples kD .. kD+D-1)
 *     is mixed with exp(-j*theta_n), theta_n = 2*pi*f_i*n/fs + phi_k: a fixed part at the
 *     configured guess f_i (exact 64-bit phase accumulator, turns * 2^64) plus the loop phase
 *     phi_k, constant over the block and held in the upper 32 bits of the same accumulator.
 *  2. Mixing and integrate-and-dump. z_k = (2/D) * sum over block k of x[n] exp(-j theta_n),
 *     computed by a Goertzel recursion at the fixed guess frequency (3 operations per sample)
 *     and, per block, the reference rotation at the block's last sample: the nearest 1/32 turn
 *     of the 32-bit phase by a table (one complex product), the rest x of the phase
 *     (|x| <= pi/32) subtracted from the detector's angle (no libm). A tone A cos(2 pi f n/fs + psi)
 *     gives |z_k| = A * B(f - f_i) (boxcar droop B, see below) and arg a_k advancing by
 *     2 pi (f - f_i) D/fs - (phi_{k+1} - phi_k) per block.
 *     Image removal: for a real input the block sum also holds the mixing image,
 *     z_k = a_k + g_k conj(a_k) with g_k = exp(-j 2 theta_last) C, C = (1/D) sum_{m<D}
 *     exp(j 2 w m), w = 2 pi f_i/fs, |C| = B(2 f_i) <= GK_FM_TRACK_IMAGE_MAX; the wanted
 *     component is recovered exactly as a_k = (z_k - g_k conj(z_k))/(1 - |C|^2) (exact for a
 *     tone whose phase relative to the reference is constant over the block).
 *  3. Phase detector e_k = arg a_k, independent of the amplitude: in the locked sector (block
 *     sum within atan(1/8) of the table phase) a short atan form exact to the r^5 term
 *     (|error| <= 1.1e-8 rad double, <= 6.8e-8 rad float), elsewhere an octant atan2
 *     approximation (exact slope 1 at 0, |error| <= 0.005 rad).
 *  4. Type-2 loop filter at fout = fs/D (nu = loop frequency, rad per output interval):
 *     nu_{k+1} = nu_k + Ki e_k,   phi_{k+1} = phi_k + nu_{k+1} + Kp e_k.
 *     Kp = 1 - a^2, Ki = 1 + a^2 - 2 a cos(wn sqrt(1 - zeta^2) T), a = exp(-zeta wn T),
 *     T = D/fs: the poles of the analog loop s^2 + 2 zeta wn s + wn^2 mapped by z = exp(sT).
 *     The frequency output follows the input frequency through
 *     Hf(z) = Ki z^2 / (z^2 + (Kp + Ki - 2) z + 1 - Kp) (unity gain at DC), the discrete
 *     counterpart of wn^2/(s^2 + 2 zeta wn s + wn^2); wn is chosen at init so that the analog
 *     response is -3.01 dB at bw_hz (the loop bandwidth: the -3 dB corner of frequency
 *     tracking; with zeta = 1/sqrt(2), wn = 2 pi bw_hz exactly).
 *  5. Outputs of block k (after the update): f = f_i + df, df = nu_{k+1} fout/(2 pi) (Hz); amplitude
 *     |a_k| / B(nu fout/(2 pi)) (peak, input units; B to second order); lock state.
 *
 * Lock criterion (per mode): L_k = L_{k-1} + alpha (|e_k| - L_{k-1}), alpha = 1 - exp(-zeta wn T),
 * L = pi/2 (the value of a signal-free input) after init/reset. A mode becomes LOCKED when
 * L_k < GK_FM_TRACK_LOCK_RAD and its amplitude >= amp_min; a LOCKED mode becomes LOST when
 * L_k > GK_FM_TRACK_UNLOCK_RAD or its amplitude < amp_min. At the edge of the tracking range
 * (f_i +- h_i, h_i = min(fout/4, f_i/2, (fs/2 - f_i)/2)) nu is clamped and L is set back to
 * pi/2 (so a LOCKED mode becomes LOST). A LOST mode relocks by the same rule.
 *
 * Statuses of the process calls: GK_OK when every output written by the call has every mode
 * LOCKED; GK_W_NOT_SETTLED when an output was written with a mode ACQUIRING (not yet locked
 * since init/reset) or LOST (outputs valid, flagged per mode in gk_fm_track_out). Calls that
 * write no output return the status of the last output written before (GK_W_NOT_SETTLED
 * before the first lock).
 *
 * Non-finite samples: processing stops at the first sample index j at which x[j] or (with two
 * modes) y[j] is NaN or Inf; samples before it are consumed normally (their outputs written and
 * counted), sample j is NOT consumed, n_used = j, GK_E_INVALID. The state is exactly as if the
 * block had ended just before j (drop or replace the sample and continue). Finite samples so
 * large that a mixing sum would exceed GK_REAL_MAX/2^20: GK_E_OVERFLOW, the samples of the
 * current block segment not consumed (n_used counts those before it).
 */
#ifndef GYROKIT_FM_TRACK_H
#define GYROKIT_FM_TRACK_H

#include <stddef.h>
#include <stdint.h>

#include "gyrokit/gk_common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Largest number of tracked modes. */
#define GK_FM_TRACK_MODES_MAX 2
/** Largest decimation factor D. */
#define GK_FM_TRACK_DECIM_MAX 1024u
/** Smallest ratio fout/bw_hz accepted (the discrete loop follows its analog design there). */
#define GK_FM_TRACK_BW_RATIO_MIN 20
/** Lock (below) and unlock (above) thresholds of the smoothed |phase error| (rad). */
#define GK_FM_TRACK_LOCK_RAD GK_R(0.5)
#define GK_FM_TRACK_UNLOCK_RAD GK_R(1.0) /**< unlock threshold (rad), see GK_FM_TRACK_LOCK_RAD */
/** Largest accepted boxcar gain at the mixing image 2 f_i (init rejects more). */
#define GK_FM_TRACK_IMAGE_MAX GK_R(0.5)
/** Damping range and default (1/sqrt(2): Butterworth frequency response). */
#define GK_FM_TRACK_DAMPING_MIN GK_R(0.3)
#define GK_FM_TRACK_DAMPING_MAX GK_R(0.95) /**< largest loop damping accepted */
#define GK_FM_TRACK_DAMPING_DEFAULT GK_R(0.70710678118654752440) /**< default loop damping */

/** Lock state of one mode. */
typedef enum gk_fm_track_lock {
    GK_FM_TRACK_ACQUIRING = 0, /**< not locked since init/reset */
    GK_FM_TRACK_LOCKED = 1,    /**< locked (criterion in the file comment) */
    GK_FM_TRACK_LOST = 2       /**< was locked, lost it (signal gone, slip, range edge) */
} gk_fm_track_lock;

/** Configuration. Fill with gk_fm_track_config_default() and override. */
typedef struct gk_fm_track_config {
    gk_real fs_hz;                       /**< input sample rate (Hz), > 0 */
    gk_real f_hz[GK_FM_TRACK_MODES_MAX]; /**< initial guesses (Hz), 0 < f < fs/2 (f_hz[1]
                                               used with two modes only) */
    gk_real bw_hz;                       /**< loop bandwidth (Hz): -3 dB corner of the
                                               frequency response; 0 < bw <= fout/20 */
    gk_real damping;                     /**< loop damping zeta, 0.3..0.95; default 1/sqrt(2) */
    gk_real amp_min;                     /**< smallest amplitude (input units, peak) counted as
                                               signal; >= 0; default 0 (criterion off) */
    uint32_t decim;                      /**< decimation D, 1..GK_FM_TRACK_DECIM_MAX; default 10 */
    uint32_t modes;                      /**< 1 (e.g. a TFG drive pickoff x) or 2; default 2 */
} gk_fm_track_config;

/** State of one mode (private layout, do not touch). */
typedef struct gk_fm_track_mode {
    /** @cond GK_PRIVATE */
    uint64_t acc;  /**< reference phase at the last sample of the current block, turns*2^64 */
    uint64_t dinc; /**< D * phase increment of the guess, turns * 2^64 */
    uint64_t inc;  /**< phase increment of the guess per sample, turns * 2^64 */
    gk_real f0;    /**< guess frequency (Hz) */
    gk_real kc;    /**< Goertzel coefficient 2 cos(w), w = 2 pi f0/fs */
    gk_real ka, kb, kg, kd; /**< Goertzel states -> image-free block sum (linear map) */
    gk_real p, q;           /**< Goertzel states s[n-1], s[n-2] of the current block */
    gk_real nu;             /**< loop frequency (turns * 2^32 per output interval) */
    gk_real numax;          /**< tracking range (turns * 2^32 per output interval) */
    gk_real res;            /**< phase-step rounding residual (turns * 2^32) */
    gk_real lm;             /**< smoothed |phase error| (turns * 2^37) */
    gk_real amp;            /**< last amplitude output */
    uint8_t lock;           /**< gk_fm_track_lock */
    uint8_t pad_[3];
    /** @endcond */
} gk_fm_track_mode;

/** Tracker instance (caller-owned; contents private). */
typedef struct gk_fm_track {
    /** @cond GK_PRIVATE */
    uint32_t magic;
    uint32_t decim;    /**< D */
    uint32_t blk_left; /**< samples missing to the next output */
    uint8_t modes;     /**< 1 or 2 */
    uint8_t settled;   /**< status of the last output: 1 all locked */
    uint8_t pad_[2];
    gk_real fs_hz;  /**< input sample rate */
    gk_real bw_hz;  /**< configured loop bandwidth */
    gk_real zeta;   /**< damping */
    gk_real kp, ki; /**< loop gains / 32 (phase error in turns * 2^37, steps in turns * 2^32) */
    gk_real alpha;  /**< lock-indicator smoothing */
    gk_real hzpr;   /**< fout/2^32: Hz per (turns * 2^32 per output interval) */
    gk_real
        droop; /**< boxcar droop (1 - 1/D^2)/24 * (2 pi / 2^32)^2, times nu^2, nu in turns * 2^32 */
    gk_real amp_min; /**< amplitude criterion */
    gk_real wn;      /**< loop natural frequency (rad/s) */
    gk_real img;     /**< largest image gain over the modes */
    gk_fm_track_mode m[GK_FM_TRACK_MODES_MAX];
    /** @endcond */
} gk_fm_track;

/** One output (one per D input samples). */
typedef struct gk_fm_track_out {
    gk_real f_hz[GK_FM_TRACK_MODES_MAX];          /**< tracked frequency of mode i (Hz) */
    gk_real df_hz[GK_FM_TRACK_MODES_MAX];         /**< f_hz minus the configured guess f_i (Hz),
                                                     not rounded to the resolution of f_hz:
                                                     use it for splits in the float build */
    gk_real amp[GK_FM_TRACK_MODES_MAX];           /**< amplitude of mode i in its pickoff (peak) */
    gk_fm_track_lock lock[GK_FM_TRACK_MODES_MAX]; /**< lock state of mode i */
    int locked;                                   /**< 1 when every configured mode is LOCKED */
} gk_fm_track_out;

/** Output descriptor of gk_fm_track_process(): the caller sets out and cap, the call sets
 *  n_out (outputs written) and n_used (input samples consumed). */
typedef struct gk_fm_track_buf {
    gk_fm_track_out *out; /**< cap outputs (may be NULL when cap == 0) */
    size_t cap;           /**< capacity of out (outputs), set by the caller */
    size_t n_out;         /**< outputs written, set by the call */
    size_t n_used;        /**< input samples consumed, set by the call */
} gk_fm_track_buf;

/** Loop figures derived at init (gk_fm_track_design()). Frequencies in Hz, times in s. */
typedef struct gk_fm_track_info {
    gk_real fout_hz;     /**< output rate fs/D */
    gk_real bw_hz;       /**< -3 dB corner of the frequency response (configured) */
    gk_real fn_hz;       /**< natural frequency wn/(2 pi) */
    gk_real zeta;        /**< damping */
    gk_real phase_bw_hz; /**< -3 dB corner of the phase transfer (2 zeta wn s + wn^2)/(...) */
    gk_real noise_bw_hz; /**< one-sided noise bandwidth of the phase transfer (Hz),
                              (wn/2)(zeta + 1/(4 zeta)) with wn in rad/s */
    gk_real lock_in_hz;  /**< offset acquired without cycle slip, 2 zeta fn */
    gk_real hold_hz;     /**< tracking range about the guesses: min over the modes of
                              min(fout/4, f_i/2, (fs/2 - f_i)/2) */
    gk_real settle_s;    /**< step settling to 1e-3 of the step, ln(1e3/sqrt(1-zeta^2))/(zeta wn) */
    gk_real lock_s;      /**< time for the lock indicator to cross the lock threshold from
                              pi/2 with zero phase error, ln(pi/(2*0.5))/(zeta wn) */
    gk_real min_split_hz; /**< split above which the other mode's beat ripple is <= r bw/4 (4 bw) */
    gk_real image_gain;   /**< largest boxcar gain at the mixing image over the modes */
    gk_real kp;           /**< loop gain, proportional path */
    gk_real ki;           /**< loop gain, integral path */
} gk_fm_track_info;

/** Defaults: fs 0 and guesses 0 (to fill in), bw 10 Hz, damping 1/sqrt(2), amp_min 0,
 *  decim 10, modes 2. Returns GK_OK or GK_E_NULL. */
gk_status gk_fm_track_config_default(gk_fm_track_config *cfg);

/**
 * Validate cfg and initialise t (n = 0, loop at the guesses, every mode ACQUIRING).
 * Returns GK_OK; GK_E_NULL; GK_E_ALIAS when cfg overlaps *t; GK_E_CONFIG for any rejected
 * field: non-finite value, fs <= 0, a guess outside (0, fs/2) or below fs/2^64, modes not 1..2,
 * decim 0 or > GK_FM_TRACK_DECIM_MAX, bw <= 0 or bw > fout/20, damping outside 0.3..0.95,
 * amp_min < 0, or a guess whose mixing image gets boxcar gain > GK_FM_TRACK_IMAGE_MAX. All checks are
 * done before the first byte of *t is written: on error *t is byte-identical.
 */
gk_status gk_fm_track_init(gk_fm_track *t, const gk_fm_track_config *cfg);

/** Back to the state right after init. GK_OK, GK_E_NULL, GK_E_NOT_INIT. */
gk_status gk_fm_track_reset(gk_fm_track *t);

/**
 * Process n samples of the pickoffs x[0..n-1] (mode 0) and y[0..n-1] (mode 1; ignored and may
 * be NULL with one mode). Writes one gk_fm_track_out per completed block into buf->out.
 * Returns GK_OK / GK_W_NOT_SETTLED (see the file comment); GK_E_NULL (t, buf, x with n > 0,
 * y with two modes and n > 0, buf->out with cap > 0); GK_E_NOT_INIT; GK_E_ALIAS when buf,
 * buf->out[0..cap) or x/y overlap *t, or buf->out overlaps x/y/buf; GK_E_BUFFER (nothing
 * consumed) when the block would complete more than cap outputs; GK_E_INVALID, GK_E_OVERFLOW
 * (partial consumption, see the file comment). buf->n_out and buf->n_used are always set
 * (0 on the errors before processing).
 */
gk_status gk_fm_track_process(gk_fm_track *t, const gk_real *x, const gk_real *y, size_t n,
                              gk_fm_track_buf *buf);

/** One sample pair (y ignored with one mode). *ready = 1 and *out written when an output
 *  completed, else 0. Statuses as gk_fm_track_process() (GK_E_INVALID: sample not consumed). */
gk_status gk_fm_track_sample(gk_fm_track *t, gk_real x, gk_real y, gk_fm_track_out *out,
                             int *ready);

/** Loop figures derived from the configuration (libm; not for the per-sample path).
 *  GK_OK, GK_E_NULL, GK_E_NOT_INIT. */
gk_status gk_fm_track_design(const gk_fm_track *t, gk_fm_track_info *info);

/** Current estimate of mode i (0-based): frequency (Hz), amplitude and lock state of the last
 *  output (the guess, 0 and ACQUIRING before the first). Any output pointer may be NULL.
 *  GK_OK, GK_E_NULL (t), GK_E_NOT_INIT, GK_E_RANGE (mode >= configured modes). */
gk_status gk_fm_track_get(const gk_fm_track *t, uint32_t mode, gk_real *f_hz, gk_real *amp,
                          gk_fm_track_lock *lock);

/**
 * Reference phase of mode i at the next input sample: the phase (turns, in [0, 1)) at which the
 * tracker will mix that sample, and the loop's current frequency (Hz). Inside a block the
 * reference advances at the guess f_g and the loop zeroes the block-average phase error, so the
 * tracked signal's own phase at that sample is turns - (f_hz - f_g)(D - 1)/(2 fs): the phase to
 * give gk_tfg_demod_retune_phase() with a TFG drive pickoff (see tools/docs/fm-track.md).
 * GK_OK, GK_E_NULL, GK_E_NOT_INIT, GK_E_RANGE (mode).
 */
gk_status gk_fm_track_phase(const gk_fm_track *t, uint32_t mode, gk_real *turns, gk_real *f_hz);

#ifdef __cplusplus
}
#endif

#endif /* GYROKIT_FM_TRACK_H */
