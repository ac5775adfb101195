/**
 * @file frame.h
 * @brief Classic-CAN sensor frames protected by AUTOSAR E2E profile 2 (CRC-8H2F, 4-bit
 *        counter, data ID list), with deadline monitoring on the receiver.
 *
 * The frames are what a gyro's firmware puts on its bus (the SAE J1939 profile, PGN 61482
 * Angular Rate Information with 29-bit identifiers, is in j1939.h). Every native frame is a classic
 * CAN data frame with an 11-bit identifier and DLC 8, laid out little-endian (Intel,
 * DBC "@1"). Bytes 0 and 1 are the E2E profile 2 header (offset 0):
 *
 *   bits  0..7   CRC-8H2F (see "E2E profile 2" below)
 *   bits  8..11  counter, 0..15, +1 (mod 16) per transmitted frame of that ID
 *   bits 12..15  four flag bits (::gk_frame_flag; the status frame: its source)
 *   bits 16..63  the signals (table; bit positions and widths per frame type)
 *
 * | type              | ID    | signal A (bits)                  | signal B (bits)                     |
 * |-------------------|-------|----------------------------------|-------------------------------------|
 * | GK_FRAME_TFG_RATE | 0x110 | rate int24 (16..39), 1e-4 deg/s  | quadrature int24 (40..63), 1e-4 deg/s |
 * | GK_FRAME_FM_FREQ  | 0x120 | f1 ccw mode uint27 (16..42), 1e-3 Hz | split f1-f2 int21 (43..63), 1e-5 Hz |
 * | GK_FRAME_FM_RATE  | 0x121 | rate int24 (16..39), 1e-3 deg/s  | split f1-f2 int21 (40..60), 1e-5 Hz; bits 61..63: FM lock field |
 * | GK_FRAME_CVG_WAVE | 0x130 | pattern angle int24 (16..39), 1e-4 deg | rate int24 (40..63), 1e-4 deg/s |
 * | GK_FRAME_CVG_AMP  | 0x131 | amplitude int24 (16..39), 1e-6 (model u.) | quadrature int24 (40..63), 1e-6 |
 * | GK_FRAME_STATUS   | 0x1F0 | see ::gk_frame_status                                                     |
 *
 * Ranges in physical units (raw int24 -8388608..8388607, uint27 0..134217727,
 * int21 -1048576..1048575):
 *   TFG rate, quadrature          -838.8608 .. 838.8607 deg/s
 *   FM f1 (ccw mode frequency)     0 .. 134217.727 Hz (1 kHz .. 100 kHz devices fit at 1 mHz)
 *   FM split f1 - f2             -10.48576 .. 10.48575 Hz (both FM frames)
 *   FM rate                       -8388.608 .. 8388.607 deg/s
 *   CVG pattern angle, rate        -838.8608 .. 838.8607 deg, deg/s
 *   CVG amplitude, quadrature      -8.388608 .. 8.388607 (model units)
 * The second FM mode frequency is f2 = f1 - split. Physical value = raw * scale (offset 0);
 * raw = round-half-even(value / scale), what cantools does with the DBC
 * (tools/gyrosim/can/gyrokit.dbc). A finite value outside the range is clamped to the
 * nearest end, the frame's saturation flag for that signal is set and pack returns
 * ::GK_W_SATURATED. FM frequencies are packed from integers (gk_frame_pack_fm_freq():
 * f1 in mHz, the split in units of 1e-5 Hz), so the float build carries 100 kHz at 1 mHz;
 * gk_frame_pack() accepts GK_FRAME_FM_FREQ too, limited by the resolution of gk_real.
 * The decoded raw integers are in gk_frame_data.raw_a / raw_b.
 *
 * FM lock field (FM_RATE bits 61..63, ::gk_frame_fm_lock): the combined lock state of the
 * FM channel's mode trackers at the rate estimate: 0 ACQUIRING (a mode not locked yet since
 * start/reset, none lost), 1 LOCKED (every mode locked), 2 LOST (a mode lost lock after
 * having been locked; priority LOST > ACQUIRING > LOCKED); 3..7 reserved (receivers treat
 * them as not locked). Written by gk_frame_pack_fm_rate() (gk_frame_pack() sends 0),
 * delivered unchanged in gk_frame_data.ext by unpack.
 *
 * Flag bits of the data frames (bits 12..15, ::gk_frame_flag): GK_FRAME_FLAG_SAT_A (bit 12,
 * signal A clamped by the codec), GK_FRAME_FLAG_SAT_B (bit 13), GK_FRAME_FLAG_WARN (bit 14,
 * the producing library call returned a warning, e.g. dead zone), GK_FRAME_FLAG_ERR
 * (bit 15, the producing call failed; the values are then not meaningful).
 *
 * E2E profile 2 (AUTOSAR): CRC-8H2F (polynomial 0x2F, init 0xFF, xorout 0xFF, not
 * reflected; check("123456789") = 0xDF) over bytes 1..7 followed by one data ID byte,
 * DataIDList[counter]: each frame type has a list of 16 data IDs (config field
 * data_id_list; default (0x20 * (type + 1)) XOR F(c), F the XOR of 0x06, 0x03, 0x0A, 0x11
 * over the set bits 0..3 of the counter c: all 96 distinct, and a corrupted counter changes
 * the implied data ID so that the Hamming distance 4 below still holds). The CRC lands in
 * byte 0. A frame copied onto another type, or replayed with a counter of another
 * position, fails the CRC. The CRC is table-driven (a 256-byte const table in flash).
 * Over the 64 protected bits (7 bytes and the CRC) every 1-, 2- and 3-bit error is
 * detected (Hamming distance 4); tools/docs/can.md gives the measured figures.
 *
 * Call order: gk_frame_tx_config_default(), adjust, gk_frame_tx_init(); then
 * gk_frame_pack() / gk_frame_pack_fm_freq() / gk_frame_pack_status() per frame;
 * gk_frame_tx_reset() restarts the counters. Receiver alike: gk_frame_rx_config_default(),
 * gk_frame_rx_init(); per received frame gk_frame_rx_tick() (the arrival time, when
 * deadline monitoring is used) then gk_frame_unpack() / gk_frame_unpack_status(); between
 * frames gk_frame_rx_tick() reports missed deadlines; gk_frame_rx_reset() forgets history.
 *
 * Receiver checks (E2E profile 2 check statuses, ::gk_frame_e2e): a receiver accepts the
 * first frame of a type (INITIAL), then delta = (counter - last) mod 16: 1 -> OK;
 * 0 -> REPEATED; 2..max_delta -> OKSOMELOST (delta-1 frames lost, resynchronises);
 * anything larger -> WRONGSEQUENCE (an older frame, e.g. reordered; does not move the
 * reference); CRC mismatch -> WRONGCRC. Deadline monitoring (period_us > 0 for a type):
 * times are a caller's monotonic microsecond clock (uint32_t, wrapping; differences are
 * taken modulo 2^32, valid for gaps below 2^31 us); a type's deadline is
 * period * (100 + late_pct) / 100 after its last new frame. gk_frame_rx_tick() reports
 * every deadline that passes without a new frame (NONEWDATA), and a frame that arrives after
 * a missed deadline is OKSOMELOST with the number of lost frames taken from the elapsed
 * time and the counter together (exact while the arrival jitter stays below 8 periods), so
 * a loss of 16 frames in a row (the counter back where it was) is reported too.
 * SYNC is not produced (no synchronisation phase after WRONGSEQUENCE).
 *
 * No heap, no global mutable state; all state lives in caller-owned ::gk_frame_tx /
 * ::gk_frame_rx.
 */
