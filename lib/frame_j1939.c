/*
 * frame_j1939.c - SAE J1939 PGN 61482 Angular Rate Information frames. Layout in
 * include/gyrokit/j1939.h and tools/docs/can.md; the DBC tools/gyrosim/can/gyrokit_j1939.dbc
 * describes the same bits.
 */
#include <stddef.h>
#include <stdint.h>
#include "gyrokit/j1939.h"
#include "gk_internal.h"

#define GK_MAGIC_J1939_TX 0x474A3958u /* "GJ9X" */

#define J1939_PF_ARI 0xF0u
#define J1939_PS_ARI 0x2Au
#define J1939_SA_MAX 253u
#define J1939_LAT_MAX 250u

static int overlaps(const void *a, size_t n_a, const void *b, size_t n_b)
{
    uintptr_t pa = (uintptr_t)a;
    uintptr_t pb = (uintptr_t)b;
    return (pa < pb + n_b) && (pb < pa + n_a);
}

/* Configuration checks shared by init (on the config) and processing (on the instance). */
static int fields_ok(uint8_t prio, uint8_t sa, uint8_t lat, const uint8_t field[GK_J1939_INPUTS])
{
    unsigned i;
    unsigned used = 0u;
    if (prio > 7u || sa > J1939_SA_MAX || (lat > J1939_LAT_MAX && lat != GK_J1939_LATENCY_NA)) {
        return 0;
    }
    for (i = 0; i < GK_J1939_INPUTS; ++i) {
        unsigned f = field[i];
        if (f > (unsigned)GK_J1939_FIELD_NONE) {
            return 0;
        }
        if (f != (unsigned)GK_J1939_FIELD_NONE) {
            if ((used & (1u << f)) != 0u) {
                return 0;
            }
            used |= 1u << f;
        }
    }
    return 1;
}

static int tx_ok(const gk_j1939_tx *tx)
{
    return tx->magic == GK_MAGIC_J1939_TX &&
           fields_ok(tx->priority, tx->source_address, tx->latency, tx->field);
}

gk_status gk_j1939_tx_config_default(gk_j1939_tx_config *cfg)
{
    if (cfg == NULL) {
        return GK_E_NULL;
    }
    cfg->priority = 3u;
    cfg->source_address = 0x80u;
    cfg->latency = (uint8_t)GK_J1939_LATENCY_NA;
    cfg->field[0] = (uint8_t)GK_J1939_FIELD_YAW;
    cfg->field[1] = (uint8_t)GK_J1939_FIELD_NONE;
    cfg->field[2] = (uint8_t)GK_J1939_FIELD_NONE;
    return GK_OK;
}

gk_status gk_j1939_tx_init(gk_j1939_tx *tx, const gk_j1939_tx_config *cfg)
{
    unsigned i;
    if (tx == NULL || cfg == NULL) {
        return GK_E_NULL;
    }
    if (overlaps(cfg, sizeof *cfg, tx, sizeof *tx)) {
        return GK_E_ALIAS;
    }
    if (!fields_ok(cfg->priority, cfg->source_address, cfg->latency, cfg->field)) {
        return GK_E_CONFIG;
    }
    tx->magic = GK_MAGIC_J1939_TX;
    tx->priority = cfg->priority;
    tx->source_address = cfg->source_address;
    tx->latency = cfg->latency;
    for (i = 0; i < GK_J1939_INPUTS; ++i) {
        tx->field[i] = cfg->field[i];
    }
    return GK_OK;
}

gk_status gk_j1939_tx_reset(gk_j1939_tx *tx)
{
    if (tx == NULL) {
        return GK_E_NULL;
    }
    return tx_ok(tx) ? GK_OK : GK_E_NOT_INIT;
}

static uint32_t ari_id(const gk_j1939_tx *tx)
{
    return ((uint32_t)(tx->priority & 7u) << 26) | (J1939_PF_ARI << 16) | (J1939_PS_ARI << 8) |
           (uint32_t)tx->source_address;
}

gk_status gk_j1939_tx_id(const gk_j1939_tx *tx, uint32_t *id)
{
    if (tx == NULL || id == NULL) {
        return GK_E_NULL;
    }
    if (!tx_ok(tx)) {
        return GK_E_NOT_INIT;
    }
    *id = ari_id(tx);
    return GK_OK;
}

