/* fuzz_frame.c - libFuzzer target: the CAN frame codec.
 * Input: a sequence of records. Record = op byte + fields.
 *  op & 3 == 0/1: an arbitrary received frame (id, extended, dlc, 8 data bytes); with op & 4 the
 *     CRC byte is recomputed so the frame gets past the CRC check (reaches counter and decode).
 *     Properties: the status is the one the documented check order (ID and kind, DLC, CRC,
 *     counter) predicts from the frame alone; GK_OK from unpack -> values finite and inside
 *     the signal range, and re-packing the decoded values (same counter, same WARN/ERR flags)
 *     gives the same bytes; an error other than GK_E_COUNTER leaves rx unchanged.
 *  op & 3 == 2: pack of arbitrary reals, types and flags; GK_OK/GK_W_SATURATED -> unpack gives
 *     GK_OK (fresh receiver), values within half a step of the (clamped) input; otherwise
 *     GK_E_RANGE for a bad type or flag (before the values), GK_E_INVALID for NaN/Inf.
 *  op & 3 == 3: status frame pack/unpack round trip with arbitrary fields.
 * The receiver state is shared by all records (counter logic on arbitrary sequences). */
#include <math.h>
#include <stdlib.h>
#include <stdint.h>
#include <string.h>

#include "fuzz_input.h"
#include "gyrokit/frame.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Decoded-minus-input bound in LSB: half a step from rounding; in the float build value/scale
 * is a float quotient and can round to the neighbouring raw value (frame.h). */
#if GK_REAL_IS_FLOAT
#define FZ_LSB_TOL 1.5
#else
#define FZ_LSB_TOL 0.5000001
#endif

static gk_status tx_init(gk_frame_tx *tx, uint8_t counter_start)
{
    gk_frame_tx_config c;
    (void)gk_frame_tx_config_default(&c);
    c.counter_start = counter_start;
    return gk_frame_tx_init(tx, &c);
}

static gk_status rx_init(gk_frame_rx *rx, uint8_t max_delta)
{
    gk_frame_rx_config c;
    (void)gk_frame_rx_config_default(&c);
    c.max_delta = max_delta;
    return gk_frame_rx_init(rx, &c);
}

/* CRC-8H2F bitwise (poly 0x2F, init/xorout 0xFF) over data[1..7] then the data ID, and the
 * default data ID list of frame.h, written again here on purpose (not the codec's table). */
static uint8_t ref_crc(const uint8_t *d, uint8_t data_id)
{
    uint8_t crc = 0xFFu, m[8];
    int i, b;
    for (i = 0; i < 7; i++) m[i] = d[i + 1];
    m[7] = data_id;
    for (i = 0; i < 8; i++) {
        crc = (uint8_t)(crc ^ m[i]);
        for (b = 0; b < 8; b++)
            crc = (crc & 0x80u) ? (uint8_t)((crc << 1) ^ 0x2Fu) : (uint8_t)(crc << 1);
    }
    return (uint8_t)(crc ^ 0xFFu);
}

static uint8_t ref_data_id(uint32_t id, uint8_t c)
{
    static const uint32_t ids[6] = {0x110u, 0x120u, 0x121u, 0x130u, 0x131u, 0x1F0u};
    static const uint8_t part[4] = {0x06u, 0x03u, 0x0Au, 0x11u};
    unsigned t, k, v = 0u;
    for (t = 0; t < 6u && ids[t] != id; t++) {
    }
    for (k = 0; k < 4u; k++)
        if ((c >> k) & 1u) v ^= part[k];
    return (uint8_t)((0x20u * (t + 1u)) ^ v);
}

/* Decoded-value tolerance: FZ_LSB_TOL steps, plus in the float build the float rounding of a
 * value of that size (FM frequencies above 2^24 LSB: frame.h, use gk_frame_pack_fm_freq). */
static double tol(double sc, double v)
{
#if GK_REAL_IS_FLOAT
    return FZ_LSB_TOL * sc + 3.0 * fabs(v) * 1.1920929e-7;
#else
    (void)v;
    return FZ_LSB_TOL * sc;
#endif
}