#ifndef GYROKIT_FRAME_H
#define GYROKIT_FRAME_H

#include <stdint.h>
#include "gyrokit/gk_common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Frame types (index into the frame table). */
typedef enum gk_frame_type {
    GK_FRAME_TFG_RATE = 0,
    GK_FRAME_FM_FREQ = 1,
    GK_FRAME_FM_RATE = 2,
    GK_FRAME_CVG_WAVE = 3,
    GK_FRAME_CVG_AMP = 4,
    GK_FRAME_STATUS = 5,
    GK_FRAME_TYPE_COUNT = 6 /**< number of frame types (not a type) */
} gk_frame_type;

/** 11-bit CAN identifiers of the frame types. */
typedef enum gk_frame_can_id {
    GK_FRAME_ID_TFG_RATE = 0x110,
    GK_FRAME_ID_FM_FREQ = 0x120,
    GK_FRAME_ID_FM_RATE = 0x121,
    GK_FRAME_ID_CVG_WAVE = 0x130,
    GK_FRAME_ID_CVG_AMP = 0x131,
    GK_FRAME_ID_STATUS = 0x1F0
} gk_frame_can_id;

/** Data length of every frame, bytes. */
#define GK_FRAME_DLC 8u

/** Entries of a data ID list (one per counter value). */
#define GK_FRAME_DATA_IDS 16u

