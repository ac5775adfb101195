/* test_frame.c - CAN frame codec: CRC-8/SAE-J1850, layout, scaling, saturation,
 * end-to-end checks (ID, DLC, CRC, counter) and bit-flip detection. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gyrokit/frame.h"
#include "unity.h"

void setUp(void) {}
void tearDown(void) {}

/* Transmitter with the default configuration. */
static gk_status tx_init(gk_frame_tx *tx)
{
    gk_frame_tx_config c;
    (void)gk_frame_tx_config_default(&c);
    return gk_frame_tx_init(tx, &c);
}

/* Receiver with the default configuration but max_delta. */
static gk_status rx_init(gk_frame_rx *rx, uint8_t max_delta)
{
    gk_frame_rx_config c;
    (void)gk_frame_rx_config_default(&c);
    c.max_delta = max_delta;
    return gk_frame_rx_init(rx, &c);
}

/* Tolerance of a decoded value: half an LSB from rounding, plus in the float
 * build the float error of value/scale and raw*scale (|raw| < 2^24, so one
 * float ulp of the quotient can move the rounding by one LSB): 1.5 LSB. */
#if GK_REAL_IS_FLOAT
#define LSB_TOL 1.5
#else
#define LSB_TOL 0.5000001
#endif

static gk_can_frame make_frame(gk_frame_type type, double a, double b)
{
    gk_frame_tx tx;
    gk_can_frame f;
    memset(&f, 0, sizeof f);
    TEST_ASSERT_EQUAL_INT(GK_OK, tx_init(&tx));
    TEST_ASSERT_TRUE(gk_frame_pack(&tx, type, (gk_real)a, (gk_real)b, 0u, &f) >= 0);
    return f;
}

/* Bitwise CRC-8H2F register update (MSB first, poly 0x2F): the definition, independent of
 * the library's table. */
static uint8_t ref_update(uint8_t crc, uint8_t byte)
{
    int i;
    crc = (uint8_t)(crc ^ byte);
    for (i = 0; i < 8; ++i) {
        crc = (crc & 0x80u) ? (uint8_t)((uint8_t)(crc << 1) ^ 0x2Fu) : (uint8_t)(crc << 1);
    }
    return crc;
}

static void test_crc_published_check_value(void)
{
    /* CRC-8/AUTOSAR (8H2F) catalogue check value: "123456789" -> 0xDF. */
    const uint8_t msg[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
    TEST_ASSERT_EQUAL_HEX8(0xDF, gk_crc8_h2f(msg, 9u));
    TEST_ASSERT_EQUAL_HEX8(0x00, gk_crc8_h2f(NULL, 3u));
}

static void test_crc_autosar_vectors(void)
{
    /* Test vectors of the AUTOSAR CRC library specification for CRC8H2F (start 0xFF,
     * final xor 0xFF); also given by the autosar-e2e package in host_tests/py. */
    const uint8_t v1[] = {0x00, 0x00, 0x00, 0x00};
    const uint8_t v2[] = {0xF2, 0x01, 0x83};
    const uint8_t v3[] = {0x0F, 0xAA, 0x00, 0x55};
    const uint8_t v4[] = {0x00, 0xFF, 0x55, 0x11};
    const uint8_t v5[] = {0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF};
    const uint8_t v6[] = {0x92, 0x6B, 0x55};
    const uint8_t v7[] = {0xFF, 0xFF, 0xFF, 0xFF};
    TEST_ASSERT_EQUAL_HEX8(0x12, gk_crc8_h2f(v1, 4u));
    TEST_ASSERT_EQUAL_HEX8(0xC2, gk_crc8_h2f(v2, 3u));
    TEST_ASSERT_EQUAL_HEX8(0xC6, gk_crc8_h2f(v3, 4u));
    TEST_ASSERT_EQUAL_HEX8(0x77, gk_crc8_h2f(v4, 4u));
    TEST_ASSERT_EQUAL_HEX8(0x11, gk_crc8_h2f(v5, 9u));
    TEST_ASSERT_EQUAL_HEX8(0x33, gk_crc8_h2f(v6, 3u));
    TEST_ASSERT_EQUAL_HEX8(0x6C, gk_crc8_h2f(v7, 4u));
    /* empty message: init 0xFF xor 0xFF */
    TEST_ASSERT_EQUAL_HEX8(0x00, gk_crc8_h2f(v1, 0u));
}

static void test_crc_table_exhaustive(void)
{
    /* The table-driven CRC against the bitwise definition for every register state and
     * every byte: a first byte p brings the register from 0xFF to state s (one byte maps the
     * 256 states one-to-one), the second byte b is the one under test. 65536 cases. */
    int s, b, hit = 0;
    uint8_t prefix_of[256];
    int p;
    for (p = 0; p < 256; ++p) {
        prefix_of[ref_update(0xFFu, (uint8_t)p)] = (uint8_t)p;
    }
    for (s = 0; s < 256; ++s) {
        TEST_ASSERT_EQUAL_HEX8(s, ref_update(0xFFu, prefix_of[s]));
        for (b = 0; b < 256; ++b) {
            uint8_t m[2];
            m[0] = prefix_of[s];
            m[1] = (uint8_t)b;
            TEST_ASSERT_EQUAL_HEX8((uint8_t)(ref_update((uint8_t)s, (uint8_t)b) ^ 0xFFu),
                                   gk_crc8_h2f(m, 2u));
            hit++;
        }
    }
    TEST_ASSERT_EQUAL_INT(65536, hit);
}

static void test_frame_crc_covers_payload_and_data_id(void)
{
    /* gk_frame_crc == CRC-8H2F over data[1..7] followed by the data ID byte */
    uint8_t d[8] = {0, 1, 2, 3, 4, 5, 6, 7};
    uint8_t seq[8] = {1, 2, 3, 4, 5, 6, 7, 0x13};
    TEST_ASSERT_EQUAL_HEX8(gk_crc8_h2f(seq, 8u), gk_frame_crc(d, 0x13u));
    d[0] = 0xAB; /* byte 0 (the CRC itself) is not covered */
    TEST_ASSERT_EQUAL_HEX8(gk_crc8_h2f(seq, 8u), gk_frame_crc(d, 0x13u));
    TEST_ASSERT_TRUE(gk_frame_crc(d, 0x13u) != gk_frame_crc(d, 0x14u));
    TEST_ASSERT_EQUAL_HEX8(0x20, gk_frame_default_data_id(GK_FRAME_TFG_RATE, 0u));
    TEST_ASSERT_EQUAL_HEX8(0x26, gk_frame_default_data_id(GK_FRAME_TFG_RATE, 1u));
    TEST_ASSERT_EQUAL_HEX8(0xDE, gk_frame_default_data_id(GK_FRAME_STATUS, 15u)); /* C0^1E */
    TEST_ASSERT_EQUAL_HEX8(0x00, gk_frame_default_data_id(GK_FRAME_TYPE_COUNT, 0u));
    TEST_ASSERT_EQUAL_HEX8(0x00, gk_frame_default_data_id(GK_FRAME_TFG_RATE, 16u));
}

static void test_ids_and_types(void)
{
    gk_frame_type t;
    TEST_ASSERT_EQUAL_HEX32(0x110u, gk_frame_id(GK_FRAME_TFG_RATE));
    TEST_ASSERT_EQUAL_HEX32(0x120u, gk_frame_id(GK_FRAME_FM_FREQ));
    TEST_ASSERT_EQUAL_HEX32(0x121u, gk_frame_id(GK_FRAME_FM_RATE));
    TEST_ASSERT_EQUAL_HEX32(0x130u, gk_frame_id(GK_FRAME_CVG_WAVE));
    TEST_ASSERT_EQUAL_HEX32(0x131u, gk_frame_id(GK_FRAME_CVG_AMP));
    TEST_ASSERT_EQUAL_HEX32(0x1F0u, gk_frame_id(GK_FRAME_STATUS));
    TEST_ASSERT_EQUAL_HEX32(0u, gk_frame_id(GK_FRAME_TYPE_COUNT));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_type_of(0x131u, &t));
    TEST_ASSERT_EQUAL_INT(GK_FRAME_CVG_AMP, t);
    TEST_ASSERT_EQUAL_INT(GK_E_ID, gk_frame_type_of(0x111u, &t));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_frame_type_of(0x110u, NULL));
}

