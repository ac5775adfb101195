/*
 * frame.c - classic-CAN sensor frame codec: AUTOSAR E2E profile 2 header (CRC-8H2F over the
 * data and a data ID chosen by the counter), signals, receiver checks with deadline
 * monitoring. Layout, scaling and check order are documented in include/gyrokit/frame.h and
 * tools/docs/can.md; the DBC tools/gyrosim/can/gyrokit.dbc describes the same bits.
 */
#include <stddef.h>
#include <stdint.h>
#include "gyrokit/frame.h"
#include "gk_internal.h"

#define GK_MAGIC_FRAME_TX 0x47465458u /* "GFTX" */
#define GK_MAGIC_FRAME_RX 0x47465258u /* "GFRX" */

typedef struct sig_def {
    uint8_t pos;       /* first bit in the frame (16..63) */
    uint8_t width;     /* bits, 1..31 */
    uint8_t is_signed; /* two's complement */
    int32_t rmin;      /* raw range (from width and signedness, see SIG) */
    int32_t rmax;
    uint32_t mask; /* (1 << width) - 1 */
    uint32_t half; /* 1 << (width - 1) for a signed signal, else 0 */
    gk_real scale; /* physical units per LSB */
} sig_def;

/* A signal of w bits at bit pos; sg 1 for two's complement. */
#define SIG(pos, w, sg, scale)                                                                     \
    {                                                                                              \
        (pos), (w), (sg), (sg) ? -(int32_t)(1L << ((w)-1)) : 0,                                    \
            (sg) ? (int32_t)((1L << ((w)-1)) - 1L) : (int32_t)((1L << (w)) - 1L),                  \
            (uint32_t)((1UL << (w)) - 1UL), (sg) ? (uint32_t)(1UL << ((w)-1)) : 0u, (scale)        \
    }

typedef struct frame_def {
    uint32_t id;
    sig_def sig[2];
} frame_def;

/* Scales must equal the DBC factors exactly (same decimal literal). */
static const frame_def k_frames[GK_FRAME_TYPE_COUNT] = {
    {GK_FRAME_ID_TFG_RATE, {SIG(16u, 24u, 1u, GK_R(0.0001)), SIG(40u, 24u, 1u, GK_R(0.0001))}},
    {GK_FRAME_ID_FM_FREQ, {SIG(16u, 27u, 0u, GK_R(0.001)), SIG(43u, 21u, 1u, GK_R(0.00001))}},
    {GK_FRAME_ID_FM_RATE, {SIG(16u, 24u, 1u, GK_R(0.001)), SIG(40u, 21u, 1u, GK_R(0.00001))}},
    {GK_FRAME_ID_CVG_WAVE, {SIG(16u, 24u, 1u, GK_R(0.0001)), SIG(40u, 24u, 1u, GK_R(0.0001))}},
    {GK_FRAME_ID_CVG_AMP, {SIG(16u, 24u, 1u, GK_R(0.000001)), SIG(40u, 24u, 1u, GK_R(0.000001))}},
    {GK_FRAME_ID_STATUS, {SIG(16u, 8u, 0u, GK_R(1.0)), SIG(24u, 8u, 0u, GK_R(1.0))}},
};

/* CRC-8H2F (poly 0x2F, MSB first), one byte as two nibble lookups: the register update of
 * a byte is linear in x = crc ^ byte, so it is the XOR of the updates of its low nibble
 * (entries 0..15: x = n) and of its high nibble (entries 16..31: x = n << 4), each through a
 * zero register. 32 B of table; a 256-entry byte table would be 224 B larger and save about
 * three instructions per byte. Generated from the bitwise definition; host_tests/test_frame.c
 * checks the byte update against a bitwise form for every register state and byte. */
static const uint8_t k_crc8h2f_nib[32] = {0x00u, 0x2Fu, 0x5Eu, 0x71u, 0xBCu, 0x93u, 0xE2u, 0xCDu,
                                          0x57u, 0x78u, 0x09u, 0x26u, 0xEBu, 0xC4u, 0xB5u, 0x9Au,
                                          0x00u, 0xAEu, 0x73u, 0xDDu, 0xE6u, 0x48u, 0x95u, 0x3Bu,
                                          0xE3u, 0x4Du, 0x90u, 0x3Eu, 0x05u, 0xABu, 0x76u, 0xD8u};