/** Largest configurable expected period of a frame type, microseconds (1000 s). */
#define GK_FRAME_PERIOD_MAX_US 1000000000u

/** Frame layout profile (the bits on the wire). */
typedef enum gk_frame_profile {
    GK_FRAME_PROFILE_NATIVE = 0 /**< 11-bit IDs, AUTOSAR E2E profile 2 header (see above) */
} gk_frame_profile;

/** Signals of a data frame. */
typedef enum gk_frame_signal {
    GK_FRAME_SIG_A = 0, /**< frame bits 16..39 */
    GK_FRAME_SIG_B = 1  /**< frame bits 40..63 */
} gk_frame_signal;

/** Flag bits of a data frame, as the value of the 4-bit flag field (frame bits 12..15). */
typedef enum gk_frame_flag {
    GK_FRAME_FLAG_SAT_A = 0x1, /**< signal A clamped by the codec (set by pack) */
    GK_FRAME_FLAG_SAT_B = 0x2, /**< signal B clamped by the codec (set by pack) */
    GK_FRAME_FLAG_WARN = 0x4,  /**< the producing library call returned a warning */
    GK_FRAME_FLAG_ERR = 0x8    /**< the producing call failed; the values are not meaningful */
} gk_frame_flag;

/** Status frame condition bits (gk_frame_status.cond, frame bits 24..31). */
typedef enum gk_frame_cond {
    GK_FRAME_COND_SATURATED = 0x01,   /**< an output was saturated (library or codec) */
    GK_FRAME_COND_DEAD_ZONE = 0x02,   /**< estimate inside a sensitivity dead zone */
    GK_FRAME_COND_CRITICAL = 0x04,    /**< at/beyond a critical point of the model */
    GK_FRAME_COND_NOT_SETTLED = 0x08, /**< a filter has not settled */
    GK_FRAME_COND_NOT_INIT = 0x20,    /**< the producing instance is not initialised (or corrupt) */
    GK_FRAME_COND_INPUT = 0x40,       /**< an input was rejected (NULL, alias, NaN/Inf, range) */
    GK_FRAME_COND_RESERVED = 0x90     /**< bits 28 and 31: reserved, sent as 0 */
} gk_frame_cond;

/** Source of a status frame (frame bits 12..15; 4..15 are free for the application). */
typedef enum gk_frame_source {
    GK_FRAME_SRC_NONE = 0,
    GK_FRAME_SRC_TFG = 1,
    GK_FRAME_SRC_FM = 2,
    GK_FRAME_SRC_CVG = 3
} gk_frame_source;

/** FM lock field of GK_FRAME_FM_RATE (bits 61..63); see the file comment. */
typedef enum gk_frame_fm_lock {
    GK_FRAME_FM_LOCK_ACQUIRING = 0, /**< a mode not locked yet since start/reset, none lost */
    GK_FRAME_FM_LOCK_LOCKED = 1,    /**< every tracked mode locked */
    GK_FRAME_FM_LOCK_LOST = 2       /**< a mode lost lock after having been locked */
} gk_frame_fm_lock;

/** A classic CAN frame as the codec sees it. */
typedef struct gk_can_frame {
    uint32_t id;      /**< 11-bit identifier (29-bit when extended) */
    uint8_t extended; /**< 1 for a 29-bit identifier (rejected by gk_frame_unpack*; J1939) */
    uint8_t dlc;      /**< data length code, 0..8 */
    uint8_t data[8];  /**< payload; bytes beyond dlc are ignored */
} gk_can_frame;