/* The frame checks of the documented order, without the counter (which needs history):
 * GK_E_ID (extended, unknown, or the other kind), GK_E_DLC, GK_E_CRC, else GK_OK. The ID
 * table is written here again on purpose (frame.h's table, not the codec's). */
static gk_status predicted(const gk_can_frame *f, int want_status)
{
    int known = f->id == 0x110u || f->id == 0x120u || f->id == 0x121u || f->id == 0x130u ||
                f->id == 0x131u || f->id == 0x1F0u;
    int is_status = f->id == 0x1F0u;
    if (f->extended != 0u || !known || is_status != want_status) return GK_E_ID;
    if (f->dlc != 8u) return GK_E_DLC;
    if (ref_crc(f->data, ref_data_id(f->id, (uint8_t)(f->data[1] & 15u))) != f->data[0])
        return GK_E_CRC;
    return GK_OK;
}


static void check_status(gk_status s, gk_status want, int with_rx)
{
    if (want != GK_OK || !with_rx)
        FZ_CHECK(s == want);
    else
        FZ_CHECK(s == GK_OK || s == GK_E_COUNTER);
}

static void check_rx_sane(const gk_frame_rx *rx)
{
    int k;
    FZ_CHECK(rx->e2e <= GK_E2E_WRONGSEQUENCE);
    FZ_CHECK(rx->lost <= 14u);
    for (k = 0; k < GK_FRAME_TYPE_COUNT; k++) FZ_CHECK(rx->last[k] <= 15u);
}

