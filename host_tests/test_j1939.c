/* test_j1939.c - SAE J1939 PGN 61482 Angular Rate Information frames: identifier, layout,
 * scaling, not-available fields, figures of merit, saturation, contracts. Expected bytes are
 * worked out by hand from the J1939 layout (frame bytes 1..8, 1/128 deg/s, -250 deg/s). */
#include <math.h>
#include <string.h>

#include "gyrokit/j1939.h"
#include "unity.h"

void setUp(void) {}
void tearDown(void) {}

static gk_j1939_input zero_in(void)
{
    gk_j1939_input in;
    memset(&in, 0, sizeof in);
    return in;
}

static void test_default_id_and_yaw_only(void)
{
    gk_j1939_tx_config c;
    gk_j1939_tx tx;
    gk_can_frame f;
    gk_j1939_input in = zero_in();
    uint32_t id = 0;
    /* 0 deg/s -> raw 32000 = 0x7D00 */
    static const uint8_t want[8] = {0xFF, 0xFF, 0xFF, 0xFF, 0x00, 0x7D, 0xCF, 0xFF};
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_j1939_tx_config_default(&c));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_j1939_tx_init(&tx, &c));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_j1939_tx_id(&tx, &id));
    TEST_ASSERT_EQUAL_HEX32(0x0CF02A80u, id);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_j1939_pack_ari(&tx, &in, &f));
    TEST_ASSERT_EQUAL_HEX32(0x0CF02A80u, f.id);
    TEST_ASSERT_EQUAL_UINT8(1u, f.extended);
    TEST_ASSERT_EQUAL_UINT8(8u, f.dlc);
    TEST_ASSERT_EQUAL_HEX8_ARRAY(want, f.data, 8);
}

static void test_mapping_scaling_fom(void)
{
    gk_j1939_tx_config c;
    gk_j1939_tx tx;
    gk_can_frame f;
    gk_j1939_ari d;
    gk_j1939_input in = zero_in();
    (void)gk_j1939_tx_config_default(&c);
    c.priority = 6u;
    c.source_address = 0xE2u;
    c.latency = 10u; /* 5 ms */
    c.field[0] = GK_J1939_FIELD_ROLL;
    c.field[1] = GK_J1939_FIELD_PITCH;
    c.field[2] = GK_J1939_FIELD_YAW;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_j1939_tx_init(&tx, &c));
    in.rate_dps[0] = 100.0;             /* roll: (350 * 128) = 44800 = 0xAF00 */
    in.rate_dps[1] = -250.0;            /* pitch: 0 */
    in.rate_dps[2] = 1.0 / 128.0 * 3.0; /* yaw: 32003 = 0x7D03 */
    in.fom[0] = GK_J1939_FOM_DEGRADED;
    in.fom[1] = GK_J1939_FOM_OK;
    in.fom[2] = GK_J1939_FOM_ERROR;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_j1939_pack_ari(&tx, &in, &f));
    TEST_ASSERT_EQUAL_HEX32((6u << 26) | 0xF02A00u | 0xE2u, f.id);
    {
        /* byte 7: pitch 0 (bits 0-1), roll 1 (bits 2-3), yaw 2 (bits 4-5), 11 on top */
        static const uint8_t want[8] = {0x00, 0x00, 0x00, 0xAF, 0x03, 0x7D, 0xE4, 0x0A};
        TEST_ASSERT_EQUAL_HEX8_ARRAY(want, f.data, 8);
    }
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_j1939_unpack_ari(&f, &d));
    TEST_ASSERT_EQUAL_UINT8(6u, d.priority);
    TEST_ASSERT_EQUAL_UINT8(0xE2u, d.source_address);
    TEST_ASSERT_EQUAL_UINT8(10u, d.latency);
    TEST_ASSERT_TRUE(d.rate_dps[GK_J1939_FIELD_PITCH] == -250.0);
    TEST_ASSERT_TRUE(d.rate_dps[GK_J1939_FIELD_ROLL] == 100.0);
    TEST_ASSERT_TRUE(d.rate_dps[GK_J1939_FIELD_YAW] == 3.0 / 128.0);
    TEST_ASSERT_EQUAL_UINT8(1u, d.fom[GK_J1939_FIELD_ROLL]);
    TEST_ASSERT_EQUAL_UINT8(2u, d.fom[GK_J1939_FIELD_YAW]);
}

