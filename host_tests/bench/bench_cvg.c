/* bench_cvg.c - workloads for the CVG benchmark (host_tests/bench/bench_cvg.py runs them under
 * callgrind and prints instruction counts; no timing here).
 *
 *   bench_cvg b0  HW NSEG         NSEG constant-rate segments of length HW/omega
 *   bench_cvg b1  HW NSEG         NSEG linear-rate segments of length HW/omega
 *   bench_cvg rk4 HW NSEG NSTEP   plain RK4 on eq. (1), NSTEP steps per segment
 *   bench_cvg err HW NSEG NSTEP   prints the max error of that RK4 against the exact
 *                                 piecewise-linear solution (gk_cvg), relative to max |x|
 *   bench_cvg long NSEG           NSEG segments (h*omega in [0.5, 1.5], rate profile below)
 *                                 with the library and prints the final x (for the long test)
 *   bench_cvg cells b0|b1         one gk_cvg_step (b0: rate w0) or gk_cvg_step_linear (b1) per
 *                                 stdin line "h w0 w1" from a fresh state (the regime map: the
 *                                 Python side counts each call's instructions with callgrind)
 *
 * Rate profile: knots h apart, W_j = 1 + 0.5 sin(0.3 j) (so the change per segment does not
 * depend on h), piecewise linear between knots; x(0) = (1, 0, 0, 0). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gyrokit/cvg.h"

static const double K = -0.8;
static double OM;

static double rate(long j) { return 1.0 + 0.5 * sin(0.3 * (double)j); }

/* the same rates by a rotation recurrence (a few instructions per knot, no libm in the timed
 * loops): sn_j = sin(0.3 j) */
typedef struct {
    double cs, sn, c3, s3;
} rate_gen;
static void rg_init(rate_gen *g)
{
    g->cs = 1.0;
    g->sn = 0.0;
    g->c3 = cos(0.3);
    g->s3 = sin(0.3);
}
static double rg_next(rate_gen *g) /* returns W_j and advances to j+1 */
{
    double w = 1.0 + 0.5 * g->sn, c = g->cs;
    g->cs = c * g->c3 - g->sn * g->s3;
    g->sn = g->sn * g->c3 + c * g->s3;
    return w;
}

static void rhs(double W, double Wd, const double s[4], double d[4])
{
    double a = OM * OM - W * W;
    d[0] = s[2];
    d[1] = s[3];
    d[2] = -a * s[0] - 2.0 * K * W * s[3] - K * Wd * s[1];
    d[3] = -a * s[1] + 2.0 * K * W * s[2] + K * Wd * s[0];
}