static void one_rx(fz_in *in, gk_frame_rx *rx, uint8_t op)
{
    gk_can_frame f;
    gk_frame_data d;
    gk_frame_status st;
    gk_frame_rx before = *rx;
    gk_status s;
    int k;
    uint32_t ids[7] = {0x110u, 0x120u, 0x121u, 0x130u, 0x131u, 0x1F0u, 0u};
    uint8_t idsel = fz_u8(in);
    f.id = (idsel < 7u * 32u) ? ids[idsel % 7u] : fz_u32(in);
    f.extended = (uint8_t)(fz_u8(in) & 1u);
    f.dlc = fz_u8(in);
    if (f.dlc >= 16u) f.dlc = 8u; /* mostly valid DLCs */
    for (k = 0; k < 8; k++) f.data[k] = fz_u8(in);
    if (op & 4u) f.data[0] = gk_frame_crc(f.data, ref_data_id(f.id, (uint8_t)(f.data[1] & 15u)));
    memset(&d, 0xA5, sizeof d);
    s = gk_frame_unpack((op & 8u) ? NULL : rx, &f, &d);
    check_status(s, predicted(&f, 0), (op & 8u) == 0u);
    if (s != GK_OK && s != GK_E_COUNTER) FZ_CHECK(memcmp(&before, rx, sizeof before) == 0);
    check_rx_sane(rx);
    if (s == GK_OK || s == GK_E_COUNTER) {
        gk_real mn, mx, sc;
        gk_frame_tx tx;
        gk_can_frame g;
        gk_status ps;
        FZ_CHECK(gk_frame_signal_range(d.type, GK_FRAME_SIG_A, &mn, &mx, &sc) == GK_OK);
        FZ_CHECK(isfinite(d.a) && d.a >= mn && d.a <= mx);
        FZ_CHECK(gk_frame_signal_range(d.type, GK_FRAME_SIG_B, &mn, &mx, &sc) == GK_OK);
        FZ_CHECK(isfinite(d.b) && d.b >= mn && d.b <= mx);
        FZ_CHECK(d.counter <= 15u && d.flags <= 15u);
        FZ_CHECK(gk_frame_id(d.type) == f.id);
        /* re-pack with the same counter */
        FZ_CHECK(tx_init(&tx, d.counter) == GK_OK);
        ps = gk_frame_pack(&tx, d.type, d.a, d.b,
                           (uint8_t)(d.flags & (GK_FRAME_FLAG_WARN | GK_FRAME_FLAG_ERR)), &g);
        FZ_CHECK(g.id == f.id && g.dlc == 8u && g.extended == 0u);
#if GK_REAL_IS_FLOAT
        /* float: raw * scale and back can land one LSB off (frame.h), and an end value can
         * then clamp: each raw value within one LSB, the counter and caller flags kept */
        FZ_CHECK(ps == GK_OK || ps == GK_W_SATURATED);
        {
            gk_frame_data dg;
            long ta = 1L + labs((long)d.raw_a) / (1L << 21),
                 tb = 1L + labs((long)d.raw_b) / (1L << 21);
            FZ_CHECK(gk_frame_unpack(NULL, &g, &dg) == GK_OK);
            FZ_CHECK(labs((long)dg.raw_a - (long)d.raw_a) <= ta);
            FZ_CHECK(labs((long)dg.raw_b - (long)d.raw_b) <= tb);
        }
        FZ_CHECK((g.data[1] & 0xCFu) == (f.data[1] & 0xCFu));
#else
        FZ_CHECK(ps == GK_OK);
        /* the FM lock field (FM_RATE bits 61..63, d.ext) is not re-packed: sent as 0 */
        FZ_CHECK(memcmp(&g.data[2], &f.data[2], 5) == 0);
        FZ_CHECK(g.data[7] == (uint8_t)(f.data[7] & (d.type == GK_FRAME_FM_RATE ? 0x1Fu : 0xFFu)));
        FZ_CHECK((g.data[1] & 0xCFu) == (f.data[1] & 0xCFu));
        if ((d.flags & (GK_FRAME_FLAG_SAT_A | GK_FRAME_FLAG_SAT_B)) == 0u && d.ext == 0u)
            FZ_CHECK(memcmp(g.data, f.data, 8) == 0);
#endif
    }
    before = *rx;
    memset(&st, 0xA5, sizeof st);
    s = gk_frame_unpack_status((op & 8u) ? NULL : rx, &f, &st);
    check_status(s, predicted(&f, 1), (op & 8u) == 0u);
    if (s != GK_OK && s != GK_E_COUNTER) FZ_CHECK(memcmp(&before, rx, sizeof before) == 0);
    check_rx_sane(rx);
    if ((s == GK_OK || s == GK_E_COUNTER) && (st.cond & GK_FRAME_COND_RESERVED) == 0u) {
        gk_frame_tx tx;
        gk_can_frame g;
        FZ_CHECK(tx_init(&tx, st.counter) == GK_OK);
        FZ_CHECK(gk_frame_pack_status(&tx, &st, &g) == GK_OK);
        FZ_CHECK(g.id == f.id && memcmp(g.data, f.data, 8) == 0);
    }
}

