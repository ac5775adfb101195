/*
 * frame.c - classic-CAN sensor frame codec with alive counter and CRC-8/SAE-J1850.
 * Layout, scaling and check order are documented in include/gyrokit/frame.h and
 * tools/docs/can.md; the DBC tools/gyrosim/can/gyrokit.dbc describes the same bits.
 */
#include <stddef.h>
#include <stdint.h>
#include "gyrokit/frame.h"
#include "gk_internal.h"

#define GK_MAGIC_FRAME_TX 0x47465458u /* "GFTX" */
#define GK_MAGIC_FRAME_RX 0x47465258u /* "GFRX" */

#define GK_I24_MIN (-8388608L)
#define GK_I24_MAX 8388607L
#define GK_U24_MAX 16777215L

typedef struct sig_def {
    uint8_t is_signed;
    gk_real scale; /* physical units per LSB */
} sig_def;

typedef struct frame_def {
    uint32_t id;
    sig_def sig[2];
} frame_def;

/* Scales must equal the DBC factors exactly (same decimal literal). */
static const frame_def k_frames[GK_FRAME_TYPE_COUNT] = {
    {GK_FRAME_ID_TFG_RATE, {{1u, GK_R(0.0001)}, {1u, GK_R(0.0001)}}},
    {GK_FRAME_ID_FM_FREQ, {{0u, GK_R(0.001)}, {0u, GK_R(0.001)}}},
    {GK_FRAME_ID_FM_RATE, {{1u, GK_R(0.001)}, {1u, GK_R(0.00001)}}},
    {GK_FRAME_ID_CVG_WAVE, {{1u, GK_R(0.0001)}, {1u, GK_R(0.0001)}}},
    {GK_FRAME_ID_CVG_AMP, {{1u, GK_R(0.000001)}, {1u, GK_R(0.000001)}}},
    {GK_FRAME_ID_STATUS, {{0u, GK_R(1.0)}, {0u, GK_R(1.0)}}},
};

static uint8_t crc8_update(uint8_t crc, uint8_t byte)
{
    int i;
    crc = (uint8_t)(crc ^ byte);
    for (i = 0; i < 8; ++i) {
        if ((crc & 0x80u) != 0u) {
            crc = (uint8_t)((uint8_t)(crc << 1) ^ 0x1Du);
        } else {
            crc = (uint8_t)(crc << 1);
        }
    }
    return crc;
}

uint8_t gk_crc8_j1850(const uint8_t *data, uint32_t n)
{
    uint8_t crc = 0xFFu;
    uint32_t i;
    if (data == NULL) {
        return 0u;
    }
    for (i = 0; i < n; ++i) {
        crc = crc8_update(crc, data[i]);
    }
    return (uint8_t)(crc ^ 0xFFu);
}

uint8_t gk_frame_crc(uint32_t id, const uint8_t *data)
{
    uint8_t crc = 0xFFu;
    int i;
    if (data == NULL) {
        return 0u;
    }
    crc = crc8_update(crc, (uint8_t)(id & 0xFFu));
    crc = crc8_update(crc, (uint8_t)((id >> 8) & 0xFFu));
    for (i = 1; i < 8; ++i) {
        crc = crc8_update(crc, data[i]);
    }
    return (uint8_t)(crc ^ 0xFFu);
}

uint32_t gk_frame_id(gk_frame_type type)
{
    if ((unsigned)type >= (unsigned)GK_FRAME_TYPE_COUNT) {
        return 0u;
    }
    return k_frames[type].id;
}

gk_status gk_frame_type_of(uint32_t id, gk_frame_type *type)
{
    int i;
    if (type == NULL) {
        return GK_E_NULL;
    }
    for (i = 0; i < (int)GK_FRAME_TYPE_COUNT; ++i) {
        if (k_frames[i].id == id) {
            *type = (gk_frame_type)i;
            return GK_OK;
        }
    }
    return GK_E_ID;
}

static int is_data_type(gk_frame_type type)
{
    return (unsigned)type < (unsigned)GK_FRAME_STATUS;
}

/* Nonzero when the n_a bytes at a and the n_b bytes at b share storage (compared as
 * addresses: relational operators on pointers to different objects are undefined). */
