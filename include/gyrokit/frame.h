/**
 * @file frame.h
 * @brief Classic-CAN sensor frames with end-to-end protection (alive counter + CRC-8).
 *
 * The frames are what a gyro's firmware puts on its bus. Every frame is a
 * classic CAN data frame with an 11-bit identifier and DLC 8, laid out
 * little-endian (Intel, DBC "@1") as
 *
 *   bits  0..7   CRC-8 (see below)
 *   bits  8..11  alive counter, 0..15, +1 (mod 16) per transmitted frame of that ID
 *   bits 12..15  four flag bits (meaning per frame, see the tables)
 *   bits 16..39  signal A (24 bit)
 *   bits 40..63  signal B (24 bit)
 *
 * except the status frame, which carries integer fields (::gk_frame_status).
 *
 * | type               | ID    | signal A                         | signal B                          |
 * |--------------------|-------|----------------------------------|-----------------------------------|
 * | GK_FRAME_TFG_RATE  | 0x110 | rate, int24, 1e-4 deg/s          | quadrature, int24, 1e-4 deg/s      |
 * | GK_FRAME_FM_FREQ   | 0x120 | f1 (ccw mode), uint24, 1e-3 Hz   | f2 (cw mode), uint24, 1e-3 Hz      |
 * | GK_FRAME_FM_RATE   | 0x121 | rate, int24, 1e-3 deg/s          | signed split f1-f2, int24, 1e-5 Hz |
 * | GK_FRAME_CVG_WAVE  | 0x130 | pattern angle, int24, 1e-4 deg   | rate, int24, 1e-4 deg/s            |
 * | GK_FRAME_CVG_AMP   | 0x131 | amplitude, int24, 1e-6 (model u.)| quadrature, int24, 1e-6 (model u.) |
 * | GK_FRAME_STATUS    | 0x1F0 | see ::gk_frame_status                                                |
 *
 * int24 signals span raw -8388608..8388607 (e.g. -838.8608..838.8607 deg/s at
 * 1e-4 deg/s); uint24 span 0..16777215 (0..16777.215 Hz at 1e-3 Hz).
 * Physical value = raw * scale (offset 0 everywhere); raw = round-half-even(value / scale),
 * which is exactly what cantools does with the DBC (tools/gyrosim/can/gyrokit.dbc).
 * A finite value outside the range is clamped to the nearest end, the frame's
 * saturation flag for that signal is set and pack returns ::GK_W_SATURATED.
 *
 * Flag bits of the data frames (bit 12..15, ::gk_frame_flag): GK_FRAME_FLAG_SAT_A (bit 12,
 * signal A clamped by the codec), GK_FRAME_FLAG_SAT_B (bit 13), GK_FRAME_FLAG_WARN (bit 14,
 * the producing library call returned a warning, e.g. dead zone), GK_FRAME_FLAG_ERR
 * (bit 15, the producing call failed; the values are then not meaningful).
 *
 * CRC: CRC-8/SAE-J1850 (polynomial 0x1D, init 0xFF, no reflection, xorout 0xFF;
 * check("123456789") = 0x4B) computed, in the style of AUTOSAR E2E profile 1 with
 * both data-ID bytes, over the sequence  dataid_lo, dataid_hi, byte1, ..., byte7,
 * where dataid is the frame's 11-bit CAN ID (e.g. 0x10, 0x01 for 0x110). The CRC
 * lands in byte 0. Including the ID makes a frame copied onto another ID fail.
 *
 * Call order: gk_frame_tx_config_default(), adjust, gk_frame_tx_init(); then
 * gk_frame_pack() / gk_frame_pack_status() per frame; gk_frame_tx_reset() restarts the
 * counters. Receiver alike: gk_frame_rx_config_default(), gk_frame_rx_init(), then
 * gk_frame_unpack() / gk_frame_unpack_status() per received frame, gk_frame_rx_reset().
 *
 * Counter: a receiver (::gk_frame_rx) accepts the first frame of an ID, then
 * delta = (counter - last) mod 16:  1 -> in sequence; 0 -> repeated;
 * 2..max_delta -> delta-1 frames lost (resynchronises); anything larger -> out of
 * order (an older frame, e.g. reordered; does not move the reference).
 *
 * No heap, no global state; all state lives in caller-owned ::gk_frame_tx / ::gk_frame_rx.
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

/** Frame layout profile (the bits on the wire). Only the native layout described above exists. */
typedef enum gk_frame_profile {
    GK_FRAME_PROFILE_NATIVE = 0 /**< 11-bit IDs, CRC-8/SAE-J1850 over the ID and bytes 1..7 */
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

/** A classic CAN frame as the codec sees it. */
typedef struct gk_can_frame {
    uint32_t id;      /**< 11-bit identifier */
    uint8_t extended; /**< 1 for a 29-bit identifier (always rejected by unpack) */
    uint8_t dlc;      /**< data length code, 0..8 */
    uint8_t data[8];  /**< payload; bytes beyond dlc are ignored */
} gk_can_frame;

/** Decoded data frame (every type except GK_FRAME_STATUS). */
typedef struct gk_frame_data {
    gk_frame_type type;
    uint8_t counter; /**< alive counter, 0..15 */
    uint8_t flags;   /**< ::gk_frame_flag bits */
    gk_real a;       /**< signal A in physical units (see table) */
    gk_real b;       /**< signal B in physical units */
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
    uint8_t counter_start;    /**< first alive counter of every type after init/reset, 0..15 */
} gk_frame_tx_config;

/** Transmitter state: one alive counter per frame type. Caller-owned, 12 bytes. */
typedef struct gk_frame_tx {
    uint32_t magic;
    uint8_t profile;                        /**< gk_frame_profile of the config */
    uint8_t counter_start;                  /**< from the config */
    uint8_t counter[GK_FRAME_TYPE_COUNT];   /**< next counter per type */
} gk_frame_tx;

/** Result of a counter check. */
typedef enum gk_frame_seq {
    GK_SEQ_FIRST = 0,     /**< first frame of this ID since init/reset */
    GK_SEQ_OK = 1,        /**< counter advanced by exactly one */
    GK_SEQ_LOST = 2,      /**< counter advanced by 2..max_delta: frames lost */
    GK_SEQ_REPEATED = 3,  /**< same counter as the previous frame */
    GK_SEQ_REORDERED = 4  /**< counter went back: an older frame */
} gk_frame_seq;

/** Receiver configuration (see gk_frame_rx_config_default()). */
typedef struct gk_frame_rx_config {
    gk_frame_profile profile; /**< frame layout expected; GK_FRAME_PROFILE_NATIVE */
    uint8_t max_delta;        /**< 2..15: largest counter jump read as lost frames, not reordered */
} gk_frame_rx_config;

/** Receiver state: last accepted counter per frame type. Caller-owned. */
typedef struct gk_frame_rx {
    uint32_t magic;
    uint8_t profile;                     /**< gk_frame_profile of the config */
    uint8_t max_delta;                   /**< from the config, 2..15 */
    uint8_t seen[GK_FRAME_TYPE_COUNT];   /**< nonzero once a frame of that type was accepted */
    uint8_t last[GK_FRAME_TYPE_COUNT];   /**< last reference counter */
    uint8_t lost;                        /**< frames lost in the last check (GK_SEQ_LOST), else 0 */
    gk_frame_seq seq;                    /**< outcome of the last counter check */
} gk_frame_rx;

/**
 * CRC-8/SAE-J1850 of n bytes (poly 0x1D, init 0xFF, xorout 0xFF, not reflected).
 * Returns 0 for data == NULL. crc8("123456789") == 0x4B.
 */
uint8_t gk_crc8_j1850(const uint8_t *data, uint32_t n);

/** The frame CRC: CRC-8/SAE-J1850 over id_lo, id_hi, data[1..7]. data must hold 8 bytes; 0 for NULL. */
uint8_t gk_frame_crc(uint32_t id, const uint8_t *data);

/** CAN ID of a frame type; 0 for a value that is not a ::gk_frame_type. */
uint32_t gk_frame_id(gk_frame_type type);

/** Frame type of an 11-bit CAN ID. Returns GK_OK, GK_E_NULL, GK_E_ID (not a gyrokit ID). */
gk_status gk_frame_type_of(uint32_t id, gk_frame_type *type);

/**
 * Physical range and resolution (physical units per LSB) of a data signal, in the units
 * of the table above. Returns GK_OK, GK_E_NULL, GK_E_RANGE (type is GK_FRAME_STATUS or
 * not a type, or sig not a ::gk_frame_signal).
 */
gk_status gk_frame_signal_range(gk_frame_type type, gk_frame_signal sig, gk_real *min,
                                gk_real *max, gk_real *scale);

/** Defaults: native profile, counters start at 0. Returns GK_OK, GK_E_NULL. */
gk_status gk_frame_tx_config_default(gk_frame_tx_config *cfg);

/**
 * Initialise a transmitter from cfg (all-or-nothing: on error *tx is not written).
 * Returns GK_OK, GK_E_NULL, GK_E_ALIAS (cfg overlaps *tx), GK_E_CONFIG (profile not a
 * ::gk_frame_profile, or counter_start > 15).
 */
gk_status gk_frame_tx_init(gk_frame_tx *tx, const gk_frame_tx_config *cfg);

/** Every counter back to the configured start. Returns GK_OK, GK_E_NULL, GK_E_NOT_INIT. */
gk_status gk_frame_tx_reset(gk_frame_tx *tx);

/** Defaults: native profile, max_delta 7 (splits the 4-bit circle evenly). GK_OK, GK_E_NULL. */
gk_status gk_frame_rx_config_default(gk_frame_rx_config *cfg);

/**
 * Initialise a receiver from cfg (all-or-nothing: on error *rx is not written); the next
 * frame of every type is GK_SEQ_FIRST. Returns GK_OK, GK_E_NULL, GK_E_ALIAS (cfg overlaps
 * *rx), GK_E_CONFIG (profile not a ::gk_frame_profile, or max_delta outside 2..15).
 */
gk_status gk_frame_rx_init(gk_frame_rx *rx, const gk_frame_rx_config *cfg);

/** Forget the counter history of every type (state as right after init).
 *  Returns GK_OK, GK_E_NULL, GK_E_NOT_INIT. */
gk_status gk_frame_rx_reset(gk_frame_rx *rx);

/**
 * Counter check alone (what unpack runs after the CRC check). Updates rx and sets
 * rx->seq / rx->lost. Returns GK_OK for GK_SEQ_FIRST/GK_SEQ_OK, GK_E_COUNTER for the
 * other verdicts, GK_E_NULL, GK_E_NOT_INIT, GK_E_RANGE (type not a ::gk_frame_type, or
 * counter > 15; rx unchanged).
 */
gk_status gk_frame_rx_check(gk_frame_rx *rx, gk_frame_type type, uint8_t counter);

/**
 * Pack a data frame. flags: the caller's GK_FRAME_FLAG_WARN / GK_FRAME_FLAG_ERR (the
 * SAT bits are set by the codec). a, b in physical units. Checks, in this order:
 * GK_E_NULL (tx or out), GK_E_NOT_INIT, GK_E_ALIAS (out overlaps *tx), GK_E_RANGE (type
 * is GK_FRAME_STATUS or not a type, or a flag bit other than WARN/ERR), GK_E_INVALID (a
 * or b NaN/Inf). Otherwise returns GK_OK, or GK_W_SATURATED (clamped, SAT flag set).
 * On error nothing is written and the counter does not advance.
 */
gk_status gk_frame_pack(gk_frame_tx *tx, gk_frame_type type, gk_real a, gk_real b,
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
 * On GK_E_COUNTER the frame is intact and *out IS written (rx->seq tells
 * lost/repeated/reordered); on the other errors *out is not written and rx is not changed.
 * rx may be NULL to skip the counter check.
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
