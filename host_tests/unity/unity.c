/*
 * unity.c - gyrokit's independent implementation of the Unity test API subset
 * declared in unity.h (see there). Written for gyrokit; contains no Unity code.
 * A failing assertion ends the current test through longjmp, as Unity does.
 */
#include "unity.h"

#include <math.h>
#include <setjmp.h>
#include <stdio.h>
#include <string.h>

static struct {
    const char *file;
    const char *test;
    int test_line;
    unsigned tests, failures, ignored;
    int current_failed, current_ignored;
    jmp_buf abort_frame;
} U;

static void print_where(int line)
{
    printf("%s:%d:%s:", U.file ? U.file : "?", line, U.test ? U.test : "?");
}

static void end_test_fail(int line, const char *detail, const char *msg)
{
    print_where(line);
    printf("FAIL");
    if (detail && detail[0]) printf(": %s", detail);
    if (msg && msg[0]) printf(" %s%s", (detail && detail[0]) ? ". " : ": ", msg);
    printf("\n");
    fflush(stdout);
    U.current_failed = 1;
    longjmp(U.abort_frame, 1);
}

void UnityBegin(const char *filename)
{
    memset(&U, 0, sizeof U);
    U.file = filename;
}

int UnityEnd(void)
{
    printf("\n-----------------------\n");
    printf("%u Tests %u Failures %u Ignored\n", U.tests, U.failures, U.ignored);
    printf("%s\n", U.failures ? "FAIL" : "OK");
    fflush(stdout);
    return (int)U.failures;
}

void UnityDefaultTestRun(UnityTestFunction func, const char *name, int line)
{
    U.test = name;
    U.test_line = line;
    U.current_failed = 0;
    U.current_ignored = 0;
    U.tests++;
    if (setjmp(U.abort_frame) == 0) {
        setUp();
        func();
    }
    if (setjmp(U.abort_frame) == 0) {
        tearDown();
    }
    if (U.current_failed) {
        U.failures++;
    } else if (U.current_ignored) {
        U.ignored++;
    } else {
        print_where(line);
        printf("PASS\n");
    }
    fflush(stdout);
    U.test = NULL;
}

void UnityFail(const char *msg, int line) { end_test_fail(line, "", msg); }

void UnityIgnore(const char *msg, int line)
{
    print_where(line);
    printf("IGNORE");
    if (msg && msg[0]) printf(": %s", msg);
    printf("\n");
    U.current_ignored = 1;
    longjmp(U.abort_frame, 1);
}

void UnityPass(int line)
{
    (void)line;
    longjmp(U.abort_frame, 1);
}

void UnityMessage(const char *msg, int line)
{
    print_where(line);
    printf("INFO: %s\n", msg ? msg : "");
}

void UnityAssertBool(int condition, const char *what, const char *msg, int line)
{
    if (!condition) end_test_fail(line, what, msg);
}

void UnityAssertPointer(const void *p, int want_null, const char *msg, int line)
{
    if (want_null && p != NULL) end_test_fail(line, "Expected NULL", msg);
    if (!want_null && p == NULL) end_test_fail(line, "Expected Non-NULL", msg);
}

void UnityAssertEqualInt(long long expected, long long actual, const char *msg, int line)
{
    char buf[96];
    if (expected == actual) return;
    snprintf(buf, sizeof buf, "Expected %lld Was %lld", expected, actual);
    end_test_fail(line, buf, msg);
}

void UnityAssertEqualUInt(unsigned long long expected, unsigned long long actual, const char *msg,
                          int line)
{
    char buf[96];
    if (expected == actual) return;
    snprintf(buf, sizeof buf, "Expected %llu Was %llu", expected, actual);
    end_test_fail(line, buf, msg);
}

void UnityAssertEqualHex(unsigned long long expected, unsigned long long actual, int nibbles,
                         const char *msg, int line)
{
    char buf[96];
    if (expected == actual) return;
    snprintf(buf, sizeof buf, "Expected 0x%0*llX Was 0x%0*llX", nibbles, expected, nibbles,
             actual);
    end_test_fail(line, buf, msg);
}

void UnityAssertIntWithin(unsigned long long delta, long long expected, long long actual,
                          const char *msg, int line)
{
    char buf[128];
    unsigned long long diff = (actual > expected) ? (unsigned long long)(actual - expected)
                                                  : (unsigned long long)(expected - actual);
    if (diff <= delta) return;
    snprintf(buf, sizeof buf, "Values Not Within Delta %llu Expected %lld Was %lld", delta,
             expected, actual);
    end_test_fail(line, buf, msg);
}

void UnityAssertUIntWithin(unsigned long long delta, unsigned long long expected,
                           unsigned long long actual, const char *msg, int line)
{
    char buf[128];
    unsigned long long diff = (actual > expected) ? actual - expected : expected - actual;
    if (diff <= delta) return;
    snprintf(buf, sizeof buf, "Values Not Within Delta %llu Expected %llu Was %llu", delta,
             expected, actual);
    end_test_fail(line, buf, msg);
}

void UnityAssertCompareInt(long long threshold, long long actual, int op, const char *msg,
                           int line)
{
    char buf[128];
    int ok = 0;
    const char *word = "";
    switch (op) {
    case UNITY_CMP_GT: ok = actual > threshold; word = "greater than"; break;
    case UNITY_CMP_LT: ok = actual < threshold; word = "less than"; break;
    case UNITY_CMP_GE: ok = actual >= threshold; word = "greater or equal to"; break;
    default: ok = actual <= threshold; word = "less or equal to"; break;
    }
    if (ok) return;
    snprintf(buf, sizeof buf, "Expected %s %lld Was %lld", word, threshold, actual);
    end_test_fail(line, buf, msg);
}