/** Decoded data frame (every type except GK_FRAME_STATUS). */
typedef struct gk_frame_data {
    gk_frame_type type; /**< frame type of the decoded frame */
    uint8_t counter;    /**< alive counter, 0..15 */
    uint8_t flags;      /**< ::gk_frame_flag bits */
    uint8_t ext;        /**< bits beyond the signals: FM_RATE bits 61..63 (FM lock field), else 0 */
    gk_real a;          /**< signal A in physical units (see table) */
    gk_real b;          /**< signal B in physical units */
    int32_t raw_a;      /**< signal A as the raw integer on the wire (e.g. FM f1 in mHz) */
    int32_t raw_b;      /**< signal B raw (e.g. FM split in units of 1e-5 Hz) */
} gk_frame_data;

/** Status / diagnostic frame contents (0x1F0). */
typedef struct gk_frame_status {
    uint8_t counter;     /**< alive counter (ignored by pack: the tx state supplies it) */
    uint8_t source;      /**< a ::gk_frame_source value, 0..15 (bits 12..15) */
    int8_t last_status;  /**< gk_status of the last library call (bits 16..23, int8) */
    uint8_t cond;        /**< ::gk_frame_cond bits (bits 24..31) */
    uint16_t err_count;  /**< library errors since start, saturating at 65535 (bits 32..47) */
    uint16_t warn_count; /**< library warnings since start, saturating at 65535 (bits 48..63) */
} gk_frame_status;

/** Transmitter configuration (see gk_frame_tx_config_default()). */
typedef struct gk_frame_tx_config {
    gk_frame_profile profile; /**< frame layout; GK_FRAME_PROFILE_NATIVE */
    uint8_t counter_start;    /**< first counter of every type after init/reset, 0..15 */
    /** E2E profile 2 DataIDList per frame type, indexed by the counter (any byte values). */
    uint8_t data_id_list[GK_FRAME_TYPE_COUNT][GK_FRAME_DATA_IDS];
} gk_frame_tx_config;

/** Transmitter state: one counter and one data ID list per frame type. Caller-owned, 108 B. */
typedef struct gk_frame_tx {
    uint32_t magic;                       /**< private: set by gk_frame_tx_init() */
    uint8_t profile;                      /**< gk_frame_profile of the config */
    uint8_t counter_start;                /**< from the config */
    uint8_t counter[GK_FRAME_TYPE_COUNT]; /**< next counter per type */
    uint8_t data_id_list[GK_FRAME_TYPE_COUNT][GK_FRAME_DATA_IDS]; /**< from the config */
} gk_frame_tx;

/** Check status of a received frame or of a deadline: the E2E profile 2 check statuses
 *  (names of AUTOSAR's E2E_P02CheckStatusType; SYNC is never produced here). */
typedef enum gk_frame_e2e {
    GK_E2E_OK = 0,           /**< counter advanced by exactly one, in time */
    GK_E2E_NONEWDATA = 1,    /**< a deadline passed without a new frame (gk_frame_rx_tick) */
    GK_E2E_WRONGCRC = 2,     /**< CRC mismatch: unpack returns GK_E_CRC, rx unchanged */
    GK_E2E_SYNC = 3,         /**< not produced by this receiver */
    GK_E2E_INITIAL = 4,      /**< first frame of this type since init/reset */
    GK_E2E_REPEATED = 5,     /**< same counter as the previous frame, in time */
    GK_E2E_OKSOMELOST = 6,   /**< frames lost (counter jump, or a missed deadline) */
    GK_E2E_WRONGSEQUENCE = 7 /**< counter jumped back or too far: an older frame */
} gk_frame_e2e;

