/* test_prop_frame.c - stateful property test of the frame transmitter and receiver (frame.h).
 *
 * A seeded random sequence of pack / pack_status calls (valid and hostile) feeds a channel
 * that delivers the frames in order, loses some, repeats, reorders, and corrupts them (bit
 * flips, DLC, ID, extended flag); the receiver unpacks them (sometimes with the wrong unpack
 * function), and hostile receiver calls are mixed in (NULL, outputs inside the receiver or
 * overlapping the input frame, corrupted receiver fields, out-of-range counter checks,
 * invalid and aliased re-init).
 *  - Transmitter twin: receives exactly the pack calls that succeeded (a failed pack writes
 *    nothing and does not advance the counter); frames compared member by member; the alive
 *    counter of every frame checked against an independent count of successful packs.
 *  - Receiver twin: sees the same clock (gk_frame_rx_tick) and receives, through
 *    gk_frame_rx_check(), exactly the (type, counter) of the frames that passed the ID, DLC
 *    and CRC checks (the documented check order: a frame rejected before the counter check
 *    changes nothing); a counter error changes the state by design (the reference
 *    resynchronises on a loss, stays on a repeat or an older frame). In the sequences without
 *    deadline monitoring an independent model of that rule predicts every verdict, rx->e2e,
 *    rx->status, rx->lost and the counter state; in those with deadline monitoring (random
 *    periods, a clock that advances with jitter and gaps) the twin alone is the reference.
 *    The expected status of every received frame is computed from the frame alone (an
 *    independent CRC-8H2F and default data ID list here) and the model.
 * Count: prop_common.h (2e4 calls here, 1e6 in make test-long). */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>

#include "gyrokit/frame.h"
#include "prop_common.h"

void setUp(void) {}
void tearDown(void) {}

static void same_frame(const gk_can_frame *a, const gk_can_frame *b)
{
    int k;
    EQ_I(a, b, id);
    EQ_I(a, b, extended);
    EQ_I(a, b, dlc);
    for (k = 0; k < 8; k++) EQ_I(a, b, data[k]);
}

static void same_tx(const gk_frame_tx *a, const gk_frame_tx *b)
{
    int k, j;
    EQ_I(a, b, magic);
    EQ_I(a, b, profile);
    EQ_I(a, b, counter_start);
    for (k = 0; k < GK_FRAME_TYPE_COUNT; k++) {
        EQ_I(a, b, counter[k]);
        for (j = 0; j < (int)GK_FRAME_DATA_IDS; j++) EQ_I(a, b, data_id_list[k][j]);
    }
}

static void same_rx(const gk_frame_rx *a, const gk_frame_rx *b)
{
    int k, j;
    EQ_I(a, b, magic);
    EQ_I(a, b, profile);
    EQ_I(a, b, max_delta);
    EQ_I(a, b, late_pct);
    EQ_I(a, b, clock_set);
    EQ_I(a, b, now_us);
    for (k = 0; k < GK_FRAME_TYPE_COUNT; k++) {
        EQ_I(a, b, period_us[k]);
        EQ_I(a, b, last_us[k]);
        EQ_I(a, b, missed[k]);
        EQ_I(a, b, seen[k]);
        EQ_I(a, b, last[k]);
        EQ_I(a, b, status[k]);
        for (j = 0; j < (int)GK_FRAME_DATA_IDS; j++) EQ_I(a, b, data_id_list[k][j]);
    }
    EQ_I(a, b, e2e);
    EQ_I(a, b, lost);
}

/* ---- independent references ---- */
/* default data ID list entry: (0x20 (type + 1)) XOR F(c), F the XOR of 0x06, 0x03, 0x0A, 0x11
 * over the set bits 0..3 of c (frame.h) */
static uint8_t ref_data_id(int type, int c)
{
    static const uint8_t f[4] = {0x06, 0x03, 0x0A, 0x11};
    uint8_t id = (uint8_t)(0x20 * (type + 1));
    int b;
    for (b = 0; b < 4; b++)
        if (c & (1 << b)) id ^= f[b];
    return id;
}

