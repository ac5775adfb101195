/*
 * gk_internal.h - private helpers shared by the library's translation units.
 * Not installed. Maps libm calls to the float or double variant so that the
 * float build never promotes to double (-Wdouble-promotion is an error there).
 */
#ifndef GYROKIT_GK_INTERNAL_H
#define GYROKIT_GK_INTERNAL_H

#include <math.h>
#include <stdint.h>
#include "gyrokit/gk_common.h"

#ifdef GK_REAL_FLOAT
#define GK_SQRT(x) sqrtf(x)
#define GK_SIN(x) sinf(x)
#define GK_COS(x) cosf(x)
#define GK_TAN(x) tanf(x)
#define GK_ATAN2(y, x) atan2f((y), (x))
#define GK_ATAN(x) atanf(x)
#define GK_ASIN(x) asinf(x)
#define GK_ACOS(x) acosf(x)
#define GK_EXP(x) expf(x)
#define GK_EXPM1(x) expm1f(x)
#define GK_LOG(x) logf(x)
#define GK_LOG1P(x) log1pf(x)
#define GK_SINH(x) sinhf(x)
#define GK_COSH(x) coshf(x)
#define GK_TANH(x) tanhf(x)
#define GK_FABS(x) fabsf(x)
#define GK_FLOOR(x) floorf(x)
#define GK_CEIL(x) ceilf(x)
#define GK_FMOD(x, y) fmodf((x), (y))
#define GK_HYPOT(x, y) hypotf((x), (y))
#define GK_POW(x, y) powf((x), (y))
#define GK_LDEXP(x, e) ldexpf((x), (e))
#define GK_COPYSIGN(x, y) copysignf((x), (y))
#define GK_RINT(x) rintf(x)
#define GK_FREXP(x, e) frexpf((x), (e))
#define GK_CBRT(x) cbrtf(x)
#else
#define GK_SQRT(x) sqrt(x)
#define GK_SIN(x) sin(x)
#define GK_COS(x) cos(x)
#define GK_TAN(x) tan(x)
#define GK_ATAN2(y, x) atan2((y), (x))
#define GK_ATAN(x) atan(x)
#define GK_ASIN(x) asin(x)
#define GK_ACOS(x) acos(x)
#define GK_EXP(x) exp(x)
#define GK_EXPM1(x) expm1(x)
#define GK_LOG(x) log(x)
#define GK_LOG1P(x) log1p(x)
#define GK_SINH(x) sinh(x)
#define GK_COSH(x) cosh(x)
#define GK_TANH(x) tanh(x)
#define GK_FABS(x) fabs(x)
#define GK_FLOOR(x) floor(x)
#define GK_CEIL(x) ceil(x)
#define GK_FMOD(x, y) fmod((x), (y))
#define GK_HYPOT(x, y) hypot((x), (y))
#define GK_POW(x, y) pow((x), (y))
#define GK_LDEXP(x, e) ldexp((x), (e))
#define GK_COPYSIGN(x, y) copysign((x), (y))
#define GK_RINT(x) rint(x)
#define GK_FREXP(x, e) frexp((x), (e))
#define GK_CBRT(x) cbrt(x)
#endif

#define GK_PI GK_R(3.14159265358979323846)
#define GK_TWO_PI GK_R(6.28318530717958647692)

/* Finite test that works under -ffast-math as well as without it. */
static inline int gk_finite(gk_real x) { return (x == x) && (x - x == GK_R(0.0)); }

/* Keeps a static function out of its callers (a hot loop's registers or a large frame stay
 * in that function; the call graph stays direct, for the stack analysis). */
#if defined(__GNUC__)
#define GK_NOINLINE __attribute__((noinline))
#else
#define GK_NOINLINE
#endif

/* Magic values stored in an instance's first member to detect use before init. */
#define GK_MAGIC_CVG 0x47435647u      /* "GCVG" */
#define GK_MAGIC_TFG 0x47544647u      /* "GTFG" */
#define GK_MAGIC_FM 0x47464d30u       /* "GFM0" */
#define GK_MAGIC_FM_TRACK 0x47465452u /* "GFTR" */

/* Exact phase accumulators (the TFG demodulator's NCO and the FM tracker's): a frequency as a
 * 64-bit count of turns per sample, and a turn count back as a signed fraction of a turn. */
#define GKI_TWO64 GK_R(18446744073709551616.0)

/* round(f/fs * 2^64) for 0 < f < fs/2, computed exactly from the binary mantissas (at most 66
 * shift-subtract steps; lib/gk_common.c: one copy for every module). */
uint64_t gki_phase_increment(gk_real f, gk_real fs);

/* Signed value of a 64-bit turn count in [-0.5, 0.5) turns, as gk_real. */
static inline gk_real gki_turns_signed(uint64_t u)
{
    if (u & ((uint64_t)1 << 63)) return -((gk_real)((~u) + 1u) / GKI_TWO64);
    return (gk_real)u / GKI_TWO64;
}

#endif /* GYROKIT_GK_INTERNAL_H */