/* One byte through the register. */
#define CRC8_BYTE(c, byte)                                                                         \
    do {                                                                                           \
        unsigned x_ = ((unsigned)(c) ^ (unsigned)(byte)) & 0xFFu;                                  \
        (c) = (uint8_t)(k_crc8h2f_nib[x_ & 0x0Fu] ^ k_crc8h2f_nib[16u + (x_ >> 4)]);               \
    } while (0)

/* Counter part of the default data IDs: linear in the counter bits (c -> XOR of 0x06, 0x03,
 * 0x0A, 0x11 for bits 0..3), each an even-weight pattern. A corrupted counter then changes
 * the implied data ID by an even-weight pattern; with the (x+1) factor of 0x2F every odd-weight
 * error on the wire stays detected, and these four were chosen (exhaustive search) so that no
 * 2-bit error escapes either: Hamming distance 4 over the 64 bits on the wire, checked
 * exhaustively in host_tests/test_frame.c. */
static const uint8_t k_ctr_id[16] = {0x00u, 0x06u, 0x03u, 0x05u, 0x0Au, 0x0Cu, 0x09u, 0x0Fu,
                                     0x11u, 0x17u, 0x12u, 0x14u, 0x1Bu, 0x1Du, 0x18u, 0x1Eu};

static uint8_t crc_run(uint8_t crc, const uint8_t *p, uint32_t n)
{
    uint32_t i;
    for (i = 0; i < n; ++i) {
        CRC8_BYTE(crc, p[i]);
    }
    return crc;
}

uint8_t gk_crc8_h2f(const uint8_t *data, uint32_t n)
{
    if (data == NULL) {
        return 0u;
    }
    return (uint8_t)(crc_run(0xFFu, data, n) ^ 0xFFu);
}

/* The frame CRC (the hot path of pack and unpack): data[1..7], then the data ID. A loop:
 * unrolled, the eight bytes are faster and about 100 B larger. */
static uint8_t frame_crc(const uint8_t *d, uint8_t data_id)
{
    uint8_t c = crc_run(0xFFu, &d[1], 7u);
    CRC8_BYTE(c, data_id);
    return (uint8_t)(c ^ 0xFFu);
}

uint8_t gk_frame_crc(const uint8_t *data, uint8_t data_id)
{
    if (data == NULL) {
        return 0u;
    }
    return frame_crc(data, data_id);
}

uint8_t gk_frame_default_data_id(gk_frame_type type, uint8_t counter)
{
    if ((unsigned)type >= (unsigned)GK_FRAME_TYPE_COUNT || counter > 15u) {
        return 0u;
    }
    return (uint8_t)((0x20u * ((unsigned)type + 1u)) ^ k_ctr_id[counter]);
}

static void default_ids(uint8_t ids[GK_FRAME_TYPE_COUNT][GK_FRAME_DATA_IDS])
{
    unsigned t;
    unsigned c;
    for (t = 0; t < (unsigned)GK_FRAME_TYPE_COUNT; ++t) {
        for (c = 0; c < GK_FRAME_DATA_IDS; ++c) {
            ids[t][c] = gk_frame_default_data_id((gk_frame_type)t, (uint8_t)c);
        }
    }
}

static void copy_ids(uint8_t dst[GK_FRAME_TYPE_COUNT][GK_FRAME_DATA_IDS],
                     const uint8_t src[GK_FRAME_TYPE_COUNT][GK_FRAME_DATA_IDS])
{
    unsigned t;
    unsigned c;
    for (t = 0; t < (unsigned)GK_FRAME_TYPE_COUNT; ++t) {
        for (c = 0; c < GK_FRAME_DATA_IDS; ++c) {
            dst[t][c] = src[t][c];
        }
    }
}

uint32_t gk_frame_id(gk_frame_type type)
{
    if ((unsigned)type >= (unsigned)GK_FRAME_TYPE_COUNT) {
        return 0u;
    }
    return k_frames[type].id;
}