static void test_layout_known_bits(void)
{
    /* TFG rate 1.0 deg/s -> raw 10000 = 0x002710 little-endian in bytes 2..4;
     * quadrature -0.0001 deg/s -> raw -1 = 0xFFFFFF in bytes 5..7. */
    gk_frame_tx tx;
    gk_can_frame f;
    const uint8_t expect[7] = {0x00, 0x10, 0x27, 0x00, 0xFF, 0xFF, 0xFF};
    TEST_ASSERT_EQUAL_INT(GK_OK, tx_init(&tx));
    TEST_ASSERT_EQUAL_INT(GK_OK,
                          gk_frame_pack(&tx, GK_FRAME_TFG_RATE, GK_R(1.0), GK_R(-0.0001), 0u, &f));
    TEST_ASSERT_EQUAL_HEX32(0x110u, f.id);
    TEST_ASSERT_EQUAL_UINT(8u, f.dlc);
    TEST_ASSERT_EQUAL_UINT(0u, f.extended);
    TEST_ASSERT_EQUAL_HEX8_ARRAY(expect, &f.data[1], 7);
    TEST_ASSERT_EQUAL_HEX8(gk_frame_crc(f.data, 0x20u), f.data[0]); /* counter 0 -> ID 0x20 */
    /* second frame: counter 1 in the low nibble of byte 1, WARN flag (bit 14) in the high one */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_pack(&tx, GK_FRAME_TFG_RATE, GK_R(1.0), GK_R(-0.0001),
                                               GK_FRAME_FLAG_WARN, &f));
    TEST_ASSERT_EQUAL_HEX8(0x41, f.data[1]);
}

static void test_status_layout_and_roundtrip(void)
{
    gk_frame_tx tx;
    gk_frame_rx rx;
    gk_can_frame f;
    gk_frame_status st, got;
    memset(&st, 0, sizeof st);
    st.source = GK_FRAME_SRC_FM;
    st.last_status = (int8_t)GK_E_CRITICAL;
    st.cond = GK_FRAME_COND_CRITICAL | GK_FRAME_COND_DEAD_ZONE;
    st.err_count = 0x1234u;
    st.warn_count = 0xFFFFu;
    TEST_ASSERT_EQUAL_INT(GK_OK, tx_init(&tx));
    TEST_ASSERT_EQUAL_INT(GK_OK, rx_init(&rx, 7u));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_pack_status(&tx, &st, &f));
    TEST_ASSERT_EQUAL_HEX32(0x1F0u, f.id);
    TEST_ASSERT_EQUAL_HEX8(0x20, f.data[1]); /* source 2, counter 0 */
    TEST_ASSERT_EQUAL_HEX8(0xF7, f.data[2]); /* -9 as int8 */
    TEST_ASSERT_EQUAL_HEX8(0x06, f.data[3]);
    TEST_ASSERT_EQUAL_HEX8(0x34, f.data[4]);
    TEST_ASSERT_EQUAL_HEX8(0x12, f.data[5]);
    TEST_ASSERT_EQUAL_HEX8(0xFF, f.data[6]);
    TEST_ASSERT_EQUAL_HEX8(0xFF, f.data[7]);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_unpack_status(&rx, &f, &got));
    TEST_ASSERT_EQUAL_UINT(GK_FRAME_SRC_FM, got.source);
    TEST_ASSERT_EQUAL_INT(GK_E_CRITICAL, got.last_status);
    TEST_ASSERT_EQUAL_HEX8(st.cond, got.cond);
    TEST_ASSERT_EQUAL_UINT(0x1234u, got.err_count);
    TEST_ASSERT_EQUAL_UINT(0xFFFFu, got.warn_count);
    /* a status frame is not a data frame and vice versa */
    {
        gk_frame_data d;
        gk_can_frame g = make_frame(GK_FRAME_TFG_RATE, 1.0, 2.0);
        TEST_ASSERT_EQUAL_INT(GK_E_ID, gk_frame_unpack(NULL, &f, &d));
        TEST_ASSERT_EQUAL_INT(GK_E_ID, gk_frame_unpack_status(NULL, &g, &got));
    }
    /* reserved condition bit and source > 15 are rejected by pack */
    st.cond = 0x80u; /* bit 31 */
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_frame_pack_status(&tx, &st, &f));
    st.cond = 0x10u; /* bit 28 (no status maps to it) */
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_frame_pack_status(&tx, &st, &f));
    st.cond = 0x6Fu; /* every defined bit */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_pack_status(&tx, &st, &f));
    st.cond = 0u;
    st.source = 16u;
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_frame_pack_status(&tx, &st, &f));
}

static void roundtrip_one(gk_frame_type type, double a, double b)
{
    gk_frame_tx tx;
    gk_can_frame f;
    gk_frame_data d;
    gk_real mn, mx, sc;
    char msg[96];
    TEST_ASSERT_EQUAL_INT(GK_OK, tx_init(&tx));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_pack(&tx, type, (gk_real)a, (gk_real)b, 0u, &f));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_unpack(NULL, &f, &d));
    TEST_ASSERT_EQUAL_INT(type, d.type);
    TEST_ASSERT_EQUAL_UINT(0u, d.flags);
    snprintf(msg, sizeof msg, "type %d a=%.9g b=%.9g", (int)type, a, b);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_signal_range(type, 0, &mn, &mx, &sc));
    TEST_ASSERT_DOUBLE_WITHIN_MESSAGE(LSB_TOL * (double)sc, a, (double)d.a, msg);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_signal_range(type, 1, &mn, &mx, &sc));
    TEST_ASSERT_DOUBLE_WITHIN_MESSAGE(LSB_TOL * (double)sc, b, (double)d.b, msg);
}

static void test_roundtrip_every_type(void)
{
    roundtrip_one(GK_FRAME_TFG_RATE, 100.0, -3.25);
    roundtrip_one(GK_FRAME_TFG_RATE, -800.12345, 0.00004);
    roundtrip_one(GK_FRAME_FM_FREQ, 10000.123, 0.55555);
    roundtrip_one(GK_FRAME_FM_FREQ, 0.0, -10.0);
    roundtrip_one(GK_FRAME_FM_RATE, -2500.5, 4.123456);
    roundtrip_one(GK_FRAME_CVG_WAVE, 179.9999, -45.5);
    roundtrip_one(GK_FRAME_CVG_AMP, 1.0, -0.000123);
}

