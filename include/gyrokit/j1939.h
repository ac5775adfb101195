/**
 * @file j1939.h
 * @brief SAE J1939 profile: PGN 61482 Angular Rate Information (ARI) frames.
 *
 * Beside the native frames (frame.h) a gyro can publish the parameter group that J1939
 * angular-rate sensors (IMUs, attitude sensors) use. Every frame is a classic CAN data
 * frame, 29-bit identifier, DLC 8:
 *
 *   identifier  bits 26..28 priority (0..7, default 3), bit 25 extended data page 0,
 *               bit 24 data page 0, bits 16..23 PDU format 0xF0, bits 8..15 PDU specific
 *               0x2A (PGN 61482 = 0xF02A, a PDU2 broadcast), bits 0..7 source address
 *               (0..253; default 0x80). Priority 3, SA 0x80 -> 0x0CF02A80.
 *   bytes 1-2   pitch rate  \
 *   bytes 3-4   roll rate    } uint16 little-endian, 1/128 deg/s per bit, offset -250 deg/s:
 *   bytes 5-6   yaw rate    /  -250 .. +251.9921875 deg/s in raw 0..0xFAFF; 0xFFFF = not
 *                              available (every field no input feeds), 0xFE00..0xFEFF = error
 *   byte 7      figures of merit, 2 bits each (::gk_j1939_fom): pitch bits 0-1, roll bits
 *               2-3, yaw bits 4-5; bits 6-7 unused, sent as 1
 *   byte 8      measurement latency, 0.5 ms per bit (0..250 = 0..125 ms; 0xFF not available)
 *
 * Bytes are numbered from 1 as in J1939 (byte 1 = data[0]). The default priority 3 is the
 * one the J1939 tables give the slope and angular-rate groups (control-grade data sent every
 * 10 ms); the source address defaults to 0x80, the first of the self-configurable range,
 * meant to be replaced by the application's own address. Address claiming (PGN 60928) is
 * not implemented: the application owns its address. There is no counter or CRC in this
 * group (J1939 relies on the CAN CRC).
 *
 * Which gyro input feeds which field is configuration (gk_j1939_tx_config.field): by
 * default input 0 is the yaw rate and the other inputs feed nothing. A finite rate outside
 * the range is clamped to the nearest end, its figure of merit raised to at least
 * GK_J1939_FOM_DEGRADED and pack returns ::GK_W_SATURATED. Rounding: raw =
 * round-half-even((rate + 250) * 128), as cantools encodes the DBC
 * (tools/gyrosim/can/gyrokit_j1939.dbc).
 */
#ifndef GYROKIT_J1939_H
#define GYROKIT_J1939_H

#include <stdint.h>
#include "gyrokit/gk_common.h"
#include "gyrokit/frame.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Parameter group number of Angular Rate Information. */
#define GK_J1939_PGN_ARI 61482u

/** Gyro inputs of one ARI frame (at most one per field). */
#define GK_J1939_INPUTS 3u

/** Largest raw rate value that carries a rate (0xFAFF = +251.9921875 deg/s). */
#define GK_J1939_RAW_MAX 0xFAFFu

/** Raw value of a field that is not available. */
#define GK_J1939_RAW_NA 0xFFFFu

/** Latency byte value "not available". */
#define GK_J1939_LATENCY_NA 0xFFu

/** Fields of the ARI frame (a gyro input is mapped to one, or to none). */
typedef enum gk_j1939_field {
    GK_J1939_FIELD_PITCH = 0, /**< bytes 1-2, figure of merit byte 7 bits 0-1 */
    GK_J1939_FIELD_ROLL = 1,  /**< bytes 3-4, figure of merit bits 2-3 */
    GK_J1939_FIELD_YAW = 2,   /**< bytes 5-6, figure of merit bits 4-5 */
    GK_J1939_FIELD_NONE = 3   /**< the input feeds no field */
} gk_j1939_field;

/** Figure of merit of a rate field (2 bits). */
typedef enum gk_j1939_fom {
    GK_J1939_FOM_OK = 0,       /**< fully functional */
    GK_J1939_FOM_DEGRADED = 1, /**< degraded (e.g. a warning status, or clamped by the codec) */
    GK_J1939_FOM_ERROR = 2,    /**< error */
    GK_J1939_FOM_NA = 3        /**< not available */
} gk_j1939_fom;