static void one_pack(fz_in *in)
{
    gk_frame_tx tx;
    gk_frame_rx rx;
    gk_can_frame f;
    gk_frame_data d;
    gk_frame_type type = (gk_frame_type)(fz_u8(in) % 8u);
    double a = fz_real(in), b = fz_real(in);
    uint8_t flags = fz_u8(in);
    gk_status s;
    if (flags >= 0x40u) flags &= (uint8_t)(GK_FRAME_FLAG_WARN | GK_FRAME_FLAG_ERR);
    FZ_CHECK(tx_init(&tx, 0u) == GK_OK);
    FZ_CHECK(rx_init(&rx, 7u) == GK_OK);
    memset(&f, 0x5A, sizeof f);
    s = gk_frame_pack(&tx, type, (gk_real)a, (gk_real)b, flags, &f);
    if (s == GK_OK || s == GK_W_SATURATED) {
        gk_real mn, mx, sc, ca;
        FZ_CHECK(gk_frame_unpack(&rx, &f, &d) == GK_OK);
        FZ_CHECK(d.type == type && d.counter == 0u && tx.counter[type] == 1u);
        FZ_CHECK(gk_frame_signal_range(type, GK_FRAME_SIG_A, &mn, &mx, &sc) == GK_OK);
        ca = (gk_real)a < mn ? mn : ((gk_real)a > mx ? mx : (gk_real)a);
        FZ_CHECK(fabs((double)(d.a - ca)) <= tol((double)sc, (double)ca));
        /* a value more than one step beyond the range is flagged */
        if ((gk_real)a > mx + sc || (gk_real)a < mn - sc)
            FZ_CHECK((d.flags & GK_FRAME_FLAG_SAT_A) != 0u);
        if ((gk_real)a <= mx && (gk_real)a >= mn) FZ_CHECK((d.flags & GK_FRAME_FLAG_SAT_A) == 0u);
        FZ_CHECK(gk_frame_signal_range(type, GK_FRAME_SIG_B, &mn, &mx, &sc) == GK_OK);
        ca = (gk_real)b < mn ? mn : ((gk_real)b > mx ? mx : (gk_real)b);
        FZ_CHECK(fabs((double)(d.b - ca)) <= tol((double)sc, (double)ca));
        FZ_CHECK((s == GK_W_SATURATED) == ((d.flags & 3u) != 0u));
    } else {
        uint8_t z[sizeof f];
        memset(z, 0x5A, sizeof z);
        int bad_arg =
            type >= GK_FRAME_STATUS || (flags & ~(GK_FRAME_FLAG_WARN | GK_FRAME_FLAG_ERR)) != 0;
        FZ_CHECK(s == (bad_arg ? GK_E_RANGE : GK_E_INVALID));
        if (!bad_arg) FZ_CHECK(!isfinite((gk_real)a) || !isfinite((gk_real)b));
        FZ_CHECK(memcmp(&f, z, sizeof f) == 0);
        FZ_CHECK(tx.counter[type < GK_FRAME_TYPE_COUNT ? type : 0] == 0u);
    }
}

static void one_status(fz_in *in)
{
    gk_frame_tx tx;
    gk_can_frame f;
    gk_frame_status st, back;
    gk_status s;
    st.counter = fz_u8(in);
    st.source = fz_u8(in);
    st.last_status = (int8_t)fz_u8(in);
    st.cond = fz_u8(in);
    st.err_count = (uint16_t)(fz_u8(in) | (fz_u8(in) << 8));
    st.warn_count = (uint16_t)(fz_u8(in) | (fz_u8(in) << 8));
    FZ_CHECK(tx_init(&tx, 0u) == GK_OK);
    s = gk_frame_pack_status(&tx, &st, &f);
    if (st.source > 15u || (st.cond & 0x90u) != 0u) { /* bits 28 and 31 reserved */
        FZ_CHECK(s == GK_E_RANGE);
        return;
    }
    FZ_CHECK(s == GK_OK);
    FZ_CHECK(gk_frame_unpack_status(NULL, &f, &back) == GK_OK);
    FZ_CHECK(back.source == st.source && back.last_status == st.last_status &&
             back.cond == st.cond && back.err_count == st.err_count &&
             back.warn_count == st.warn_count && back.counter == 0u);
    (void)gk_frame_cond_of((gk_status)st.last_status);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_in in = {data, size};
    gk_frame_rx rx;
    int guard = 0;
    uint8_t md = (uint8_t)(fz_u8(&in) % 20u);
    gk_status s = rx_init(&rx, md);
    if (md < 2u || md > 15u) {
        FZ_CHECK(s == GK_E_CONFIG);
        FZ_CHECK(rx_init(&rx, 7u) == GK_OK);
    } else {
        FZ_CHECK(s == GK_OK);
    }
    while (in.n > 0 && guard++ < 64) {
        uint8_t op = fz_u8(&in);
        switch (op & 3u) {
        case 0:
        case 1:
            one_rx(&in, &rx, op);
            break;
        case 2:
            one_pack(&in);
            break;
        default:
            one_status(&in);
            break;
        }
    }
    return 0;
}