/* CRC-8H2F (poly 0x2F, init 0xFF, xorout 0xFF) over data[1..7] and the data ID */
static uint8_t ref_crc(int type, const uint8_t *d)
{
    uint8_t buf[8], crc = 0xFFu;
    int i, b;
    for (i = 1; i < 8; i++) buf[i - 1] = d[i];
    buf[7] = ref_data_id(type, d[1] & 0x0F);
    for (i = 0; i < 8; i++) {
        crc ^= buf[i];
        for (b = 0; b < 8; b++)
            crc = (uint8_t)((crc & 0x80u) ? ((unsigned)crc << 1) ^ 0x2Fu : (unsigned)crc << 1);
    }
    return (uint8_t)(crc ^ 0xFFu);
}

static const uint32_t ref_ids[GK_FRAME_TYPE_COUNT] = {0x110, 0x120, 0x121, 0x130, 0x131, 0x1F0};

static int ref_type(uint32_t id)
{
    int k;
    for (k = 0; k < GK_FRAME_TYPE_COUNT; k++)
        if (ref_ids[k] == id) return k;
    return -1;
}

/* the documented counter rule */
typedef struct rx_model {
    int max_delta;
    int seen[GK_FRAME_TYPE_COUNT], last[GK_FRAME_TYPE_COUNT];
    int lost, e2e, status[GK_FRAME_TYPE_COUNT];
} rx_model;

static void model_reset(rx_model *m)
{
    int k;
    for (k = 0; k < GK_FRAME_TYPE_COUNT; k++) m->seen[k] = m->last[k] = m->status[k] = 0;
    m->lost = 0;
    m->e2e = -1; /* not compared before the first check */
}

static gk_status model_check(rx_model *m, int type, int ctr)
{
    int delta;
    gk_status st = GK_E_COUNTER;
    m->lost = 0;
    if (!m->seen[type]) {
        m->seen[type] = 1;
        m->last[type] = ctr;
        m->e2e = GK_E2E_INITIAL;
        st = GK_OK;
    } else {
        delta = (ctr - m->last[type] + 16) % 16;
        if (delta == 1) {
            m->last[type] = ctr;
            m->e2e = GK_E2E_OK;
            st = GK_OK;
        } else if (delta == 0) {
            m->e2e = GK_E2E_REPEATED;
        } else if (delta <= m->max_delta) {
            m->last[type] = ctr; /* resynchronise */
            m->lost = delta - 1;
            m->e2e = GK_E2E_OKSOMELOST;
        } else {
            m->e2e = GK_E2E_WRONGSEQUENCE; /* an older frame: the reference stays */
        }
    }
    m->status[type] = m->e2e;
    return st;
}

static int use_model; /* no deadline monitoring in this sequence: the counter model applies */

static void same_model(const gk_frame_rx *a, const rx_model *m)
{
    int k;
    if (!use_model) return;
    PROP_CHECK(a->max_delta == m->max_delta);
    for (k = 0; k < GK_FRAME_TYPE_COUNT; k++) {
        PROP_CHECK((a->seen[k] != 0) == (m->seen[k] != 0));
        if (m->seen[k]) PROP_CHECK(a->last[k] == m->last[k] && a->status[k] == m->status[k]);
    }
    if (m->e2e >= 0) PROP_CHECK(a->lost == (uint32_t)m->lost && (int)a->e2e == m->e2e);
}

#define CH 32 /* channel history */

typedef struct tx_box {
    gk_frame_tx tx;
    unsigned char tail[sizeof(gk_frame_tx_config)];
} tx_box;
typedef struct rx_box {
    gk_frame_rx rx;
    unsigned char tail[sizeof(gk_frame_rx_config)];
} rx_box;

static long n_delivered, n_counter_err, n_lost_frames, n_lost_time;

