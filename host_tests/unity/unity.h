/*
 * unity.h - gyrokit's test framework header.
 *
 * This is an INDEPENDENT, small implementation of the API of the Unity unit-test
 * framework (ThrowTheSwitch.org). It contains no Unity code: it was written from
 * the documented API only, so that the test files in host_tests/ compile
 * unchanged against this file or against upstream Unity (make test
 * UNITY_DIR=/path/to/Unity/src). Only the subset of the API that gyrokit's tests
 * use is provided. Output follows Unity's format:
 *   file:line:test_name:PASS
 *   file:line:test_name:FAIL: message
 *   file:line:test_name:IGNORE: message
 *   -----------------------
 *   N Tests F Failures I Ignored
 *   OK | FAIL
 */
#ifndef GYROKIT_UNITY_H
#define GYROKIT_UNITY_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Relative precision of TEST_ASSERT_EQUAL_FLOAT / _DOUBLE, as in Unity. */
#ifndef UNITY_FLOAT_PRECISION
#define UNITY_FLOAT_PRECISION (0.00001f)
#endif
#ifndef UNITY_DOUBLE_PRECISION
#define UNITY_DOUBLE_PRECISION (1e-12)
#endif

typedef void (*UnityTestFunction)(void);

/* Provided by each test file. */
void setUp(void);
void tearDown(void);

/* Framework entry points (not called directly by tests). */
void UnityBegin(const char *filename);
int UnityEnd(void);
void UnityDefaultTestRun(UnityTestFunction func, const char *name, int line);
void UnityFail(const char *msg, int line);
void UnityIgnore(const char *msg, int line);
void UnityPass(int line);
void UnityMessage(const char *msg, int line);
void UnityAssertBool(int condition, const char *what, const char *msg, int line);
void UnityAssertEqualInt(long long expected, long long actual, const char *msg, int line);
void UnityAssertEqualUInt(unsigned long long expected, unsigned long long actual, const char *msg,
                          int line);
void UnityAssertEqualHex(unsigned long long expected, unsigned long long actual, int nibbles,
                         const char *msg, int line);
void UnityAssertIntWithin(unsigned long long delta, long long expected, long long actual,
                          const char *msg, int line);
void UnityAssertUIntWithin(unsigned long long delta, unsigned long long expected,
                           unsigned long long actual, const char *msg, int line);
void UnityAssertCompareInt(long long threshold, long long actual, int op, const char *msg,
                           int line);
void UnityAssertDoubleWithin(double delta, double expected, double actual, const char *msg,
                             int line);
void UnityAssertCompareDouble(double threshold, double actual, int op, const char *msg, int line);
void UnityAssertDoubleSpecial(double actual, int which, const char *msg, int line);
void UnityAssertFloatArray(const float *expected, const float *actual, size_t n, const char *msg,
                           int line);
void UnityAssertDoubleArray(const double *expected, const double *actual, size_t n,
                            const char *msg, int line);
void UnityAssertIntArray(const int *expected, const int *actual, size_t n, const char *msg,
                         int line);
void UnityAssertBytes(const void *expected, const void *actual, size_t n, int hex,
                      const char *msg, int line);
void UnityAssertString(const char *expected, const char *actual, const char *msg, int line);
void UnityAssertPointer(const void *p, int want_null, const char *msg, int line);

/* ---- runner ---- */
#define UNITY_BEGIN() UnityBegin(__FILE__)
#define UNITY_END() UnityEnd()
#define RUN_TEST(func) UnityDefaultTestRun(func, #func, __LINE__)

/* ---- control ---- */
#define TEST_FAIL_MESSAGE(m) UnityFail((m), __LINE__)
#define TEST_FAIL() UnityFail(NULL, __LINE__)
#define TEST_IGNORE_MESSAGE(m) UnityIgnore((m), __LINE__)
#define TEST_IGNORE() UnityIgnore(NULL, __LINE__)
#define TEST_PASS() UnityPass(__LINE__)
#define TEST_PASS_MESSAGE(m) (UnityMessage((m), __LINE__), UnityPass(__LINE__))
#define TEST_MESSAGE(m) UnityMessage((m), __LINE__)

