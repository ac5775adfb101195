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
 *     samples). Samples are mixed in segments of GK_TFG_NCO_RESEED samples: the weight
 *     (r_i, r_q) of a segment's first sample is cos/sin of the accumulator (exact reduction of
 *     the turns, a series on [0, pi/4]; no libm), the following ones by rotating it by e^{jw}
 *     (w = 2*pi*f0/fs) once per sample; the NCO gain is corrected for the rotation's rounded
 *     magnitude (tools/docs/tfg-demod.md section 4). No rounding
 *     error is carried from one segment to the next, and results do not depend on how the
 *     caller splits its blocks.
 *     Table path: when the phase repeats exactly every T samples (T a multiple of D, at most
 *     GK_TFG_TABLE_MAX: T*f0/fs whole carrier periods) and the configuration gives a work
 *     buffer of GK_TFG_WORK_LEN(T, D) gk_real elements (gk_tfg_demod_work_len()), init fills
 *     it with the T (cos, sin) weights and the instance mixes with them instead (fixed
 *     weights, no recursion; gk_tfg_demod_mode() tells the path). The buffer belongs to the
 *     instance from init on (the caller must not write it while the instance is used).
 *     Both paths compute the same demodulator; on each, outputs do not depend on how the
 *     caller splits its blocks.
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
 * Call order: gk_tfg_demod_config_default(), set fs_hz, f0_hz (and any other field),
 * gk_tfg_demod_init() (validates everything: GK_E_CONFIG), then any sequence of
 * gk_tfg_demod_process(), gk_tfg_demod_process_ext() and gk_tfg_demod_sample();
 * gk_tfg_demod_reset() restarts at n = 0. Instances are independent (no shared state).
 * Concurrency (tools/docs/tfg-demod.md section 10): the processing calls are bounded and
 * allocation-free, meant for a DMA interrupt; init and the configuration queries run the
 * filter design and searches (call them at start-up); one instance, one context at a time.
 *
 * Settling: the first K outputs after init/reset are flagged GK_W_NOT_SETTLED, K from
 * gk_tfg_demod_settling(). K is computed at init from the designed filter: a unit step
 * entering the mixer output at input sample 0 (i.e. a carrier of constant amplitude present
 * from init on) gives the boxcar output 1 at every output and the Butterworth step response
 * y[k] = 1 + sum_i R_i p_i^k (p_i the bilinear-transformed poles s_i of the normalised
 * analog Butterworth, R_i = 1/(s_i (1 - g s_i) prod_{j != i} (s_i - s_j))); K is the smallest
 * index with |y[k] - 1| <= settle_tol for every k >= K. The envelope sum |R_i| |p_i|^k bounds
 * the search; up to 4096 outputs it is scanned output by output, beyond that on 4096 evenly
 * spaced outputs and the last crossing refined by bisection (exact unless |y - 1| crosses
 * settle_tol twice within one grid step, i.e. in less than 1/4096 of the settling time).
 * Block calls report the first settled output of the call in out->settled_from.
 *
 * Corruption: the process calls re-check what they divide by and index with (decim, the
 * block and segment counters, the section counts) and return GK_E_NOT_INIT when a field no
 * longer passes init's checks. gk_tfg_demod_sample() between two flush points (a sample that
 * completes neither an output nor a segment or table period) checks its arguments and what it
 * uses: the magic, the block counter (1 < blk_left <= decim) and the table index (seg_off + 1
 * below the table's length seg_len, and within GK_TFG_TABLE_MAX; NCO path: seg_off + 1 <
 * GK_TFG_NCO_RESEED), so the next flush point is at most seg_len samples away; the other
 * fields are checked there.
 *
 * Capacitance linearisation (gk_tfg_cap_*)
 * ----------------------------------------
 * Eqs. (A1)-(A2) of Fang et al. (2018): dC = 4*eps_as*v*(1/(d1^2 - v^2) - 1/(d2^2 - v^2))
 * with 0 < d1 < d2 the two initial gaps and eps_as = permittivity x overlap area of one
 * capacitor group (F*m). Call order: gk_tfg_cap_config_default(), override, gk_tfg_cap_init()
 * (validates once: GK_E_CONFIG; derives the constants and fits the fast path of
 * gk_tfg_cap_linearize()), then forward/invert/gain/linearize on
 * the const instance (they check only the instance's magic, never the configuration again).
 * gk_tfg_cap_invert() returns the unique v in (-d1, d1): closed form (quartic solved by a
 * resolvent cubic), then Newton steps that remove its rounding: at least two, at most eight,
 * stopping after the second once a step is below one ulp (more than two only for d2 close to
 * d1 with |v| near d1, where the closed form cancels); gk_tfg_cap_linearize() inverts both
 * gyros and returns G*(v_L - v_R), G = 4*eps_as*(1/d1^2 - 1/d2^2): the differential capacitance
 * a perfectly linear sensor of the same small-signal gain would give (no cubic term, eq. 10);
 * it inverts by a polynomial fit made at init over |v| <= fast_range*d1 (exact beyond it).
 */
#ifndef GYROKIT_TFG_H
#define GYROKIT_TFG_H

#include <stddef.h>
#include <stdint.h>

#include "gyrokit/gk_common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Smallest Butterworth order. */
#define GK_TFG_ORDER_MIN 1
/** Largest order the filter code supports: the upper limit of GK_TFG_MAX_ORDER. */
#define GK_TFG_ORDER_MAX 8
/** Compile-time maximum Butterworth order of this build (default 4). The instance holds
 *  (GK_TFG_MAX_ORDER + 1)/2 filter sections, so this sets sizeof(gk_tfg_demod): with the
 *  default 4, 160 B (float) / 248 B (double); with 8, 208 B / 344 B. Override for the whole
 *  build (library and every user of this header) with -DGK_TFG_MAX_ORDER=N,
 *  GK_TFG_ORDER_DEFAULT <= N <= GK_TFG_ORDER_MAX, i.e. 4 <= N <= 8 (smaller N is a build
 *  error). The configured order (gk_tfg_demod_config.order) is in GK_TFG_ORDER_MIN ..
 *  GK_TFG_MAX_ORDER, i.e. 1..4 by default and at most 1..8; orders outside are rejected by
 *  gk_tfg_demod_init() with GK_E_CONFIG. */
#ifndef GK_TFG_MAX_ORDER
#define GK_TFG_MAX_ORDER 4
#endif
#if GK_TFG_MAX_ORDER < GK_TFG_ORDER_MIN || GK_TFG_MAX_ORDER > GK_TFG_ORDER_MAX
#error "GK_TFG_MAX_ORDER must be in 1..8"
#endif
/** Default Butterworth order (gk_tfg_demod_config_default()). */
#define GK_TFG_ORDER_DEFAULT 4
#if GK_TFG_MAX_ORDER < GK_TFG_ORDER_DEFAULT
#error "GK_TFG_MAX_ORDER below the default order 4"
#endif
/** Default low-pass -3 dB corner (Hz). */
#define GK_TFG_CUTOFF_DEFAULT_HZ 100
/** Largest decimation factor accepted. */
#define GK_TFG_DECIM_MAX 1000000u
/** Maximum number of input samples between two re-seeds of the NCO rotator. */
#define GK_TFG_NCO_RESEED 64u
/** Largest accepted gap ratio d2/d1 of the capacitance model. */
#define GK_TFG_GAP_RATIO_MAX 100
/** Smallest accepted gap ratio d2/d1 of the capacitance model (GK_E_CONFIG below it): the
 * inverse's accuracy (a few eps) is established for d2/d1 in [1.0001, 100]; with nearly equal
 * gaps (such as d2/d1 = 1 + 1e-12) the differential signal of an offset-free sensor
 * degenerates and the quartic root near the electrode is not resolved. */
#define GK_TFG_GAP_RATIO_MIN 1.0001

/** Longest mixing table (input samples, one phase period T) of the table path. */
#define GK_TFG_TABLE_MAX 4096u
/** gk_real elements a work buffer needs for a mixing table of T samples (T a multiple of D):
 *  T (cos, sin) pairs and T/D per-block (cos, sin) sums. gk_tfg_demod_work_len() gives T's
 *  requirement for a configuration. */
#define GK_TFG_WORK_LEN(T, D) (2u * (T) + 2u * ((T) / (D)))

/** Default settling tolerance of gk_tfg_demod_config.settle_tol (relative to the step). */
#define GK_TFG_SETTLE_TOL_DEFAULT 1e-3
/** Largest settling tolerance accepted. */
#define GK_TFG_SETTLE_TOL_MAX 0.5
/** Settling counts above this are refused by init (GK_E_CONFIG). */
#define GK_TFG_SETTLE_MAX 4000000000u

/** Default alias-rejection floor of gk_tfg_demod_config.alias_floor_db (dB). */
#define GK_TFG_ALIAS_FLOOR_DEFAULT_DB 40
/** Largest alias-rejection figure reported (dB): no mixing product folds into the passband,
 *  or every one that does is attenuated by at least this much. Also the largest floor. */
#define GK_TFG_ALIAS_DB_MAX 300

/** Demodulator configuration. Fill with gk_tfg_demod_config_default() and override. */
typedef struct gk_tfg_demod_config {
    gk_real fs_hz;          /**< input sample rate (Hz), > 0 */
    gk_real f0_hz;          /**< operating (reference) frequency (Hz), 0 < f0 < fs/2 */
    gk_real phase_rad;      /**< reference phase phi (rad), finite */
    gk_real cutoff_hz;      /**< low-pass -3 dB corner (Hz), 0 < cutoff < f0; default 100 */
    int order;              /**< Butterworth order 1..GK_TFG_MAX_ORDER; default 4 */
    uint32_t decim;         /**< decimation factor D, 1..GK_TFG_DECIM_MAX; default 1 */
    gk_real scale;          /**< output scale factor (output units per input unit), finite, != 0 */
    gk_real settle_tol;     /**< settling tolerance (relative, dimensionless) in
                             (0, GK_TFG_SETTLE_TOL_MAX]; default GK_TFG_SETTLE_TOL_DEFAULT */
    gk_real input_bw_hz;    /**< one-sided bandwidth (Hz) of the sense signal around f0 and of
                                 the input content around DC, for the alias rule; 0 (default)
                                 means cutoff_hz; else 0 < input_bw < f0 */
    gk_real alias_floor_db; /**< least accepted attenuation (dB) of a mixing product that folds
                                 into the passband (see gk_tfg_demod_alias_check()), in
                                 [0, GK_TFG_ALIAS_DB_MAX]; default GK_TFG_ALIAS_FLOOR_DEFAULT_DB */
    gk_real retune_hz;      /**< largest |f0' - f0_hz| gk_tfg_demod_retune() accepts (Hz), >= 0,
                                 f0 - retune > input band, f0 + retune < fs/2; the alias rule
                                 covers the bands it opens (see gk_tfg_demod_alias_check());
                                 default 0 (no retune) */
    gk_real *work;          /**< optional caller-owned work buffer for the mixing table (table
                                 path, see the file comment), or NULL (default): NCO path */
    size_t work_len;        /**< its length in gk_real elements (0 with work NULL) */
} gk_tfg_demod_config;

/** Mode of a demodulator instance (gk_tfg_demod_mode()). */
typedef enum gk_tfg_demod_path {
    GK_TFG_PATH_NCO = 0,  /**< 64-bit phase accumulator, rotated weights (any f0/fs) */
    GK_TFG_PATH_TABLE = 1 /**< fixed mixing weights from the work buffer (periodic phase) */
} gk_tfg_demod_path;

/** Integer ADC input of the block calls gk_tfg_demod_process_i16/_i32: sample value
 *  x = scale * (code - offset). Codes at or beyond code_min/code_max are counted as clipped.
 *  The default code range is -32768..32767 for the int32 call too: for a converter of another
 *  width set code_min/code_max to its range, or the clip count means nothing. In the float
 *  build an int32 code of magnitude above 2^24 is rounded when it is converted to float
 *  (24-bit significand). */
typedef struct gk_tfg_adc {
    gk_real scale;    /**< input units per code, finite, != 0; default 1 */
    gk_real offset;   /**< code of a zero input (codes), finite; default 0 */
    int32_t code_min; /**< lowest code the converter produces; default -32768 */
    int32_t code_max; /**< highest code, > code_min; default 32767 */
    int count_clip;   /**< nonzero (default): count clipped codes into out->n_clip; 0: not
                           counted (n_clip 0): the fastest int16 loop (table path) */
} gk_tfg_adc;

/** One filter section (private layout, do not touch). The integrator gain g is common to
 *  all sections and held once in gk_tfg_demod. */
typedef struct gk_tfg_section {
    gk_real k;     /**< 2R + g (second order); 0 for the first-order section */
    gk_real h;     /**< 1/(1 + 2Rg + g^2) (second order) or g/(1+g) (first order) */
    gk_real s1[2]; /**< first integrator state, [rate, quad] */
    gk_real s2[2]; /**< second integrator state, [rate, quad] (second order only) */
} gk_tfg_section;

/** Demodulator instance (caller-owned; contents private). Holds only what processing,
 *  reset and the query calls need; the configuration itself is not kept (phase is in ph0,
 *  f0 in inc, scale in gain). */
typedef struct gk_tfg_demod {
    /** @cond GK_PRIVATE */
    uint32_t magic;
    uint32_t decim;    /**< D */
    uint32_t blk_left; /**< samples missing to the next output, 1..D */
    uint32_t seg_off;  /**< offset of the next sample in the current NCO segment / table */
    uint32_t seg_len;  /**< NCO segment length GK_TFG_NCO_RESEED;
                             table path: the table period T (a multiple of D) */
    uint32_t settle_n; /**< outputs flagged not settled after init/reset */
    uint32_t n_done;   /**< outputs produced since init/reset, saturated at settle_n */
    uint8_t order;     /**< Butterworth order N */
    uint8_t nsec;      /**< number of sections (second-order ones first) */
    uint8_t nsec2;     /**< number of second-order sections */
    uint8_t path;      /**< gk_tfg_demod_path */
    uint64_t ph0;      /**< phase at n = 0, turns * 2^64 */
    union {
        uint64_t ph;        /**< NCO path: phase of the first sample of the current segment */
        const gk_real *tab; /**< table path: the mixing table (caller's work buffer) */
    } seg;
    uint64_t inc;         /**< phase increment per sample, turns * 2^64 */
    uint64_t inc_lo;      /**< smallest increment gk_tfg_demod_retune() accepts */
    uint64_t inc_hi;      /**< largest increment gk_tfg_demod_retune() accepts */
    gk_real fs_hz;        /**< input sample rate (Hz) */
    gk_real g;            /**< pre-warped Butterworth integrator gain tan(pi fc'/fout) */
    gk_real gain0;        /**< 2*scale/D */
    gk_real gain;         /**< gain0, on the NCO path divided by the rotation's mean magnitude */
    gk_real cr, sr;       /**< cos/sin(2*pi*f0/fs): rotation of the NCO weight by one sample */
    gk_real pr, pi;       /**< NCO path: mixing weight cos/sin(theta) of the next sample */
    gk_real acc_i, acc_q; /**< integrate-and-dump accumulators */
    gk_tfg_section sec[(GK_TFG_MAX_ORDER + 1) / 2];
    /** @endcond */
} gk_tfg_demod;

/** Output descriptor of the block calls. The caller sets rate, quad and cap; the call sets
 *  n_out, n_used and settled_from (also when it returns an error). */
typedef struct gk_tfg_demod_out {
    gk_real *rate;       /**< in: room for cap rate outputs, or NULL to discard them */
    gk_real *quad;       /**< in: room for cap quadrature outputs, or NULL to discard them */
    size_t cap;          /**< in: capacity of rate[] and quad[] (outputs) */
    size_t n_out;        /**< out: outputs written */
    size_t n_used;       /**< out: input samples consumed */
    size_t settled_from; /**< out: index (in this call's outputs) of the first settled output;
                              n_out when none of them is settled, 0 when all are */
    size_t n_clip;       /**< out: consumed samples at or beyond the ADC code limits
                              (gk_tfg_demod_process_i16/_i32; 0 for the other calls) */
} gk_tfg_demod_out;

/** Defaults: cutoff 100 Hz, order 4, decim 1, scale 1, phase 0, settle_tol 1e-3,
 *  input_bw 0 (= cutoff), alias_floor 40 dB; fs and f0 set to 0 (must be filled in by the
 *  caller). Returns GK_OK or GK_E_NULL. */
gk_status gk_tfg_demod_config_default(gk_tfg_demod_config *cfg);

/**
 * Validate cfg and initialise d (phase n = 0, filter at rest, settling count restarted; on
 * the table path the work buffer filled). Returns GK_OK; GK_E_NULL; GK_E_ALIAS when *cfg
 * overlaps *d, or the work buffer (when used) overlaps *d or *cfg; GK_E_CONFIG for every
 * rejected configuration (also work_len > 0 with work NULL), among them: a non-finite
 * field, fs <= 0, f0 <= 0, f0 >= fs/2, cutoff <= 0, cutoff >= f0, order outside
 * 1..GK_TFG_MAX_ORDER (of this build), decim 0 or > GK_TFG_DECIM_MAX, scale == 0 (or so
 * small or large that 2*scale/D is 0 or not finite),
 * settle_tol outside (0, GK_TFG_SETTLE_TOL_MAX], cutoff >= fs/(4D) (passband in the lower
 * half of the output band, boxcar droop at the cutoff above 0.9), input_bw < 0 or
 * input_bw >= f0, alias_floor_db
 * outside [0, GK_TFG_ALIAS_DB_MAX], retune_hz < 0, f0 - retune_hz <= the input band (input_bw,
 * or the cutoff when input_bw is 0), f0 + retune_hz >= fs/2, an f0/fs (or (f0 - retune_hz)/fs)
 * too small for the 64-bit phase increment, a
 * filter design that under- or overflows, a settling count above GK_TFG_SETTLE_MAX, and an
 * alias-rejection figure (gk_tfg_demod_alias_check()) below alias_floor_db.
 * All-or-nothing: every check (including the filter design and the settling count, computed
 * into locals) is done before the first byte of *d is written, so on any error *d is left
 * exactly as it was. On GK_OK *d is fully rewritten.
 */
gk_status gk_tfg_demod_init(gk_tfg_demod *d, const gk_tfg_demod_config *cfg);

/**
 * Alias rejection of a configuration, without an instance: the same checks as
 * gk_tfg_demod_init(), and the figure its alias rule compares with alias_floor_db.
 * Mixing turns the sense band f0 +- B (B = input_bw_hz, or cutoff_hz when 0) into the wanted
 * band 0 +- B and the image 2 f0 +- B, and input content around DC (offsets, vibration) into
 * f0 +- B. A product at baseband frequency f reaches the output at its alias
 * a(f) = |f - k fs/D| (k the nearest integer); it is in the passband when a(f) <= cutoff, and
 * there it is attenuated by the designed response |H(f)| = |B(f)| |W(a(f))| (boxcar at its true
 * frequency, Butterworth at its alias; see the file comment). The figure is
 *     min over f in [f0 - B, f0 + B] u [2 f0 - B, 2 f0 + B], a(f) <= cutoff, of -20 log10|H(f)|,
 * capped at GK_TFG_ALIAS_DB_MAX (also the value when no product folds into the passband).
 * Bounded: at most 7 alias orders k per band (those next to the band ends and to fs, where the
 * boxcar is weakest), each side of k fs/D searched with 9 grid points and 16 golden-section
 * steps (the product of the rising boxcar and the falling Butterworth has one maximum there).
 * Returns GK_OK (init would accept cfg); GK_E_NULL; GK_E_CONFIG (init would refuse cfg: then
 * *atten_db is the figure when the fields it needs are valid, NaN otherwise; the figure below
 * alias_floor_db is the alias rule's refusal).
 */
gk_status gk_tfg_demod_alias_check(const gk_tfg_demod_config *cfg, gk_real *atten_db);

/** Work buffer length (gk_real elements) the table path needs for cfg: *len =
 *  GK_TFG_WORK_LEN(T, D) with T the smallest multiple of D, at most GK_TFG_TABLE_MAX, over
 *  which the reference phase repeats exactly (T f0/fs a whole number of carrier periods,
 *  within the 64-bit accumulator's resolution), or 0 when there is none (NCO path only).
 *  Returns GK_OK; GK_E_NULL; GK_E_CONFIG (cfg refused by the checks of init). */
gk_status gk_tfg_demod_work_len(const gk_tfg_demod_config *cfg, size_t *len);

/** Path the instance runs (GK_TFG_PATH_TABLE when init found a table period and the work
 *  buffer holds it). Returns GK_OK, GK_E_NULL, GK_E_NOT_INIT. */
gk_status gk_tfg_demod_mode(const gk_tfg_demod *d, gk_tfg_demod_path *path);

/**
 * Run-time retune of the internal reference to f0_hz (a drive frequency tracked at run time,
 * e.g. by gk_fm_track_phase()): from the next sample on, the phase advances by
 * 2*pi*f0_hz/fs per sample; the phase accumulator is kept, so the reference is continuous in
 * phase (no jump) and the mixing sums, the block position and the filter state carry on. A
 * table-path instance switches to the NCO path (its table holds one frequency); the NCO path
 * stays on it (gk_tfg_demod_mode() tells). gk_tfg_demod_reset() keeps the retuned frequency
 * (it restarts the phase at n = 0 with it). Accepted: |f0_hz - f0| <= retune_hz of the
 * configuration (f0 the frequency of init; within the 64-bit increment's resolution), the range
 * whose mixing products the alias rule of init checked.
 * Returns GK_OK (also when the increment does not change: then nothing changes); GK_E_NULL;
 * GK_E_NOT_INIT; GK_E_INVALID (f0_hz non-finite); GK_E_RANGE (f0_hz outside (0, fs/2) or the
 * retune range). On an error nothing changes. Bounded and allocation-free (frexp/ldexp and
 * 64-bit integer arithmetic, no trigonometric libm call; ~1,750 instructions on the M4F).
 */
gk_status gk_tfg_demod_retune(gk_tfg_demod *d, gk_real f0_hz);

/**
 * gk_tfg_demod_retune() that also sets the reference phase of the next sample to `turns`
 * (turns, any finite value, taken modulo 1; the reference is cos/sin of 2*pi*turns there): the
 * demodulator then follows a tracked drive phase, e.g. `turns` from gk_fm_track_phase() plus the
 * sense channel's phase calibration (phase_rad / 2 pi). The reference jumps by the difference
 * between `turns` and the phase it would have had (with a tracker: the loop's correction over
 * one output interval).
 * Returns GK_OK; GK_E_NULL; GK_E_NOT_INIT; GK_E_INVALID (f0_hz or turns non-finite); GK_E_RANGE
 * (f0_hz as for gk_tfg_demod_retune()). On an error nothing changes. Bounded (libm: frexp, ldexp,
 * floor; ~1,960 instructions on the M4F). Moves
 * a table-path instance to the NCO path in every case, also with the frequency unchanged.
 */
gk_status gk_tfg_demod_retune_phase(gk_tfg_demod *d, gk_real f0_hz, gk_real turns);

/** Back to the state right after init (n = 0, filter at rest, not settled again).
 *  Returns GK_OK, GK_E_NULL or GK_E_NOT_INIT. */
gk_status gk_tfg_demod_reset(gk_tfg_demod *d);

/**
 * Process n input samples x[0..n-1] with the internal NCO. Writes one (rate, quad) pair per
 * completed output into out->rate[]/out->quad[] and sets out->n_out, out->n_used and
 * out->settled_from.
 * Returns GK_OK (every output written is settled, or none was written);
 * GK_W_NOT_SETTLED (at least one output written is not settled: outputs
 * 0 .. settled_from-1 of this call); GK_E_NULL (d or out NULL, x NULL with n > 0);
 * GK_E_NOT_INIT (never initialised or corrupted); GK_E_ALIAS (out, rate[] or quad[] overlap
 * *d); GK_E_BUFFER (nothing consumed: the block would produce more than cap outputs);
 * GK_E_INVALID (a non-finite sample: see the file comment); GK_E_OVERFLOW (either the mixing
 * sum overflows: the samples before the chunk that overflows are consumed and it is not; or a
 * completed output's filter input would overflow: that output's block is consumed and
 * dropped, no output for it, the filter state kept; out->n_used says how far it got).
 */
gk_status gk_tfg_demod_process(gk_tfg_demod *d, const gk_real *x, size_t n, gk_tfg_demod_out *out);

/** As gk_tfg_demod_process() with supplied references ri[] (required when n > 0) and rq[]
 *  (NULL: quad is NaN). Non-finite x, ri or rq samples are treated like non-finite x.
 *  Same statuses as gk_tfg_demod_process(). */
gk_status gk_tfg_demod_process_ext(gk_tfg_demod *d, const gk_real *x, const gk_real *ri,
                                   const gk_real *rq, size_t n, gk_tfg_demod_out *out);

/** ADC defaults: scale 1, offset 0, code range -32768..32767, clipped codes counted.
 *  Returns GK_OK or GK_E_NULL. */
gk_status gk_tfg_adc_default(gk_tfg_adc *adc);

/**
 * As gk_tfg_demod_process() on integer ADC codes: sample n is adc->scale * (x[n] -
 * adc->offset), converted in the mixing loop (no extra pass over the data). out->n_clip counts
 * the consumed samples with x[n] <= code_min or x[n] >= code_max. Each code is converted to
 * (x[n] - offset) in the mixing loop and the scale is folded into the output gain.
 * Returns the statuses of gk_tfg_demod_process() (a code cannot be non-finite, so no
 * GK_E_INVALID from a sample), plus GK_E_NULL (adc NULL), GK_E_INVALID (adc->scale or
 * adc->offset non-finite), GK_E_RANGE (adc->scale 0 or code_min >= code_max); nothing is
 * consumed on an adc error.
 */
gk_status gk_tfg_demod_process_i16(gk_tfg_demod *d, const int16_t *x, size_t n,
                                   const gk_tfg_adc *adc, gk_tfg_demod_out *out);

/** As gk_tfg_demod_process_i16() on int32_t codes (codes above 2^24 in magnitude are rounded
 *  to the float build's 24-bit mantissa when converted). */
gk_status gk_tfg_demod_process_i32(gk_tfg_demod *d, const int32_t *x, size_t n,
                                   const gk_tfg_adc *adc, gk_tfg_demod_out *out);

/** One sample. *ready = 1 and *rate and *quad written when an output completed, else 0.
 *  Returns GK_OK; GK_W_NOT_SETTLED (an output completed and is not settled); GK_E_NULL (d,
 *  rate, quad or ready NULL: nothing written, x not consumed); GK_E_NOT_INIT; GK_E_INVALID (x non-finite, not
 *  consumed); GK_E_OVERFLOW (the mixing sum
 *  would overflow: x not consumed; or x completes an output whose filter input would
 *  overflow: x consumed and that output's block dropped, *ready = 0, as in the block calls). */
gk_status gk_tfg_demod_sample(gk_tfg_demod *d, gk_real x, gk_real *rate, gk_real *quad, int *ready);

/** Number of outputs after init/reset that are flagged GK_W_NOT_SETTLED: the smallest K such
 *  that the designed step response (unit step at input sample 0, see the file comment) stays
 *  within settle_tol of 1 at every output k >= K. Returns GK_OK, GK_E_NULL, GK_E_NOT_INIT. */
gk_status gk_tfg_demod_settling(const gk_tfg_demod *d, uint32_t *n_outputs);

/** Designed low-pass magnitude |H(f)| (overall: boxcar x Butterworth, see the file comment)
 *  for a baseband (post-mixing) frequency f_hz in [0, fs/2]. Returns GK_OK, GK_E_NULL,
 *  GK_E_NOT_INIT, GK_E_INVALID (f_hz non-finite), GK_E_RANGE (f_hz outside [0, fs/2]). */
gk_status gk_tfg_demod_response(const gk_tfg_demod *d, gk_real f_hz, gk_real *mag);

/** Output rate fs/D (Hz). Returns GK_OK, GK_E_NULL, GK_E_NOT_INIT. */
gk_status gk_tfg_demod_output_rate(const gk_tfg_demod *d, gk_real *fout_hz);

/** Default operating range of the fast linearisation path (largest |v|/d1). */
#define GK_TFG_CAP_FAST_RANGE_DEFAULT 0.5
/** Most Chebyshev terms of the fast linearisation path (its worst-case per-sample cost). */
#define GK_TFG_CAP_FAST_NMAX 20u
/** Error target of the fast path's fit, relative to d1: init uses the fewest terms (at most
 *  GK_TFG_CAP_FAST_NMAX) whose error estimate is below it. */
#if GK_REAL_IS_FLOAT
#define GK_TFG_CAP_FAST_TOL 1e-6
#else
#define GK_TFG_CAP_FAST_TOL 1e-11
#endif

/** Parallel-plate differential capacitance model of one gyro (eqs. A1-A2). */
typedef struct gk_tfg_cap_config {
    gk_real eps_as;     /**< permittivity x overlap area of one capacitor group (F*m), > 0 */
    gk_real d1_m;       /**< smaller initial gap (m), > 0 */
    gk_real d2_m;       /**< larger initial gap (m), GK_TFG_GAP_RATIO_MIN*d1 <= d2 <=
                             GK_TFG_GAP_RATIO_MAX*d1 */
    gk_real fast_range; /**< operating range of the fast path of gk_tfg_cap_linearize(): the
                             largest |v|/d1 it covers, in (0, 1); default
                             GK_TFG_CAP_FAST_RANGE_DEFAULT */
} gk_tfg_cap_config;

/** Capacitance model instance (caller-owned; contents private): the validated configuration
 *  and the constants derived from it at init. No run-time state. */
typedef struct gk_tfg_cap {
    /** @cond GK_PRIVATE */
    uint32_t magic;
    uint32_t pad_;
    gk_real d1_m;   /**< smaller gap (m) */
    gk_real d2_m;   /**< larger gap (m) */
    gk_real e4;     /**< 4*eps_as (F*m) */
    gk_real dd;     /**< (d2 - d1)*(d2 + d1) (m^2): dC = e4 v (dd/((d1^2-v^2)(d2^2-v^2))) */
    gk_real inv_q;  /**< d1^3/(4*eps_as*(d2^2 - d1^2)) (1/F): s = dC*inv_q */
    gk_real rm1;    /**< (d2 - d1)/d1 */
    gk_real gain;   /**< G = 4*eps_as*(1/d1^2 - 1/d2^2) (F/m) */
    gk_real kt;     /**< fast path: 1/s_max, t = dC*inv_q*kt, |t| <= 1 over the fitted range */
    gk_real ferr;   /**< fast path: error bound estimate of the fit (m) */
    uint32_t nfast; /**< fast path: Chebyshev terms used */
    uint32_t pad2_;
    gk_real cf[GK_TFG_CAP_FAST_NMAX]; /**< fast path: v = t sum_k cf[k] T_k(2t^2 - 1) (m) */
    /** @endcond */
} gk_tfg_cap;

/** Defaults: the sensor of the paper's model (tools/docs/tfg.md): d1 = 1 um, d2 = 2 um,
 *  eps_as = 8.8541878128e-20 F*m (10 plates of 1e-9 m^2 per capacitor group).
 *  Returns GK_OK or GK_E_NULL. */
gk_status gk_tfg_cap_config_default(gk_tfg_cap_config *cfg);

/** Validate cfg and initialise c (all-or-nothing, like gk_tfg_demod_init()).
 *  Returns GK_OK; GK_E_NULL; GK_E_ALIAS (*cfg overlaps *c); GK_E_CONFIG for a non-finite
 *  field, eps_as <= 0, d1 <= 0, d2/d1 outside [GK_TFG_GAP_RATIO_MIN, GK_TFG_GAP_RATIO_MAX]
 *  (a few ulps of slack so that the limits as typed are accepted), fast_range outside (0, 1),
 *  or derived constants that overflow. Fits the fast path of gk_tfg_cap_linearize()
 *  (GK_TFG_CAP_FAST_NMAX + 6 exact inverses and their cosine sums: bounded, no heap). */
gk_status gk_tfg_cap_init(gk_tfg_cap *c, const gk_tfg_cap_config *cfg);

/** Back to the state right after init (the model has no run-time state: checks only).
 *  Returns GK_OK, GK_E_NULL, GK_E_NOT_INIT. */
gk_status gk_tfg_cap_reset(gk_tfg_cap *c);

/** Forward model dC(v) (F) for |v| < d1. Returns GK_OK; GK_E_NULL; GK_E_NOT_INIT;
 *  GK_E_INVALID (v non-finite); GK_E_RANGE (|v| >= d1); GK_E_OVERFLOW. */
gk_status gk_tfg_cap_forward(const gk_tfg_cap *c, gk_real v_m, gk_real *dc_f);

/** Exact inverse: the v (m) in (-d1, d1) with dC(v) = dc_f. Any finite dc_f has a solution.
 *  Returns GK_OK; GK_E_NULL; GK_E_NOT_INIT; GK_E_INVALID (dc_f non-finite). */
gk_status gk_tfg_cap_invert(const gk_tfg_cap *c, gk_real dc_f, gk_real *v_m);

/** Small-signal gain G = 4*eps_as*(1/d1^2 - 1/d2^2) (F/m). Returns GK_OK, GK_E_NULL,
 *  GK_E_NOT_INIT. */
gk_status gk_tfg_cap_gain(const gk_tfg_cap *c, gk_real *g_f_per_m);

/** Linearised TFG output G*(v_L - v_R) (F) from the two per-gyro readouts dC_L, dC_R (F).
 *  Fast path: each v is the fit of the inverse made at init (gk_tfg_cap_init(): Chebyshev
 *  series in u = 2t^2 - 1 times t, t = dC/dC(fast_range*d1), at most GK_TFG_CAP_FAST_NMAX
 *  terms, summed by Clenshaw's recurrence: a fixed cost per readout, no libm) for readouts
 *  with |v| <= fast_range*d1; a readout beyond the range is inverted exactly
 *  (gk_tfg_cap_invert(): its cost). Error of v against the exact inverse: below the bound
 *  gk_tfg_cap_fast_info() reports (plus rounding, a few ulps of d1).
 *  Returns GK_OK; GK_E_NULL; GK_E_NOT_INIT (also a corrupted term count); GK_E_INVALID (a
 *  readout non-finite); GK_E_OVERFLOW. */
gk_status gk_tfg_cap_linearize(const gk_tfg_cap *c, gk_real dcl_f, gk_real dcr_f, gk_real *c_lin_f);

/** The fast path of gk_tfg_cap_linearize(): *n_terms Chebyshev terms (the fewest, at most
 *  GK_TFG_CAP_FAST_NMAX, whose estimated bound is below GK_TFG_CAP_FAST_TOL*d1) and *err_m,
 *  the estimated bound (m) of |v_fit - v| over |v| <= fast_range*d1 (twice the sum of the
 *  magnitudes of the dropped coefficients of a fit through GK_TFG_CAP_FAST_NMAX + 6 nodes;
 *  above GK_TFG_CAP_FAST_TOL*d1 when the range needs more terms than the build holds).
 *  Returns GK_OK, GK_E_NULL, GK_E_NOT_INIT. */
gk_status gk_tfg_cap_fast_info(const gk_tfg_cap *c, uint32_t *n_terms, gk_real *err_m);

#ifdef __cplusplus
}
#endif

#endif /* GYROKIT_TFG_H */