static void test_ranges_documented(void)
{
    gk_real mn, mx, sc;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_signal_range(GK_FRAME_TFG_RATE, 0, &mn, &mx, &sc));
    TEST_ASSERT_DOUBLE_WITHIN(1e-3, -838.8608, (double)mn);
    TEST_ASSERT_DOUBLE_WITHIN(1e-3, 838.8607, (double)mx);
    /* FM f1: uint27 at 1 mHz, 0 .. 134217.727 Hz (covers 1 kHz .. 100 kHz devices) */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_signal_range(GK_FRAME_FM_FREQ, 0, &mn, &mx, &sc));
    TEST_ASSERT_DOUBLE_WITHIN(1e-9, 0.0, (double)mn);
    TEST_ASSERT_DOUBLE_WITHIN(2e-2, 134217.727, (double)mx);
    TEST_ASSERT_DOUBLE_WITHIN(1e-9, 0.001, (double)sc);
    /* split in both FM frames: int21 at 1e-5 Hz, -10.48576 .. 10.48575 Hz */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_signal_range(GK_FRAME_FM_FREQ, 1, &mn, &mx, &sc));
    TEST_ASSERT_DOUBLE_WITHIN(1e-6, -10.48576, (double)mn);
    TEST_ASSERT_DOUBLE_WITHIN(1e-6, 10.48575, (double)mx);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_signal_range(GK_FRAME_FM_RATE, 1, &mn, &mx, &sc));
    TEST_ASSERT_DOUBLE_WITHIN(1e-6, 10.48575, (double)mx);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_signal_range(GK_FRAME_FM_RATE, 0, &mn, &mx, &sc));
    TEST_ASSERT_DOUBLE_WITHIN(1e-3, 8388.607, (double)mx);
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_frame_signal_range(GK_FRAME_STATUS, 0, &mn, &mx, &sc));
    TEST_ASSERT_EQUAL_INT(
        GK_E_RANGE, gk_frame_signal_range(GK_FRAME_TFG_RATE, (gk_frame_signal)2, &mn, &mx, &sc));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_frame_signal_range(GK_FRAME_TFG_RATE, 0, NULL, &mx, &sc));
}

static void test_saturation_clamps_and_flags(void)
{
    gk_frame_tx tx;
    gk_can_frame f;
    gk_frame_data d;
    TEST_ASSERT_EQUAL_INT(GK_OK, tx_init(&tx));
    /* 1000 deg/s is above the +838.8607 deg/s range: clamped to raw 0x7FFFFF, SAT_A set */
    TEST_ASSERT_EQUAL_INT(GK_W_SATURATED,
                          gk_frame_pack(&tx, GK_FRAME_TFG_RATE, GK_R(1000.0), GK_R(5.0), 0u, &f));
    TEST_ASSERT_EQUAL_HEX8(0xFF, f.data[2]);
    TEST_ASSERT_EQUAL_HEX8(0xFF, f.data[3]);
    TEST_ASSERT_EQUAL_HEX8(0x7F, f.data[4]);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_unpack(NULL, &f, &d));
    TEST_ASSERT_EQUAL_HEX8(GK_FRAME_FLAG_SAT_A, d.flags);
    TEST_ASSERT_DOUBLE_WITHIN(1e-3, 838.8607, (double)d.a);
    /* huge negative quadrature: raw 0x800000, SAT_B, and the caller's ERR flag kept */
    TEST_ASSERT_EQUAL_INT(GK_W_SATURATED, gk_frame_pack(&tx, GK_FRAME_TFG_RATE, GK_R(0.0),
                                                        GK_R(-1e30), GK_FRAME_FLAG_ERR, &f));
    TEST_ASSERT_EQUAL_HEX8(0x00, f.data[5]);
    TEST_ASSERT_EQUAL_HEX8(0x00, f.data[6]);
    TEST_ASSERT_EQUAL_HEX8(0x80, f.data[7]);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_unpack(NULL, &f, &d));
    TEST_ASSERT_EQUAL_HEX8(GK_FRAME_FLAG_SAT_B | GK_FRAME_FLAG_ERR, d.flags);
    TEST_ASSERT_DOUBLE_WITHIN(1e-3, -838.8608, (double)d.b);
    /* unsigned FM frequency below 0 clamps to 0; a split above 10.48575 Hz clamps */
    TEST_ASSERT_EQUAL_INT(GK_W_SATURATED,
                          gk_frame_pack(&tx, GK_FRAME_FM_FREQ, GK_R(-1.0), GK_R(20.0), 0u, &f));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_unpack(NULL, &f, &d));
    TEST_ASSERT_EQUAL_HEX8(GK_FRAME_FLAG_SAT_A | GK_FRAME_FLAG_SAT_B, d.flags);
    TEST_ASSERT_DOUBLE_WITHIN(1e-9, 0.0, (double)d.a);
    TEST_ASSERT_EQUAL_INT(1048575, d.raw_b);
#if !GK_REAL_IS_FLOAT
    /* exact limits in double: in range, not saturated (838.8607/1e-4 rounds to 8388607) */
    TEST_ASSERT_EQUAL_INT(GK_OK,
                          gk_frame_pack(&tx, GK_FRAME_TFG_RATE, 838.8607, -838.8608, 0u, &f));
    /* half an LSB beyond the top rounds to 8388608 -> clamped */
    TEST_ASSERT_EQUAL_INT(GK_W_SATURATED,
                          gk_frame_pack(&tx, GK_FRAME_TFG_RATE, 838.86076, 0.0, 0u, &f));
#endif
}

static void test_pack_rejects_bad_input(void)
{
    gk_frame_tx tx;
    gk_can_frame f;
    gk_frame_tx bad;
    memset(&bad, 0, sizeof bad);
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, tx_init(NULL));
    TEST_ASSERT_EQUAL_INT(GK_OK, tx_init(&tx));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_frame_pack(NULL, GK_FRAME_TFG_RATE, 0, 0, 0u, &f));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_frame_pack(&tx, GK_FRAME_TFG_RATE, 0, 0, 0u, NULL));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_frame_pack(&bad, GK_FRAME_TFG_RATE, 0, 0, 0u, &f));
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID,
                          gk_frame_pack(&tx, GK_FRAME_TFG_RATE, (gk_real)NAN, 0, 0u, &f));
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID,
                          gk_frame_pack(&tx, GK_FRAME_TFG_RATE, 0, (gk_real)INFINITY, 0u, &f));
    /* an enum argument that is not one of the data types is a range error, not an invalid real */
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_frame_pack(&tx, GK_FRAME_STATUS, 0, 0, 0u, &f));
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_frame_pack(&tx, GK_FRAME_TYPE_COUNT, 0, 0, 0u, &f));
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_frame_pack(&tx, (gk_frame_type)-1, 0, 0, 0u, &f));
    /* range is checked before the values: a bad type with a NaN value is GK_E_RANGE */
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_frame_pack(&tx, GK_FRAME_STATUS, (gk_real)NAN, 0, 0u, &f));
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE,
                          gk_frame_pack(&tx, GK_FRAME_TFG_RATE, 0, 0, GK_FRAME_FLAG_SAT_A, &f));
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_frame_pack(&tx, GK_FRAME_TFG_RATE, 0, 0, 0x10u, &f));
    /* the rejected calls did not advance the counter: the next frame has counter 0 */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_pack(&tx, GK_FRAME_TFG_RATE, 0, 0, 0u, &f));
    TEST_ASSERT_EQUAL_HEX8(0x00, f.data[1] & 0x0F);
}

