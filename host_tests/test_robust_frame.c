/* test_robust_frame.c - adversarial inputs for every public function of the frame codec
 * (frame.h): NULL pointers, uninitialised (zero and garbage) states, non-finite / zero /
 * negative / denormal / huge signal values, wrong IDs, DLCs, CRCs and counters. Each returns
 * its documented status, leaves the caller's structs usable, and writes nothing outside them
 * (guard bytes). The matrix is in tools/docs/robustness.md. */
#include <string.h>

#include "gyrokit/frame.h"
#include "robust_common.h"
#include "unity.h"

void setUp(void) {}
void tearDown(void) {}

static gk_status tx_init(gk_frame_tx *tx)
{
    gk_frame_tx_config c;
    (void)gk_frame_tx_config_default(&c);
    return gk_frame_tx_init(tx, &c);
}

static gk_status rx_init(gk_frame_rx *rx, int max_delta)
{
    gk_frame_rx_config c;
    (void)gk_frame_rx_config_default(&c);
    c.max_delta = (uint8_t)max_delta;
    return gk_frame_rx_init(rx, &c);
}

static void test_crc_and_lookup_null_and_range(void)
{
    gk_frame_type t = GK_FRAME_CVG_AMP;
    gk_real mn = 0, mx = 0, sc = 0;
    TEST_ASSERT_EQUAL_HEX8(0x00, gk_crc8_h2f(NULL, 9));
    TEST_ASSERT_EQUAL_HEX8(0xDF, gk_crc8_h2f((const uint8_t *)"123456789", 9));
    TEST_ASSERT_EQUAL_HEX8(0x00, gk_frame_crc(NULL, 0x20u));
    TEST_ASSERT_EQUAL_UINT(0u, gk_frame_id((gk_frame_type)-1));
    TEST_ASSERT_EQUAL_UINT(0u, gk_frame_id(GK_FRAME_TYPE_COUNT));
    expect_status(gk_frame_type_of(0x110u, NULL), GK_E_NULL, "gk_frame_type_of", "NULL");
    expect_status(gk_frame_type_of(0x7FFu, &t), GK_E_ID, "gk_frame_type_of", "0x7FF");
    expect_status(gk_frame_type_of(0xFFFFFFFFu, &t), GK_E_ID, "gk_frame_type_of", "0xFFFFFFFF");
    TEST_ASSERT_EQUAL_INT(GK_FRAME_CVG_AMP, t); /* not written on error */
    expect_status(gk_frame_signal_range(GK_FRAME_TFG_RATE, 0, NULL, &mx, &sc), GK_E_NULL,
                  "gk_frame_signal_range", "NULL min");
    expect_status(gk_frame_signal_range(GK_FRAME_STATUS, 0, &mn, &mx, &sc), GK_E_RANGE,
                  "gk_frame_signal_range", "status type");
    expect_status(gk_frame_signal_range((gk_frame_type)99, 0, &mn, &mx, &sc), GK_E_RANGE,
                  "gk_frame_signal_range", "type 99");
    expect_status(gk_frame_signal_range(GK_FRAME_TFG_RATE, (gk_frame_signal)2, &mn, &mx, &sc),
                  GK_E_RANGE, "gk_frame_signal_range", "sig 2");
    expect_status(gk_frame_signal_range(GK_FRAME_TFG_RATE, (gk_frame_signal)-1, &mn, &mx, &sc),
                  GK_E_RANGE, "gk_frame_signal_range", "sig -1");
}