/* one segment [0, h] of the linear rate w0 -> w1 with n RK4 steps */
static void rk4_segment(double h, double w0, double w1, long n, double s[4])
{
    double dt = h / (double)n, c = (w1 - w0) / h, k1[4], k2[4], k3[4], k4[4], tmp[4];
    long i;
    int j;
    for (i = 0; i < n; i++) {
        double t = (double)i * dt;
        rhs(w0 + c * t, c, s, k1);
        for (j = 0; j < 4; j++) tmp[j] = s[j] + 0.5 * dt * k1[j];
        rhs(w0 + c * (t + 0.5 * dt), c, tmp, k2);
        for (j = 0; j < 4; j++) tmp[j] = s[j] + 0.5 * dt * k2[j];
        rhs(w0 + c * (t + 0.5 * dt), c, tmp, k3);
        for (j = 0; j < 4; j++) tmp[j] = s[j] + dt * k3[j];
        rhs(w0 + c * (t + dt), c, tmp, k4);
        for (j = 0; j < 4; j++) s[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    }
}

static int init(gk_cvg *s, double w0)
{
    gk_cvg_config cfg;
    gk_real x0[4] = {1, 0, 0, 0};
    gk_cvg_config_default(&cfg);
    return gk_cvg_init(s, &cfg) != GK_OK || gk_cvg_set_state(s, 0, x0, (gk_real)w0) != GK_OK;
}

int main(int argc, char **argv)
{
    gk_cvg s;
    gk_real x[4];
    long nseg, j, nstep = 0;
    double hw, h;
    OM = 6.0 / sqrt(5.0);
    if (argc >= 3 && strcmp(argv[1], "long") == 0) {
        nseg = atol(argv[2]);
        if (init(&s, rate(0))) return 1;
        for (j = 0; j < nseg; j++) {
            double hj = (0.5 + 0.5 * (1.0 + sin(1.234 * (double)j))) / OM;
            if (gk_cvg_step_linear(&s, (gk_real)hj, (gk_real)rate(j), (gk_real)rate(j + 1)) !=
                GK_OK)
                return 2;
        }
        gk_cvg_get(&s, x);
        printf("%.17g %.17g %.17g %.17g\n", (double)x[0], (double)x[1], (double)x[2], (double)x[3]);
        return 0;
    }
    if (argc >= 3 && strcmp(argv[1], "cells") == 0) {
        int b0 = strcmp(argv[2], "b0") == 0;
        double hc, w0c, w1c;
        if (init(&s, 0.0)) return 1;
        while (scanf("%lf %lf %lf", &hc, &w0c, &w1c) == 3) {
            gk_cvg_info info;
            gk_status st;
            gk_real xs[4] = {1, 0, 0, 0};
            if (gk_cvg_set_state(&s, 0, xs, (gk_real)w0c) != GK_OK) return 1;
            st = b0 ? gk_cvg_step(&s, (gk_real)hc, (gk_real)w0c)
                    : gk_cvg_step_linear(&s, (gk_real)hc, (gk_real)w0c, (gk_real)w1c);
            (void)gk_cvg_last_info(&s, &info);
            printf("%d %d %u\n", (int)st, (int)info.method, info.substeps);
        }
        return 0;
    }
    if (argc < 4) {
        fprintf(stderr,
                "usage: bench_cvg b0|b1|rk4|err HW NSEG [NSTEP] | long NSEG | cells b0|b1\n");
        return 2;
    }
    hw = atof(argv[2]);
    nseg = atol(argv[3]);
    if (argc > 4) nstep = atol(argv[4]);
    h = hw / OM;
    if (strcmp(argv[1], "b0") == 0 || strcmp(argv[1], "b1") == 0) {
        int lin = argv[1][1] == '1';
        rate_gen g;
        double wa, wb;
        rg_init(&g);
        wa = rg_next(&g);
        if (init(&s, wa)) return 1;
        for (j = 0; j < nseg; j++) {
            gk_status st;
            wb = rg_next(&g);
            st = lin ? gk_cvg_step_linear(&s, (gk_real)h, (gk_real)wa, (gk_real)wb)
                     : gk_cvg_step(&s, (gk_real)h, (gk_real)wa);
            if (st != GK_OK) return 3;
            wa = wb;
        }
        gk_cvg_get(&s, x);
        printf("%.17g\n", (double)x[0]);
        return 0;
    }
    if (strcmp(argv[1], "rk4") == 0 || strcmp(argv[1], "err") == 0) {
        double st4[4] = {1, 0, 0, 0}, err = 0.0, mx = 0.0;
        int cmp = argv[1][0] == 'e';
        rate_gen g;
        double wa, wb;
        if (nstep < 1) return 2;
        rg_init(&g);
        wa = rg_next(&g);
        if (cmp && init(&s, wa)) return 1;
        for (j = 0; j < nseg; j++) {
            wb = rg_next(&g);
            rk4_segment(h, wa, wb, nstep, st4);
            if (cmp) {
                int i;
                if (gk_cvg_step_linear(&s, (gk_real)h, (gk_real)wa, (gk_real)wb) != GK_OK) return 3;
                gk_cvg_get(&s, x);
                for (i = 0; i < 4; i++) {
                    double sc = i < 2 ? 1.0 : 1.0 / OM; /* velocities scaled by 1/omega */
                    double e = fabs(st4[i] - (double)x[i]) * sc, m = fabs((double)x[i]) * sc;
                    if (e > err) err = e;
                    if (m > mx) mx = m;
                }
            }
            wa = wb;
        }
        if (cmp)
            printf("%.6e\n", err / mx);
        else
            printf("%.17g\n", st4[0]);
        return 0;
    }
    return 2;
}