static void test_saturation_and_rounding(void)
{
    gk_j1939_tx_config c;
    gk_j1939_tx tx;
    gk_can_frame f;
    gk_j1939_ari d;
    gk_j1939_input in = zero_in();
    (void)gk_j1939_tx_config_default(&c);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_j1939_tx_init(&tx, &c));
    in.rate_dps[0] = 300.0;
    TEST_ASSERT_EQUAL_INT(GK_W_SATURATED, gk_j1939_pack_ari(&tx, &in, &f));
    TEST_ASSERT_EQUAL_HEX8(0xFF, f.data[4]);
    TEST_ASSERT_EQUAL_HEX8(0xFA, f.data[5]);
    TEST_ASSERT_EQUAL_HEX8(0xDF, f.data[6]); /* yaw fom raised to DEGRADED */
    in.rate_dps[0] = -1e30;
    TEST_ASSERT_EQUAL_INT(GK_W_SATURATED, gk_j1939_pack_ari(&tx, &in, &f));
    TEST_ASSERT_EQUAL_HEX8(0x00, f.data[4]);
    TEST_ASSERT_EQUAL_HEX8(0x00, f.data[5]);
    /* half an LSB rounds to even: 0.5/128 -> 32000, 1.5/128 -> 32002 */
    in.rate_dps[0] = 0.5 / 128.0;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_j1939_pack_ari(&tx, &in, &f));
    TEST_ASSERT_EQUAL_HEX8(0x00, f.data[4]);
    in.rate_dps[0] = 1.5 / 128.0;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_j1939_pack_ari(&tx, &in, &f));
    TEST_ASSERT_EQUAL_HEX8(0x02, f.data[4]);
    /* top of the range is exact */
    in.rate_dps[0] = 251.9921875;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_j1939_pack_ari(&tx, &in, &f));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_j1939_unpack_ari(&f, &d));
    TEST_ASSERT_TRUE(d.rate_dps[GK_J1939_FIELD_YAW] == 251.9921875);
    TEST_ASSERT_EQUAL_UINT8(0u, d.valid[GK_J1939_FIELD_PITCH]);
    TEST_ASSERT_EQUAL_UINT8(1u, d.valid[GK_J1939_FIELD_YAW]);
    TEST_ASSERT_EQUAL_UINT16(0xFFFFu, d.raw[GK_J1939_FIELD_ROLL]);
}

static void test_config_rejected_all_or_nothing(void)
{
    gk_j1939_tx_config c;
    gk_j1939_tx tx;
    gk_j1939_tx before;
    memset(&tx, 0x5A, sizeof tx);
    before = tx;
    (void)gk_j1939_tx_config_default(&c);
    c.priority = 8u;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_j1939_tx_init(&tx, &c));
    (void)gk_j1939_tx_config_default(&c);
    c.source_address = 254u;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_j1939_tx_init(&tx, &c));
    (void)gk_j1939_tx_config_default(&c);
    c.latency = 251u;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_j1939_tx_init(&tx, &c));
    (void)gk_j1939_tx_config_default(&c);
    c.field[1] = GK_J1939_FIELD_YAW; /* two inputs on yaw */
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_j1939_tx_init(&tx, &c));
    (void)gk_j1939_tx_config_default(&c);
    c.field[2] = 4u;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_j1939_tx_init(&tx, &c));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_j1939_tx_init(&tx, NULL));
    TEST_ASSERT_EQUAL_INT(0, memcmp(&tx, &before, sizeof tx));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_j1939_tx_reset(&tx));
}

static void test_run_time_checks(void)
{
    gk_j1939_tx_config c;
    gk_j1939_tx tx;
    gk_can_frame f;
    gk_can_frame before;
    gk_j1939_input in = zero_in();
    (void)gk_j1939_tx_config_default(&c);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_j1939_tx_init(&tx, &c));
    memset(&f, 0x33, sizeof f);
    before = f;
    in.rate_dps[0] = (gk_real)NAN;
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID, gk_j1939_pack_ari(&tx, &in, &f));
    in.rate_dps[0] = 0.0;
    in.rate_dps[1] = (gk_real)NAN; /* input 1 feeds nothing: ignored */
    in.fom[0] = 4u;
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_j1939_pack_ari(&tx, &in, &f));
    TEST_ASSERT_EQUAL_INT(0, memcmp(&f, &before, sizeof f));
    in.fom[0] = 0u;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_j1939_pack_ari(&tx, &in, &f));
    tx.field[0] = 7u; /* corruption */
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_j1939_pack_ari(&tx, &in, &f));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_j1939_pack_ari(NULL, &in, &f));
}

static void test_unpack_checks(void)
{
    gk_can_frame f;
    gk_j1939_ari d;
    memset(&f, 0, sizeof f);
    f.id = 0x0CF02A80u;
    f.extended = 1u;
    f.dlc = 8u;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_j1939_unpack_ari(&f, &d));
    f.extended = 0u;
    TEST_ASSERT_EQUAL_INT(GK_E_ID, gk_j1939_unpack_ari(&f, &d));
    f.extended = 1u;
    f.id = 0x0CF02980u; /* PGN 61481 */
    TEST_ASSERT_EQUAL_INT(GK_E_ID, gk_j1939_unpack_ari(&f, &d));
    f.id = 0x0DF02A80u; /* data page 1 */
    TEST_ASSERT_EQUAL_INT(GK_E_ID, gk_j1939_unpack_ari(&f, &d));
    f.id = 0x0EF02A80u; /* extended data page */
    TEST_ASSERT_EQUAL_INT(GK_E_ID, gk_j1939_unpack_ari(&f, &d));
    f.id = 0x1CF02A00u; /* priority 7, SA 0: fine */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_j1939_unpack_ari(&f, &d));
    TEST_ASSERT_EQUAL_UINT8(7u, d.priority);
    TEST_ASSERT_EQUAL_UINT8(0u, d.source_address);
    f.dlc = 7u;
    TEST_ASSERT_EQUAL_INT(GK_E_DLC, gk_j1939_unpack_ari(&f, &d));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_j1939_unpack_ari(NULL, &d));
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_default_id_and_yaw_only);
    RUN_TEST(test_mapping_scaling_fom);
    RUN_TEST(test_saturation_and_rounding);
    RUN_TEST(test_config_rejected_all_or_nothing);
    RUN_TEST(test_run_time_checks);
    RUN_TEST(test_unpack_checks);
    return UNITY_END();
}