static void test_init_null_and_config(void)
{
    GUARDED(gk_frame_rx) rx;
    GUARDED(gk_frame_tx) tx;
    gk_frame_tx_config tc;
    gk_frame_rx_config rc;
    int d;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_tx_config_default(&tc));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_rx_config_default(&rc));
    expect_status(gk_frame_tx_config_default(NULL), GK_E_NULL, "gk_frame_tx_config_default",
                  "NULL");
    expect_status(gk_frame_rx_config_default(NULL), GK_E_NULL, "gk_frame_rx_config_default",
                  "NULL");
    expect_status(gk_frame_tx_init(NULL, &tc), GK_E_NULL, "gk_frame_tx_init", "NULL tx");
    expect_status(gk_frame_tx_init(&tx.v, NULL), GK_E_NULL, "gk_frame_tx_init", "NULL cfg");
    expect_status(gk_frame_rx_init(NULL, &rc), GK_E_NULL, "gk_frame_rx_init", "NULL rx");
    expect_status(gk_frame_rx_init(&rx.v, NULL), GK_E_NULL, "gk_frame_rx_init", "NULL cfg");
    expect_status(gk_frame_rx_reset(NULL), GK_E_NULL, "gk_frame_rx_reset", "NULL");
    expect_status(gk_frame_tx_reset(NULL), GK_E_NULL, "gk_frame_tx_reset", "NULL");
    GUARD_SET(rx);
    GUARD_SET(tx);
    for (d = 0; d < 256; d++) {
        gk_frame_rx before;
        gk_frame_tx tbefore;
        gk_status want = (d >= 2 && d <= 15) ? GK_OK : GK_E_CONFIG;
        memset(&rx.v, 0xC3, sizeof rx.v);
        before = rx.v;
        expect_status(rx_init(&rx.v, d), want, "gk_frame_rx_init", "max_delta 0..255");
        if (want != GK_OK) TEST_ASSERT_EQUAL_MEMORY(&before, &rx.v, sizeof before);
        memset(&tx.v, 0xC3, sizeof tx.v);
        tbefore = tx.v;
        tc.counter_start = (uint8_t)d;
        want = d <= 15 ? GK_OK : GK_E_CONFIG;
        expect_status(gk_frame_tx_init(&tx.v, &tc), want, "gk_frame_tx_init",
                      "counter_start 0..255");
        if (want != GK_OK) TEST_ASSERT_EQUAL_MEMORY(&tbefore, &tx.v, sizeof tbefore);
    }
    for (d = -2; d < 8; d++) {
        gk_status want = d == (int)GK_FRAME_PROFILE_NATIVE ? GK_OK : GK_E_CONFIG;
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_tx_config_default(&tc));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_rx_config_default(&rc));
        tc.profile = (gk_frame_profile)d;
        rc.profile = (gk_frame_profile)d;
        expect_status(gk_frame_tx_init(&tx.v, &tc), want, "gk_frame_tx_init", "profile");
        expect_status(gk_frame_rx_init(&rx.v, &rc), want, "gk_frame_rx_init", "profile");
    }
    GUARD_CHECK(rx);
    GUARD_CHECK(tx);
}

static void test_uninitialised_states(void)
{
    GUARDED(gk_frame_tx) tx;
    GUARDED(gk_frame_rx) rx;
    GUARDED(gk_can_frame) f;
    gk_frame_data d;
    gk_frame_status st;
    int fill;
    memset(&st, 0, sizeof st);
    for (fill = 0; fill < 2; fill++) {
        const int b = fill ? 0xA5 : 0x00;
        GUARD_SET(tx);
        GUARD_SET(rx);
        GUARD_SET(f);
        memset(&tx.v, b, sizeof tx.v);
        memset(&rx.v, b, sizeof rx.v);
        memset(&f.v, 0x3C, sizeof f.v);
        expect_status(gk_frame_pack(&tx.v, GK_FRAME_TFG_RATE, 1, 2, 0, &f.v), GK_E_NOT_INIT,
                      "gk_frame_pack", fill ? "garbage tx" : "zero tx");
        expect_status(gk_frame_pack_status(&tx.v, &st, &f.v), GK_E_NOT_INIT, "gk_frame_pack_status",
                      "uninitialised tx");
        expect_status(gk_frame_rx_reset(&rx.v), GK_E_NOT_INIT, "gk_frame_rx_reset",
                      "uninitialised");
        expect_status(gk_frame_tx_reset(&tx.v), GK_E_NOT_INIT, "gk_frame_tx_reset",
                      "uninitialised");
        expect_status(gk_frame_rx_check(&rx.v, GK_FRAME_TFG_RATE, 1), GK_E_NOT_INIT,
                      "gk_frame_rx_check", "uninitialised");
        expect_status(gk_frame_unpack(&rx.v, &f.v, &d), GK_E_NOT_INIT, "gk_frame_unpack",
                      "uninitialised rx");
        expect_status(gk_frame_unpack_status(&rx.v, &f.v, &st), GK_E_NOT_INIT,
                      "gk_frame_unpack_status", "uninitialised rx");
        GUARD_CHECK(tx);
        GUARD_CHECK(rx);
        GUARD_CHECK(f);
    }
    /* a magic that matches with a corrupted max_delta is still rejected */
    TEST_ASSERT_EQUAL_INT(GK_OK, rx_init(&rx.v, 7));
    rx.v.max_delta = 200;
    expect_status(gk_frame_rx_check(&rx.v, GK_FRAME_TFG_RATE, 1), GK_E_NOT_INIT,
                  "gk_frame_rx_check", "corrupted max_delta");
}