static int overlaps(const void *a, size_t n_a, const void *b, size_t n_b)
{
    uintptr_t pa = (uintptr_t)a;
    uintptr_t pb = (uintptr_t)b;
    return (pa < pb + n_b) && (pb < pa + n_a);
}

static void raw_limits(const sig_def *s, long *rmin, long *rmax)
{
    if (s->is_signed != 0u) {
        *rmin = GK_I24_MIN;
        *rmax = GK_I24_MAX;
    } else {
        *rmin = 0L;
        *rmax = GK_U24_MAX;
    }
}

gk_status gk_frame_signal_range(gk_frame_type type, gk_frame_signal sig, gk_real *min,
                                gk_real *max, gk_real *scale)
{
    long rmin;
    long rmax;
    const sig_def *s;
    if (min == NULL || max == NULL || scale == NULL) {
        return GK_E_NULL;
    }
    if (!is_data_type(type) || ((unsigned)sig != (unsigned)GK_FRAME_SIG_A &&
                                (unsigned)sig != (unsigned)GK_FRAME_SIG_B)) {
        return GK_E_RANGE;
    }
    s = &k_frames[type].sig[(unsigned)sig];
    raw_limits(s, &rmin, &rmax);
    *min = (gk_real)rmin * s->scale;
    *max = (gk_real)rmax * s->scale;
    *scale = s->scale;
    return GK_OK;
}

static int profile_ok(unsigned profile)
{
    return profile == (unsigned)GK_FRAME_PROFILE_NATIVE;
}

/* The instance checks processing relies on (cheap; catch corruption). */
static int tx_ok(const gk_frame_tx *tx)
{
    return tx->magic == GK_MAGIC_FRAME_TX && profile_ok(tx->profile) && tx->counter_start <= 15u;
}

static int rx_ok(const gk_frame_rx *rx)
{
    return rx->magic == GK_MAGIC_FRAME_RX && profile_ok(rx->profile) && rx->max_delta >= 2u &&
           rx->max_delta <= 15u;
}

gk_status gk_frame_tx_config_default(gk_frame_tx_config *cfg)
{
    if (cfg == NULL) {
        return GK_E_NULL;
    }
    cfg->profile = GK_FRAME_PROFILE_NATIVE;
    cfg->counter_start = 0u;
    return GK_OK;
}

static void tx_restart(gk_frame_tx *tx)
{
    int i;
    for (i = 0; i < (int)GK_FRAME_TYPE_COUNT; ++i) {
        tx->counter[i] = (uint8_t)(tx->counter_start & 0x0Fu);
    }
}

gk_status gk_frame_tx_init(gk_frame_tx *tx, const gk_frame_tx_config *cfg)
{
    uint8_t start;
    if (tx == NULL || cfg == NULL) {
        return GK_E_NULL;
    }
    if (overlaps(cfg, sizeof *cfg, tx, sizeof *tx)) {
        return GK_E_ALIAS;
    }
    if (!profile_ok((unsigned)cfg->profile) || cfg->counter_start > 15u) {
        return GK_E_CONFIG;
    }
    start = cfg->counter_start;
    tx->magic = GK_MAGIC_FRAME_TX;
    tx->profile = (uint8_t)GK_FRAME_PROFILE_NATIVE;
    tx->counter_start = start;
    tx_restart(tx);
    return GK_OK;
}

gk_status gk_frame_tx_reset(gk_frame_tx *tx)
{
    if (tx == NULL) {
        return GK_E_NULL;
    }
    if (!tx_ok(tx)) {
        return GK_E_NOT_INIT;
    }
    tx_restart(tx);
    return GK_OK;
}

gk_status gk_frame_rx_config_default(gk_frame_rx_config *cfg)
{
    if (cfg == NULL) {
        return GK_E_NULL;
    }
    cfg->profile = GK_FRAME_PROFILE_NATIVE;
    cfg->max_delta = 7u;
    return GK_OK;
}

static void rx_restart(gk_frame_rx *rx)
{
    int i;
    for (i = 0; i < (int)GK_FRAME_TYPE_COUNT; ++i) {
        rx->seen[i] = 0u;
        rx->last[i] = 0u;
    }
    rx->seq = GK_SEQ_FIRST;
    rx->lost = 0u;
}