/** Receiver configuration (see gk_frame_rx_config_default()). */
typedef struct gk_frame_rx_config {
    gk_frame_profile profile; /**< frame layout expected; GK_FRAME_PROFILE_NATIVE */
    uint8_t max_delta;        /**< 2..15: largest counter jump read as lost frames, not reordered */
    uint8_t late_pct;         /**< 1..100: deadline = period * (100 + late_pct) / 100 */
    /** Expected period of each frame type, us; 0 = no deadline monitoring for the type,
     *  else 1..GK_FRAME_PERIOD_MAX_US. */
    uint32_t period_us[GK_FRAME_TYPE_COUNT];
    /** E2E profile 2 DataIDList per frame type (must equal the transmitter's). */
    uint8_t data_id_list[GK_FRAME_TYPE_COUNT][GK_FRAME_DATA_IDS];
} gk_frame_rx_config;

/** Receiver state. Caller-owned. */
typedef struct gk_frame_rx {
    uint32_t magic;                          /**< private: set by gk_frame_rx_init() */
    uint8_t profile;                         /**< gk_frame_profile of the config */
    uint8_t max_delta;                       /**< from the config, 2..15 */
    uint8_t late_pct;                        /**< from the config, 1..100 */
    uint8_t clock_set;                       /**< nonzero once gk_frame_rx_tick() gave a time */
    uint32_t now_us;                         /**< time of the last gk_frame_rx_tick() */
    uint32_t period_us[GK_FRAME_TYPE_COUNT]; /**< from the config */
    uint32_t last_us[GK_FRAME_TYPE_COUNT];   /**< arrival of the last new frame per type */
    uint16_t missed[GK_FRAME_TYPE_COUNT];    /**< deadlines missed since it (saturating) */
    uint8_t seen[GK_FRAME_TYPE_COUNT];       /**< nonzero once a frame of that type was accepted */
    uint8_t last[GK_FRAME_TYPE_COUNT];       /**< last reference counter */
    uint8_t status[GK_FRAME_TYPE_COUNT];     /**< last ::gk_frame_e2e per type */
    gk_frame_e2e e2e;                        /**< outcome of the last frame check */
    uint32_t lost; /**< frames lost in the last check (OKSOMELOST), else 0 */
    uint8_t data_id_list[GK_FRAME_TYPE_COUNT][GK_FRAME_DATA_IDS]; /**< from the config */
} gk_frame_rx;

/**
 * CRC-8H2F of n bytes (poly 0x2F, init 0xFF, xorout 0xFF, not reflected; the CRC of AUTOSAR
 * E2E profile 2). Returns 0 for data == NULL. gk_crc8_h2f("123456789") == 0xDF.
 */
uint8_t gk_crc8_h2f(const uint8_t *data, uint32_t n);

/** The frame CRC: CRC-8H2F over data[1..7] then data_id (the DataIDList entry of the
 *  frame's counter). data must hold 8 bytes; 0 for NULL. */
uint8_t gk_frame_crc(const uint8_t *data, uint8_t data_id);

/** Default data ID list entry of a frame type and counter c: (0x20 * (type + 1)) XOR F(c)
 *  (F: XOR of 0x06, 0x03, 0x0A, 0x11 for the counter bits 0..3 that are set);
 *  0 for a type that is not a ::gk_frame_type or a counter > 15. */
uint8_t gk_frame_default_data_id(gk_frame_type type, uint8_t counter);

/** CAN ID of a frame type; 0 for a value that is not a ::gk_frame_type. */
uint32_t gk_frame_id(gk_frame_type type);

/** Frame type of an 11-bit CAN ID. Returns GK_OK, GK_E_NULL, GK_E_ID (not a gyrokit ID). */
gk_status gk_frame_type_of(uint32_t id, gk_frame_type *type);

/**
 * Physical range and resolution (physical units per LSB) of a data signal, in the units
 * of the table above. Returns GK_OK, GK_E_NULL, GK_E_RANGE (type is GK_FRAME_STATUS or
 * not a type, or sig not a ::gk_frame_signal).
 */
gk_status gk_frame_signal_range(gk_frame_type type, gk_frame_signal sig, gk_real *min, gk_real *max,
                                gk_real *scale);

/** Defaults: native profile, counters start at 0, the default data ID lists
 *  (gk_frame_default_data_id()). Returns GK_OK, GK_E_NULL. */
gk_status gk_frame_tx_config_default(gk_frame_tx_config *cfg);