/** Transmitter configuration (see gk_j1939_tx_config_default()). */
typedef struct gk_j1939_tx_config {
    uint8_t priority;               /**< 0..7 (0 highest); default 3 */
    uint8_t source_address;         /**< 0..253; default 0x80 */
    uint8_t latency;                /**< byte 8: 0..250 (0.5 ms/bit) or 0xFF; default 0xFF */
    uint8_t field[GK_J1939_INPUTS]; /**< ::gk_j1939_field per input; default {YAW, NONE, NONE} */
} gk_j1939_tx_config;

/** Transmitter state (configuration only; ARI has no counter). Caller-owned, 12 B. */
typedef struct gk_j1939_tx {
    /** @cond GK_PRIVATE */
    uint32_t magic;
    uint8_t priority;
    uint8_t source_address;
    uint8_t latency;
    uint8_t field[GK_J1939_INPUTS];
    /** @endcond */
} gk_j1939_tx;

/** One frame's inputs: a rate per gyro input and its figure of merit. */
typedef struct gk_j1939_input {
    gk_real rate_dps[GK_J1939_INPUTS]; /**< deg/s; inputs mapped to no field are ignored */
    uint8_t fom[GK_J1939_INPUTS];      /**< ::gk_j1939_fom per input */
} gk_j1939_input;

/** Decoded ARI frame. */
typedef struct gk_j1939_ari {
    uint8_t priority;       /**< identifier bits 26..28 */
    uint8_t source_address; /**< identifier bits 0..7 */
    uint8_t valid[3];    /**< per field (::gk_j1939_field order): 1 when raw <= GK_J1939_RAW_MAX */
    uint8_t fom[3];      /**< per field, byte 7 */
    uint8_t latency;     /**< byte 8 raw (0.5 ms/bit; 0xFF not available) */
    uint16_t raw[3];     /**< per field, as on the wire */
    gk_real rate_dps[3]; /**< per field: raw / 128 - 250 when valid, else 0 */
} gk_j1939_ari;

/** Defaults: priority 3, source address 0x80, latency 0xFF, input 0 -> yaw, others none.
 *  Returns GK_OK, GK_E_NULL. */
gk_status gk_j1939_tx_config_default(gk_j1939_tx_config *cfg);

/**
 * Initialise a transmitter (all-or-nothing: on error *tx is not written). Returns GK_OK,
 * GK_E_NULL, GK_E_ALIAS (cfg overlaps *tx), GK_E_CONFIG (priority > 7, source address
 * > 253, latency in 251..254, a field not a ::gk_j1939_field, or two inputs on one field).
 */
gk_status gk_j1939_tx_init(gk_j1939_tx *tx, const gk_j1939_tx_config *cfg);

/** Nothing to restart (no counter); checks the instance. GK_OK, GK_E_NULL, GK_E_NOT_INIT. */
gk_status gk_j1939_tx_reset(gk_j1939_tx *tx);

/** The 29-bit identifier of the transmitter's ARI frames. GK_OK, GK_E_NULL, GK_E_NOT_INIT. */
gk_status gk_j1939_tx_id(const gk_j1939_tx *tx, uint32_t *id);

/**
 * Pack an ARI frame. Checks, in this order: GK_E_NULL (tx, in or out), GK_E_NOT_INIT,
 * GK_E_ALIAS (out overlaps *tx or *in), GK_E_RANGE (a fom of a mapped input > 3),
 * GK_E_INVALID (a mapped rate NaN/Inf). Otherwise GK_OK, or GK_W_SATURATED (a rate clamped;
 * its figure of merit raised to at least DEGRADED). On error *out is not written.
 */
gk_status gk_j1939_pack_ari(const gk_j1939_tx *tx, const gk_j1939_input *in, gk_can_frame *out);

/**
 * Decode an ARI frame. Checks, in this order: GK_E_NULL, GK_E_ALIAS (out overlaps *in),
 * GK_E_ID (not extended, or the identifier's PGN is not 61482: data page, extended data
 * page, PDU format and PDU specific all compared), GK_E_DLC (dlc != 8). Returns GK_OK
 * otherwise (any source address and priority are accepted and reported). On error *out is
 * not written.
 */
gk_status gk_j1939_unpack_ari(const gk_can_frame *in, gk_j1939_ari *out);

#ifdef __cplusplus
}
#endif

#endif /* GYROKIT_J1939_H */