/* Signal values of every input class through pack: documented status, nothing written and
 * the counter not advanced on error, round trip through unpack otherwise. */
static void test_pack_value_classes(void)
{
    static const gk_status want[RC_COUNT] = {GK_E_INVALID, GK_E_INVALID, GK_E_INVALID,  GK_OK,
                                             GK_OK,        GK_OK,        GK_W_SATURATED};
    int type, c, sig;
    for (type = 0; type < GK_FRAME_STATUS; type++) {
        for (sig = 0; sig < 2; sig++) {
            for (c = 0; c < RC_COUNT; c++) {
                GUARDED(gk_frame_tx) tx;
                GUARDED(gk_can_frame) f;
                gk_can_frame before;
                gk_frame_data d;
                gk_real v = rc_value(c);
                gk_status s, w = want[c];
                gk_real mn, mx, sc;
                GUARD_SET(tx);
                GUARD_SET(f);
                TEST_ASSERT_EQUAL_INT(GK_OK, tx_init(&tx.v));
                memset(&f.v, 0x5A, sizeof f.v);
                before = f.v;
                TEST_ASSERT_EQUAL_INT(GK_OK,
                                      gk_frame_signal_range((gk_frame_type)type,
                                                            (gk_frame_signal)sig, &mn, &mx, &sc));
                /* unsigned signals (FM frequencies): a negative value is clamped to 0 */
                if (c == RC_NEG && mn == GK_R(0.0)) w = GK_W_SATURATED;
                s = sig ? gk_frame_pack(&tx.v, (gk_frame_type)type, 0, v, 0, &f.v)
                        : gk_frame_pack(&tx.v, (gk_frame_type)type, v, 0, 0, &f.v);
                expect_status(s, w, "gk_frame_pack", rc_name[c]);
                GUARD_CHECK(tx);
                GUARD_CHECK(f);
                if (s < 0) {
                    TEST_ASSERT_EQUAL_MEMORY(&before, &f.v, sizeof before);
                    TEST_ASSERT_EQUAL_HEX8(0u, tx.v.counter[type]);
                    continue;
                }
                TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_unpack(NULL, &f.v, &d));
                TEST_ASSERT_EQUAL_INT(s == GK_W_SATURATED, (d.flags & (sig ? 2u : 1u)) != 0u);
            }
        }
    }
}