/* receive one frame on the subject, the twin and the model */
static gk_status receive(prop_rng *r, gk_frame_rx *a, gk_frame_rx *twin, rx_model *m,
                         const gk_can_frame *f)
{
    gk_frame_data da, db;
    gk_frame_status sa_, sb_;
    int t = ref_type(f->id),
        want_status = prop_below(r, 8) == 0 ? (t != GK_FRAME_STATUS) : (t == GK_FRAME_STATUS);
    gk_status want, got;
    memset(&da, 0x77, sizeof da);
    memset(&sa_, 0x77, sizeof sa_);
    prop_op = want_status ? "unpack_status" : "unpack";
    got = want_status ? gk_frame_unpack_status(a, f, &sa_) : gk_frame_unpack(a, f, &da);
    /* the documented order: ID and kind, DLC, CRC, counter */
    if (f->extended || t < 0 || (want_status ? t != GK_FRAME_STATUS : t == GK_FRAME_STATUS))
        want = GK_E_ID;
    else if (f->dlc != 8u)
        want = GK_E_DLC;
    else if (ref_crc(t, f->data) != f->data[0])
        want = GK_E_CRC;
    else if (use_model)
        want = model_check(m, t, f->data[1] & 0x0F);
    else
        want = got == GK_OK ? GK_OK : GK_E_COUNTER; /* the twin decides below */
    PROP_STATUS(got, want);
    if (want == GK_OK || want == GK_E_COUNTER) {
        /* consumed: the twin sees the same (type, counter) through the counter check */
        PROP_STATUS(gk_frame_rx_check(twin, (gk_frame_type)t, (uint8_t)(f->data[1] & 0x0F)), want);
        n_delivered++;
        if (want == GK_E_COUNTER) n_counter_err++;
        if (use_model)
            n_lost_frames += (long)a->lost;
        else
            n_lost_time += (long)a->lost;
        /* the payload is written in both cases: the same as without a receiver */
        if (want_status) {
            PROP_STATUS(gk_frame_unpack_status(NULL, f, &sb_), GK_OK);
            PROP_CHECK(sa_.counter == sb_.counter && sa_.source == sb_.source &&
                       sa_.last_status == sb_.last_status && sa_.cond == sb_.cond &&
                       sa_.err_count == sb_.err_count && sa_.warn_count == sb_.warn_count);
        } else {
            PROP_STATUS(gk_frame_unpack(NULL, f, &db), GK_OK);
            PROP_CHECK(da.type == db.type && da.counter == db.counter && da.flags == db.flags &&
                       da.ext == db.ext && da.raw_a == db.raw_a && da.raw_b == db.raw_b);
            PROP_CHECK(prop_same_real(da.a, db.a) && prop_same_real(da.b, db.b));
            PROP_CHECK(prop_finite(da.a) && prop_finite(da.b));
        }
    } else {
        /* not consumed: nothing written */
        gk_frame_data z;
        memset(&z, 0x77, sizeof z);
        if (!want_status) PROP_CHECK(memcmp(&z, &da, sizeof z) == 0);
    }
    same_rx(a, twin);
    same_model(a, m);
    return got;
}

static uint32_t now_us;

/* both receivers see the same clock; the late masks and statuses must agree */
static void tick_both(prop_rng *r, gk_frame_rx *a, gk_frame_rx *b)
{
    uint32_t la = 0xDEADu, lb = 0xBEEFu, dt;
    gk_status sa, sb;
    uint32_t how = prop_below(r, 50);
    dt = how == 0 ? 100000u + prop_below(r, 400000u) /* a long gap */
                  : prop_below(r, 4000u);
    now_us += dt; /* wraps at 2^32 like the caller's clock */
    prop_op = "rx_tick";
    sa = gk_frame_rx_tick(a, now_us, &la);
    sb = gk_frame_rx_tick(b, now_us, &lb);
    PROP_STATUS(sa, sb);
    PROP_CHECK(sa == GK_OK || sa == GK_E_COUNTER);
    PROP_CHECK(la == lb && (sa == GK_OK) == (la == 0u));
    if (use_model) PROP_STATUS(sa, GK_OK); /* nothing monitored */
}

static void random_periods(prop_rng *r, gk_frame_rx_config *c)
{
    int k;
    for (k = 0; k < GK_FRAME_TYPE_COUNT; k++)
        c->period_us[k] = use_model || prop_below(r, 4) == 0 ? 0u : 1000u + prop_below(r, 20000u);
    c->late_pct = (uint8_t)(1u + prop_below(r, 100));
}