/* Frame type of an 11-bit ID, or GK_FRAME_TYPE_COUNT for any other value. */
static unsigned type_of_id(uint32_t id)
{
    switch (id) {
    case GK_FRAME_ID_TFG_RATE:
        return (unsigned)GK_FRAME_TFG_RATE;
    case GK_FRAME_ID_FM_FREQ:
        return (unsigned)GK_FRAME_FM_FREQ;
    case GK_FRAME_ID_FM_RATE:
        return (unsigned)GK_FRAME_FM_RATE;
    case GK_FRAME_ID_CVG_WAVE:
        return (unsigned)GK_FRAME_CVG_WAVE;
    case GK_FRAME_ID_CVG_AMP:
        return (unsigned)GK_FRAME_CVG_AMP;
    case GK_FRAME_ID_STATUS:
        return (unsigned)GK_FRAME_STATUS;
    default:
        return (unsigned)GK_FRAME_TYPE_COUNT;
    }
}

gk_status gk_frame_type_of(uint32_t id, gk_frame_type *type)
{
    unsigned t;
    if (type == NULL) {
        return GK_E_NULL;
    }
    t = type_of_id(id);
    if (t >= (unsigned)GK_FRAME_TYPE_COUNT) {
        return GK_E_ID;
    }
    *type = (gk_frame_type)t;
    return GK_OK;
}

static int is_data_type(gk_frame_type type) { return (unsigned)type < (unsigned)GK_FRAME_STATUS; }

/* Nonzero when the n_a bytes at a and the n_b bytes at b share storage (compared as
 * addresses: relational operators on pointers to different objects are undefined). */
static int overlaps(const void *a, size_t n_a, const void *b, size_t n_b)
{
    uintptr_t pa = (uintptr_t)a;
    uintptr_t pb = (uintptr_t)b;
    return (pa < pb + n_b) && (pb < pa + n_a);
}

static void raw_limits(const sig_def *s, int32_t *rmin, int32_t *rmax)
{
    *rmin = s->rmin;
    *rmax = s->rmax;
}

gk_status gk_frame_signal_range(gk_frame_type type, gk_frame_signal sig, gk_real *min, gk_real *max,
                                gk_real *scale)
{
    int32_t rmin;
    int32_t rmax;
    const sig_def *s;
    if (min == NULL || max == NULL || scale == NULL) {
        return GK_E_NULL;
    }
    if (!is_data_type(type) ||
        ((unsigned)sig != (unsigned)GK_FRAME_SIG_A && (unsigned)sig != (unsigned)GK_FRAME_SIG_B)) {
        return GK_E_RANGE;
    }
    s = &k_frames[type].sig[(unsigned)sig];
    raw_limits(s, &rmin, &rmax);
    *min = (gk_real)rmin * s->scale;
    *max = (gk_real)rmax * s->scale;
    *scale = s->scale;
    return GK_OK;
}

static int profile_ok(unsigned profile) { return profile == (unsigned)GK_FRAME_PROFILE_NATIVE; }

/* The instance checks processing relies on (cheap; catch corruption). */
static int tx_ok(const gk_frame_tx *tx)
{
    return tx->magic == GK_MAGIC_FRAME_TX && profile_ok(tx->profile) && tx->counter_start <= 15u;
}

static int rx_ok(const gk_frame_rx *rx)
{
    return rx->magic == GK_MAGIC_FRAME_RX && profile_ok(rx->profile) && rx->max_delta >= 2u &&
           rx->max_delta <= 15u && rx->late_pct >= 1u && rx->late_pct <= 100u;
}

gk_status gk_frame_tx_config_default(gk_frame_tx_config *cfg)
{
    if (cfg == NULL) {
        return GK_E_NULL;
    }
    cfg->profile = GK_FRAME_PROFILE_NATIVE;
    cfg->counter_start = 0u;
    default_ids(cfg->data_id_list);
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
    if (tx == NULL || cfg == NULL) {
        return GK_E_NULL;
    }
    if (overlaps(cfg, sizeof *cfg, tx, sizeof *tx)) {
        return GK_E_ALIAS;
    }
    if (!profile_ok((unsigned)cfg->profile) || cfg->counter_start > 15u) {
        return GK_E_CONFIG;
    }
    tx->magic = GK_MAGIC_FRAME_TX;
    tx->profile = (uint8_t)GK_FRAME_PROFILE_NATIVE;
    tx->counter_start = cfg->counter_start;
    copy_ids(tx->data_id_list, cfg->data_id_list);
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
    int i;
    if (cfg == NULL) {
        return GK_E_NULL;
    }
    cfg->profile = GK_FRAME_PROFILE_NATIVE;
    cfg->max_delta = 7u;
    cfg->late_pct = 50u;
    for (i = 0; i < (int)GK_FRAME_TYPE_COUNT; ++i) {
        cfg->period_us[i] = 0u;
    }
    default_ids(cfg->data_id_list);
    return GK_OK;
}