/**
 * Initialise a transmitter from cfg (all-or-nothing: on error *tx is not written).
 * Returns GK_OK, GK_E_NULL, GK_E_ALIAS (cfg overlaps *tx), GK_E_CONFIG (profile not a
 * ::gk_frame_profile, or counter_start > 15).
 */
gk_status gk_frame_tx_init(gk_frame_tx *tx, const gk_frame_tx_config *cfg);

/** Every counter back to the configured start. Returns GK_OK, GK_E_NULL, GK_E_NOT_INIT. */
gk_status gk_frame_tx_reset(gk_frame_tx *tx);

/** Defaults: native profile, max_delta 7 (splits the 4-bit circle evenly), late_pct 50, no
 *  deadline monitoring (every period_us 0), the default data ID lists. GK_OK, GK_E_NULL. */
gk_status gk_frame_rx_config_default(gk_frame_rx_config *cfg);

/**
 * Initialise a receiver from cfg (all-or-nothing: on error *rx is not written); the next
 * frame of every type is GK_E2E_INITIAL. Returns GK_OK, GK_E_NULL, GK_E_ALIAS (cfg overlaps
 * *rx), GK_E_CONFIG (profile not a ::gk_frame_profile, max_delta outside 2..15, late_pct
 * outside 1..100, or a period_us above GK_FRAME_PERIOD_MAX_US).
 */
gk_status gk_frame_rx_init(gk_frame_rx *rx, const gk_frame_rx_config *cfg);

/** Forget the counter and time history of every type (state as right after init).
 *  Returns GK_OK, GK_E_NULL, GK_E_NOT_INIT. */
gk_status gk_frame_rx_reset(gk_frame_rx *rx);

/**
 * Counter and arrival-time check alone (what unpack runs after the CRC check), at the time
 * of the last gk_frame_rx_tick(). Updates rx and sets rx->e2e, rx->status[type], rx->lost.
 * Returns GK_OK for GK_E2E_INITIAL/GK_E2E_OK, GK_E_COUNTER for the other verdicts,
 * GK_E_NULL, GK_E_NOT_INIT, GK_E_RANGE (type not a ::gk_frame_type, or counter > 15; rx
 * unchanged).
 */
gk_status gk_frame_rx_check(gk_frame_rx *rx, gk_frame_type type, uint8_t counter);

/**
 * Deadline monitoring: set the receiver's clock to now_us (a monotonic microsecond
 * timestamp, wrapping at 2^32) and report, in *late (bit t for frame type t), every
 * monitored type (period_us > 0, seen at least once) whose deadline passed without a new
 * frame since the previous report: its rx->status becomes GK_E2E_NONEWDATA and
 * rx->missed counts the deadlines missed since its last new frame. Call it with each
 * frame's arrival time before unpacking it, and periodically in between. Returns GK_OK
 * (nothing late), GK_E_COUNTER (a bit of *late set), GK_E_NULL, GK_E_NOT_INIT.
 */
gk_status gk_frame_rx_tick(gk_frame_rx *rx, uint32_t now_us, uint32_t *late);

/**
 * Pack a data frame (counter, flags, signals, then the E2E CRC). flags: the caller's GK_FRAME_FLAG_WARN / GK_FRAME_FLAG_ERR (the
 * SAT bits are set by the codec). a, b in physical units. Checks, in this order:
 * GK_E_NULL (tx or out), GK_E_NOT_INIT, GK_E_ALIAS (out overlaps *tx), GK_E_RANGE (type
 * is GK_FRAME_STATUS or not a type, or a flag bit other than WARN/ERR), GK_E_INVALID (a
 * or b NaN/Inf). Otherwise returns GK_OK, or GK_W_SATURATED (clamped, SAT flag set).
 * On error nothing is written and the counter does not advance.
 */
gk_status gk_frame_pack(gk_frame_tx *tx, gk_frame_type type, gk_real a, gk_real b, uint8_t flags,
                        gk_can_frame *out);