/* ---- booleans ---- */
#define TEST_ASSERT_MESSAGE(c, m) UnityAssertBool(!!(c), "Expression Evaluated To FALSE", (m), __LINE__)
#define TEST_ASSERT(c) TEST_ASSERT_MESSAGE(c, NULL)
#define TEST_ASSERT_TRUE_MESSAGE(c, m) UnityAssertBool(!!(c), "Expected TRUE Was FALSE", (m), __LINE__)
#define TEST_ASSERT_TRUE(c) TEST_ASSERT_TRUE_MESSAGE(c, NULL)
#define TEST_ASSERT_FALSE_MESSAGE(c, m) UnityAssertBool(!(c), "Expected FALSE Was TRUE", (m), __LINE__)
#define TEST_ASSERT_FALSE(c) TEST_ASSERT_FALSE_MESSAGE(c, NULL)
#define TEST_ASSERT_UNLESS(c) TEST_ASSERT_FALSE(c)
#define TEST_ASSERT_NULL_MESSAGE(p, m) UnityAssertPointer((const void *)(p), 1, (m), __LINE__)
#define TEST_ASSERT_NULL(p) TEST_ASSERT_NULL_MESSAGE(p, NULL)
#define TEST_ASSERT_NOT_NULL_MESSAGE(p, m) UnityAssertPointer((const void *)(p), 0, (m), __LINE__)
#define TEST_ASSERT_NOT_NULL(p) TEST_ASSERT_NOT_NULL_MESSAGE(p, NULL)