static void rx_restart(gk_frame_rx *rx)
{
    int i;
    for (i = 0; i < (int)GK_FRAME_TYPE_COUNT; ++i) {
        rx->seen[i] = 0u;
        rx->last[i] = 0u;
        rx->last_us[i] = 0u;
        rx->missed[i] = 0u;
        rx->status[i] = (uint8_t)GK_E2E_INITIAL;
    }
    rx->clock_set = 0u;
    rx->now_us = 0u;
    rx->e2e = GK_E2E_INITIAL;
    rx->lost = 0u;
}

gk_status gk_frame_rx_init(gk_frame_rx *rx, const gk_frame_rx_config *cfg)
{
    int i;
    if (rx == NULL || cfg == NULL) {
        return GK_E_NULL;
    }
    if (overlaps(cfg, sizeof *cfg, rx, sizeof *rx)) {
        return GK_E_ALIAS;
    }
    if (!profile_ok((unsigned)cfg->profile) || cfg->max_delta < 2u || cfg->max_delta > 15u ||
        cfg->late_pct < 1u || cfg->late_pct > 100u) {
        return GK_E_CONFIG;
    }
    for (i = 0; i < (int)GK_FRAME_TYPE_COUNT; ++i) {
        if (cfg->period_us[i] > GK_FRAME_PERIOD_MAX_US) {
            return GK_E_CONFIG;
        }
    }
    rx->magic = GK_MAGIC_FRAME_RX;
    rx->profile = (uint8_t)GK_FRAME_PROFILE_NATIVE;
    rx->max_delta = cfg->max_delta;
    rx->late_pct = cfg->late_pct;
    for (i = 0; i < (int)GK_FRAME_TYPE_COUNT; ++i) {
        rx->period_us[i] = cfg->period_us[i];
    }
    copy_ids(rx->data_id_list, cfg->data_id_list);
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

/* Deadline of a type, us (period <= GK_FRAME_PERIOD_MAX_US, so no overflow); 0 = none.
 * The period is re-checked here: a corrupted field must not overflow the arithmetic. */
static uint32_t deadline_us(const gk_frame_rx *rx, unsigned t)
{
    uint32_t p = rx->period_us[t];
    if (p == 0u || p > GK_FRAME_PERIOD_MAX_US) {
        return 0u;
    }
    return p + (uint32_t)(((uint64_t)p * rx->late_pct) / 100u);
}

/* Deadlines passed after a gap (the first one at the deadline, then one per period). */
static uint32_t deadlines_passed(const gk_frame_rx *rx, unsigned t, uint32_t gap)
{
    uint32_t d = deadline_us(rx, t);
    if (d == 0u || gap <= d) {
        return 0u;
    }
    return 1u + (gap - d) / rx->period_us[t];
}

gk_status gk_frame_rx_tick(gk_frame_rx *rx, uint32_t now_us, uint32_t *late)
{
    unsigned t;
    uint32_t mask = 0u;
    if (rx == NULL || late == NULL) {
        return GK_E_NULL;
    }
    if (!rx_ok(rx)) {
        return GK_E_NOT_INIT;
    }
    rx->now_us = now_us;
    rx->clock_set = 1u;
    for (t = 0; t < (unsigned)GK_FRAME_TYPE_COUNT; ++t) {
        uint32_t n;
        if (rx->seen[t] == 0u) {
            continue;
        }
        n = deadlines_passed(rx, t, (uint32_t)(now_us - rx->last_us[t]));
        if (n > 0xFFFFu) {
            n = 0xFFFFu;
        }
        if (n > rx->missed[t]) {
            rx->missed[t] = (uint16_t)n;
            rx->status[t] = (uint8_t)GK_E2E_NONEWDATA;
            mask |= 1u << t;
        }
    }
    *late = mask;
    return mask != 0u ? GK_E_COUNTER : GK_OK;
}

/* Frames lost between two accepted frames when a deadline was missed: the count that the
 * counter allows ((delta - 1) mod 16, plus whole turns of 16) closest to the count the
 * elapsed time gives (round(gap / period) - 1). */
static uint32_t lost_by_time(uint32_t gap, uint32_t period, uint8_t delta)
{
    uint32_t by_time = (gap + period / 2u) / period;
    uint32_t base = (uint32_t)((delta + 15u) & 0x0Fu);
    uint32_t turns;
    by_time = by_time > 0u ? by_time - 1u : 0u;
    if (by_time <= base) {
        return base;
    }
    turns = (by_time - base + 8u) / 16u;
    return base + 16u * turns;
}

/* The counter and time check on a receiver that passed rx_ok(), type and counter in range. */
static gk_status rx_check(gk_frame_rx *rx, unsigned t, uint8_t counter)
{
    uint8_t delta;
    uint32_t gap = 0u;
    uint32_t passed = 0u;
    gk_frame_e2e v;
    rx->lost = 0u;
    if (rx->seen[t] == 0u) {
        rx->seen[t] = 1u;
        rx->last[t] = counter;
        rx->last_us[t] = rx->now_us;
        rx->missed[t] = 0u;
        rx->status[t] = (uint8_t)GK_E2E_INITIAL;
        rx->e2e = GK_E2E_INITIAL;
        return GK_OK;
    }
    delta = (uint8_t)((unsigned)(counter - rx->last[t]) & 0x0Fu);
    if (rx->clock_set != 0u) {
        gap = (uint32_t)(rx->now_us - rx->last_us[t]);
        passed = deadlines_passed(rx, t, gap);
    }
    if (passed > 0u) {
        /* a deadline was missed: frames were lost whatever the counter says */
        rx->lost = lost_by_time(gap, rx->period_us[t], delta);
        v = rx->lost > 0u ? GK_E2E_OKSOMELOST : GK_E2E_OK;
    } else if (delta == 1u) {
        v = GK_E2E_OK;
    } else if (delta == 0u) {
        v = GK_E2E_REPEATED;
    } else if (delta <= rx->max_delta) {
        rx->lost = (uint32_t)delta - 1u;
        v = GK_E2E_OKSOMELOST;
    } else {
        v = GK_E2E_WRONGSEQUENCE;
    }
    rx->e2e = v;
    rx->status[t] = (uint8_t)v;
    if (v == GK_E2E_OK || v == GK_E2E_OKSOMELOST) {
        rx->last[t] = counter;
        rx->last_us[t] = rx->now_us;
        rx->missed[t] = 0u;
        return v == GK_E2E_OK ? GK_OK : GK_E_COUNTER;
    }
    return GK_E_COUNTER;
}

gk_status gk_frame_rx_check(gk_frame_rx *rx, gk_frame_type type, uint8_t counter)
{
    if (rx == NULL) {
        return GK_E_NULL;
    }
    if (!rx_ok(rx)) {
        return GK_E_NOT_INIT;
    }
    if ((unsigned)type >= (unsigned)GK_FRAME_TYPE_COUNT || counter > 15u) {
        return GK_E_RANGE;
    }
    return rx_check(rx, (unsigned)type, counter);
}

/* Round half to even of q, |q| < 2^31 (what rint does in the default mode, as Python's
 * round()), without a libm call: truncate, then the fraction q - trunc(q), which is exact. */
static int32_t round_even(gk_real q)
{
    int32_t r = (int32_t)q;
    gk_real f = q - (gk_real)r;
    uint32_t odd = (uint32_t)r & 1u;
    if (f > GK_R(0.5) || (f == GK_R(0.5) && odd != 0u)) {
        r += 1;
    } else if (f < GK_R(-0.5) || (f == GK_R(-0.5) && odd != 0u)) {
        r -= 1;
    }
    return r;
}

/* value -> raw (two's complement in the low width bits); *sat set when clamped. */
static uint32_t encode(gk_real v, const sig_def *s, int *sat)
{
    int32_t r;
    gk_real q = v / s->scale;
    *sat = 0;
    if (q > (gk_real)s->rmax + GK_R(1.0)) {
        r = s->rmax;
        *sat = 1;
    } else if (q < (gk_real)s->rmin - GK_R(1.0)) {
        r = s->rmin;
        *sat = 1;
    } else {
        r = round_even(q); /* |q| <= 2^27 + 1 here */
        if (r > s->rmax) {
            r = s->rmax;
            *sat = 1;
        } else if (r < s->rmin) {
            r = s->rmin;
            *sat = 1;
        }
    }
    return (uint32_t)r & s->mask;
}

/* raw field -> signed value (u holds at least the width bits; higher bits are ignored) */
static int32_t raw_of(uint32_t u, const sig_def *s)
{
    return (int32_t)((u & s->mask) ^ s->half) - (int32_t)s->half;
}

static gk_real decode(int32_t r, const sig_def *s)
{
    /* as cantools: raw * scale + offset; the offset is 0 and raw * scale is never -0 */
    return (gk_real)r * s->scale;
}

/* Payload bits 16..63 as a 48-bit integer (bit 0 = frame bit 16), for the layouts whose
 * signal B does not start at bit 40 (FM_FREQ). */
static void put_payload(uint8_t *d, uint64_t p)
{
    int i;
    for (i = 2; i < 8; ++i) {
        d[i] = (uint8_t)(p & 0xFFu);
        p >>= 8;
    }
}

static uint64_t get_payload(const uint8_t *d)
{
    uint64_t p = 0u;
    int i;
    for (i = 7; i >= 2; --i) {
        p = (p << 8) | d[i];
    }
    return p;
}

/* Write the two signals: the common layout (A in bytes 2..4, B from bit 40 in bytes 5..7)
 * byte by byte, any other through a 64-bit payload. */
static void put_signals(uint8_t *d, const frame_def *fd, uint32_t ua, uint32_t ub)
{
    if (fd->sig[1].pos == 40u) {
        d[2] = (uint8_t)ua;
        d[3] = (uint8_t)(ua >> 8);
        d[4] = (uint8_t)(ua >> 16);
        d[5] = (uint8_t)ub;
        d[6] = (uint8_t)(ub >> 8);
        d[7] = (uint8_t)(ub >> 16);
    } else {
        put_payload(d, (uint64_t)ua | ((uint64_t)ub << (fd->sig[1].pos - 16u)));
    }
}

/* Header, CRC, counter advance; the signals are already in out->data[2..7]. */
static void seal(gk_frame_tx *tx, unsigned type, uint8_t nibble_hi, gk_can_frame *out)
{
    uint8_t ctr = (uint8_t)(tx->counter[type] & 0x0Fu);
    out->id = k_frames[type].id;
    out->extended = 0u;
    out->dlc = (uint8_t)GK_FRAME_DLC;
    out->data[1] = (uint8_t)(ctr | (uint8_t)((nibble_hi & 0x0Fu) << 4));
    out->data[0] = frame_crc(out->data, tx->data_id_list[type][ctr]);
    tx->counter[type] = (uint8_t)((ctr + 1u) & 0x0Fu);
}

static gk_status pack_checks(const gk_frame_tx *tx, const gk_can_frame *out, uint8_t flags)
{
    if (tx == NULL || out == NULL) {
        return GK_E_NULL;
    }
    if (!tx_ok(tx)) {
        return GK_E_NOT_INIT;
    }
    if (overlaps(out, sizeof *out, tx, sizeof *tx)) {
        return GK_E_ALIAS;
    }
    if ((flags & (uint8_t) ~(unsigned)(GK_FRAME_FLAG_WARN | GK_FRAME_FLAG_ERR)) != 0u) {
        return GK_E_RANGE;
    }
    return GK_OK;
}

/* gk_frame_pack() with payload bits beyond the signals (ext, already placed). */
static gk_status pack_data(gk_frame_tx *tx, gk_frame_type type, gk_real a, gk_real b, uint8_t flags,
                           uint64_t ext, gk_can_frame *out)
{
    int sat_a;
    int sat_b;
    uint32_t ua;
    uint32_t ub;
    const frame_def *fd;
    gk_status s = pack_checks(tx, out, flags);
    if (s != GK_OK) {
        return s;
    }
    if (!is_data_type(type)) {
        return GK_E_RANGE;
    }
    if (!gk_finite(a) || !gk_finite(b)) {
        return GK_E_INVALID;
    }
    fd = &k_frames[type];
    ua = encode(a, &fd->sig[0], &sat_a);
    ub = encode(b, &fd->sig[1], &sat_b);
    if (sat_a != 0) {
        flags = (uint8_t)(flags | GK_FRAME_FLAG_SAT_A);
    }
    if (sat_b != 0) {
        flags = (uint8_t)(flags | GK_FRAME_FLAG_SAT_B);
    }
    put_signals(out->data, fd, ua, ub);
    if (ext != 0u) {
        unsigned k; /* payload bits beyond the signals (bytes 2..7) */
        for (k = 0u; k < 6u; k++) {
            out->data[2u + k] = (uint8_t)(out->data[2u + k] | (uint8_t)(ext >> (8u * k)));
        }
    }
    seal(tx, (unsigned)type, flags, out);
    return (sat_a != 0 || sat_b != 0) ? GK_W_SATURATED : GK_OK;
}

gk_status gk_frame_pack(gk_frame_tx *tx, gk_frame_type type, gk_real a, gk_real b, uint8_t flags,
                        gk_can_frame *out)
{
    return pack_data(tx, type, a, b, flags, 0u, out);
}

gk_status gk_frame_pack_fm_rate(gk_frame_tx *tx, gk_real rate_dps, gk_real split_hz, uint8_t flags,
                                gk_frame_fm_lock lock, gk_can_frame *out)
{
    unsigned v = (unsigned)lock;
    gk_status s = pack_checks(tx, out, flags);
    if (s != GK_OK) {
        return s;
    }
    if (v > (unsigned)GK_FRAME_FM_LOCK_LOST) {
        return GK_E_RANGE;
    }
    /* frame bit 61 is payload bit 45 (the payload starts at frame bit 16) */
    return pack_data(tx, GK_FRAME_FM_RATE, rate_dps, split_hz, flags, (uint64_t)v << 45, out);
}

gk_status gk_frame_pack_fm_freq(gk_frame_tx *tx, uint32_t f1_mhz, int32_t split_1e5hz,
                                uint8_t flags, gk_can_frame *out)
{
    const frame_def *fd = &k_frames[GK_FRAME_FM_FREQ];
    int32_t sp = split_1e5hz;
    uint32_t f1 = f1_mhz;
    gk_status s = pack_checks(tx, out, flags);
    if (s != GK_OK) {
        return s;
    }
    if (f1 > (uint32_t)fd->sig[0].rmax) {
        f1 = (uint32_t)fd->sig[0].rmax;
        flags = (uint8_t)(flags | GK_FRAME_FLAG_SAT_A);
    }
    if (sp > fd->sig[1].rmax) {
        sp = fd->sig[1].rmax;
        flags = (uint8_t)(flags | GK_FRAME_FLAG_SAT_B);
    } else if (sp < fd->sig[1].rmin) {
        sp = fd->sig[1].rmin;
        flags = (uint8_t)(flags | GK_FRAME_FLAG_SAT_B);
    }
    put_signals(out->data, fd, f1, (uint32_t)sp & fd->sig[1].mask);
    seal(tx, (unsigned)GK_FRAME_FM_FREQ, flags, out);
    return (flags & (GK_FRAME_FLAG_SAT_A | GK_FRAME_FLAG_SAT_B)) != 0u ? GK_W_SATURATED : GK_OK;
}

gk_status gk_frame_pack_status(gk_frame_tx *tx, const gk_frame_status *st, gk_can_frame *out)
{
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
    out->data[2] = (uint8_t)st->last_status;
    out->data[3] = st->cond;
    out->data[4] = (uint8_t)(st->err_count & 0xFFu);
    out->data[5] = (uint8_t)(st->err_count >> 8);
    out->data[6] = (uint8_t)(st->warn_count & 0xFFu);
    out->data[7] = (uint8_t)(st->warn_count >> 8);
    seal(tx, (unsigned)GK_FRAME_STATUS, st->source, out);
    return GK_OK;
}

/* The receive path shared by both unpack functions, in the documented order: receiver state
 * (and output aliasing), ID and frame kind (data or status, as wanted), DLC, CRC, then the
 * counter and time. Returns an error before any output is due; otherwise GK_OK or the
 * counter verdict (GK_E_COUNTER), with *type set and *deliver = 1: the payload is decoded in
 * both cases. */
static gk_status receive(gk_frame_rx *rx, const gk_can_frame *in, const void *out, size_t out_size,
                         int want_status, unsigned *type, int *deliver)
{
    unsigned t;
    uint8_t c;
    uint8_t id_byte;
    *deliver = 0;
    if (rx != NULL && !rx_ok(rx)) {
        return GK_E_NOT_INIT;
    }
    if ((rx != NULL && overlaps(out, out_size, rx, sizeof *rx)) ||
        overlaps(out, out_size, in, sizeof *in)) {
        return GK_E_ALIAS;
    }
    t = type_of_id(in->id);
    if (in->extended != 0u || t >= (unsigned)GK_FRAME_TYPE_COUNT ||
        (want_status ? (t != (unsigned)GK_FRAME_STATUS) : (t == (unsigned)GK_FRAME_STATUS))) {
        return GK_E_ID;
    }
    if (in->dlc != GK_FRAME_DLC) {
        return GK_E_DLC;
    }
    c = (uint8_t)(in->data[1] & 0x0Fu);
    id_byte = (rx != NULL) ? rx->data_id_list[t][c] : gk_frame_default_data_id((gk_frame_type)t, c);
    if (frame_crc(in->data, id_byte) != in->data[0]) {
        return GK_E_CRC; /* E2E WRONGCRC; rx unchanged */
    }
    *type = t;
    *deliver = 1;
    return (rx != NULL) ? rx_check(rx, t, c) : GK_OK;
}

gk_status gk_frame_unpack(gk_frame_rx *rx, const gk_can_frame *in, gk_frame_data *out)
{
    unsigned type = 0u;
    int deliver;
    gk_status cs;
    uint32_t ua;
    uint32_t ub;
    const uint8_t *d;
    const frame_def *fd;
    if (in == NULL || out == NULL) {
        return GK_E_NULL;
    }
    cs = receive(rx, in, out, sizeof *out, 0, &type, &deliver);
    if (!deliver) {
        return cs;
    }
    fd = &k_frames[type];
    d = in->data;
    if (fd->sig[1].pos == 40u) {
        ua = (uint32_t)d[2] | ((uint32_t)d[3] << 8) | ((uint32_t)d[4] << 16);
        ub = (uint32_t)d[5] | ((uint32_t)d[6] << 8) | ((uint32_t)d[7] << 16);
    } else {
        uint64_t p = get_payload(d);
        ua = (uint32_t)p;
        ub = (uint32_t)(p >> (fd->sig[1].pos - 16u));
    }
    out->type = (gk_frame_type)type;
    out->counter = (uint8_t)(d[1] & 0x0Fu);
    out->flags = (uint8_t)(d[1] >> 4);
    out->raw_a = raw_of(ua, &fd->sig[0]);
    out->raw_b = raw_of(ub, &fd->sig[1]);
    out->a = decode(out->raw_a, &fd->sig[0]);
    out->b = decode(out->raw_b, &fd->sig[1]);
    out->ext = (type == (unsigned)GK_FRAME_FM_RATE) ? (uint8_t)(d[7] >> 5) : 0u;
    return cs;
}

gk_status gk_frame_unpack_status(gk_frame_rx *rx, const gk_can_frame *in, gk_frame_status *out)
{
    unsigned type = 0u;
    int deliver;
    gk_status cs;
    if (in == NULL || out == NULL) {
        return GK_E_NULL;
    }
    cs = receive(rx, in, out, sizeof *out, 1, &type, &deliver);
    if (!deliver) {
        return cs;
    }
    out->counter = (uint8_t)(in->data[1] & 0x0Fu);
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