static void test_unpack_distinct_codes(void)
{
    gk_can_frame good = make_frame(GK_FRAME_CVG_WAVE, 12.5, -1.0);
    gk_can_frame f;
    gk_frame_data d;
    gk_frame_rx rx, bad;
    memset(&bad, 0, sizeof bad);
    TEST_ASSERT_EQUAL_INT(GK_OK, rx_init(&rx, 7u));
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, rx_init(&rx, 1u));
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, rx_init(&rx, 16u));
    TEST_ASSERT_EQUAL_INT(GK_OK, rx_init(&rx, 7u));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_frame_unpack(&rx, NULL, &d));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_frame_unpack(&rx, &good, NULL));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_frame_unpack(&bad, &good, &d));
    f = good;
    f.id = 0x111u;
    TEST_ASSERT_EQUAL_INT(GK_E_ID, gk_frame_unpack(&rx, &f, &d));
    f = good;
    f.extended = 1u;
    TEST_ASSERT_EQUAL_INT(GK_E_ID, gk_frame_unpack(&rx, &f, &d));
    f = good;
    f.dlc = 7u;
    TEST_ASSERT_EQUAL_INT(GK_E_DLC, gk_frame_unpack(&rx, &f, &d));
    f.dlc = 0u;
    TEST_ASSERT_EQUAL_INT(GK_E_DLC, gk_frame_unpack(&rx, &f, &d));
    f = good;
    f.data[0] ^= 0x01u;
    TEST_ASSERT_EQUAL_INT(GK_E_CRC, gk_frame_unpack(&rx, &f, &d));
    /* a valid frame copied onto another known ID fails the CRC (data ID = CAN ID) */
    f = good;
    f.id = 0x131u;
    TEST_ASSERT_EQUAL_INT(GK_E_CRC, gk_frame_unpack(&rx, &f, &d));
    /* the rejections left rx untouched: the good frame is still the first one */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_unpack(&rx, &good, &d));
    TEST_ASSERT_EQUAL_INT(GK_E2E_INITIAL, rx.e2e);
    TEST_ASSERT_EQUAL_INT(GK_E_COUNTER, gk_frame_unpack(&rx, &good, &d));
    TEST_ASSERT_EQUAL_INT(GK_E2E_REPEATED, rx.e2e);
    /* on a counter error the intact frame is still decoded */
    TEST_ASSERT_DOUBLE_WITHIN(1e-3, 12.5, (double)d.a);
}

/* Send 40 frames through the sequence `order` (indices of transmitted frames)
 * and count the receiver's verdicts. */
static void run_sequence(const int *order, int n, int *ok, int *lost, int *rep, int *reord)
{
    gk_frame_tx tx;
    gk_frame_rx rx;
    gk_can_frame frames[40];
    gk_frame_data d;
    int i;
    TEST_ASSERT_EQUAL_INT(GK_OK, tx_init(&tx));
    TEST_ASSERT_EQUAL_INT(GK_OK, rx_init(&rx, 7u));
    for (i = 0; i < 40; ++i) {
        TEST_ASSERT_EQUAL_INT(GK_OK,
                              gk_frame_pack(&tx, GK_FRAME_FM_RATE, (gk_real)i, 0, 0u, &frames[i]));
    }
    *ok = *lost = *rep = *reord = 0;
    for (i = 0; i < n; ++i) {
        gk_status s = gk_frame_unpack(&rx, &frames[order[i]], &d);
        TEST_ASSERT_TRUE(s == GK_OK || s == GK_E_COUNTER);
        switch (rx.e2e) {
        case GK_E2E_INITIAL:
        case GK_E2E_OK:
            (*ok)++;
            TEST_ASSERT_EQUAL_INT(GK_OK, s);
            break;
        case GK_E2E_OKSOMELOST:
            *lost += rx.lost;
            TEST_ASSERT_EQUAL_INT(GK_E_COUNTER, s);
            break;
        case GK_E2E_REPEATED:
            (*rep)++;
            TEST_ASSERT_EQUAL_INT(GK_E_COUNTER, s);
            break;
        case GK_E2E_WRONGSEQUENCE:
            (*reord)++;
            TEST_ASSERT_EQUAL_INT(GK_E_COUNTER, s);
            break;
        default:
            TEST_FAIL();
        }
    }
}

static void test_counter_in_sequence_with_wrap(void)
{
    int order[40], i, ok, lost, rep, reord;
    for (i = 0; i < 40; ++i) order[i] = i; /* counter wraps 15 -> 0 twice */
    run_sequence(order, 40, &ok, &lost, &rep, &reord);
    TEST_ASSERT_EQUAL_INT(40, ok);
    TEST_ASSERT_EQUAL_INT(0, lost + rep + reord);
}

static void test_counter_lost_repeated_reordered(void)
{
    int ok, lost, rep, reord;
    /* 3 lost (4,5,6), 0..3 fine */
    const int lost3[] = {0, 1, 2, 3, 7, 8};
    /* 2 repeated */
    const int repeated[] = {0, 1, 1, 2, 2, 3};
    /* swap of 2 and 3: 3 arrives early (1 lost at that moment), 2 is then older */
    const int swapped[] = {0, 1, 3, 2, 4, 5};
    /* a loss across the wrap: 14 -> 17 (counters 14 -> 1) */
    const int wraplost[] = {13, 14, 17, 18};
    run_sequence(lost3, 6, &ok, &lost, &rep, &reord);
    TEST_ASSERT_EQUAL_INT(5, ok);
    TEST_ASSERT_EQUAL_INT(3, lost);
    TEST_ASSERT_EQUAL_INT(0, rep + reord);
    run_sequence(repeated, 6, &ok, &lost, &rep, &reord);
    TEST_ASSERT_EQUAL_INT(4, ok);
    TEST_ASSERT_EQUAL_INT(2, rep);
    TEST_ASSERT_EQUAL_INT(0, lost + reord);
    run_sequence(swapped, 6, &ok, &lost, &rep, &reord);
    TEST_ASSERT_EQUAL_INT(1, lost);
    TEST_ASSERT_EQUAL_INT(1, reord);
    TEST_ASSERT_EQUAL_INT(0, rep);
    TEST_ASSERT_EQUAL_INT(4, ok);
    run_sequence(wraplost, 4, &ok, &lost, &rep, &reord);
    TEST_ASSERT_EQUAL_INT(2, lost);
    TEST_ASSERT_EQUAL_INT(3, ok);
}

static void test_counter_independent_per_id_and_reset(void)
{
    gk_frame_rx rx;
    TEST_ASSERT_EQUAL_INT(GK_OK, rx_init(&rx, 7u));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_rx_check(&rx, GK_FRAME_TFG_RATE, 5u));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_rx_check(&rx, GK_FRAME_STATUS, 9u));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_rx_check(&rx, GK_FRAME_TFG_RATE, 6u));
    /* max_delta 7: a jump of 8 is read as an older frame, not as 7 lost */
    TEST_ASSERT_EQUAL_INT(GK_E_COUNTER, gk_frame_rx_check(&rx, GK_FRAME_TFG_RATE, 14u));
    TEST_ASSERT_EQUAL_INT(GK_E2E_WRONGSEQUENCE, rx.e2e);
    TEST_ASSERT_EQUAL_INT(GK_E_COUNTER, gk_frame_rx_check(&rx, GK_FRAME_TFG_RATE, 13u));
    TEST_ASSERT_EQUAL_INT(GK_E2E_OKSOMELOST, rx.e2e);
    TEST_ASSERT_EQUAL_UINT(6u, rx.lost);
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_frame_rx_check(&rx, GK_FRAME_TFG_RATE, 16u));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_rx_reset(&rx));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_rx_check(&rx, GK_FRAME_TFG_RATE, 2u));
    TEST_ASSERT_EQUAL_INT(GK_E2E_INITIAL, rx.e2e);
}

static gk_can_frame sample_frame(int type)
{
    gk_frame_tx tx;
    gk_can_frame f;
    gk_frame_status st = {0u, GK_FRAME_SRC_CVG, -3, GK_FRAME_COND_SATURATED, 17u, 4242u};
    TEST_ASSERT_EQUAL_INT(GK_OK, tx_init(&tx));
    if (type == (int)GK_FRAME_STATUS) {
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_pack_status(&tx, &st, &f));
    } else {
        TEST_ASSERT_TRUE(gk_frame_pack(&tx, (gk_frame_type)type, GK_R(12.34), GK_R(56.78),
                                       GK_FRAME_FLAG_WARN, &f) >= 0);
    }
    return f;
}

static gk_status unpack_any(const gk_can_frame *f)
{
    gk_frame_data d;
    gk_frame_status st;
    if (f->id == GK_FRAME_ID_STATUS) return gk_frame_unpack_status(NULL, f, &st);
    return gk_frame_unpack(NULL, f, &d);
}