/* ---- integers ---- */
#define TEST_ASSERT_EQUAL_INT_MESSAGE(e, a, m) UnityAssertEqualInt((long long)(e), (long long)(a), (m), __LINE__)
#define TEST_ASSERT_EQUAL_INT(e, a) TEST_ASSERT_EQUAL_INT_MESSAGE(e, a, NULL)
#define TEST_ASSERT_EQUAL_MESSAGE(e, a, m) TEST_ASSERT_EQUAL_INT_MESSAGE(e, a, m)
#define TEST_ASSERT_EQUAL(e, a) TEST_ASSERT_EQUAL_INT(e, a)
#define TEST_ASSERT_EQUAL_INT8(e, a) TEST_ASSERT_EQUAL_INT(e, a)
#define TEST_ASSERT_EQUAL_INT16(e, a) TEST_ASSERT_EQUAL_INT(e, a)
#define TEST_ASSERT_EQUAL_INT32(e, a) TEST_ASSERT_EQUAL_INT(e, a)
#define TEST_ASSERT_EQUAL_INT64(e, a) TEST_ASSERT_EQUAL_INT(e, a)
#define TEST_ASSERT_EQUAL_UINT_MESSAGE(e, a, m) UnityAssertEqualUInt((unsigned long long)(e), (unsigned long long)(a), (m), __LINE__)
#define TEST_ASSERT_EQUAL_UINT(e, a) TEST_ASSERT_EQUAL_UINT_MESSAGE(e, a, NULL)
#define TEST_ASSERT_EQUAL_UINT8(e, a) TEST_ASSERT_EQUAL_UINT(e, a)
#define TEST_ASSERT_EQUAL_UINT16(e, a) TEST_ASSERT_EQUAL_UINT(e, a)
#define TEST_ASSERT_EQUAL_UINT32(e, a) TEST_ASSERT_EQUAL_UINT(e, a)
#define TEST_ASSERT_EQUAL_UINT64(e, a) TEST_ASSERT_EQUAL_UINT(e, a)
#define TEST_ASSERT_EQUAL_UINT8_MESSAGE(e, a, m) TEST_ASSERT_EQUAL_UINT_MESSAGE(e, a, m)
#define TEST_ASSERT_EQUAL_UINT16_MESSAGE(e, a, m) TEST_ASSERT_EQUAL_UINT_MESSAGE(e, a, m)
#define TEST_ASSERT_EQUAL_UINT32_MESSAGE(e, a, m) TEST_ASSERT_EQUAL_UINT_MESSAGE(e, a, m)
#define TEST_ASSERT_EQUAL_HEX8_MESSAGE(e, a, m) UnityAssertEqualHex((unsigned long long)(uint8_t)(e), (unsigned long long)(uint8_t)(a), 2, (m), __LINE__)
#define TEST_ASSERT_EQUAL_HEX8(e, a) TEST_ASSERT_EQUAL_HEX8_MESSAGE(e, a, NULL)
#define TEST_ASSERT_EQUAL_HEX16_MESSAGE(e, a, m) UnityAssertEqualHex((unsigned long long)(uint16_t)(e), (unsigned long long)(uint16_t)(a), 4, (m), __LINE__)
#define TEST_ASSERT_EQUAL_HEX16(e, a) TEST_ASSERT_EQUAL_HEX16_MESSAGE(e, a, NULL)
#define TEST_ASSERT_EQUAL_HEX32_MESSAGE(e, a, m) UnityAssertEqualHex((unsigned long long)(uint32_t)(e), (unsigned long long)(uint32_t)(a), 8, (m), __LINE__)
#define TEST_ASSERT_EQUAL_HEX32(e, a) TEST_ASSERT_EQUAL_HEX32_MESSAGE(e, a, NULL)
#define TEST_ASSERT_EQUAL_HEX_MESSAGE(e, a, m) TEST_ASSERT_EQUAL_HEX32_MESSAGE(e, a, m)
#define TEST_ASSERT_EQUAL_HEX(e, a) TEST_ASSERT_EQUAL_HEX32(e, a)
#define TEST_ASSERT_EQUAL_HEX64_MESSAGE(e, a, m) UnityAssertEqualHex((unsigned long long)(e), (unsigned long long)(a), 16, (m), __LINE__)
#define TEST_ASSERT_EQUAL_HEX64(e, a) TEST_ASSERT_EQUAL_HEX64_MESSAGE(e, a, NULL)
#define TEST_ASSERT_INT_WITHIN_MESSAGE(d, e, a, m) UnityAssertIntWithin((unsigned long long)(d), (long long)(e), (long long)(a), (m), __LINE__)
#define TEST_ASSERT_INT_WITHIN(d, e, a) TEST_ASSERT_INT_WITHIN_MESSAGE(d, e, a, NULL)
#define TEST_ASSERT_UINT_WITHIN_MESSAGE(d, e, a, m) UnityAssertUIntWithin((unsigned long long)(d), (unsigned long long)(e), (unsigned long long)(a), (m), __LINE__)
#define TEST_ASSERT_UINT_WITHIN(d, e, a) TEST_ASSERT_UINT_WITHIN_MESSAGE(d, e, a, NULL)
#define UNITY_CMP_GT 1
#define UNITY_CMP_LT 2
#define UNITY_CMP_GE 3
#define UNITY_CMP_LE 4
#define TEST_ASSERT_GREATER_THAN_MESSAGE(t, a, m) UnityAssertCompareInt((long long)(t), (long long)(a), UNITY_CMP_GT, (m), __LINE__)
#define TEST_ASSERT_GREATER_THAN(t, a) TEST_ASSERT_GREATER_THAN_MESSAGE(t, a, NULL)
#define TEST_ASSERT_LESS_THAN_MESSAGE(t, a, m) UnityAssertCompareInt((long long)(t), (long long)(a), UNITY_CMP_LT, (m), __LINE__)
#define TEST_ASSERT_LESS_THAN(t, a) TEST_ASSERT_LESS_THAN_MESSAGE(t, a, NULL)
#define TEST_ASSERT_GREATER_OR_EQUAL_MESSAGE(t, a, m) UnityAssertCompareInt((long long)(t), (long long)(a), UNITY_CMP_GE, (m), __LINE__)
#define TEST_ASSERT_GREATER_OR_EQUAL(t, a) TEST_ASSERT_GREATER_OR_EQUAL_MESSAGE(t, a, NULL)
#define TEST_ASSERT_LESS_OR_EQUAL_MESSAGE(t, a, m) UnityAssertCompareInt((long long)(t), (long long)(a), UNITY_CMP_LE, (m), __LINE__)
#define TEST_ASSERT_LESS_OR_EQUAL(t, a) TEST_ASSERT_LESS_OR_EQUAL_MESSAGE(t, a, NULL)