static void run_sequence(uint64_t seed, long n, prop_tally *t)
{
    prop_rng r = {seed};
    tx_box txb;
    rx_box rxb;
    gk_frame_tx txt;
    gk_frame_rx rxt;
    gk_frame_tx_config tc;
    gk_frame_rx_config rc;
    rx_model m;
    gk_can_frame ch[CH];
    int n_ch = 0, next = 0, npk[GK_FRAME_TYPE_COUNT] = {0, 0, 0, 0, 0, 0};
    long i;

    memset(&txb, 0x5A, sizeof txb);
    memset(&rxb, 0x5A, sizeof rxb);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_tx_config_default(&tc));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_rx_config_default(&rc));
    use_model = (seed & 1u) == 0u;
    now_us = (uint32_t)prop_u64(&r); /* anywhere on the wrapping clock */
    random_periods(&r, &rc);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_tx_init(&txb.tx, &tc));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_tx_init(&txt, &tc));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_rx_init(&rxb.rx, &rc));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_rx_init(&rxt, &rc));
    m.max_delta = rc.max_delta;
    model_reset(&m);
    for (i = 0; i < n; i++) {
        gk_frame_tx *tx = &txb.tx;
        gk_frame_rx *rx = &rxb.rx;
        gk_status sa = GK_OK;
        uint32_t op = prop_below(&r, 100);
        int hostile = prop_below(&r, 4) == 0;
        prop_step = i;
        if (op < 35) { /* pack a data frame */
            gk_can_frame fa, fb;
            int type = (int)prop_below(&r, 5);
            double sc = type == 1 ? 16000.0 : 1000.0;
            gk_real a = prop_uni(&r, -sc, sc), b = prop_uni(&r, -sc, sc);
            uint8_t flags = (uint8_t)(prop_below(&r, 4) << 2);
            memset(&fa, 0x66, sizeof fa);
            prop_op = "pack";
            if (hostile) {
                switch (prop_below(&r, 6)) {
                case 0:
                    type = GK_FRAME_STATUS + (int)prop_below(&r, 3);
                    break;
                case 1:
                    flags = (uint8_t)(flags | (1u + prop_below(&r, 3)));
                    break;
                case 2:
                    a = prop_hostile_real(&r);
                    break;
                case 3:
                    b = prop_hostile_real(&r);
                    break;
                case 4:
                    prop_op = "pack(NULL out)";
                    PROP_STATUS(gk_frame_pack(tx, (gk_frame_type)type, a, b, flags, NULL),
                                GK_E_NULL);
                    prop_count(t, GK_E_NULL);
                    same_tx(tx, &txt);
                    continue;
                default: {
                    gk_frame_tx saved = *tx;
                    prop_op = "pack(out inside the transmitter)";
                    sa = gk_frame_pack(
                        tx, (gk_frame_type)type, a, b, flags,
                        (gk_can_frame *)(void *)((unsigned char *)&txb + 4u * prop_below(&r, 2)));
                    PROP_STATUS(sa, GK_E_ALIAS);
                    *tx = saved; /* (the test's pointer may have been written by nobody) */
                    prop_count(t, sa);
                    same_tx(tx, &txt);
                    continue;
                }
                }
            }
            if (type == GK_FRAME_FM_FREQ && prop_below(&r, 2)) {
                /* the integer FM frequency packer */
                uint32_t f1 = prop_below(&r, 140000000u);
                int32_t sp = (int32_t)prop_below(&r, 2200000u) - 1100000;
                gk_status s2;
                prop_op = "pack_fm_freq";
                sa = gk_frame_pack_fm_freq(tx, f1, sp, flags, &fa);
                if (flags & 0x3u)
                    PROP_STATUS(sa, GK_E_RANGE);
                else
                    PROP_STATUS(sa, (f1 > 134217727u || sp < -1048576 || sp > 1048575)
                                        ? GK_W_SATURATED
                                        : GK_OK);
                if (sa >= 0) {
                    s2 = gk_frame_pack_fm_freq(&txt, f1, sp, flags, &fb);
                    PROP_STATUS(s2, sa);
                    same_frame(&fa, &fb);
                    PROP_CHECK((fa.data[1] & 0x0F) == (tx->counter_start + npk[type]) % 16);
                    PROP_CHECK(ref_crc(type, fa.data) == fa.data[0]);
                    npk[type]++;
                    ch[n_ch % CH] = fa;
                    n_ch++;
                }
                prop_count(t, sa);
                same_tx(tx, &txt);
                continue;
            }
            sa = gk_frame_pack(tx, (gk_frame_type)type, a, b, flags, &fa);
            if (type > GK_FRAME_CVG_AMP || (flags & 0x3u))
                PROP_STATUS(sa, GK_E_RANGE);
            else if (!prop_finite(a) || !prop_finite(b))
                PROP_STATUS(sa, GK_E_INVALID);
            else
                PROP_CHECK(sa == GK_OK || sa == GK_W_SATURATED);
            if (sa >= 0) {
                PROP_STATUS(gk_frame_pack(&txt, (gk_frame_type)type, a, b, flags, &fb), sa);
                same_frame(&fa, &fb);
                PROP_CHECK((fa.data[1] & 0x0F) == (tx->counter_start + npk[type]) % 16);
                PROP_CHECK(fa.id == ref_ids[type] && fa.dlc == 8u && fa.extended == 0u);
                PROP_CHECK(ref_crc(type, fa.data) == fa.data[0]);
                npk[type]++;
                ch[n_ch % CH] = fa;
                n_ch++;
            } else {
                gk_can_frame z;
                memset(&z, 0x66, sizeof z);
                same_frame(&fa, &z);
            }
        } else if (op < 42) { /* pack a status frame */
            gk_can_frame fa, fb;
            gk_frame_status st;
            st.counter = (uint8_t)prop_below(&r, 256);
            st.source = (uint8_t)prop_below(&r, 16);
            st.last_status = (int8_t)((int)prop_below(&r, 40) - 20);
            st.cond = (uint8_t)(prop_below(&r, 256) & ~(unsigned)GK_FRAME_COND_RESERVED);
            st.err_count = (uint16_t)prop_below(&r, 65536);
            st.warn_count = (uint16_t)prop_below(&r, 65536);
            prop_op = "pack_status";
            if (hostile) {
                if (prop_below(&r, 2))
                    st.source = (uint8_t)(16u + prop_below(&r, 200));
                else
                    st.cond |= (uint8_t)(prop_below(&r, 2) ? 0x10u : 0x80u);
            }
            sa = gk_frame_pack_status(tx, &st, &fa);
            PROP_STATUS(sa, hostile ? GK_E_RANGE : GK_OK);
            if (sa >= 0) {
                PROP_STATUS(gk_frame_pack_status(&txt, &st, &fb), sa);
                same_frame(&fa, &fb);
                PROP_CHECK((fa.data[1] & 0x0F) == (tx->counter_start + npk[GK_FRAME_STATUS]) % 16);
                npk[GK_FRAME_STATUS]++;
                ch[n_ch % CH] = fa;
                n_ch++;
            }
        } else if (op < 80) { /* the channel delivers a frame */
            gk_can_frame f;
            uint32_t how = prop_below(&r, 20);
            int avail = n_ch < CH ? n_ch : CH, idx;
            if (n_ch == 0) continue;
            if (next < n_ch - avail) next = n_ch - avail;
            if (how < 12 && next < n_ch) { /* in order */
                idx = next++;
            } else if (how < 15) { /* lose some */
                next += 1 + (int)prop_below(&r, 18);
                if (next >= n_ch) next = n_ch - 1;
                if (next < n_ch - avail) next = n_ch - avail;
                idx = next++;
            } else { /* repeat or an older one */
                idx = n_ch - 1 - (int)prop_below(&r, (uint32_t)avail);
            }
            f = ch[idx % CH];
            if (prop_below(&r, 4) != 0) tick_both(&r, rx, &rxt);
            if (hostile) {
                switch (prop_below(&r, 5)) {
                case 0:
                    f.data[prop_below(&r, 8)] ^= (uint8_t)(1u << prop_below(&r, 8));
                    break;
                case 1:
                    f.dlc = (uint8_t)prop_below(&r, 8);
                    break;
                case 2:
                    f.id ^= 1u << prop_below(&r, 11);
                    break;
                case 3:
                    f.extended = 1u;
                    break;
                default:
                    f.data[0] ^= 0xFFu;
                    break;
                }
            }
            sa = receive(&r, rx, &rxt, &m, &f);
        } else if (op < 86) { /* hostile receiver calls */
            gk_can_frame f = n_ch ? ch[(n_ch - 1) % CH] : ch[0];
            gk_frame_data d;
            gk_frame_rx saved = *rx;
            if (n_ch == 0) continue;
            switch (prop_below(&r, 6)) {
            case 0:
                prop_op = "unpack(NULL)";
                sa = prop_below(&r, 2) ? gk_frame_unpack(rx, NULL, &d)
                                       : gk_frame_unpack(rx, &f, NULL);
                PROP_STATUS(sa, GK_E_NULL);
                break;
            case 1:
                prop_op = "unpack(out inside the receiver)";
                sa = gk_frame_unpack(rx, &f, (gk_frame_data *)(void *)&rxb);
                PROP_STATUS(sa, GK_E_ALIAS);
                *rx = saved;
                break;
            case 2: {
                /* out overlapping the input frame */
                union {
                    gk_can_frame f;
                    gk_frame_data d;
                } u;
                prop_op = "unpack(out overlapping in)";
                u.f = f;
                sa = gk_frame_unpack(rx, &u.f, &u.d);
                PROP_STATUS(sa, GK_E_ALIAS);
                break;
            }
            case 3: {
                gk_frame_rx corrupt;
                prop_op = "unpack(corrupted receiver)";
                switch (prop_below(&r, 3)) {
                case 0:
                    rx->magic ^= 1u << prop_below(&r, 32);
                    break;
                case 1:
                    rx->max_delta = prop_below(&r, 2) ? 1u : (uint8_t)(16u + prop_below(&r, 200));
                    break;
                default:
                    rx->profile = (uint8_t)(1u + prop_below(&r, 200));
                    break;
                }
                corrupt = *rx;
                {
                    uint32_t late = 0;
                    switch (prop_below(&r, 3)) {
                    case 0:
                        sa = gk_frame_unpack(rx, &f, &d);
                        break;
                    case 1:
                        sa = gk_frame_rx_check(rx, GK_FRAME_TFG_RATE, 1);
                        break;
                    default:
                        sa = gk_frame_rx_tick(rx, now_us + 12345u, &late);
                        break;
                    }
                }
                PROP_STATUS(sa, GK_E_NOT_INIT);
                if (prop_below(&r, 2)) PROP_STATUS(gk_frame_rx_reset(rx), GK_E_NOT_INIT);
                same_rx(rx, &corrupt);
                *rx = saved;
                break;
            }
            case 4:
                prop_op = "rx_tick(NULL late)";
                sa = gk_frame_rx_tick(rx, now_us + 777u, NULL);
                PROP_STATUS(sa, GK_E_NULL);
                break;
            default:
                prop_op = "rx_check(out of range)";
                sa = prop_below(&r, 2)
                         ? gk_frame_rx_check(rx, (gk_frame_type)(6 + prop_below(&r, 100)), 1)
                         : gk_frame_rx_check(rx, GK_FRAME_TFG_RATE,
                                             (uint8_t)(16u + prop_below(&r, 240)));
                PROP_STATUS(sa, GK_E_RANGE);
                break;
            }
            same_rx(rx, &rxt);
            same_model(rx, &m);
        } else if (op < 90) { /* resets */
            prop_op = "reset";
            if (prop_below(&r, 2)) {
                int k;
                (void)k;
                sa = gk_frame_tx_reset(tx);
                PROP_STATUS(gk_frame_tx_reset(&txt), sa);
                for (k = 0; k < GK_FRAME_TYPE_COUNT; k++) npk[k] = 0;
                n_ch = next = 0; /* a restarted sender: a new stream */
            } else {
                sa = gk_frame_rx_reset(rx);
                PROP_STATUS(gk_frame_rx_reset(&rxt), sa);
                model_reset(&m);
            }
            PROP_STATUS(sa, GK_OK);
        } else { /* init / re-init, valid or hostile */
            gk_frame_tx_config c1;
            gk_frame_rx_config c2;
            int k;
            (void)gk_frame_tx_config_default(&c1);
            (void)gk_frame_rx_config_default(&c2);
            c1.counter_start = (uint8_t)prop_below(&r, 16);
            c2.max_delta = (uint8_t)(2u + prop_below(&r, 14));
            random_periods(&r, &c2);
            prop_op = "init";
            if (!hostile) {
                if (prop_below(&r, 2)) {
                    sa = gk_frame_tx_init(tx, &c1);
                    PROP_STATUS(sa, GK_OK);
                    PROP_STATUS(gk_frame_tx_init(&txt, &c1), GK_OK);
                    for (k = 0; k < GK_FRAME_TYPE_COUNT; k++) npk[k] = 0;
                    n_ch = next = 0;
                } else {
                    sa = gk_frame_rx_init(rx, &c2);
                    PROP_STATUS(sa, GK_OK);
                    PROP_STATUS(gk_frame_rx_init(&rxt, &c2), GK_OK);
                    m.max_delta = c2.max_delta;
                    model_reset(&m);
                }
            } else {
                uint32_t how = prop_below(&r, 4);
                if (how == 0) {
                    prop_op = "init(invalid cfg)";
                    c1.counter_start = (uint8_t)(16u + prop_below(&r, 240));
                    switch (prop_below(&r, 3)) {
                    case 0:
                        c2.max_delta = prop_below(&r, 2) ? (uint8_t)prop_below(&r, 2)
                                                         : (uint8_t)(16u + prop_below(&r, 240));
                        break;
                    case 1:
                        c2.late_pct =
                            prop_below(&r, 2) ? 0u : (uint8_t)(101u + prop_below(&r, 155));
                        break;
                    default:
                        c2.period_us[prop_below(&r, GK_FRAME_TYPE_COUNT)] =
                            GK_FRAME_PERIOD_MAX_US + 1u + prop_below(&r, 1000u);
                        break;
                    }
                    PROP_STATUS(gk_frame_tx_init(tx, &c1), GK_E_CONFIG);
                    sa = gk_frame_rx_init(rx, &c2);
                    PROP_STATUS(sa, GK_E_CONFIG);
                } else if (how == 1) {
                    prop_op = "init(invalid profile)";
                    c1.profile = (gk_frame_profile)(1 + (int)prop_below(&r, 100));
                    c2.profile = c1.profile;
                    PROP_STATUS(gk_frame_tx_init(tx, &c1), GK_E_CONFIG);
                    sa = gk_frame_rx_init(rx, &c2);
                    PROP_STATUS(sa, GK_E_CONFIG);
                } else {
                    /* the config inside the instance, or overlapping its end */
                    unsigned char s1[sizeof txb], s2[sizeof rxb];
                    gk_frame_tx savedt = *tx;
                    gk_frame_rx savedr = *rx;
                    size_t o1 =
                        how == 2 ? prop_below(&r, (uint32_t)(sizeof(gk_frame_tx) - sizeof c1 + 1))
                                 : sizeof(gk_frame_tx) - 1 - prop_below(&r, sizeof c1 - 1);
                    size_t o2 =
                        how == 2 ? prop_below(&r, (uint32_t)(sizeof(gk_frame_rx) - sizeof c2 + 1))
                                 : sizeof(gk_frame_rx) - 1 - prop_below(&r, sizeof c2 - 1);
                    prop_op = "init(cfg inside the instance)";
                    memcpy((unsigned char *)&txb + o1, &c1, sizeof c1);
                    memcpy((unsigned char *)&rxb + o2, &c2, sizeof c2);
                    memcpy(s1, &txb, sizeof txb);
                    memcpy(s2, &rxb, sizeof rxb);
                    PROP_STATUS(
                        gk_frame_tx_init(
                            tx,
                            (const gk_frame_tx_config *)(const void *)((unsigned char *)&txb + o1)),
                        GK_E_ALIAS);
                    sa = gk_frame_rx_init(
                        rx, (const gk_frame_rx_config *)(const void *)((unsigned char *)&rxb + o2));
                    PROP_STATUS(sa, GK_E_ALIAS);
                    PROP_CHECK(memcmp(s1, &txb, sizeof txb) == 0);
                    PROP_CHECK(memcmp(s2, &rxb, sizeof rxb) == 0);
                    *tx = savedt;
                    *rx = savedr;
                }
            }
        }
        prop_count(t, sa);
        same_tx(tx, &txt);
        same_rx(rx, &rxt);
        same_model(rx, &m);
    }
}