static void test_pack_bad_arguments(void)
{
    GUARDED(gk_frame_tx) tx;
    GUARDED(gk_can_frame) f;
    gk_frame_status st;
    int fl;
    GUARD_SET(tx);
    GUARD_SET(f);
    TEST_ASSERT_EQUAL_INT(GK_OK, tx_init(&tx.v));
    expect_status(gk_frame_pack(NULL, GK_FRAME_TFG_RATE, 1, 1, 0, &f.v), GK_E_NULL, "gk_frame_pack",
                  "NULL tx");
    expect_status(gk_frame_pack(&tx.v, GK_FRAME_TFG_RATE, 1, 1, 0, NULL), GK_E_NULL,
                  "gk_frame_pack", "NULL out");
    expect_status(gk_frame_pack(&tx.v, GK_FRAME_STATUS, 1, 1, 0, &f.v), GK_E_RANGE, "gk_frame_pack",
                  "status type");
    expect_status(gk_frame_pack(&tx.v, (gk_frame_type)77, 1, 1, 0, &f.v), GK_E_RANGE,
                  "gk_frame_pack", "type 77");
    expect_status(gk_frame_pack(&tx.v, (gk_frame_type)-3, 1, 1, 0, &f.v), GK_E_RANGE,
                  "gk_frame_pack", "type -3");
    for (fl = 0; fl < 256; fl++) {
        const int ok = (fl & ~(int)(GK_FRAME_FLAG_WARN | GK_FRAME_FLAG_ERR)) == 0;
        expect_status(gk_frame_pack(&tx.v, GK_FRAME_TFG_RATE, 1, 1, (uint8_t)fl, &f.v),
                      ok ? GK_OK : GK_E_RANGE, "gk_frame_pack", "flags 0..255");
    }
    memset(&st, 0, sizeof st);
    expect_status(gk_frame_pack_status(NULL, &st, &f.v), GK_E_NULL, "gk_frame_pack_status",
                  "NULL tx");
    expect_status(gk_frame_pack_status(&tx.v, NULL, &f.v), GK_E_NULL, "gk_frame_pack_status",
                  "NULL st");
    expect_status(gk_frame_pack_status(&tx.v, &st, NULL), GK_E_NULL, "gk_frame_pack_status",
                  "NULL out");
    st.source = 16;
    expect_status(gk_frame_pack_status(&tx.v, &st, &f.v), GK_E_RANGE, "gk_frame_pack_status",
                  "source 16");
    st.source = 15;
    for (fl = 0; fl < 256; fl++) {
        st.cond = (uint8_t)fl;
        expect_status(gk_frame_pack_status(&tx.v, &st, &f.v),
                      (fl & (int)GK_FRAME_COND_RESERVED) ? GK_E_RANGE : GK_OK,
                      "gk_frame_pack_status", "cond 0..255");
    }
    st.cond = 0x6F;
    st.last_status = -128;
    st.err_count = 65535;
    st.warn_count = 65535;
    expect_status(gk_frame_pack_status(&tx.v, &st, &f.v), GK_OK, "gk_frame_pack_status",
                  "extremes");
    GUARD_CHECK(tx);
    GUARD_CHECK(f);
}

/* Unpack: every DLC, extended IDs, every ID class, CRC flips; the rx state is unchanged by
 * every error except GK_E_COUNTER, and a following valid frame is accepted. */
