/* bench_tfg.c - throughput of the TFG demodulator (gk_tfg_demod_process).
 *
 *   bench_tfg FILE.f64 FS F0 DECIM ORDER REPS
 *
 * Reads little-endian float64 samples from FILE, converts them to gk_real, demodulates them
 * REPS times (re-initialised each time) and prints one line
 *   "real=<type> n=<samples> decim=<D> order=<N> best_s=<seconds> samples_per_s=<rate>
 *    rate_last=<..> quad_last=<..>"
 * Under callgrind use REPS=1 and --toggle-collect=gk_tfg_demod_process. Host code (stdio). */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "gyrokit/tfg.h"

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv)
{
    FILE *f;
    long sz;
    size_t n, i, no = 0;
    double *xd, best = 1e300;
    gk_real *x, *rate, *quad;
    gk_tfg_demod d;
    gk_tfg_demod_config c;
    int reps, r;
    if (argc != 7) {
        fprintf(stderr, "usage: bench_tfg FILE.f64 FS F0 DECIM ORDER REPS\n");
        return 2;
    }
    f = fopen(argv[1], "rb");
    if (!f) {
        perror(argv[1]);
        return 2;
    }
    fseek(f, 0, SEEK_END);
    sz = ftell(f);
    fseek(f, 0, SEEK_SET);
    n = (size_t)sz / sizeof(double);
    xd = malloc(n * sizeof *xd);
    x = malloc(n * sizeof *x);
    rate = malloc(n * sizeof *rate);
    quad = malloc(n * sizeof *quad);
    if (!xd || !x || !rate || !quad || fread(xd, sizeof *xd, n, f) != n) {
        fprintf(stderr, "read failed\n");
        return 2;
    }
    fclose(f);
    for (i = 0; i < n; i++) x[i] = (gk_real)xd[i];
    gk_tfg_demod_config_default(&c);
    c.fs_hz = (gk_real)atof(argv[2]);
    c.f0_hz = (gk_real)atof(argv[3]);
    c.decim = (uint32_t)atol(argv[4]);
    c.order = atoi(argv[5]);
    reps = atoi(argv[6]);
    for (r = 0; r < reps; r++) {
        double t0, t1;
        gk_status st = gk_tfg_demod_init(&d, &c);
        if (st != GK_OK) {
            fprintf(stderr, "init: %s\n", gk_status_str(st));
            return 2;
        }
        {
            gk_tfg_demod_out o;
            o.rate = rate;
            o.quad = quad;
            o.cap = n;
            t0 = now_s();
            st = gk_tfg_demod_process(&d, x, n, &o);
            t1 = now_s();
            no = o.n_out;
        }
        if (st < 0) {
            fprintf(stderr, "process: %s\n", gk_status_str(st));
            return 3;
        }
        if (t1 - t0 < best) best = t1 - t0;
    }
    printf("real=%s n=%zu decim=%u order=%d best_s=%.6g samples_per_s=%.6g rate_last=%.17g "
           "quad_last=%.17g\n",
           gk_real_name(), n, (unsigned)c.decim, c.order, best, (double)n / best,
           (double)rate[no - 1], (double)quad[no - 1]);
    free(xd);
    free(x);
    free(rate);
    free(quad);
    return 0;
}