static void flip(gk_can_frame *f, int bit)
{
    f->data[bit / 8] = (uint8_t)(f->data[bit / 8] ^ (1u << (bit % 8)));
}

static void test_all_1_and_2_bit_flips_detected(void)
{
    /* Every 1- and 2-bit error over the 64 bits on the wire (7 data bytes and the CRC;
     * the data ID is implicit) is detected: exhaustive. */
    int type, i, j, checked = 0;
    for (type = 0; type < (int)GK_FRAME_TYPE_COUNT; ++type) {
        gk_can_frame good = sample_frame(type);
        TEST_ASSERT_EQUAL_INT(GK_OK, unpack_any(&good));
        for (i = 0; i < 64; ++i) {
            gk_can_frame f = good;
            flip(&f, i);
            TEST_ASSERT_EQUAL_INT(GK_E_CRC, unpack_any(&f));
            checked++;
            for (j = i + 1; j < 64; ++j) {
                gk_can_frame g = f;
                flip(&g, j);
                TEST_ASSERT_EQUAL_INT(GK_E_CRC, unpack_any(&g));
                checked++;
            }
        }
    }
    TEST_ASSERT_EQUAL_INT(6 * (64 + 2016), checked);
}

static void test_3_bit_flips(void)
{
    /* All C(64,3) = 41664 3-bit patterns per frame type (exhaustive): CRC-8H2F has Hamming
     * distance 4 at this length, so none may pass (CRC-8/SAE-J1850 would let some through). */
    int type, i, j, k;
    for (type = 0; type < (int)GK_FRAME_TYPE_COUNT; ++type) {
        gk_can_frame good = sample_frame(type);
        long undetected = 0, total = 0;
        for (i = 0; i < 64; ++i) {
            for (j = i + 1; j < 64; ++j) {
                for (k = j + 1; k < 64; ++k) {
                    gk_can_frame f = good;
                    flip(&f, i);
                    flip(&f, j);
                    flip(&f, k);
                    total++;
                    if (unpack_any(&f) == GK_OK) undetected++;
                }
            }
        }
        TEST_ASSERT_EQUAL_INT(41664, total);
        TEST_ASSERT_EQUAL_INT(0, undetected);
    }
}

static void test_fm_freq_integer_path_100khz(void)
{
    /* 100 kHz at 1 mHz and a 1e-5 Hz split, exact in both real types (no gk_real on the way):
     * f1 = 99999.999 Hz -> raw 99999999 = 0x05F5E0FF in bits 16..42, split -0.00001 Hz ->
     * raw -1 = 0x1FFFFF (21 bits) in bits 43..63. */
    gk_frame_tx tx;
    gk_can_frame f;
    gk_frame_data d;
    uint64_t p = 0u;
    int i;
    TEST_ASSERT_EQUAL_INT(GK_OK, tx_init(&tx));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_pack_fm_freq(&tx, 99999999u, -1, 0u, &f));
    TEST_ASSERT_EQUAL_HEX32(0x120u, f.id);
    for (i = 7; i >= 2; --i) p = (p << 8) | f.data[i];
    TEST_ASSERT_EQUAL_HEX32(99999999u, (uint32_t)(p & 0x7FFFFFFu));
    TEST_ASSERT_EQUAL_HEX32(0x1FFFFFu, (uint32_t)(p >> 27));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_unpack(NULL, &f, &d));
    TEST_ASSERT_EQUAL_INT(99999999, d.raw_a);
    TEST_ASSERT_EQUAL_INT(-1, d.raw_b);
    TEST_ASSERT_EQUAL_HEX8(0u, d.flags);
    /* 1 kHz, the smallest device frequency, and a large positive split */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_pack_fm_freq(&tx, 1000000u, 1048575, 0u, &f));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_unpack(NULL, &f, &d));
    TEST_ASSERT_EQUAL_INT(1000000, d.raw_a);
    TEST_ASSERT_EQUAL_INT(1048575, d.raw_b);
    /* beyond the ranges: clamped with the SAT flags */
    TEST_ASSERT_EQUAL_INT(
        GK_W_SATURATED, gk_frame_pack_fm_freq(&tx, 0xFFFFFFFFu, -2000000, GK_FRAME_FLAG_WARN, &f));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_unpack(NULL, &f, &d));
    TEST_ASSERT_EQUAL_INT(134217727, d.raw_a);
    TEST_ASSERT_EQUAL_INT(-1048576, d.raw_b);
    TEST_ASSERT_EQUAL_HEX8(GK_FRAME_FLAG_SAT_A | GK_FRAME_FLAG_SAT_B | GK_FRAME_FLAG_WARN, d.flags);
    /* argument checks; on error no counter advance */
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_frame_pack_fm_freq(NULL, 1u, 0, 0u, &f));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_frame_pack_fm_freq(&tx, 1u, 0, 0u, NULL));
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_frame_pack_fm_freq(&tx, 1u, 0, GK_FRAME_FLAG_SAT_A, &f));
    TEST_ASSERT_EQUAL_UINT(3u, tx.counter[GK_FRAME_FM_FREQ]);
    /* FM_RATE bits 61..63 (FM lock field) are delivered in ext */
    TEST_ASSERT_EQUAL_INT(GK_OK,
                          gk_frame_pack(&tx, GK_FRAME_FM_RATE, GK_R(1.0), GK_R(0.5), 0u, &f));
    f.data[7] = (uint8_t)(f.data[7] | 0xA0u); /* ext = 5 */
    f.data[0] = gk_frame_crc(f.data, gk_frame_default_data_id(GK_FRAME_FM_RATE, 0u));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_unpack(NULL, &f, &d));
    TEST_ASSERT_EQUAL_UINT(5u, d.ext);
    TEST_ASSERT_DOUBLE_WITHIN(1e-5, 0.5, (double)d.b);
}

/* gk_frame_pack_fm_rate: the lock field lands in bits 61..63 (byte 7, bits 5..7), the
 * signals and the CRC are those of gk_frame_pack with the same values. */
