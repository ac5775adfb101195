/*
 * selftest.c - proves that the target test harness can tell a pass from a failure, a CPU
 * fault and a hang (built five times: -DGK_SELFTEST_PASS / _FAIL / _FAULT / _HANG / _STUCK).
 * HANG loops forever: the instruction-count watchdog must stop it (exit 123, naming the test).
 * STUCK loops with interrupts masked, so the watchdog cannot run: the harness's wall-clock
 * backstop must stop it (exit 124).
 * The PASS variant also checks the target's arithmetic environment: the FPU is enabled,
 * gk_real has the size of the build, float/double printing through newlib works.
 */
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <math.h>

#include "gyrokit/gk_common.h"
#include "unity.h"

void setUp(void) {}
void tearDown(void) {}

static void test_library_real_type(void)
{
    TEST_ASSERT_EQUAL_INT((int)sizeof(gk_real), gk_real_size());
    TEST_ASSERT_EQUAL_STRING(GK_REAL_NAME, gk_real_name());
}

static void test_fpu_arithmetic(void)
{
    volatile float a = 2.0f;
    volatile double b = 2.0;
    char buf[64];
    /* sqrtf(2) rounded to float is 0x3FB504F3 (IEEE 754 correctly rounded square root). */
    float r = sqrtf(a);
    uint32_t bits;
    memcpy(&bits, &r, sizeof bits);
    TEST_ASSERT_EQUAL_HEX32(0x3FB504F3u, bits);
    /* Exact double: 1.4142135623730951 is the correctly rounded sqrt(2). */
    TEST_ASSERT_EQUAL_DOUBLE(1.4142135623730951, sqrt(b));
    /* Unity's messages need %.17g and %lld from newlib's printf (not %zu: this newlib build
     * has no C99 'z' length modifier). */
    snprintf(buf, sizeof buf, "%.17g %lld %lu", sqrt(b), -5LL, (unsigned long)7u);
    TEST_ASSERT_EQUAL_STRING("1.4142135623730951 -5 7", buf);
}

#ifdef GK_SELFTEST_FAIL
static void test_must_fail(void)
{
    TEST_ASSERT_EQUAL_INT_MESSAGE(1, 2, "deliberate failure: the harness must report it");
}
#endif

#ifdef GK_SELFTEST_FAULT
static void test_must_fault(void)
{
    /* Load from an unmapped address: a precise BusFault, reported by startup.c (exit 125). */
    volatile uint32_t *bad = (volatile uint32_t *)0x50000000u;
    TEST_ASSERT_EQUAL_HEX32(0u, *bad);
}
#endif

#ifdef GK_SELFTEST_HANG
static void test_must_hang(void)
{
    volatile int forever = 1;
    while (forever) {
    }
}
#endif

#ifdef GK_SELFTEST_STUCK
static void test_must_stick(void)
{
    volatile int forever = 1;
    __asm__ volatile("cpsid i" ::: "memory");
    while (forever) {
    }
}
#endif

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_library_real_type);
    RUN_TEST(test_fpu_arithmetic);
#ifdef GK_SELFTEST_FAIL
    RUN_TEST(test_must_fail);
#endif
#ifdef GK_SELFTEST_FAULT
    RUN_TEST(test_must_fault);
#endif
#ifdef GK_SELFTEST_HANG
    RUN_TEST(test_must_hang);
#endif
#ifdef GK_SELFTEST_STUCK
    RUN_TEST(test_must_stick);
#endif
    return UNITY_END();
}
