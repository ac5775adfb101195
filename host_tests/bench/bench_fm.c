/* bench_fm.c - time per call of the FM estimator (host, -O2, double build).
 *
 *   bench_fm            wall-clock ns per call (best of 5 runs over 4096 inputs x R)
 *   bench_fm --count N  run each function N times once (for callgrind instruction counts)
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "gyrokit/fm.h"

#define NIN 4096

static gk_real in_a[NIN], in_b[NIN], in_s[NIN], in_w[NIN];
static volatile gk_real sink;

/* CPU time of this process: on a shared machine the wall clock also counts the
 * time the process waits for a core; the CPU time does not (cache and SMT
 * contention still show). Both are printed. */
static double now_ns(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static void setup(gk_fm *fm)
{
    gk_fm_config c;
    gk_real wc;
    int i;
    gk_fm_config_default(&c);
    c.omega1 = (gk_real)65650.0;
    c.omega2 = (gk_real)63700.0;
    c.c1 = (gk_real)1.99;
    c.c3 = (gk_real)1.97;
    c.c2 = (gk_real)-0.98;
    c.c4 = (gk_real)-1.01;
    c.c21 = (gk_real)-1.0e9;
    c.c31 = (gk_real)-2.0e9;
    if (gk_fm_init(fm, &c) != GK_OK) {
        fprintf(stderr, "init failed\n");
        exit(1);
    }
    gk_fm_critical_rate(fm, &wc);
    for (i = 0; i < NIN; ++i) {
        /* rates spread over (0.05, 0.9) Wc, outside the dead zone */
        gk_real w = wc * (gk_real)(0.05 + 0.85 * (double)i / NIN);
        gk_real a, b, s;
        gk_fm_forward(fm, w, &a, &b);
        gk_fm_split(fm, (i & 1) ? w : -w, &s, NULL);
        in_a[i] = (i & 1) ? a : b; /* either order */
        in_b[i] = (i & 1) ? b : a;
        in_s[i] = s;
        in_w[i] = w;
    }
}

enum which { F_FREQS, F_SPLIT, F_FORWARD, F_FREQS_NL, F_N };
static const char *names[F_N] = {"gk_fm_rate_from_freqs", "gk_fm_rate_from_split", "gk_fm_forward",
                                 "gk_fm_rate_from_freqs_nl"};

static void run(const gk_fm *fm, enum which f, long count)
{
    long k;
    gk_real r = 0, s = 0, acc = 0;
    const gk_fm_amp amp = {GK_R(0.1), GK_R(0.1)};
    for (k = 0; k < count; ++k) {
        int i = (int)(k & (NIN - 1));
        switch (f) {
        case F_FREQS:
            gk_fm_rate_from_freqs(fm, in_a[i], in_b[i], &r, &s);
            break;
        case F_SPLIT:
            gk_fm_rate_from_split(fm, in_s[i], &r, &s);
            break;
        case F_FORWARD:
            gk_fm_forward(fm, in_w[i], &r, &s);
            break;
        case F_FREQS_NL:
            gk_fm_rate_from_freqs_nl(fm, in_a[i], in_b[i], &amp, &r, &s);
            break;
        default:
            break;
        }
        acc += r;
    }
    sink = acc;
}

int main(int argc, char **argv)
{
    gk_fm fm;
    int f, rep;
    setup(&fm);
    if (argc == 3 && strcmp(argv[1], "--count") == 0) {
        long n = atol(argv[2]);
        for (f = 0; f < F_N; ++f) {
            run(&fm, (enum which)f, n);
        }
        return 0;
    }
    printf("FM estimator, %s build, ns per call, best of 7 x %d calls (cpu time / wall clock)\n",
           GK_REAL_NAME, 64 * NIN);
    for (f = 0; f < F_N; ++f) {
        double best = 1e300, bestw = 1e300;
        for (rep = 0; rep < 7; ++rep) {
            double t0 = now_ns(CLOCK_PROCESS_CPUTIME_ID), w0 = now_ns(CLOCK_MONOTONIC), dt, dw;
            run(&fm, (enum which)f, 64L * NIN);
            dt = (now_ns(CLOCK_PROCESS_CPUTIME_ID) - t0) / (64.0 * NIN);
            dw = (now_ns(CLOCK_MONOTONIC) - w0) / (64.0 * NIN);
            if (dt < best) {
                best = dt;
            }
            if (dw < bestw) {
                bestw = dw;
            }
        }
        printf("  %-26s %8.1f ns cpu %8.1f ns wall\n", names[f], best, bestw);
    }
    return 0;
}