static void test_fm_rate_lock_field(void)
{
    gk_frame_tx tx, tx2;
    gk_frame_tx_config c;
    gk_can_frame f, g;
    gk_frame_data d;
    unsigned lk;
    (void)gk_frame_tx_config_default(&c);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_tx_init(&tx, &c));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_tx_init(&tx2, &c));
    for (lk = 0; lk <= 2u; ++lk) {
        TEST_ASSERT_EQUAL_INT(GK_OK,
                              gk_frame_pack_fm_rate(&tx, GK_R(123.456), GK_R(-0.25),
                                                    GK_FRAME_FLAG_WARN, (gk_frame_fm_lock)lk, &f));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_pack(&tx2, GK_FRAME_FM_RATE, GK_R(123.456),
                                                   GK_R(-0.25), GK_FRAME_FLAG_WARN, &g));
        TEST_ASSERT_EQUAL_HEX8(lk, (unsigned)(f.data[7] >> 5));
        TEST_ASSERT_EQUAL_HEX8((unsigned)(g.data[7] & 0x1Fu), (unsigned)(f.data[7] & 0x1Fu));
        TEST_ASSERT_EQUAL_MEMORY(&g.data[1], &f.data[1], 6);
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_unpack(NULL, &f, &d));
        TEST_ASSERT_EQUAL_UINT(lk, d.ext);
        TEST_ASSERT_EQUAL_HEX8(GK_FRAME_FLAG_WARN, d.flags);
        TEST_ASSERT_DOUBLE_WITHIN(1e-3, 123.456, (double)d.a);
        TEST_ASSERT_DOUBLE_WITHIN(1e-5, -0.25, (double)d.b);
    }
    /* saturation as gk_frame_pack */
    TEST_ASSERT_EQUAL_INT(
        GK_W_SATURATED, gk_frame_pack_fm_rate(&tx, GK_R(1e5), 0, 0u, GK_FRAME_FM_LOCK_LOCKED, &f));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_unpack(NULL, &f, &d));
    TEST_ASSERT_EQUAL_UINT(1u, d.ext);
    TEST_ASSERT_EQUAL_HEX8(GK_FRAME_FLAG_SAT_A, d.flags);
    /* bad lock value, NULLs, NaN: nothing written, no counter advance */
    TEST_ASSERT_EQUAL_UINT(4u, tx.counter[GK_FRAME_FM_RATE]);
    memset(&f, 0x5A, sizeof f);
    g = f;
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE,
                          gk_frame_pack_fm_rate(&tx, 1, 0, 0u, (gk_frame_fm_lock)3, &f));
    TEST_ASSERT_EQUAL_MEMORY(&g, &f, sizeof f);
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_frame_pack_fm_rate(&tx, 1, 0, GK_FRAME_FLAG_SAT_B,
                                                            GK_FRAME_FM_LOCK_LOCKED, &f));
    TEST_ASSERT_EQUAL_INT(
        GK_E_INVALID, gk_frame_pack_fm_rate(&tx, (gk_real)NAN, 0, 0u, GK_FRAME_FM_LOCK_LOCKED, &f));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL,
                          gk_frame_pack_fm_rate(NULL, 1, 0, 0u, GK_FRAME_FM_LOCK_LOCKED, &f));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL,
                          gk_frame_pack_fm_rate(&tx, 1, 0, 0u, GK_FRAME_FM_LOCK_LOCKED, NULL));
    TEST_ASSERT_EQUAL_UINT(4u, tx.counter[GK_FRAME_FM_RATE]);
}

/* Receiver with deadline monitoring of the TFG rate frame (period 1000 us). */
static void rx_init_timed(gk_frame_rx *rx)
{
    gk_frame_rx_config c;
    (void)gk_frame_rx_config_default(&c);
    c.period_us[GK_FRAME_TFG_RATE] = 1000u;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_rx_init(rx, &c));
}

static gk_status rx_at(gk_frame_rx *rx, uint32_t t_us, const gk_can_frame *f, uint32_t *late)
{
    gk_frame_data d;
    (void)gk_frame_rx_tick(rx, t_us, late);
    return gk_frame_unpack(rx, f, &d);
}

static void test_deadline_sees_16_lost_frames(void)
{
    /* 1 kHz frames; frames 1..16 lost: the counter of frame 17 is again "next" (delta 1),
     * which a counter alone reads as OK; the deadline monitor reports the gap and the lost
     * count 16 from time and counter together. The clock starts near the uint32 wrap. */
    gk_frame_tx tx;
    gk_frame_rx rx;
    gk_can_frame f[40];
    uint32_t late = 0u, t0 = 0xFFFFF000u;
    int k;
    TEST_ASSERT_EQUAL_INT(GK_OK, tx_init(&tx));
    rx_init_timed(&rx);
    for (k = 0; k < 40; ++k) {
        TEST_ASSERT_EQUAL_INT(
            GK_OK, gk_frame_pack(&tx, GK_FRAME_TFG_RATE, GK_R(1.0), GK_R(0.0), 0u, &f[k]));
    }
    TEST_ASSERT_EQUAL_INT(GK_OK, rx_at(&rx, t0, &f[0], &late));
    TEST_ASSERT_EQUAL_INT(GK_E2E_INITIAL, rx.e2e);
    /* in between: the deadline (1500 us) passes at 1501 us, then one per period */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_rx_tick(&rx, t0 + 1500u, &late));
    TEST_ASSERT_EQUAL_HEX32(0u, late);
    TEST_ASSERT_EQUAL_INT(GK_E_COUNTER, gk_frame_rx_tick(&rx, t0 + 1501u, &late));
    TEST_ASSERT_EQUAL_HEX32(1u << GK_FRAME_TFG_RATE, late);
    TEST_ASSERT_EQUAL_INT(GK_E2E_NONEWDATA, rx.status[GK_FRAME_TFG_RATE]);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_rx_tick(&rx, t0 + 2000u, &late)); /* reported once */
    TEST_ASSERT_EQUAL_INT(GK_E_COUNTER, gk_frame_rx_tick(&rx, t0 + 2600u, &late));
    TEST_ASSERT_EQUAL_UINT(2u, rx.missed[GK_FRAME_TFG_RATE]);
    /* frame 17 at 17 ms (+40 us jitter): OKSOMELOST, 16 lost */
    TEST_ASSERT_EQUAL_INT(GK_E_COUNTER, rx_at(&rx, t0 + 17040u, &f[17], &late));
    TEST_ASSERT_EQUAL_INT(GK_E2E_OKSOMELOST, rx.e2e);
    TEST_ASSERT_EQUAL_UINT(16u, rx.lost);
    TEST_ASSERT_EQUAL_UINT(0u, rx.missed[GK_FRAME_TFG_RATE]);
    /* in time again */
    TEST_ASSERT_EQUAL_INT(GK_OK, rx_at(&rx, t0 + 18000u, &f[18], &late));
    TEST_ASSERT_EQUAL_HEX32(0u, late);
    /* 3 lost (delta 4) and 19 lost (delta 4 + one turn): told apart by the time */
    TEST_ASSERT_EQUAL_INT(GK_E_COUNTER, rx_at(&rx, t0 + 22000u, &f[22], &late));
    TEST_ASSERT_EQUAL_UINT(3u, rx.lost);
    /* a late but not lost frame (1.6 periods, delta 1) is OK */
    TEST_ASSERT_EQUAL_INT(GK_OK, rx_at(&rx, t0 + 23600u, &f[23], &late));
    TEST_ASSERT_EQUAL_INT(GK_E2E_OK, rx.e2e);
    /* without a period (status frame) nothing is monitored */
    TEST_ASSERT_EQUAL_INT(0u, rx.period_us[GK_FRAME_STATUS]);
}

static void test_deadline_config_checks(void)
{
    gk_frame_rx_config c;
    gk_frame_rx rx;
    uint32_t late = 7u;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_rx_config_default(&c));
    TEST_ASSERT_EQUAL_UINT(50u, c.late_pct);
    c.late_pct = 0u;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_frame_rx_init(&rx, &c));
    c.late_pct = 101u;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_frame_rx_init(&rx, &c));
    c.late_pct = 100u;
    c.period_us[GK_FRAME_STATUS] = GK_FRAME_PERIOD_MAX_US + 1u;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_frame_rx_init(&rx, &c));
    c.period_us[GK_FRAME_STATUS] = GK_FRAME_PERIOD_MAX_US;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_rx_init(&rx, &c));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_frame_rx_tick(NULL, 0u, &late));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_frame_rx_tick(&rx, 0u, NULL));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_rx_tick(&rx, 0u, &late));
    TEST_ASSERT_EQUAL_HEX32(0u, late);
    rx.magic = 0u;
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_frame_rx_tick(&rx, 0u, &late));
}

static void test_config_defaults(void)
{
    gk_frame_tx_config tc;
    gk_frame_rx_config rc;
    memset(&tc, 0xA5, sizeof tc);
    memset(&rc, 0xA5, sizeof rc);
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_frame_tx_config_default(NULL));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_frame_rx_config_default(NULL));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_tx_config_default(&tc));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_rx_config_default(&rc));
    TEST_ASSERT_EQUAL_INT(GK_FRAME_PROFILE_NATIVE, tc.profile);
    TEST_ASSERT_EQUAL_UINT(0u, tc.counter_start);
    TEST_ASSERT_EQUAL_INT(GK_FRAME_PROFILE_NATIVE, rc.profile);
    TEST_ASSERT_EQUAL_UINT(7u, rc.max_delta);
}

