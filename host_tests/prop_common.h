/* prop_common.h - shared helpers of the stateful property tests host_tests/test_prop_*.c.
 *
 * Each test drives a long seeded random sequence of valid and hostile calls on a subject
 * instance and feeds a twin instance exactly what the contracts say the subject consumed:
 * nothing of a call that failed without consuming, the consumed prefix where a call documents
 * partial consumption, the documented resynchronisation where an error changes state by design.
 * After every call the two are compared member by member (reals by their bits; never memcmp of
 * whole structs, whose padding and enum sizes differ between toolchains) and every output the
 * subject delivered is compared bit for bit with the twin's.
 *
 * Call count per module: PROP_DEFAULT_CALLS, or the first command-line argument, or the
 * environment variable GK_PROP_CALLS (make test-long runs 1e6 through
 * host_tests/py/test_prop_long.py). On the emulated boards (GK_TARGET_WATCHDOG, no command
 * line) the default is the same unless the test sets PROP_TARGET_CALLS lower, so that each test
 * case stays under a quarter of its instruction budget (port/cortex-m/test_budgets.txt). */
#ifndef GK_PROP_COMMON_H
#define GK_PROP_COMMON_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gyrokit/gk_common.h"
#include "unity.h"

/* PROP_TARGET_CALLS: a test may lower the count on the emulated boards (defined before this
 * header) where its sequence costs more instructions than the budget's quarter. */
#ifndef PROP_TARGET_CALLS
#define PROP_TARGET_CALLS 20000L
#endif
#ifdef GK_TARGET_WATCHDOG
#define PROP_DEFAULT_CALLS PROP_TARGET_CALLS
#else
#define PROP_DEFAULT_CALLS 20000L
#endif

static long prop_calls = PROP_DEFAULT_CALLS;

static inline void prop_parse_count(int argc, char **argv)
{
    const char *e = NULL;
    if (argc > 1) e = argv[1];
#ifndef GK_TARGET_WATCHDOG
    if (e == NULL) e = getenv("GK_PROP_CALLS");
#endif
    if (e != NULL) {
        long n = strtol(e, NULL, 10);
        if (n > 0) prop_calls = n;
    }
}

/* splitmix64: a seeded, portable generator (same sequence on every host and target). */
typedef struct prop_rng {
    uint64_t s;
} prop_rng;

static inline uint64_t prop_u64(prop_rng *r)
{
    uint64_t z = (r->s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/* uniform integer in [0, n) (n > 0; the modulo bias is irrelevant here) */
static inline uint32_t prop_below(prop_rng *r, uint32_t n)
{
    return (uint32_t)(prop_u64(r) % (uint64_t)n);
}

/* uniform real in [lo, hi) */
static inline gk_real prop_uni(prop_rng *r, double lo, double hi)
{
    double u = (double)(prop_u64(r) >> 11) * (1.0 / 9007199254740992.0);
    return (gk_real)(lo + (hi - lo) * u);
}

/* A hostile real: NaN, +-Inf, or a finite value out of every sensible range. */
static inline gk_real prop_hostile_real(prop_rng *r)
{
    volatile gk_real z = GK_R(0.0);
    switch (prop_below(r, 8)) {
    case 0:
        return z / z;
    case 1:
        return GK_R(1.0) / z;
    case 2:
        return GK_R(-1.0) / z;
    case 3:
        return GK_REAL_MAX;
    case 4:
        return -GK_REAL_MAX;
    case 5:
        return GK_R(0.0);
    case 6:
        return GK_R(-1.0);
#if GK_REAL_IS_FLOAT
    default:
        return GK_R(1.0e-45);
#else
    default:
        return 4.9406564584124654e-324;
#endif
    }
}

static inline int prop_finite(gk_real v) { return v == v && v - v == GK_R(0.0); }

/* ---- failure reporting: the call index and the operation name ---- */
static long prop_step;
static const char *prop_op = "";
static char prop_msg[256];

#define PROP_FAIL(...)                                                                             \
    do {                                                                                           \
        int n_ = snprintf(prop_msg, sizeof prop_msg, "call %ld (%s): ", prop_step, prop_op);       \
        if (n_ > 0 && (size_t)n_ < sizeof prop_msg)                                                \
            snprintf(prop_msg + n_, sizeof prop_msg - (size_t)n_, __VA_ARGS__);                    \
        TEST_FAIL_MESSAGE(prop_msg);                                                               \
    } while (0)

#define PROP_CHECK(cond)                                                                           \
    do {                                                                                           \
        if (!(cond)) PROP_FAIL("%s (line %d)", #cond, __LINE__);                                   \
    } while (0)

#define PROP_STATUS(got, want)                                                                     \
    do {                                                                                           \
        gk_status g_ = (got), w_ = (want);                                                         \
        if (g_ != w_)                                                                              \
            PROP_FAIL("status %d (%s), documented %d (%s) (line %d)", (int)g_, gk_status_str(g_),  \
                      (int)w_, gk_status_str(w_), __LINE__);                                       \
    } while (0)

/* Bit-for-bit equality of two reals (NaN payloads and signed zeros included). */
static inline int prop_same_real(gk_real a, gk_real b) { return memcmp(&a, &b, sizeof a) == 0; }

/* Member comparison: the first differing member is named. */
#define EQ_R(a, b, m)                                                                              \
    do {                                                                                           \
        if (!prop_same_real((a)->m, (b)->m))                                                       \
            PROP_FAIL("member %s differs: %.9g vs %.9g (line %d)", #m, (double)(a)->m,             \
                      (double)(b)->m, __LINE__);                                                   \
    } while (0)
#define EQ_I(a, b, m)                                                                              \
    do {                                                                                           \
        if ((a)->m != (b)->m)                                                                      \
            PROP_FAIL("member %s differs: %lld vs %lld (line %d)", #m, (long long)(a)->m,          \
                      (long long)(b)->m, __LINE__);                                                \
    } while (0)

static inline void prop_same_reals(const gk_real *a, const gk_real *b, size_t n, const char *what)
{
    size_t k;
    for (k = 0; k < n; k++)
        if (!prop_same_real(a[k], b[k]))
            PROP_FAIL("%s[%u] differs from the twin's: %.9g vs %.9g", what, (unsigned)k,
                      (double)a[k], (double)b[k]);
}

/* Per-operation counters reported at the end of a run. */
typedef struct prop_tally {
    long calls, ok, warn, err;
} prop_tally;

static inline void prop_count(prop_tally *t, gk_status st)
{
    t->calls++;
    if (st == GK_OK)
        t->ok++;
    else if (st > 0)
        t->warn++;
    else
        t->err++;
}

static inline void prop_report(const char *module, const prop_tally *t, const char *extra)
{
    char msg[320];
    snprintf(msg, sizeof msg, "%s: %ld calls (%ld ok, %ld warnings, %ld errors) %s", module,
             t->calls, t->ok, t->warn, t->err, extra ? extra : "");
    TEST_MESSAGE(msg);
}

#endif
