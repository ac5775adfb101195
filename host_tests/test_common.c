/* test_common.c - the common module: status strings, build identification, GK_R. */
#include <string.h>

#include "gyrokit/gk_common.h"
#include "unity.h"

void setUp(void) {}
void tearDown(void) {}

static void test_status_ok_string(void) { TEST_ASSERT_EQUAL_STRING("ok", gk_status_str(GK_OK)); }

static void test_every_code_has_a_distinct_string(void)
{
    /* Every code from the lowest error to the highest warning is named, never NULL, and no two
     * codes share a string: a user printing gk_status_str() must be able to tell them apart. */
    const char *seen[64];
    int n = 0, code, i;
    for (code = (int)GK_E_ALIAS; code <= (int)GK_W_NOT_SETTLED; code++) {
        const char *s = gk_status_str((gk_status)code);
        TEST_ASSERT_NOT_NULL(s);
        TEST_ASSERT_TRUE_MESSAGE(strstr(s, "unknown") == NULL, s);
        for (i = 0; i < n; i++) TEST_ASSERT_TRUE_MESSAGE(strcmp(seen[i], s) != 0, s);
        seen[n++] = s;
    }
    TEST_ASSERT_EQUAL_INT((int)GK_W_NOT_SETTLED - (int)GK_E_ALIAS + 1, n);
}

static void test_errors_are_negative_warnings_positive(void)
{
    TEST_ASSERT_EQUAL_INT(0, GK_OK);
    TEST_ASSERT_LESS_THAN(0, GK_E_INVALID);
    TEST_ASSERT_LESS_THAN(0, GK_E_RANGE);
    TEST_ASSERT_LESS_THAN(0, GK_E_NUMERIC);
    TEST_ASSERT_GREATER_THAN(0, GK_W_DEAD_ZONE);
    TEST_ASSERT_TRUE(strncmp(gk_status_str(GK_E_RANGE), "error", 5) == 0);
    TEST_ASSERT_TRUE(strncmp(gk_status_str(GK_W_SATURATED), "warning", 7) == 0);
}

static void test_unknown_code_is_named_unknown(void)
{
    TEST_ASSERT_NOT_NULL(strstr(gk_status_str((gk_status)-1000), "unknown"));
    TEST_ASSERT_NOT_NULL(strstr(gk_status_str((gk_status)1000), "unknown"));
}

static void test_real_type_matches_header(void)
{
    /* The library and this test were compiled separately: a float/double mix-up shows here. */
    TEST_ASSERT_EQUAL_INT((int)sizeof(gk_real), gk_real_size());
    TEST_ASSERT_EQUAL_STRING(GK_REAL_NAME, gk_real_name());
    TEST_ASSERT_EQUAL_INT(GK_REAL_IS_FLOAT ? 4 : 8, gk_real_size());
}

static void test_version(void) { TEST_ASSERT_EQUAL_STRING(GK_VERSION_STRING, gk_version()); }

static void test_literal_macro_has_real_type(void)
{
    gk_real x = GK_R(0.1);
    TEST_ASSERT_EQUAL_INT((int)sizeof(gk_real), (int)sizeof(GK_R(0.1)));
    TEST_ASSERT_TRUE(x == (gk_real)0.1);
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_status_ok_string);
    RUN_TEST(test_every_code_has_a_distinct_string);
    RUN_TEST(test_errors_are_negative_warnings_positive);
    RUN_TEST(test_unknown_code_is_named_unknown);
    RUN_TEST(test_real_type_matches_header);
    RUN_TEST(test_version);
    RUN_TEST(test_literal_macro_has_real_type);
    return UNITY_END();
}