static void test_unpack_bad_frames(void)
{
    GUARDED(gk_frame_tx) tx;
    GUARDED(gk_frame_rx) rx;
    GUARDED(gk_frame_data) d;
    GUARDED(gk_frame_status) st;
    gk_can_frame good, f;
    gk_frame_rx snap;
    int k, bit;
    GUARD_SET(tx);
    GUARD_SET(rx);
    GUARD_SET(d);
    GUARD_SET(st);
    TEST_ASSERT_EQUAL_INT(GK_OK, tx_init(&tx.v));
    TEST_ASSERT_EQUAL_INT(GK_OK, rx_init(&rx.v, 7));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_frame_pack(&tx.v, GK_FRAME_TFG_RATE, 12.5, -3, 0, &good));
    expect_status(gk_frame_unpack(&rx.v, NULL, &d.v), GK_E_NULL, "gk_frame_unpack", "NULL in");
    expect_status(gk_frame_unpack(&rx.v, &good, NULL), GK_E_NULL, "gk_frame_unpack", "NULL out");
    expect_status(gk_frame_unpack_status(&rx.v, NULL, &st.v), GK_E_NULL, "gk_frame_unpack_status",
                  "NULL in");
    expect_status(gk_frame_unpack_status(&rx.v, &good, NULL), GK_E_NULL, "gk_frame_unpack_status",
                  "NULL out");
    snap = rx.v;
    for (k = 0; k < 256; k++) {
        f = good;
        f.dlc = (uint8_t)k;
        if (k == 8) continue;
        expect_status(gk_frame_unpack(&rx.v, &f, &d.v), GK_E_DLC, "gk_frame_unpack", "dlc != 8");
    }
    f = good;
    f.extended = 1;
    expect_status(gk_frame_unpack(&rx.v, &f, &d.v), GK_E_ID, "gk_frame_unpack", "extended");
    for (k = 0; k < 0x800; k++) {
        gk_frame_type t;
        f = good;
        f.id = (uint32_t)k;
        f.data[0] =
            gk_frame_crc(f.data, gk_frame_default_data_id(GK_FRAME_TFG_RATE, f.data[1] & 15u));
        if (gk_frame_type_of(f.id, &t) == GK_OK) continue;
        expect_status(gk_frame_unpack(&rx.v, &f, &d.v), GK_E_ID, "gk_frame_unpack", "unknown id");
        expect_status(gk_frame_unpack_status(&rx.v, &f, &st.v), GK_E_ID, "gk_frame_unpack_status",
                      "unknown id");
    }
    expect_status(gk_frame_unpack_status(&rx.v, &good, &st.v), GK_E_ID, "gk_frame_unpack_status",
                  "data id");
    for (bit = 0; bit < 64; bit++) {
        f = good;
        f.data[bit / 8] = (uint8_t)(f.data[bit / 8] ^ (1u << (bit % 8)));
        expect_status(gk_frame_unpack(&rx.v, &f, &d.v), GK_E_CRC, "gk_frame_unpack", "1-bit flip");
    }
    TEST_ASSERT_EQUAL_MEMORY(&snap, &rx.v, sizeof snap);
    /* still usable: the good frame is accepted, its repeat is a counter error with out written */
    expect_status(gk_frame_unpack(&rx.v, &good, &d.v), GK_OK, "gk_frame_unpack",
                  "valid after errors");
    TEST_ASSERT_EQUAL_DOUBLE(12.5, (double)d.v.a);
    memset(&d.v, 0, sizeof d.v);
    expect_status(gk_frame_unpack(&rx.v, &good, &d.v), GK_E_COUNTER, "gk_frame_unpack", "repeat");
    TEST_ASSERT_EQUAL_INT(GK_E2E_REPEATED, rx.v.e2e);
    TEST_ASSERT_EQUAL_DOUBLE(12.5, (double)d.v.a);
    expect_status(gk_frame_rx_check(NULL, GK_FRAME_TFG_RATE, 1), GK_E_NULL, "gk_frame_rx_check",
                  "NULL");
    expect_status(gk_frame_rx_check(&rx.v, GK_FRAME_TYPE_COUNT, 1), GK_E_RANGE, "gk_frame_rx_check",
                  "type 6");
    expect_status(gk_frame_rx_check(&rx.v, GK_FRAME_TFG_RATE, 16), GK_E_RANGE, "gk_frame_rx_check",
                  "counter 16");
    /* rx may be NULL: no counter check */
    expect_status(gk_frame_unpack(NULL, &good, &d.v), GK_OK, "gk_frame_unpack", "NULL rx");
    GUARD_CHECK(tx);
    GUARD_CHECK(rx);
    GUARD_CHECK(d);
    GUARD_CHECK(st);
}

static void test_cond_of_every_status(void)
{
    int s;
    for (s = -128; s < 128; s++) {
        uint8_t c = gk_frame_cond_of((gk_status)s);
        TEST_ASSERT_EQUAL_HEX8(0u, c & GK_FRAME_COND_RESERVED);
    }
    TEST_ASSERT_EQUAL_HEX8(0u, gk_frame_cond_of(GK_OK));
    TEST_ASSERT_EQUAL_HEX8(GK_FRAME_COND_INPUT, gk_frame_cond_of(GK_E_INVALID));
    TEST_ASSERT_EQUAL_HEX8(GK_FRAME_COND_INPUT, gk_frame_cond_of(GK_E_ALIAS));
    TEST_ASSERT_EQUAL_HEX8(0u, gk_frame_cond_of((gk_status)-100));
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_crc_and_lookup_null_and_range);
    RUN_TEST(test_init_null_and_config);
    RUN_TEST(test_uninitialised_states);
    RUN_TEST(test_pack_value_classes);
    RUN_TEST(test_pack_bad_arguments);
    RUN_TEST(test_unpack_bad_frames);
    RUN_TEST(test_cond_of_every_status);
    return UNITY_END();
}
