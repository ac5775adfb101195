/* fuzz_input.h - decoding of libFuzzer bytes into the arguments of the fuzz targets.
 *
 * A real is one selector byte: values 0..47 pick an "interesting" value (zeros, ones, NaN,
 * +-Inf, denormals, the extremes of float and double, powers of ten), 48..127 a small signed
 * number (sel - 88)/8 (so typical physical values are reachable), 128..255 the next 8 bytes
 * read as a raw IEEE double (any bit pattern). Missing bytes read as 0.
 * Shared by the libFuzzer targets and the plain replay harness (replay_main.c). */
#ifndef GK_FUZZ_INPUT_H
#define GK_FUZZ_INPUT_H

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

typedef struct fz_in {
    const uint8_t *p;
    size_t n;
} fz_in;

static uint8_t fz_u8(fz_in *in)
{
    uint8_t v = 0;
    if (in->n > 0) {
        v = in->p[0];
        in->p++;
        in->n--;
    }
    return v;
}

static uint32_t fz_u32(fz_in *in)
{
    uint32_t v = 0;
    int k;
    for (k = 0; k < 4; k++) v |= (uint32_t)fz_u8(in) << (8 * k);
    return v;
}

static double fz_interesting(unsigned k)
{
    static const double t[48] = {0.0,
                                 -0.0,
                                 1.0,
                                 -1.0,
                                 0.5,
                                 -0.5,
                                 2.0,
                                 -2.0,
                                 NAN,
                                 -NAN,
                                 INFINITY,
                                 -INFINITY,
                                 DBL_MAX,
                                 -DBL_MAX,
                                 DBL_MIN,
                                 -DBL_MIN,
                                 4.9406564584124654e-324,
                                 -4.9406564584124654e-324,
                                 FLT_MAX,
                                 -FLT_MAX,
                                 FLT_MIN,
                                 1.4e-45,
                                 1e-300,
                                 1e300,
                                 1e-12,
                                 -1e-12,
                                 1e12,
                                 -1e12,
                                 1e-6,
                                 1e6,
                                 1e-3,
                                 1e3,
                                 10.0,
                                 100.0,
                                 1e4,
                                 1e5,
                                 0.1,
                                 0.8,
                                 -0.8,
                                 2.6832815729997476,
                                 3.14159265358979323846,
                                 6.28318530717958647692,
                                 1.0000000000000002,
                                 0.9999999999999999,
                                 16777216.0,
                                 8388607.0,
                                 -8388608.0,
                                 1e30};
    return t[k % 48u];
}

static double fz_real(fz_in *in)
{
    uint8_t sel = fz_u8(in);
    if (sel < 48u) return fz_interesting(sel);
    if (sel < 128u) return ((double)sel - 88.0) / 8.0;
    {
        uint8_t b[8] = {0, 0, 0, 0, 0, 0, 0, 0};
        double v;
        int k;
        for (k = 0; k < 8; k++) b[k] = fz_u8(in);
        memcpy(&v, b, sizeof v);
        return v;
    }
}

/* A real that is positive and usually of a physically sensible size: 10^(sel/16 - 6). */
static double fz_pos(fz_in *in)
{
    uint8_t sel = fz_u8(in);
    if (sel >= 240u) return fz_real(in);
    return pow(10.0, (double)sel / 16.0 - 6.0);
}

/* Abort with the property that failed (the replay harness and libFuzzer both report it). */
#define FZ_CHECK(cond)                                                                             \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fz_fail(#cond, __FILE__, __LINE__);                                                    \
        }                                                                                          \
    } while (0)

#include <stdio.h>
#include <stdlib.h>
static void fz_fail(const char *what, const char *file, int line)
{
    fprintf(stderr, "%s:%d: property violated: %s\n", file, line, what);
    abort();
}

#endif
