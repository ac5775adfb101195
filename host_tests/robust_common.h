/* robust_common.h - shared helpers of the adversarial tests host_tests/test_robust_*.c:
 * the input classes (NaN, +-Inf, zero, negative, denormal, huge), guard bytes around caller
 * structs, and a status-matrix check that names the function and input class on failure. */
#ifndef GK_ROBUST_COMMON_H
#define GK_ROBUST_COMMON_H

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gyrokit/gk_common.h"
#include "unity.h"

/* Input classes of a real argument, in the column order of tools/docs/robustness.md. */
enum { RC_NAN, RC_PINF, RC_NINF, RC_ZERO, RC_NEG, RC_DENORM, RC_HUGE, RC_COUNT };
static const char *const rc_name[RC_COUNT] = {"NaN", "+Inf", "-Inf", "0", "-1", "denormal", "huge"};

static inline gk_real rc_value(int c)
{
    volatile gk_real z = GK_R(0.0);
    switch (c) {
    case RC_NAN:
        return z / z;
    case RC_PINF:
        return GK_R(1.0) / z;
    case RC_NINF:
        return GK_R(-1.0) / z;
    case RC_ZERO:
        return GK_R(0.0);
    case RC_NEG:
        return GK_R(-1.0);
#if GK_REAL_IS_FLOAT
    case RC_DENORM:
        return GK_R(1.0e-45);
    case RC_HUGE:
        return GK_R(3.0e38);
#else
    case RC_DENORM:
        return 4.9406564584124654e-324;
    case RC_HUGE:
        return 1.0e300;
#endif
    default:
        return GK_R(0.0);
    }
}

#define GUARD_BYTES 32
#define GUARD_FILL 0xC7
/* A caller struct of type T with guard bytes on both sides. */
#define GUARDED(T)                                                                                 \
    struct {                                                                                       \
        unsigned char pre[GUARD_BYTES];                                                            \
        T v;                                                                                       \
        unsigned char post[GUARD_BYTES];                                                           \
    }
#define GUARD_SET(g)                                                                               \
    (memset((g).pre, GUARD_FILL, GUARD_BYTES), memset((g).post, GUARD_FILL, GUARD_BYTES))

static inline int guard_intact(const unsigned char *p)
{
    int k;
    for (k = 0; k < GUARD_BYTES; k++)
        if (p[k] != GUARD_FILL) return 0;
    return 1;
}
#define GUARD_CHECK(g)                                                                             \
    TEST_ASSERT_TRUE_MESSAGE(guard_intact((g).pre) && guard_intact((g).post),                      \
                             "a guard byte next to a caller struct was overwritten")

/* Compare a status with the expected one, naming function and input. */
static inline void expect_status(gk_status got, gk_status want, const char *fn, const char *input)
{
    char msg[200];
    if (got == want) return;
    snprintf(msg, sizeof msg, "%s(%s): status %d (%s), documented %d (%s)", fn, input, (int)got,
             gk_status_str(got), (int)want, gk_status_str(want));
    TEST_FAIL_MESSAGE(msg);
}

static inline int all_finite(const gk_real *v, int n)
{
    int k;
    for (k = 0; k < n; k++)
        if (!(v[k] == v[k]) || !(v[k] - v[k] == GK_R(0.0))) return 0;
    return 1;
}

#endif