/* A rejected init leaves every byte of the instance as it was. */
static void test_tx_init_all_or_nothing(void)
{
    gk_frame_tx tx, ref;
    gk_frame_tx_config c;
    gk_can_frame f;
    union {
        gk_frame_tx tx;
        gk_frame_tx_config cfg;
    } u;
    memset(&tx, 0x5A, sizeof tx);
    ref = tx;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_tx_config_default(&c));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_frame_tx_init(NULL, &c));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_frame_tx_init(&tx, NULL));
    c.counter_start = 16u;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_frame_tx_init(&tx, &c));
    TEST_ASSERT_EQUAL_MEMORY(&ref, &tx, sizeof tx);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_tx_config_default(&c));
    c.profile = (gk_frame_profile)1;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_frame_tx_init(&tx, &c));
    TEST_ASSERT_EQUAL_MEMORY(&ref, &tx, sizeof tx);
    /* never initialised: processing and reset refuse */
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_frame_tx_reset(&tx));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_frame_tx_reset(NULL));
    /* a config stored in the instance's own storage (a reused pool) is refused untouched */
    memset(&u, 0, sizeof u);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_tx_config_default(&u.cfg));
    {
        unsigned char before[sizeof u];
        memcpy(before, &u, sizeof u);
        TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_frame_tx_init(&u.tx, &u.cfg));
        TEST_ASSERT_EQUAL_MEMORY(before, &u, sizeof u);
    }
    /* counter_start: the first frame of every type carries it, and reset returns to it */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_tx_config_default(&c));
    c.counter_start = 14u;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_tx_init(&tx, &c));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_pack(&tx, GK_FRAME_TFG_RATE, 1, 2, 0u, &f));
    TEST_ASSERT_EQUAL_HEX8(0x0E, f.data[1] & 0x0Fu);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_pack(&tx, GK_FRAME_TFG_RATE, 1, 2, 0u, &f));
    TEST_ASSERT_EQUAL_HEX8(0x0F, f.data[1] & 0x0Fu);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_pack(&tx, GK_FRAME_TFG_RATE, 1, 2, 0u, &f));
    TEST_ASSERT_EQUAL_HEX8(0x00, f.data[1] & 0x0Fu);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_pack(&tx, GK_FRAME_CVG_AMP, 1, 2, 0u, &f));
    TEST_ASSERT_EQUAL_HEX8(0x0E, f.data[1] & 0x0Fu);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_tx_reset(&tx));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_pack(&tx, GK_FRAME_TFG_RATE, 1, 2, 0u, &f));
    TEST_ASSERT_EQUAL_HEX8(0x0E, f.data[1] & 0x0Fu);
    /* a corrupted field init validated is caught by processing */
    ref = tx;
    tx.counter_start = 200u;
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_frame_pack(&tx, GK_FRAME_TFG_RATE, 1, 2, 0u, &f));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_frame_tx_reset(&tx));
    tx = ref;
    tx.profile = 7u;
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_frame_pack(&tx, GK_FRAME_TFG_RATE, 1, 2, 0u, &f));
}

static void test_rx_init_all_or_nothing(void)
{
    gk_frame_rx rx, ref;
    gk_frame_rx_config c;
    gk_can_frame good = make_frame(GK_FRAME_TFG_RATE, 1.0, 2.0);
    gk_frame_data d;
    union {
        gk_frame_rx rx;
        gk_frame_rx_config cfg;
    } u;
    memset(&rx, 0x5A, sizeof rx);
    ref = rx;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_rx_config_default(&c));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_frame_rx_init(NULL, &c));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_frame_rx_init(&rx, NULL));
    c.max_delta = 1u;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_frame_rx_init(&rx, &c));
    c.max_delta = 16u;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_frame_rx_init(&rx, &c));
    c.max_delta = 7u;
    c.profile = (gk_frame_profile)3;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_frame_rx_init(&rx, &c));
    TEST_ASSERT_EQUAL_MEMORY(&ref, &rx, sizeof rx);
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_frame_rx_reset(&rx));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_frame_unpack(&rx, &good, &d));
    memset(&u, 0, sizeof u);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_rx_config_default(&u.cfg));
    {
        unsigned char before[sizeof u];
        memcpy(before, &u, sizeof u);
        TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_frame_rx_init(&u.rx, &u.cfg));
        TEST_ASSERT_EQUAL_MEMORY(before, &u, sizeof u);
    }
    /* re-init of a used receiver forgets its history */
    TEST_ASSERT_EQUAL_INT(GK_OK, rx_init(&rx, 7u));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_unpack(&rx, &good, &d));
    TEST_ASSERT_EQUAL_INT(GK_E_COUNTER, gk_frame_unpack(&rx, &good, &d));
    TEST_ASSERT_EQUAL_INT(GK_OK, rx_init(&rx, 3u));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_unpack(&rx, &good, &d));
    TEST_ASSERT_EQUAL_INT(GK_E2E_INITIAL, rx.e2e);
    /* corrupted max_delta: processing refuses rather than misjudging counters */
    rx.max_delta = 0u;
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_frame_unpack(&rx, &good, &d));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_frame_rx_check(&rx, GK_FRAME_TFG_RATE, 1u));
}

/* Outputs overlapping the instance (or the input) are refused before anything is written. */
static void test_output_alias_refused(void)
{
    union {
        gk_frame_tx tx;
        gk_can_frame f;
    } ut;
    union {
        gk_frame_rx rx;
        gk_frame_data d;
        gk_frame_status s;
    } ur;
    union {
        gk_can_frame f;
        gk_frame_data d;
    } uf;
    gk_frame_status st = {0u, GK_FRAME_SRC_TFG, 0, 0u, 0u, 0u};
    gk_can_frame good = make_frame(GK_FRAME_TFG_RATE, 1.0, 2.0);
    gk_can_frame gs;
    gk_frame_tx tx;
    unsigned char before[256];
    TEST_ASSERT_EQUAL_INT(GK_OK, tx_init(&ut.tx));
    memcpy(before, &ut, sizeof ut);
    TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_frame_pack(&ut.tx, GK_FRAME_TFG_RATE, 1, 2, 0u, &ut.f));
    TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_frame_pack_status(&ut.tx, &st, &ut.f));
    TEST_ASSERT_EQUAL_MEMORY(before, &ut, sizeof ut);
    TEST_ASSERT_EQUAL_INT(GK_OK, rx_init(&ur.rx, 7u));
    memcpy(before, &ur, sizeof ur);
    TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_frame_unpack(&ur.rx, &good, &ur.d));
    TEST_ASSERT_EQUAL_MEMORY(before, &ur, sizeof ur);
    TEST_ASSERT_EQUAL_INT(GK_OK, tx_init(&tx));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_pack_status(&tx, &st, &gs));
    TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_frame_unpack_status(&ur.rx, &gs, &ur.s));
    TEST_ASSERT_EQUAL_MEMORY(before, &ur, sizeof ur);
    uf.f = good;
    TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_frame_unpack(NULL, &uf.f, &uf.d));
    TEST_ASSERT_EQUAL_MEMORY(&good, &uf.f, sizeof good);
}

/* The documented check order: NULL, receiver state, ID (incl. the frame kind), DLC, CRC,
 * counter. Each frame below fails two or more checks; the first documented one wins. */