/* deg/s -> raw 0..GK_J1939_RAW_MAX, half-even rounding; *sat set when clamped. */
static uint16_t encode_rate(gk_real v, int *sat)
{
    gk_real q = (v + GK_R(250.0)) * GK_R(128.0);
    *sat = 0;
    if (q < GK_R(-0.5)) {
        *sat = 1;
        return 0u;
    }
    if (q > (gk_real)GK_J1939_RAW_MAX + GK_R(0.5)) {
        *sat = 1;
        return (uint16_t)GK_J1939_RAW_MAX;
    }
    q = GK_RINT(q);
    if (q < GK_R(0.0)) {
        return 0u;
    }
    if (q > (gk_real)GK_J1939_RAW_MAX) {
        *sat = 1;
        return (uint16_t)GK_J1939_RAW_MAX;
    }
    return (uint16_t)q;
}

gk_status gk_j1939_pack_ari(const gk_j1939_tx *tx, const gk_j1939_input *in, gk_can_frame *out)
{
    uint16_t raw[3] = {GK_J1939_RAW_NA, GK_J1939_RAW_NA, GK_J1939_RAW_NA};
    uint8_t fom[3] = {GK_J1939_FOM_NA, GK_J1939_FOM_NA, GK_J1939_FOM_NA};
    unsigned i;
    int any_sat = 0;
    if (tx == NULL || in == NULL || out == NULL) {
        return GK_E_NULL;
    }
    if (!tx_ok(tx)) {
        return GK_E_NOT_INIT;
    }
    if (overlaps(out, sizeof *out, tx, sizeof *tx) || overlaps(out, sizeof *out, in, sizeof *in)) {
        return GK_E_ALIAS;
    }
    for (i = 0; i < GK_J1939_INPUTS; ++i) {
        if (tx->field[i] != (uint8_t)GK_J1939_FIELD_NONE && in->fom[i] > 3u) {
            return GK_E_RANGE;
        }
    }
    for (i = 0; i < GK_J1939_INPUTS; ++i) {
        if (tx->field[i] != (uint8_t)GK_J1939_FIELD_NONE && !gk_finite(in->rate_dps[i])) {
            return GK_E_INVALID;
        }
    }
    for (i = 0; i < GK_J1939_INPUTS; ++i) {
        unsigned f = tx->field[i];
        int sat;
        uint8_t m;
        if (f >= (unsigned)GK_J1939_FIELD_NONE) {
            continue;
        }
        raw[f] = encode_rate(in->rate_dps[i], &sat);
        m = in->fom[i];
        if (sat != 0) {
            any_sat = 1;
            if (m < (uint8_t)GK_J1939_FOM_DEGRADED) {
                m = (uint8_t)GK_J1939_FOM_DEGRADED;
            }
        }
        fom[f] = m;
    }
    out->id = ari_id(tx);
    out->extended = 1u;
    out->dlc = (uint8_t)GK_FRAME_DLC;
    for (i = 0; i < 3u; ++i) {
        out->data[2u * i] = (uint8_t)(raw[i] & 0xFFu);
        out->data[2u * i + 1u] = (uint8_t)(raw[i] >> 8);
    }
    out->data[6] =
        (uint8_t)(0xC0u | (unsigned)fom[0] | ((unsigned)fom[1] << 2) | ((unsigned)fom[2] << 4));
    out->data[7] = tx->latency;
    return any_sat != 0 ? GK_W_SATURATED : GK_OK;
}

gk_status gk_j1939_unpack_ari(const gk_can_frame *in, gk_j1939_ari *out)
{
    unsigned i;
    if (in == NULL || out == NULL) {
        return GK_E_NULL;
    }
    if (overlaps(out, sizeof *out, in, sizeof *in)) {
        return GK_E_ALIAS;
    }
    /* EDP (bit 25) and DP (bit 24) zero, PF 0xF0, PS 0x2A; bits 29..31 must be clear */
    if (in->extended == 0u ||
        (in->id & 0xE3FFFF00u) != ((J1939_PF_ARI << 16) | (J1939_PS_ARI << 8))) {
        return GK_E_ID;
    }
    if (in->dlc != GK_FRAME_DLC) {
        return GK_E_DLC;
    }
    out->priority = (uint8_t)((in->id >> 26) & 7u);
    out->source_address = (uint8_t)(in->id & 0xFFu);
    for (i = 0; i < 3u; ++i) {
        uint16_t r =
            (uint16_t)((unsigned)in->data[2u * i] | ((unsigned)in->data[2u * i + 1u] << 8));
        out->raw[i] = r;
        out->fom[i] = (uint8_t)((in->data[6] >> (2u * i)) & 3u);
        out->valid[i] = (uint8_t)(r <= GK_J1939_RAW_MAX ? 1u : 0u);
        /* same operation order as cantools: raw * scale + offset */
        out->rate_dps[i] =
            out->valid[i] != 0u ? (gk_real)r * GK_R(0.0078125) + GK_R(-250.0) : GK_R(0.0);
    }
    out->latency = in->data[7];
    return GK_OK;
}
