/* cvg_gsl_peer.c - the GSL odeiv2 peer of the CVG B1 segment (compiled by bench_cvg.py when GSL is
 * installed; not part of the library or of the default build).
 *
 *   cvg_gsl_peer err STEPPER HW W0 W1 TOL   error of one segment integrated by the GSL driver
 *                                           (eps_abs = eps_rel = TOL) against gk_cvg, relative to
 *                                           the solution size (velocities / omega)
 *   cvg_gsl_peer run STEPPER HW W0 W1 TOL   one segment by GSL (driver reset included, in
 *                                           gsl_segment) and one by gk_cvg_step_linear, once each
 *                                           after a warm-up (callgrind counts each function)
 *
 * Eq. (1), the 4-dimensional x-system, K = -0.8, omega = 1, rate linear W0 -> W1 (multiples of
 * omega) over h = HW/omega, x(0) = (1, 0, 0, 0). STEPPER: rk8pd | rkf45. */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gyrokit/cvg.h"

static const double K = -0.8, OM = 1.0;
typedef struct {
    double w0, c;
} seg;

static int rhs(double t, const double s[], double d[], void *par)
{
    const seg *g = (const seg *)par;
    double W = g->w0 + g->c * t, a = OM * OM - W * W;
    d[0] = s[2];
    d[1] = s[3];
    d[2] = -a * s[0] - 2.0 * K * W * s[3] - K * g->c * s[1];
    d[3] = -a * s[1] + 2.0 * K * W * s[2] + K * g->c * s[0];
    return GSL_SUCCESS;
}

int gsl_segment(gsl_odeiv2_driver *d, double h, double y[4]);
int __attribute__((noinline)) gsl_segment(gsl_odeiv2_driver *d, double h, double y[4])
{
    double t = 0.0;
    gsl_odeiv2_driver_reset(d);
    y[0] = 1.0;
    y[1] = y[2] = y[3] = 0.0;
    return gsl_odeiv2_driver_apply(d, &t, h, y);
}

static int ref(double h, double w0, double w1, double x[4])
{
    gk_cvg_config cfg;
    gk_cvg s;
    gk_real x0[4] = {1, 0, 0, 0}, xr[4];
    int i;
    gk_cvg_config_default(&cfg);
    cfg.K = (gk_real)K;
    cfg.omega = (gk_real)OM;
    if (gk_cvg_init(&s, &cfg) != GK_OK || gk_cvg_set_state(&s, 0, x0, (gk_real)w0) != GK_OK)
        return 1;
    if (gk_cvg_step_linear(&s, (gk_real)h, (gk_real)w0, (gk_real)w1) != GK_OK) return 1;
    gk_cvg_get(&s, xr);
    for (i = 0; i < 4; i++) x[i] = (double)xr[i];
    return 0;
}

int main(int argc, char **argv)
{
    const gsl_odeiv2_step_type *T;
    gsl_odeiv2_system sys;
    gsl_odeiv2_driver *d;
    seg g;
    double hw, w0, w1, tol, h, y[4], x[4];
    if (argc != 7) {
        fprintf(stderr, "usage: cvg_gsl_peer err|run rk8pd|rkf45 HW W0 W1 TOL\n");
        return 2;
    }
    T = strcmp(argv[2], "rkf45") == 0 ? gsl_odeiv2_step_rkf45 : gsl_odeiv2_step_rk8pd;
    hw = atof(argv[3]);
    w0 = atof(argv[4]) * OM;
    w1 = atof(argv[5]) * OM;
    tol = atof(argv[6]);
    h = hw / OM;
    g.w0 = w0;
    g.c = (w1 - w0) / h;
    sys.function = rhs;
    sys.jacobian = NULL;
    sys.dimension = 4;
    sys.params = &g;
    gsl_set_error_handler_off();
    d = gsl_odeiv2_driver_alloc_y_new(&sys, T, h, tol,
                                      tol); /* first step: the controller shrinks it */
    if (d == NULL) return 1;
    gsl_odeiv2_driver_set_nmax(d, 50000000);
    if (strcmp(argv[1], "err") == 0) {
        double e = 0.0, m = 0.0;
        int i;
        if (gsl_segment(d, h, y) != GSL_SUCCESS || ref(h, w0, w1, x)) return 1;
        for (i = 0; i < 4; i++) {
            double sc = i < 2 ? 1.0 : 1.0 / OM;
            if (fabs(y[i] - x[i]) * sc > e) e = fabs(y[i] - x[i]) * sc;
            if (fabs(x[i]) * sc > m) m = fabs(x[i]) * sc;
        }
        printf("%.3e\n", e / m);
    } else {
        int st = gsl_segment(d, h, y); /* warm-up */
        st |= gsl_segment(d, h, y);    /* counted */
        st |= ref(h, w0, w1, x);       /* warm-up of the library */
        st |= ref(h, w0, w1, x);       /* counted (gk_cvg_step_linear) */
        printf("%d\n", st);
    }
    gsl_odeiv2_driver_free(d);
    return 0;
}