/* ---- reals: |expected - actual| <= delta; EQUAL uses Unity's relative precision ---- */
#define TEST_ASSERT_FLOAT_WITHIN_MESSAGE(d, e, a, m) UnityAssertDoubleWithin((double)(float)(d), (double)(float)(e), (double)(float)(a), (m), __LINE__)
#define TEST_ASSERT_FLOAT_WITHIN(d, e, a) TEST_ASSERT_FLOAT_WITHIN_MESSAGE(d, e, a, NULL)
#define TEST_ASSERT_EQUAL_FLOAT_MESSAGE(e, a, m) UnityAssertDoubleWithin((double)((float)(e) * UNITY_FLOAT_PRECISION), (double)(float)(e), (double)(float)(a), (m), __LINE__)
#define TEST_ASSERT_EQUAL_FLOAT(e, a) TEST_ASSERT_EQUAL_FLOAT_MESSAGE(e, a, NULL)
#define TEST_ASSERT_DOUBLE_WITHIN_MESSAGE(d, e, a, m) UnityAssertDoubleWithin((double)(d), (double)(e), (double)(a), (m), __LINE__)
#define TEST_ASSERT_DOUBLE_WITHIN(d, e, a) TEST_ASSERT_DOUBLE_WITHIN_MESSAGE(d, e, a, NULL)
#define TEST_ASSERT_EQUAL_DOUBLE_MESSAGE(e, a, m) UnityAssertDoubleWithin((double)(e) * UNITY_DOUBLE_PRECISION, (double)(e), (double)(a), (m), __LINE__)
#define TEST_ASSERT_EQUAL_DOUBLE(e, a) TEST_ASSERT_EQUAL_DOUBLE_MESSAGE(e, a, NULL)
#define TEST_ASSERT_GREATER_THAN_DOUBLE_MESSAGE(t, a, m) UnityAssertCompareDouble((double)(t), (double)(a), UNITY_CMP_GT, (m), __LINE__)
#define TEST_ASSERT_GREATER_THAN_DOUBLE(t, a) TEST_ASSERT_GREATER_THAN_DOUBLE_MESSAGE(t, a, NULL)
#define TEST_ASSERT_LESS_THAN_DOUBLE_MESSAGE(t, a, m) UnityAssertCompareDouble((double)(t), (double)(a), UNITY_CMP_LT, (m), __LINE__)
#define TEST_ASSERT_LESS_THAN_DOUBLE(t, a) TEST_ASSERT_LESS_THAN_DOUBLE_MESSAGE(t, a, NULL)
#define TEST_ASSERT_GREATER_THAN_FLOAT_MESSAGE(t, a, m) UnityAssertCompareDouble((double)(float)(t), (double)(float)(a), UNITY_CMP_GT, (m), __LINE__)
#define TEST_ASSERT_GREATER_THAN_FLOAT(t, a) TEST_ASSERT_GREATER_THAN_FLOAT_MESSAGE(t, a, NULL)
#define TEST_ASSERT_LESS_THAN_FLOAT_MESSAGE(t, a, m) UnityAssertCompareDouble((double)(float)(t), (double)(float)(a), UNITY_CMP_LT, (m), __LINE__)
#define TEST_ASSERT_LESS_THAN_FLOAT(t, a) TEST_ASSERT_LESS_THAN_FLOAT_MESSAGE(t, a, NULL)
#define UNITY_IS_NAN 1
#define UNITY_IS_INF 2
#define UNITY_IS_NEG_INF 3
#define UNITY_IS_DETERMINATE 4
#define UNITY_IS_NOT_NAN 5
#define TEST_ASSERT_FLOAT_IS_NAN(a) UnityAssertDoubleSpecial((double)(float)(a), UNITY_IS_NAN, NULL, __LINE__)
#define TEST_ASSERT_DOUBLE_IS_NAN(a) UnityAssertDoubleSpecial((double)(a), UNITY_IS_NAN, NULL, __LINE__)
#define TEST_ASSERT_FLOAT_IS_NOT_NAN(a) UnityAssertDoubleSpecial((double)(float)(a), UNITY_IS_NOT_NAN, NULL, __LINE__)
#define TEST_ASSERT_DOUBLE_IS_NOT_NAN(a) UnityAssertDoubleSpecial((double)(a), UNITY_IS_NOT_NAN, NULL, __LINE__)
#define TEST_ASSERT_FLOAT_IS_INF(a) UnityAssertDoubleSpecial((double)(float)(a), UNITY_IS_INF, NULL, __LINE__)
#define TEST_ASSERT_DOUBLE_IS_INF(a) UnityAssertDoubleSpecial((double)(a), UNITY_IS_INF, NULL, __LINE__)
#define TEST_ASSERT_FLOAT_IS_NEG_INF(a) UnityAssertDoubleSpecial((double)(float)(a), UNITY_IS_NEG_INF, NULL, __LINE__)
#define TEST_ASSERT_DOUBLE_IS_NEG_INF(a) UnityAssertDoubleSpecial((double)(a), UNITY_IS_NEG_INF, NULL, __LINE__)
#define TEST_ASSERT_FLOAT_IS_DETERMINATE(a) UnityAssertDoubleSpecial((double)(float)(a), UNITY_IS_DETERMINATE, NULL, __LINE__)
#define TEST_ASSERT_DOUBLE_IS_DETERMINATE(a) UnityAssertDoubleSpecial((double)(a), UNITY_IS_DETERMINATE, NULL, __LINE__)