gk_status gk_frame_rx_init(gk_frame_rx *rx, const gk_frame_rx_config *cfg)
{
    uint8_t max_delta;
    if (rx == NULL || cfg == NULL) {
        return GK_E_NULL;
    }
    if (overlaps(cfg, sizeof *cfg, rx, sizeof *rx)) {
        return GK_E_ALIAS;
    }
    if (!profile_ok((unsigned)cfg->profile) || cfg->max_delta < 2u || cfg->max_delta > 15u) {
        return GK_E_CONFIG;
    }
    max_delta = cfg->max_delta;
    rx->magic = GK_MAGIC_FRAME_RX;
    rx->profile = (uint8_t)GK_FRAME_PROFILE_NATIVE;
    rx->max_delta = max_delta;
    rx_restart(rx);
    return GK_OK;
}

gk_status gk_frame_rx_reset(gk_frame_rx *rx)
{
    if (rx == NULL) {
        return GK_E_NULL;
    }
    if (!rx_ok(rx)) {
        return GK_E_NOT_INIT;
    }
    rx_restart(rx);
    return GK_OK;
}

gk_status gk_frame_rx_check(gk_frame_rx *rx, gk_frame_type type, uint8_t counter)
{
    uint8_t delta;
    if (rx == NULL) {
        return GK_E_NULL;
    }
    if (!rx_ok(rx)) {
        return GK_E_NOT_INIT;
    }
    if ((unsigned)type >= (unsigned)GK_FRAME_TYPE_COUNT || counter > 15u) {
        return GK_E_RANGE;
    }
    rx->lost = 0u;
    if (rx->seen[type] == 0u) {
        rx->seen[type] = 1u;
        rx->last[type] = counter;
        rx->seq = GK_SEQ_FIRST;
        return GK_OK;
    }
    delta = (uint8_t)((unsigned)(counter - rx->last[type]) & 0x0Fu);
    if (delta == 1u) {
        rx->last[type] = counter;
        rx->seq = GK_SEQ_OK;
        return GK_OK;
    }
    if (delta == 0u) {
        rx->seq = GK_SEQ_REPEATED;
        return GK_E_COUNTER;
    }
    if (delta <= rx->max_delta) {
        rx->last[type] = counter;
        rx->lost = (uint8_t)(delta - 1u);
        rx->seq = GK_SEQ_LOST;
        return GK_E_COUNTER;
    }
    rx->seq = GK_SEQ_REORDERED;
    return GK_E_COUNTER;
}

/* value -> raw24 (two's complement in the low 24 bits); *sat set when clamped. */
static uint32_t encode24(gk_real v, const sig_def *s, int *sat)
{
    long rmin;
    long rmax;
    long r;
    gk_real q = v / s->scale;
    raw_limits(s, &rmin, &rmax);
    *sat = 0;
    if (q > (gk_real)(rmax + 1L)) {
        r = rmax;
        *sat = 1;
    } else if (q < (gk_real)(rmin - 1L)) {
        r = rmin;
        *sat = 1;
    } else {
        /* rint rounds half to even in the default mode, as Python's round() */
        r = (long)GK_RINT(q);
        if (r > rmax) {
            r = rmax;
            *sat = 1;
        } else if (r < rmin) {
            r = rmin;
            *sat = 1;
        }
    }
    return (uint32_t)r & 0x00FFFFFFu;
}

static gk_real decode24(uint32_t u, const sig_def *s)
{
    long r = (long)(u & 0x00FFFFFFu);
    if (s->is_signed != 0u && (u & 0x00800000u) != 0u) {
        r -= 16777216L;
    }
    /* same operation order as cantools: raw * scale + offset (offset 0) */
    return (gk_real)r * s->scale + GK_R(0.0);
}

static void put24(uint8_t *p, uint32_t u)
{
    p[0] = (uint8_t)(u & 0xFFu);
    p[1] = (uint8_t)((u >> 8) & 0xFFu);
    p[2] = (uint8_t)((u >> 16) & 0xFFu);
}