/* Unity's rule: equal infinities and NaN==NaN pass; otherwise |a-e| <= |delta|. */
static int reals_within(double delta, double expected, double actual)
{
    double diff;
    if (isinf(expected) && isinf(actual)) return (expected > 0) == (actual > 0);
    if (isnan(expected) && isnan(actual)) return 1;
    diff = fabs(actual - expected);
    if (isnan(diff) || isinf(diff)) return 0;
    return diff <= fabs(delta);
}

void UnityAssertDoubleWithin(double delta, double expected, double actual, const char *msg,
                             int line)
{
    char buf[160];
    if (reals_within(delta, expected, actual)) return;
    snprintf(buf, sizeof buf, "Values Not Within Delta %.9g Expected %.17g Was %.17g", delta,
             expected, actual);
    end_test_fail(line, buf, msg);
}

void UnityAssertCompareDouble(double threshold, double actual, int op, const char *msg, int line)
{
    char buf[160];
    int ok = (op == UNITY_CMP_GT) ? (actual > threshold) : (actual < threshold);
    if (ok) return;
    snprintf(buf, sizeof buf, "Expected %s %.17g Was %.17g",
             op == UNITY_CMP_GT ? "greater than" : "less than", threshold, actual);
    end_test_fail(line, buf, msg);
}

void UnityAssertDoubleSpecial(double actual, int which, const char *msg, int line)
{
    char buf[96];
    int ok;
    const char *want;
    switch (which) {
    case UNITY_IS_NAN: ok = isnan(actual); want = "NaN"; break;
    case UNITY_IS_NOT_NAN: ok = !isnan(actual); want = "Not NaN"; break;
    case UNITY_IS_INF: ok = isinf(actual) && actual > 0; want = "Infinity"; break;
    case UNITY_IS_NEG_INF: ok = isinf(actual) && actual < 0; want = "Negative Infinity"; break;
    default: ok = isfinite(actual); want = "Determinate"; break;
    }
    if (ok) return;
    snprintf(buf, sizeof buf, "Expected %s Was %.17g", want, actual);
    end_test_fail(line, buf, msg);
}

void UnityAssertFloatArray(const float *expected, const float *actual, size_t n, const char *msg,
                           int line)
{
    char buf[200];
    size_t i;
    if (!expected || !actual) end_test_fail(line, "Array pointer is NULL", msg);
    for (i = 0; i < n; i++) {
        double e = (double)expected[i], a = (double)actual[i];
        if (!reals_within(e * (double)UNITY_FLOAT_PRECISION, e, a)) {
            snprintf(buf, sizeof buf, "Element %lu Expected %.9g Was %.9g", (unsigned long)i, e, a);
            end_test_fail(line, buf, msg);
        }
    }
}

void UnityAssertDoubleArray(const double *expected, const double *actual, size_t n,
                            const char *msg, int line)
{
    char buf[200];
    size_t i;
    if (!expected || !actual) end_test_fail(line, "Array pointer is NULL", msg);
    for (i = 0; i < n; i++) {
        if (!reals_within(expected[i] * UNITY_DOUBLE_PRECISION, expected[i], actual[i])) {
            snprintf(buf, sizeof buf, "Element %lu Expected %.17g Was %.17g", (unsigned long)i, expected[i],
                     actual[i]);
            end_test_fail(line, buf, msg);
        }
    }
}

void UnityAssertIntArray(const int *expected, const int *actual, size_t n, const char *msg,
                         int line)
{
    char buf[128];
    size_t i;
    if (!expected || !actual) end_test_fail(line, "Array pointer is NULL", msg);
    for (i = 0; i < n; i++) {
        if (expected[i] != actual[i]) {
            snprintf(buf, sizeof buf, "Element %lu Expected %d Was %d", (unsigned long)i, expected[i],
                     actual[i]);
            end_test_fail(line, buf, msg);
        }
    }
}

void UnityAssertBytes(const void *expected, const void *actual, size_t n, int hex,
                      const char *msg, int line)
{
    char buf[128];
    const unsigned char *e = (const unsigned char *)expected;
    const unsigned char *a = (const unsigned char *)actual;
    size_t i;
    if (!expected || !actual) end_test_fail(line, "Array pointer is NULL", msg);
    for (i = 0; i < n; i++) {
        if (e[i] != a[i]) {
            if (hex)
                snprintf(buf, sizeof buf, "Byte %lu Expected 0x%02X Was 0x%02X", (unsigned long)i, e[i], a[i]);
            else
                snprintf(buf, sizeof buf, "Element %lu Expected %u Was %u", (unsigned long)i, e[i], a[i]);
            end_test_fail(line, buf, msg);
        }
    }
}

void UnityAssertString(const char *expected, const char *actual, const char *msg, int line)
{
    char buf[256];
    if (expected == NULL && actual == NULL) return;
    if (expected && actual && strcmp(expected, actual) == 0) return;
    snprintf(buf, sizeof buf, "Expected '%.100s' Was '%.100s'", expected ? expected : "(null)",
             actual ? actual : "(null)");
    end_test_fail(line, buf, msg);
}