/* ---- arrays, memory, strings ---- */
#define TEST_ASSERT_EQUAL_INT_ARRAY_MESSAGE(e, a, n, m) UnityAssertIntArray((e), (a), (size_t)(n), (m), __LINE__)
#define TEST_ASSERT_EQUAL_INT_ARRAY(e, a, n) TEST_ASSERT_EQUAL_INT_ARRAY_MESSAGE(e, a, n, NULL)
#define TEST_ASSERT_EQUAL_UINT8_ARRAY_MESSAGE(e, a, n, m) UnityAssertBytes((e), (a), (size_t)(n), 0, (m), __LINE__)
#define TEST_ASSERT_EQUAL_UINT8_ARRAY(e, a, n) TEST_ASSERT_EQUAL_UINT8_ARRAY_MESSAGE(e, a, n, NULL)
#define TEST_ASSERT_EQUAL_HEX8_ARRAY_MESSAGE(e, a, n, m) UnityAssertBytes((e), (a), (size_t)(n), 1, (m), __LINE__)
#define TEST_ASSERT_EQUAL_HEX8_ARRAY(e, a, n) TEST_ASSERT_EQUAL_HEX8_ARRAY_MESSAGE(e, a, n, NULL)
#define TEST_ASSERT_EQUAL_MEMORY_MESSAGE(e, a, len, m) UnityAssertBytes((e), (a), (size_t)(len), 1, (m), __LINE__)
#define TEST_ASSERT_EQUAL_MEMORY(e, a, len) TEST_ASSERT_EQUAL_MEMORY_MESSAGE(e, a, len, NULL)
#define TEST_ASSERT_EQUAL_FLOAT_ARRAY_MESSAGE(e, a, n, m) UnityAssertFloatArray((e), (a), (size_t)(n), (m), __LINE__)
#define TEST_ASSERT_EQUAL_FLOAT_ARRAY(e, a, n) TEST_ASSERT_EQUAL_FLOAT_ARRAY_MESSAGE(e, a, n, NULL)
#define TEST_ASSERT_EQUAL_DOUBLE_ARRAY_MESSAGE(e, a, n, m) UnityAssertDoubleArray((e), (a), (size_t)(n), (m), __LINE__)
#define TEST_ASSERT_EQUAL_DOUBLE_ARRAY(e, a, n) TEST_ASSERT_EQUAL_DOUBLE_ARRAY_MESSAGE(e, a, n, NULL)
#define TEST_ASSERT_EQUAL_STRING_MESSAGE(e, a, m) UnityAssertString((e), (a), (m), __LINE__)
#define TEST_ASSERT_EQUAL_STRING(e, a) TEST_ASSERT_EQUAL_STRING_MESSAGE(e, a, NULL)

#ifdef __cplusplus
}
#endif

#endif /* GYROKIT_UNITY_H */