static uint32_t get24(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16);
}

static void seal(gk_frame_tx *tx, gk_frame_type type, uint8_t nibble_hi, gk_can_frame *out,
                 const uint8_t *payload)
{
    int i;
    uint8_t ctr = (uint8_t)(tx->counter[type] & 0x0Fu);
    out->id = k_frames[type].id;
    out->extended = 0u;
    out->dlc = (uint8_t)GK_FRAME_DLC;
    out->data[1] = (uint8_t)(ctr | (uint8_t)((nibble_hi & 0x0Fu) << 4));
    for (i = 2; i < 8; ++i) {
        out->data[i] = payload[i];
    }
    out->data[0] = gk_frame_crc(out->id, out->data);
    tx->counter[type] = (uint8_t)((ctr + 1u) & 0x0Fu);
}

gk_status gk_frame_pack(gk_frame_tx *tx, gk_frame_type type, gk_real a, gk_real b,
                        uint8_t flags, gk_can_frame *out)
{
    uint8_t buf[8] = {0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u};
    int sat_a;
    int sat_b;
    uint32_t ua;
    uint32_t ub;
    if (tx == NULL || out == NULL) {
        return GK_E_NULL;
    }
    if (!tx_ok(tx)) {
        return GK_E_NOT_INIT;
    }
    if (overlaps(out, sizeof *out, tx, sizeof *tx)) {
        return GK_E_ALIAS;
    }
    if (!is_data_type(type) ||
        (flags & (uint8_t)~(unsigned)(GK_FRAME_FLAG_WARN | GK_FRAME_FLAG_ERR)) != 0u) {
        return GK_E_RANGE;
    }
    if (!gk_finite(a) || !gk_finite(b)) {
        return GK_E_INVALID;
    }
    ua = encode24(a, &k_frames[type].sig[0], &sat_a);
    ub = encode24(b, &k_frames[type].sig[1], &sat_b);
    if (sat_a != 0) {
        flags = (uint8_t)(flags | GK_FRAME_FLAG_SAT_A);
    }
    if (sat_b != 0) {
        flags = (uint8_t)(flags | GK_FRAME_FLAG_SAT_B);
    }
    put24(&buf[2], ua);
    put24(&buf[5], ub);
    seal(tx, type, flags, out, buf);
    return (sat_a != 0 || sat_b != 0) ? GK_W_SATURATED : GK_OK;
}

gk_status gk_frame_pack_status(gk_frame_tx *tx, const gk_frame_status *st, gk_can_frame *out)
{
    uint8_t buf[8] = {0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u};
    if (tx == NULL || st == NULL || out == NULL) {
        return GK_E_NULL;
    }
    if (!tx_ok(tx)) {
        return GK_E_NOT_INIT;
    }
    if (overlaps(out, sizeof *out, tx, sizeof *tx)) {
        return GK_E_ALIAS;
    }
    if (st->source > 15u || (st->cond & (unsigned)GK_FRAME_COND_RESERVED) != 0u) {
        return GK_E_RANGE;
    }
    buf[2] = (uint8_t)st->last_status;
    buf[3] = st->cond;
    buf[4] = (uint8_t)(st->err_count & 0xFFu);
    buf[5] = (uint8_t)((st->err_count >> 8) & 0xFFu);
    buf[6] = (uint8_t)(st->warn_count & 0xFFu);
    buf[7] = (uint8_t)((st->warn_count >> 8) & 0xFFu);
    seal(tx, GK_FRAME_STATUS, st->source, out, buf);
    return GK_OK;
}

/* The receive path shared by both unpack functions, in the documented order: receiver state
 * (and output aliasing), ID and frame kind (data or status, as wanted), DLC, CRC, then the
 * alive counter. Returns an error before any output is due; otherwise GK_OK or the counter
 * verdict (GK_E_COUNTER), with *type and *ctr set and *deliver = 1: the payload is decoded in
 * both cases. */