static void test_frame_twin_sequences(void)
{
    prop_tally t = {0, 0, 0, 0};
    char extra[220];
    long per = prop_calls / 4 > 0 ? prop_calls / 4 : 1;
    int k;
    n_delivered = n_counter_err = n_lost_frames = n_lost_time = 0;
    for (k = 0; k < 4; k++) run_sequence(0xF4A3E000u + (uint64_t)k, per, &t);
    snprintf(extra, sizeof extra,
             "in 4 sequences of %ld; %ld frames through the counter check, %ld counter errors; "
             "lost frames reported: %ld by counter, %ld with deadlines (long gaps)",
             per, n_delivered, n_counter_err, n_lost_frames, n_lost_time);
    prop_report("frame tx/rx", &t, extra);
}

/* Regression (float fuzz run): a value at or just beyond a signal's end packs to the end raw
 * value (saturated beyond it), never wraps. In float, FM f1 = 134217.727 Hz (raw 2^27 - 1)
 * reads back as 134217.734 and re-packed to raw 0 (f1 = 0 Hz) with GK_OK. */
static void test_pack_at_the_signal_ends(void)
{
    /* raw limits per data type and signal (frame.h table) */
    static const long lim[5][2][2] = {{{-8388608L, 8388607L}, {-8388608L, 8388607L}},
                                      {{0L, 134217727L}, {-1048576L, 1048575L}},
                                      {{-8388608L, 8388607L}, {-1048576L, 1048575L}},
                                      {{-8388608L, 8388607L}, {-8388608L, 8388607L}},
                                      {{-8388608L, 8388607L}, {-8388608L, 8388607L}}};
    gk_frame_tx tx;
    gk_frame_tx_config tc;
    int type, sig, end, k;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_tx_config_default(&tc));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_tx_init(&tx, &tc));
    for (type = 0; type < 5; type++)
        for (sig = 0; sig < 2; sig++)
            for (end = 0; end < 2; end++)
                for (k = 0; k < 3; k++) {
                    gk_real mn, mx, sc, v, a, b;
                    gk_can_frame f;
                    gk_frame_data d;
                    gk_status st;
                    long want = lim[type][sig][end], got;
                    char msg[120];
                    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_signal_range((gk_frame_type)type,
                                                                       (gk_frame_signal)sig, &mn,
                                                                       &mx, &sc));
                    v = end ? mx : mn;
                    /* the end itself, one LSB beyond, far beyond */
                    if (k == 1) v = end ? v + sc : v - sc;
                    if (k == 2) v = end ? v * GK_R(2.0) + GK_R(1.0) : v * GK_R(2.0) - GK_R(1.0);
                    a = sig == 0 ? v : GK_R(0.0);
                    b = sig == 1 ? v : GK_R(0.0);
                    st = gk_frame_pack(&tx, (gk_frame_type)type, a, b, 0, &f);
                    TEST_ASSERT_TRUE(st == GK_OK || st == GK_W_SATURATED);
                    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_unpack(NULL, &f, &d));
                    got = sig == 0 ? (long)d.raw_a : (long)d.raw_b;
                    snprintf(msg, sizeof msg, "type %d signal %d %s%s: raw %ld, expected %ld", type,
                             sig, end ? "max" : "min",
                             k == 0 ? "" : (k == 1 ? " + 1 LSB" : " far beyond"), got, want);
                    /* the end value itself may round one LSB inward in float */
                    if (k == 0 && GK_REAL_IS_FLOAT)
                        TEST_ASSERT_TRUE_MESSAGE(labs(got - want) <= 1L + labs(want) / (1L << 21),
                                                 msg);
                    else
                        TEST_ASSERT_EQUAL_INT_MESSAGE((int)want, (int)got, msg);
                    if (k == 2) TEST_ASSERT_EQUAL_INT_MESSAGE(GK_W_SATURATED, st, msg);
                }
}

int main(int argc, char **argv)
{
    prop_parse_count(argc, argv);
    UNITY_BEGIN();
    RUN_TEST(test_frame_twin_sequences);
    RUN_TEST(test_pack_at_the_signal_ends);
    return UNITY_END();
}