static void test_check_order_as_documented(void)
{
    gk_frame_tx tx;
    gk_frame_rx rx, bad, ref;
    gk_frame_data d;
    gk_frame_status so;
    gk_frame_status st = {0u, GK_FRAME_SRC_FM, 0, 0u, 1u, 2u};
    gk_can_frame sf, df, f;
    TEST_ASSERT_EQUAL_INT(GK_OK, tx_init(&tx));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_pack_status(&tx, &st, &sf));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_pack(&tx, GK_FRAME_FM_RATE, 1, 2, 0u, &df));
    TEST_ASSERT_EQUAL_INT(GK_OK, rx_init(&rx, 7u));
    ref = rx;
    /* a status frame (0x1F0) with DLC 7 given to the data unpack: wrong kind -> ID */
    f = sf;
    f.dlc = 7u;
    TEST_ASSERT_EQUAL_INT(GK_E_ID, gk_frame_unpack(&rx, &f, &d));
    TEST_ASSERT_EQUAL_INT(GK_E_ID, gk_frame_unpack(NULL, &f, &d));
    /* ... and with a broken CRC too */
    f.data[0] ^= 0xFFu;
    TEST_ASSERT_EQUAL_INT(GK_E_ID, gk_frame_unpack(&rx, &f, &d));
    /* a data frame with DLC 0 and a broken CRC given to the status unpack -> ID */
    f = df;
    f.dlc = 0u;
    f.data[3] ^= 0x10u;
    TEST_ASSERT_EQUAL_INT(GK_E_ID, gk_frame_unpack_status(&rx, &f, &so));
    /* unknown and extended IDs with a wrong DLC -> ID */
    f = df;
    f.id = 0x7FFu;
    f.dlc = 3u;
    TEST_ASSERT_EQUAL_INT(GK_E_ID, gk_frame_unpack(&rx, &f, &d));
    TEST_ASSERT_EQUAL_INT(GK_E_ID, gk_frame_unpack_status(&rx, &f, &so));
    f = sf;
    f.extended = 1u;
    f.dlc = 9u;
    TEST_ASSERT_EQUAL_INT(GK_E_ID, gk_frame_unpack_status(&rx, &f, &so));
    /* right kind, wrong DLC and wrong CRC -> DLC */
    f = df;
    f.dlc = 7u;
    f.data[0] ^= 0x01u;
    TEST_ASSERT_EQUAL_INT(GK_E_DLC, gk_frame_unpack(&rx, &f, &d));
    f = sf;
    f.dlc = 7u;
    f.data[0] ^= 0x01u;
    TEST_ASSERT_EQUAL_INT(GK_E_DLC, gk_frame_unpack_status(&rx, &f, &so));
    /* none of these touched the receiver */
    TEST_ASSERT_EQUAL_MEMORY(&ref, &rx, sizeof rx);
    /* receiver state comes before any frame check, NULL before the receiver state */
    memset(&bad, 0, sizeof bad);
    f = sf;
    f.dlc = 7u;
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_frame_unpack(&bad, &f, &d));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_frame_unpack_status(&bad, &df, &so));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_frame_unpack(&bad, NULL, &d));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_frame_unpack_status(&bad, &sf, NULL));
    /* the good frames still go through, then the counter check runs last */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_unpack_status(&rx, &sf, &so));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_unpack(&rx, &df, &d));
    f = df;
    f.dlc = 5u; /* a repeated frame with a bad DLC is a DLC error, not a counter error */
    TEST_ASSERT_EQUAL_INT(GK_E_DLC, gk_frame_unpack(&rx, &f, &d));
    TEST_ASSERT_EQUAL_INT(GK_E_COUNTER, gk_frame_unpack(&rx, &df, &d));
    TEST_ASSERT_EQUAL_INT(GK_E2E_REPEATED, rx.e2e);
}

static void test_cond_mapping(void)
{
    TEST_ASSERT_EQUAL_HEX8(GK_FRAME_COND_SATURATED, gk_frame_cond_of(GK_W_SATURATED));
    TEST_ASSERT_EQUAL_HEX8(GK_FRAME_COND_DEAD_ZONE, gk_frame_cond_of(GK_W_DEAD_ZONE));
    TEST_ASSERT_EQUAL_HEX8(GK_FRAME_COND_CRITICAL, gk_frame_cond_of(GK_E_CRITICAL));
    TEST_ASSERT_EQUAL_HEX8(GK_FRAME_COND_NOT_SETTLED, gk_frame_cond_of(GK_W_NOT_SETTLED));
    TEST_ASSERT_EQUAL_HEX8(GK_FRAME_COND_NOT_INIT, gk_frame_cond_of(GK_E_NOT_INIT));
    TEST_ASSERT_EQUAL_HEX8(GK_FRAME_COND_INPUT, gk_frame_cond_of(GK_E_INVALID));
    TEST_ASSERT_EQUAL_HEX8(GK_FRAME_COND_INPUT, gk_frame_cond_of(GK_E_ALIAS));
    TEST_ASSERT_EQUAL_HEX8(GK_FRAME_COND_INPUT, gk_frame_cond_of(GK_E_CONFIG));
    TEST_ASSERT_EQUAL_HEX8(GK_FRAME_COND_INPUT, gk_frame_cond_of(GK_E_RANGE));
    TEST_ASSERT_EQUAL_HEX8(GK_FRAME_COND_SATURATED, gk_frame_cond_of(GK_E_OVERFLOW));
    TEST_ASSERT_EQUAL_HEX8(GK_FRAME_COND_CRITICAL, gk_frame_cond_of(GK_E_NO_SOLUTION));
    TEST_ASSERT_EQUAL_HEX8(0x00, gk_frame_cond_of(GK_OK));
    TEST_ASSERT_EQUAL_HEX8(0x00, gk_frame_cond_of(GK_E_CRC));
    TEST_ASSERT_EQUAL_HEX8(0x20, GK_FRAME_COND_NOT_INIT); /* bit 29 of the frame (DBC ST_NotInit) */
    TEST_ASSERT_EQUAL_HEX8(0x90, GK_FRAME_COND_RESERVED); /* bits 28 and 31 */
    {
        /* no status value, known or not, maps to a reserved bit (pack would reject it) */
        int v;
        for (v = -40; v <= 40; ++v) {
            TEST_ASSERT_EQUAL_HEX8(0x00, gk_frame_cond_of((gk_status)v) & GK_FRAME_COND_RESERVED);
        }
    }
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_crc_published_check_value);
    RUN_TEST(test_fm_rate_lock_field);
    RUN_TEST(test_crc_autosar_vectors);
    RUN_TEST(test_crc_table_exhaustive);
    RUN_TEST(test_frame_crc_covers_payload_and_data_id);
    RUN_TEST(test_ids_and_types);
    RUN_TEST(test_layout_known_bits);
    RUN_TEST(test_status_layout_and_roundtrip);
    RUN_TEST(test_roundtrip_every_type);
    RUN_TEST(test_ranges_documented);
    RUN_TEST(test_saturation_clamps_and_flags);
    RUN_TEST(test_pack_rejects_bad_input);
    RUN_TEST(test_unpack_distinct_codes);
    RUN_TEST(test_counter_in_sequence_with_wrap);
    RUN_TEST(test_counter_lost_repeated_reordered);
    RUN_TEST(test_counter_independent_per_id_and_reset);
    RUN_TEST(test_all_1_and_2_bit_flips_detected);
    RUN_TEST(test_3_bit_flips);
    RUN_TEST(test_fm_freq_integer_path_100khz);
    RUN_TEST(test_deadline_sees_16_lost_frames);
    RUN_TEST(test_deadline_config_checks);
    RUN_TEST(test_config_defaults);
    RUN_TEST(test_tx_init_all_or_nothing);
    RUN_TEST(test_rx_init_all_or_nothing);
    RUN_TEST(test_output_alias_refused);
    RUN_TEST(test_check_order_as_documented);
    RUN_TEST(test_cond_mapping);
    return UNITY_END();
}