static gk_status receive(gk_frame_rx *rx, const gk_can_frame *in, const void *out,
                         size_t out_size, int want_status, gk_frame_type *type, uint8_t *ctr,
                         int *deliver)
{
    gk_status s;
    *deliver = 0;
    if (rx != NULL && !rx_ok(rx)) {
        return GK_E_NOT_INIT;
    }
    if ((rx != NULL && overlaps(out, out_size, rx, sizeof *rx)) ||
        overlaps(out, out_size, in, sizeof *in)) {
        return GK_E_ALIAS;
    }
    if (in->extended != 0u) {
        return GK_E_ID;
    }
    s = gk_frame_type_of(in->id, type);
    if (s != GK_OK) {
        return s;
    }
    if (want_status ? (*type != GK_FRAME_STATUS) : !is_data_type(*type)) {
        return GK_E_ID;
    }
    if (in->dlc != GK_FRAME_DLC) {
        return GK_E_DLC;
    }
    if (gk_frame_crc(in->id, in->data) != in->data[0]) {
        return GK_E_CRC;
    }
    *ctr = (uint8_t)(in->data[1] & 0x0Fu);
    *deliver = 1;
    return (rx != NULL) ? gk_frame_rx_check(rx, *type, *ctr) : GK_OK;
}

gk_status gk_frame_unpack(gk_frame_rx *rx, const gk_can_frame *in, gk_frame_data *out)
{
    gk_frame_type type = GK_FRAME_TFG_RATE;
    uint8_t ctr = 0u;
    int deliver;
    gk_status cs;
    if (in == NULL || out == NULL) {
        return GK_E_NULL;
    }
    cs = receive(rx, in, out, sizeof *out, 0, &type, &ctr, &deliver);
    if (!deliver) {
        return cs;
    }
    out->type = type;
    out->counter = ctr;
    out->flags = (uint8_t)((in->data[1] >> 4) & 0x0Fu);
    out->a = decode24(get24(&in->data[2]), &k_frames[type].sig[0]);
    out->b = decode24(get24(&in->data[5]), &k_frames[type].sig[1]);
    return cs;
}

gk_status gk_frame_unpack_status(gk_frame_rx *rx, const gk_can_frame *in, gk_frame_status *out)
{
    gk_frame_type type = GK_FRAME_TFG_RATE;
    uint8_t ctr = 0u;
    int deliver;
    gk_status cs;
    if (in == NULL || out == NULL) {
        return GK_E_NULL;
    }
    cs = receive(rx, in, out, sizeof *out, 1, &type, &ctr, &deliver);
    if (!deliver) {
        return cs;
    }
    out->counter = ctr;
    out->source = (uint8_t)((in->data[1] >> 4) & 0x0Fu);
    out->last_status = (int8_t)((int)in->data[2] - ((in->data[2] & 0x80u) != 0u ? 256 : 0));
    out->cond = in->data[3];
    out->err_count = (uint16_t)((unsigned)in->data[4] | ((unsigned)in->data[5] << 8));
    out->warn_count = (uint16_t)((unsigned)in->data[6] | ((unsigned)in->data[7] << 8));
    return cs;
}

uint8_t gk_frame_cond_of(gk_status st)
{
    switch (st) {
    case GK_W_SATURATED:
    case GK_E_OVERFLOW:
        return (uint8_t)GK_FRAME_COND_SATURATED;
    case GK_W_DEAD_ZONE:
        return (uint8_t)GK_FRAME_COND_DEAD_ZONE;
    case GK_E_CRITICAL:
    case GK_E_NO_SOLUTION:
        return (uint8_t)GK_FRAME_COND_CRITICAL;
    case GK_W_NOT_SETTLED:
        return (uint8_t)GK_FRAME_COND_NOT_SETTLED;
    case GK_E_NOT_INIT:
        return (uint8_t)GK_FRAME_COND_NOT_INIT;
    case GK_E_NULL:
    case GK_E_INVALID:
    case GK_E_RANGE:
    case GK_E_CONFIG:
    case GK_E_ALIAS:
        return (uint8_t)GK_FRAME_COND_INPUT;
    case GK_OK:
    case GK_E_NUMERIC:
    case GK_E_DLC:
    case GK_E_CRC:
    case GK_E_COUNTER:
    case GK_E_ID:
    case GK_E_BUFFER:
    default:
        return 0u;
    }
}
