/*
 * parity_main.c - the same library calls on the host and on the target, results printed as
 * exact bit patterns, so that `make target-parity` can report, per function, how many results
 * differ between the host float build and the Cortex-M4F float build (and host double vs
 * Cortex-M7 double) and by how many units in the last place.
 *
 * Built twice from this one file: with the host compiler against build/float (or build) and
 * with arm-none-eabi-gcc against the target library. Output lines: "<name> <index> <hex bits>".
 * Modules are included when their header exists.
 */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "gyrokit/gk_common.h"
#include "gk_internal.h" /* GK_SIN & co: the libm functions the library itself calls */

#if defined(__has_include)
#if __has_include("gyrokit/fm.h")
#include "gyrokit/fm.h"
#define PARITY_FM 1
#endif
#if __has_include("gyrokit/tfg.h")
#include "gyrokit/tfg.h"
#define PARITY_TFG 1
#endif
#if __has_include("gyrokit/cvg.h")
#include "gyrokit/cvg.h"
#define PARITY_CVG 1
#endif
#endif

static void out(const char *name, int i, gk_real v)
{
#if GK_REAL_IS_FLOAT
    uint32_t b;
    memcpy(&b, &v, sizeof b);
    printf("%s %d %08lx\n", name, i, (unsigned long)b);
#else
    uint64_t b;
    memcpy(&b, &v, sizeof b);
    printf("%s %d %08lx%08lx\n", name, i, (unsigned long)(b >> 32),
           (unsigned long)(b & 0xFFFFFFFFu));
#endif
}

static void out_status(const char *name, int i, int st)
{
    printf("%s.status %d %d\n", name, i, st);
}

int main(void)
{
    int i;
#ifdef PARITY_FM
    {
        gk_fm fm;
        gk_fm_config c;
        (void)gk_fm_config_default(&c);
        c.omega1 = GK_R(65650.0);
        c.omega2 = GK_R(63700.0);
        c.c1 = GK_R(1.99);
        c.c3 = GK_R(1.97);
        c.c2 = GK_R(-0.98);
        c.c4 = GK_R(-1.01);
        out_status("gk_fm_init", 0, (int)gk_fm_init(&fm, &c));
        for (i = 0; i < 200; ++i) {
            gk_real w = (gk_real)(i * 150) + GK_R(0.5), a = 0, b = 0, r = 0, s = 0;
            out_status("gk_fm_forward", i, (int)gk_fm_forward(&fm, w, &a, &b));
            out("gk_fm_forward.wn1", i, a);
            out("gk_fm_forward.wn2", i, b);
            out_status("gk_fm_rate_from_freqs", i, (int)gk_fm_rate_from_freqs(&fm, a, b, &r, &s));
            out("gk_fm_rate_from_freqs.rate", i, r);
            out("gk_fm_rate_from_freqs.sens", i, s);
            out_status("gk_fm_rate_from_split", i, (int)gk_fm_rate_from_split(&fm, b - a, &r, &s));
            out("gk_fm_rate_from_split.rate", i, r);
        }
    }
#endif
#ifdef PARITY_TFG
    {
        static gk_tfg_demod d;
        gk_tfg_demod_config c;
        int n = 0, settled = 0;
        (void)gk_tfg_demod_config_default(&c);
        c.fs_hz = GK_R(200000.0);
        c.f0_hz = GK_R(3125.0);
        c.cutoff_hz = GK_R(100.0);
        c.order = 4;
        c.decim = 10u;
        out_status("gk_tfg_demod_init", 0, (int)gk_tfg_demod_init(&d, &c));
        for (i = 0; i < 20000; ++i) {
            /* a rate-like amplitude step at sample 5000 on a carrier of 64 samples per period */
            gk_real amp = i < 5000 ? GK_R(0.25) : GK_R(0.75);
            gk_real x = amp * (gk_real)((i % 64) < 32 ? 1 : -1); /* square carrier: exact */
            gk_real r = 0, q = 0;
            int ready = 0;
            int st = (int)gk_tfg_demod_sample(&d, x, &r, &q, &ready);
            /* the first output that is not flagged GK_W_NOT_SETTLED, and any error */
            if (st < 0) out_status("gk_tfg_demod_sample", i, st);
            if (ready && st == 0 && !settled) {
                out_status("gk_tfg_demod_sample.settled", i, st);
                settled = 1;
            }
            if (ready && (n++ % 50) == 0) {
                out("gk_tfg_demod_sample.rate", i, r);
                out("gk_tfg_demod_sample.quad", i, q);
            }
        }
    }
#endif
#ifdef PARITY_CVG
    {
        static gk_cvg s;
        gk_cvg_config c;
        static const gk_real x0[4] = {GK_R(1.0), GK_R(0.0), GK_R(0.0), GK_R(0.0)};
        gk_real x[4];
        (void)gk_cvg_config_default(&c);
        out_status("gk_cvg_init", 0, (int)gk_cvg_init(&s, &c));
        out_status("gk_cvg_set_state", 0, (int)gk_cvg_set_state(&s, GK_R(0.0), x0, GK_R(0.01)));
        for (i = 0; i < 400; ++i) {
            int st = (i & 1) ? (int)gk_cvg_step(&s, GK_R(0.1), GK_R(0.01))
                             : (int)gk_cvg_step_linear(&s, GK_R(0.1), GK_R(0.01), GK_R(0.01));
            if (st != 0) out_status("gk_cvg_step", i, st);
            if (i % 10 == 9) {
                (void)gk_cvg_get(&s, x);
                out("gk_cvg_step.x1", i, x[0]);
                out("gk_cvg_step.x2", i, x[1]);
                out("gk_cvg_step.v1", i, x[2]);
            }
        }
    }
#endif
    /* The C library's own functions on a grid: where the host's and the target's libm differ. */
    for (i = 0; i < 1000; ++i) {
        gk_real x = (gk_real)(i - 500) * GK_R(0.00731) + GK_R(0.001);
        gk_real p = (gk_real)i * GK_R(0.0123) + GK_R(0.01);
        out("libm.sqrt", i, GK_SQRT(p));
        out("libm.sin", i, GK_SIN(x));
        out("libm.cos", i, GK_COS(x));
        out("libm.tan", i, GK_TAN(x * GK_R(0.4)));
        out("libm.atan2", i, GK_ATAN2(x, GK_R(1.3)));
        out("libm.exp", i, GK_EXP(x));
        out("libm.log", i, GK_LOG(p));
        out("libm.pow", i, GK_POW(p, GK_R(-0.125)));
        out("libm.acos", i, GK_ACOS(x * GK_R(0.27)));
        out("libm.cosh", i, GK_COSH(x));
    }
    printf("parity end\n");
    return 0;
}