/**
 * Pack a GK_FRAME_FM_RATE frame (rate in deg/s, signed split in Hz, as gk_frame_pack()) with
 * the FM lock field @p lock (bits 61..63). Returns the statuses of gk_frame_pack(), and
 * GK_E_RANGE for a lock value not one of ::gk_frame_fm_lock; on error nothing is written
 * and the counter does not advance.
 */
gk_status gk_frame_pack_fm_rate(gk_frame_tx *tx, gk_real rate_dps, gk_real split_hz, uint8_t flags,
                                gk_frame_fm_lock lock, gk_can_frame *out);

/**
 * Pack a GK_FRAME_FM_FREQ frame from integers (no gk_real on the way, so the float build
 * keeps every mHz): f1_mhz the ccw mode frequency in mHz (0..134217727 fit; larger values
 * are clamped, SAT_A), split the signed split f1 - f2 in units of 1e-5 Hz (-1048576..1048575
 * fit; beyond clamped, SAT_B). flags as for gk_frame_pack(). Returns GK_OK,
 * GK_W_SATURATED, GK_E_NULL, GK_E_NOT_INIT, GK_E_ALIAS, GK_E_RANGE (a flag bit other than
 * WARN/ERR); on error nothing is written and the counter does not advance.
 */
gk_status gk_frame_pack_fm_freq(gk_frame_tx *tx, uint32_t f1_mhz, int32_t split_1e5hz,
                                uint8_t flags, gk_can_frame *out);

/**
 * Pack the status frame (the counter field of st is ignored). Returns GK_OK, GK_E_NULL,
 * GK_E_NOT_INIT, GK_E_ALIAS (out overlaps *tx), GK_E_RANGE (source > 15 or a
 * GK_FRAME_COND_RESERVED bit set). On error nothing is written, the counter does not advance.
 */
gk_status gk_frame_pack_status(gk_frame_tx *tx, const gk_frame_status *st, gk_can_frame *out);

/**
 * Unpack and check a frame of the data types. Checks, in this order:
 *  1. in or out NULL -> GK_E_NULL; rx not NULL and not initialised (or corrupt) ->
 *     GK_E_NOT_INIT; out overlapping *rx or *in -> GK_E_ALIAS;
 *  2. ID: extended, not a gyrokit ID, or the status ID -> GK_E_ID;
 *  3. dlc != 8 -> GK_E_DLC;
 *  4. CRC -> GK_E_CRC;
 *  5. counter (when rx is not NULL) -> GK_E_COUNTER.
 * On GK_E_COUNTER the frame is intact and *out IS written (rx->e2e tells
 * OKSOMELOST / REPEATED / WRONGSEQUENCE, rx->lost how many were lost); on the other errors
 * (GK_E_CRC is the E2E status WRONGCRC) *out is not written and rx is not changed. rx may be NULL to skip the counter and time checks (the CRC
 * is then checked with the default data ID lists).
 */
gk_status gk_frame_unpack(gk_frame_rx *rx, const gk_can_frame *in, gk_frame_data *out);

/**
 * Unpack and check the status frame; the same order and semantics as gk_frame_unpack,
 * with step 2 rejecting every ID but GK_FRAME_ID_STATUS (GK_E_ID).
 */
gk_status gk_frame_unpack_status(gk_frame_rx *rx, const gk_can_frame *in, gk_frame_status *out);

/**
 * Map a library status to status-frame condition bits (::gk_frame_cond):
 * GK_W_SATURATED/GK_E_OVERFLOW -> SATURATED, GK_W_DEAD_ZONE -> DEAD_ZONE,
 * GK_E_CRITICAL/GK_E_NO_SOLUTION -> CRITICAL, GK_W_NOT_SETTLED -> NOT_SETTLED,
 * GK_E_NOT_INIT -> NOT_INIT, GK_E_NULL/GK_E_ALIAS/GK_E_INVALID/GK_E_RANGE/GK_E_CONFIG
 * -> INPUT, every other value (GK_OK, GK_E_NUMERIC, the frame errors, unknown values) 0.
 * Never sets a GK_FRAME_COND_RESERVED bit.
 */
uint8_t gk_frame_cond_of(gk_status st);

#ifdef __cplusplus
}
#endif

#endif /* GYROKIT_FRAME_H */
