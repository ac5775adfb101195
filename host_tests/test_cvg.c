/* test_cvg.c - CVG ring propagator: closed forms, Bryan precession, regimes, rate steps, bad input.
 *
 * Independent checks used here (none of them calls the code under test for expected values):
 *  - a plain RK4 on the component form eq. (1) in double with small steps (reference for the
 *    sign of the Coriolis terms and for the impulse at rate steps);
 *  - closed forms written out in the test (cos/cosh/linear for constant q);
 *  - a plain RK4 on y'' + q(t) y = 0 in double (reference for the linear-rate segments).
 * Tolerances: double build ~1e-9 where RK4 (global error ~ (w dt)^4 w T / 120 < 1e-11 for the
 * steps below) is the reference; float build ~ 1e3 float eps, for segments with h*w <= 10. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gyrokit/cvg.h"
#include "cvg_int.h" /* gki_cvg_sincos (internal) */
#include "unity.h"

void setUp(void) {}
void tearDown(void) {}

#if GK_REAL_IS_FLOAT
#define TOL_RK 2e-4 /* float: ~1e3 eps over a few segments, + rounding of inputs */
#define TOL_CLOSED 2e-5
#else
#define TOL_RK 1e-9 /* RK4 reference error < 1e-11; margin for the reference itself */
#define TOL_CLOSED 1e-12
#endif

#define TEST_PI 3.14159265358979323846
static const double K0 = -0.8;
static double om0(void) { return 6.0 / sqrt(5.0); }

/* ---- reference: RK4 on eq. (1) with a rate function W(t), W'(t) ---- */
typedef struct {
    double K, om;
    double t0, t1, w0, w1; /* W linear from w0 at t0 to w1 at t1, constant outside */
} rate_lin;

/* on one piece the rate is the formula w0 + wd (t - t0) (no clamping: each RK4 run covers one
 * smooth piece, so the kinks of W fall on step boundaries with one-sided derivatives) */
static void rate_eval(const rate_lin *r, double t, double *w, double *wd)
{
    *wd = (r->w1 - r->w0) / (r->t1 - r->t0);
    *w = r->w0 + *wd * (t - r->t0);
}

static void set_piece(rate_lin *r, double t0, double t1, double w0, double w1)
{
    r->K = K0;
    r->om = 6.0 / sqrt(5.0);
    r->t0 = t0;
    r->t1 = t1;
    r->w0 = w0;
    r->w1 = w1;
}

static void rhs1(const rate_lin *r, double t, const double s[4], double d[4])
{
    double W, Wd;
    rate_eval(r, t, &W, &Wd);
    d[0] = s[2];
    d[1] = s[3];
    d[2] = -(r->om * r->om - W * W) * s[0] - 2.0 * r->K * W * s[3] - r->K * Wd * s[1];
    d[3] = -(r->om * r->om - W * W) * s[1] + 2.0 * r->K * W * s[2] + r->K * Wd * s[0];
}

/* integrate eq. (1) from ta to tb with n RK4 steps */
static void rk4_eq1(const rate_lin *r, double ta, double tb, int n, double s[4])
{
    double dt = (tb - ta) / n, k1[4], k2[4], k3[4], k4[4], tmp[4];
    int i, j;
    for (i = 0; i < n; i++) {
        double t = ta + i * dt;
        rhs1(r, t, s, k1);
        for (j = 0; j < 4; j++) tmp[j] = s[j] + 0.5 * dt * k1[j];
        rhs1(r, t + 0.5 * dt, tmp, k2);
        for (j = 0; j < 4; j++) tmp[j] = s[j] + 0.5 * dt * k2[j];
        rhs1(r, t + 0.5 * dt, tmp, k3);
        for (j = 0; j < 4; j++) tmp[j] = s[j] + dt * k3[j];
        rhs1(r, t + dt, tmp, k4);
        for (j = 0; j < 4; j++) s[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    }
}

/* RK4 on y'' + q y = 0, q = om^2 - (1-K^2) W^2, W linear w0->w1 on [0,h]; returns Phi */
static void rk4_phi(double K, double om, double h, double w0, double w1, int n, double P[4])
{
    double kap = 1.0 - K * K, dt = h / n;
    int col, i;
    for (col = 0; col < 2; col++) {
        double y = col == 0 ? 1.0 : 0.0, v = col == 0 ? 0.0 : 1.0;
        for (i = 0; i < n; i++) {
            double t = i * dt, W;
            double qa, qm, qb, k1y, k1v, k2y, k2v, k3y, k3v, k4y, k4v;
            W = w0 + (w1 - w0) * t / h;
            qa = om * om - kap * W * W;
            W = w0 + (w1 - w0) * (t + 0.5 * dt) / h;
            qm = om * om - kap * W * W;
            W = w0 + (w1 - w0) * (t + dt) / h;
            qb = om * om - kap * W * W;
            k1y = v;
            k1v = -qa * y;
            k2y = v + 0.5 * dt * k1v;
            k2v = -qm * (y + 0.5 * dt * k1y);
            k3y = v + 0.5 * dt * k2v;
            k3v = -qm * (y + 0.5 * dt * k2y);
            k4y = v + dt * k3v;
            k4v = -qb * (y + dt * k3y);
            y += dt / 6.0 * (k1y + 2 * k2y + 2 * k3y + k4y);
            v += dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
        }
        P[col] = y;
        P[2 + col] = v;
    }
}

static gk_cvg make(double w0, const double x0d[4])
{
    gk_cvg s;
    gk_cvg_config cfg;
    gk_real x0[4];
    int i;
    memset(&s, 0, sizeof s);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_config_default(&cfg));
    for (i = 0; i < 4; i++) x0[i] = (gk_real)x0d[i];
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_init(&s, &cfg));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_set_state(&s, (gk_real)0.0, x0, (gk_real)w0));
    return s;
}

/* An instance with the default configuration and the post-init state (for gk_cvg_phi). */
static gk_cvg make_cfg(const gk_cvg_config *cfg)
{
    gk_cvg s;
    memset(&s, 0, sizeof s);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_init(&s, cfg));
    return s;
}

/* Constant rate: the closed form of eq. (1), x = A(KWt/2) y, y_i = cos/sin, derived by hand:
 * y(0) = x(0), y'(0) = x'(0) - K W J x(0). */
static void test_constant_rate_closed_form(void)
{
    const double x0[4] = {0.7, -0.2, 0.3, 0.1};
    const double W = 0.9, hs[5] = {0.05, 0.4, 1.3, 2.9, 0.01};
    gk_cvg s = make(W, x0);
    double kap = 1.0 - K0 * K0, nu = sqrt(om0() * om0() - kap * W * W), t = 0.0;
    double y0[2], yd0[2];
    int k;
    y0[0] = x0[0];
    y0[1] = x0[1];
    yd0[0] = x0[2] + K0 * W * x0[1];
    yd0[1] = x0[3] - K0 * W * x0[0];
    for (k = 0; k < 25; k++) {
        gk_real x[4];
        double g, y[2], yd[2], e[4], v1, v2;
        int i;
        t += hs[k % 5];
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_step(&s, (gk_real)hs[k % 5], (gk_real)W));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_get(&s, x));
        for (i = 0; i < 2; i++) {
            y[i] = cos(nu * t) * y0[i] + sin(nu * t) / nu * yd0[i];
            yd[i] = -nu * sin(nu * t) * y0[i] + cos(nu * t) * yd0[i];
        }
        g = 0.5 * K0 * W * t;
        v1 = yd[0] - K0 * W * y[1];
        v2 = yd[1] + K0 * W * y[0];
        e[0] = cos(2 * g) * y[0] - sin(2 * g) * y[1];
        e[1] = sin(2 * g) * y[0] + cos(2 * g) * y[1];
        e[2] = cos(2 * g) * v1 - sin(2 * g) * v2;
        e[3] = sin(2 * g) * v1 + cos(2 * g) * v2;
        /* relative to the state size (~1 here) */
        for (i = 0; i < 4; i++) TEST_ASSERT_DOUBLE_WITHIN(TOL_CLOSED * 50, e[i], (double)x[i]);
    }
}

/* The closed form above is itself checked against a direct RK4 of the component form eq. (1)
 * (this is what pins the sign of the Coriolis terms: with J of eq. (4) the error is O(1)). */
static void test_constant_and_linear_rate_vs_rk4_eq1(void)
{
    const double x0[4] = {1.0, 0.0, 0.0, 0.0};
    rate_lin r;
    double s4[4];
    gk_cvg s = make(0.4, x0);
    gk_real x[4];
    int i;
    /* W = 0.4 on [0,2], linear 0.4 -> 2.5 on [2,5], constant 2.5 on [5,6] (no jumps) */
    memcpy(s4, x0, sizeof s4);
    set_piece(&r, 0.0, 2.0, 0.4, 0.4);
    rk4_eq1(&r, 0.0, 2.0, 20000, s4);
    set_piece(&r, 2.0, 5.0, 0.4, 2.5);
    rk4_eq1(&r, 2.0, 5.0, 30000, s4);
    set_piece(&r, 5.0, 6.0, 2.5, 2.5);
    rk4_eq1(&r, 5.0, 6.0, 10000, s4);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_step(&s, (gk_real)2.0, (gk_real)0.4));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_step_linear(&s, (gk_real)1.0, (gk_real)0.4, (gk_real)1.1));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_step_linear(&s, (gk_real)2.0, (gk_real)1.1, (gk_real)2.5));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_step(&s, (gk_real)1.0, (gk_real)2.5));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_get(&s, x));
    for (i = 0; i < 4; i++) TEST_ASSERT_DOUBLE_WITHIN(TOL_RK, s4[i], (double)x[i]);
}

/* Bryan precession: for constant W the pattern angle on the ring (comoving velocity) is
 * gamma = (K/2) W t exactly, for a release from rest: y = (cos nu t, -K W sin(nu t)/nu) has
 * S_y = 0, so theta = gamma (mod pi/2). Quadrature Q = -2 K W / nu, E = 1 + (K W/nu)^2. */
static void test_bryan_precession(void)
{
    const double x0[4] = {1.0, 0.0, 0.0, 0.0};
    const double W = 0.37;
    gk_cvg s = make(W, x0);
    double nu = sqrt(om0() * om0() - (1.0 - K0 * K0) * W * W), t = 0.0;
    int k;
    for (k = 1; k <= 40; k++) {
        gk_cvg_wave wv;
        double th, d, h = 0.25 + 0.05 * (k % 3);
        t += h;
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_step(&s, (gk_real)h, (gk_real)W));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_wave_params(&s, GK_CVG_WAVE_COMOVING, 0, &wv));
        th = 0.5 * K0 * W * t;
        d = (double)wv.theta - th;
        d -= (TEST_PI / 2) * floor(d / (TEST_PI / 2) + 0.5); /* pattern period on the ring: pi/2 */
        TEST_ASSERT_DOUBLE_WITHIN(GK_REAL_IS_FLOAT ? 2e-5 : 1e-12, 0.0, d);
        TEST_ASSERT_DOUBLE_WITHIN(GK_REAL_IS_FLOAT ? 2e-5 : 1e-12, -2.0 * K0 * W / nu,
                                  (double)wv.Q);
        TEST_ASSERT_DOUBLE_WITHIN(GK_REAL_IS_FLOAT ? 2e-5 : 1e-12,
                                  1.0 + (K0 * W / nu) * (K0 * W / nu), (double)wv.E);
    }
    /* the precession rate: 10 rad of integrated rate turn the pattern by K/2*10 = -4 rad,
     * against the ring rotation (K < 0): the Bryan factor of the n = 2 ring is 0.4 */
}

/* B0 in the three regimes against the closed forms (and det Phi = 1). */
static void test_b0_regimes(void)
{
    gk_cvg_config cfg;
    const double om = om0(), kap = 1.0 - K0 * K0, wc = om / sqrt(kap);
    const double Ws[3] = {1.0, 6.0, 0.0};
    const double hs[4] = {1e-3, 0.3, 3.0, 20.0};
    int i, j, k;
    gk_cvg_config_default(&cfg);
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 4; j++) {
            double W = i < 2 ? Ws[i] : wc, h = hs[j] / om, q = om * om - kap * W * W;
            double e[4], nrm;
            gk_real P[4];
            gk_cvg_info info;
            if (i == 2) q = 0.0; /* wc rounded: q is ~1e-16 w^2; the test uses the limit */
            gk_cvg ps = make_cfg(&cfg);
            TEST_ASSERT_EQUAL_INT(GK_OK,
                                  gk_cvg_phi(&ps, (gk_real)h, (gk_real)W, (gk_real)W, P, &info));
            if (q > 0) {
                double nu = sqrt(q);
                e[0] = cos(nu * h);
                e[1] = sin(nu * h) / nu;
                e[2] = -nu * sin(nu * h);
                e[3] = e[0];
            } else if (q < 0) {
                double la = sqrt(-q);
                e[0] = cosh(la * h);
                e[1] = sinh(la * h) / la;
                e[2] = la * sinh(la * h);
                e[3] = e[0];
            } else {
                e[0] = 1.0;
                e[1] = h;
                e[2] = 0.0;
                e[3] = 1.0;
            }
            /* size of the solution: scale velocities by 1/om */
            nrm = fabs(e[0]) + fabs(e[1]) * om + fabs(e[2]) / om + fabs(e[3]);
            {
                double tol = (GK_REAL_IS_FLOAT ? 2e-5 : 1e-12) * nrm;
                if (i == 2) tol += (GK_REAL_IS_FLOAT ? 1e-6 : 1e-14) * (om * h) * (om * h) * nrm;
                TEST_ASSERT_DOUBLE_WITHIN(tol, e[0], (double)P[0]);
                TEST_ASSERT_DOUBLE_WITHIN(tol / om, e[1], (double)P[1]);
                TEST_ASSERT_DOUBLE_WITHIN(tol * om, e[2], (double)P[2]);
                TEST_ASSERT_DOUBLE_WITHIN(tol, e[3], (double)P[3]);
            }
            for (k = 0; k < 1; k++) {
                double det = (double)P[0] * P[3] - (double)P[1] * P[2];
                TEST_ASSERT_DOUBLE_WITHIN((GK_REAL_IS_FLOAT ? 1e-5 : 1e-13) * nrm * nrm, 1.0, det);
            }
        }
    }
}

/* B1 below, across and above the critical rate against RK4 on y'' + q y = 0 (dt*w ~ 1e-3). */
static void test_b1_regimes(void)
{
    gk_cvg_config cfg;
    const double om = om0();
    const double cases[][3] = {
        /* h*w, W0, W1 */
        {1.0, 0.5, 0.7},   {10.0, 0.0, 2.0},  {10.0, 4.0, 5.0},  {5.0, 5.0, 6.0},
        {10.0, -3.0, 3.0}, {3.0, 4.47, 4.48}, {20.0, 0.2, 0.25}, {1e-2, 1.0, 30.0},
    };
    unsigned i;
    gk_cvg_config_default(&cfg);
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        double h = cases[i][0] / om, E[4], nrm;
        gk_real P[4];
        int n = (int)(cases[i][0] * 2000.0) + 100;
        gk_cvg ps = make_cfg(&cfg);
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_phi(&ps, (gk_real)h, (gk_real)cases[i][1],
                                                (gk_real)cases[i][2], P, NULL));
        rk4_phi(K0, om, h, cases[i][1], cases[i][2], n, E);
        nrm = fabs(E[0]) + fabs(E[1]) * om + fabs(E[2]) / om + fabs(E[3]);
        {
            double tol = (GK_REAL_IS_FLOAT ? 2e-5 : 1e-10) * nrm;
            TEST_ASSERT_DOUBLE_WITHIN(tol, E[0], (double)P[0]);
            TEST_ASSERT_DOUBLE_WITHIN(tol / om, E[1], (double)P[1]);
            TEST_ASSERT_DOUBLE_WITHIN(tol * om, E[2], (double)P[2]);
            TEST_ASSERT_DOUBLE_WITHIN(tol, E[3], (double)P[3]);
        }
    }
}

/* Rate step: the x-velocity jumps by K dW J x; a steep smooth ramp (RK4 on eq. 1) converges to
 * the stepwise solution (difference O(ramp width)); without the impulse it would be O(K dW). */
static void test_rate_step_impulse(void)
{
    const double x0[4] = {1.0, 0.0, 0.0, 0.0};
    const double Wa = 0.5, Wb = 1.5, eps = 1e-4;
    gk_cvg s = make(Wa, x0);
    gk_real xb[4], xa[4];
    rate_lin r;
    double s4[4];
    int i;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_step(&s, (gk_real)1.0, (gk_real)Wa));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_get(&s, xb));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_get_after(&s, (gk_real)Wb, xa));
    /* jump: v += K (Wb - Wa) J x, J x = (-x2, x1) */
    TEST_ASSERT_DOUBLE_WITHIN(TOL_CLOSED * 10, (double)xb[2] - K0 * (Wb - Wa) * (double)xb[1],
                              (double)xa[2]);
    TEST_ASSERT_DOUBLE_WITHIN(TOL_CLOSED * 10, (double)xb[3] + K0 * (Wb - Wa) * (double)xb[0],
                              (double)xa[3]);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_step(&s, (gk_real)1.0, (gk_real)Wb));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_get(&s, xa));
    /* ramp of width eps centred on the step time 1 */
    memcpy(s4, x0, sizeof s4);
    set_piece(&r, 0.0, 1.0, Wa, Wa);
    rk4_eq1(&r, 0.0, 1.0 - 0.5 * eps, 20000, s4);
    set_piece(&r, 1.0 - 0.5 * eps, 1.0 + 0.5 * eps, Wa, Wb);
    rk4_eq1(&r, 1.0 - 0.5 * eps, 1.0 + 0.5 * eps, 200, s4);
    set_piece(&r, 1.0, 2.0, Wb, Wb);
    rk4_eq1(&r, 1.0 + 0.5 * eps, 2.0, 20000, s4);
    /* a centred ramp differs from the step by O(eps^2) in timing; the residual is dominated by
     * O(eps * |dW| * |x|) inside the ramp ~ 1e-4 at most; without the impulse the error is
     * K dW |x| ~ 0.8 */
    for (i = 0; i < 4; i++) TEST_ASSERT_DOUBLE_WITHIN(2e-4, s4[i], (double)xa[i]);
}

/* eval inside the last segment equals a propagation over the shorter segment */
static void test_eval_inside_segment(void)
{
    const double x0[4] = {0.3, 0.8, -0.5, 0.2};
    gk_cvg s = make(0.2, x0), s2;
    gk_real xe[4], xs[4];
    int i;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_step_linear(&s, (gk_real)1.5, (gk_real)0.2, (gk_real)1.0));
    s2 = s;
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_step_linear(&s, (gk_real)2.0, (gk_real)1.0, (gk_real)3.0));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_eval(&s, (gk_real)0.8, xe));
    /* same segment, cut at 0.8: rate there 1.0 + 2.0*0.8/2.0 = 1.8 */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_step_linear(&s2, (gk_real)0.8, (gk_real)1.0, (gk_real)1.8));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_get(&s2, xs));
    for (i = 0; i < 4; i++)
        TEST_ASSERT_DOUBLE_WITHIN(TOL_CLOSED * 100, (double)xs[i], (double)xe[i]);
    /* ends of the segment */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_eval(&s, (gk_real)2.0, xe));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_get(&s, xs));
    for (i = 0; i < 4; i++) TEST_ASSERT_EQUAL_MEMORY(&xs[i], &xe[i], sizeof xs[i]);
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_cvg_eval(&s, (gk_real)2.5, xe));
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_cvg_eval(&s, (gk_real)-0.1, xe));
}

static void test_bad_input(void)
{
    const double x0[4] = {1.0, 0.0, 0.0, 0.0};
    gk_cvg s = make(0.0, x0), copy, un;
    gk_cvg_config cfg;
    gk_real x[4], nanv = (gk_real)NAN, inf = (gk_real)INFINITY, P[4];
    gk_real x0r[4] = {1, 0, 0, 0};
    gk_cvg_wave wv;
    gk_cvg_config_default(&cfg);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_step(&s, (gk_real)0.5, (gk_real)0.3));
    copy = s;
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_cvg_step(NULL, (gk_real)1, (gk_real)0));
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID, gk_cvg_step(&s, nanv, (gk_real)0));
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID, gk_cvg_step(&s, (gk_real)1, inf));
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID, gk_cvg_step_linear(&s, (gk_real)1, (gk_real)0, nanv));
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_cvg_step(&s, (gk_real)0, (gk_real)0));
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_cvg_step(&s, (gk_real)-1, (gk_real)0));
    /* exact solution overflows: rate far above critical over a long segment */
    TEST_ASSERT_EQUAL_INT(GK_E_OVERFLOW, gk_cvg_step(&s, (gk_real)100, (gk_real)50));
    TEST_ASSERT_EQUAL_INT(GK_E_OVERFLOW,
                          gk_cvg_step_linear(&s, (gk_real)100, (gk_real)30, (gk_real)50));
    /* rate slope (w1 - w0)/h not representable */
    TEST_ASSERT_EQUAL_INT(
        GK_E_RANGE, gk_cvg_step_linear(&s, (gk_real)1e-30, (gk_real)0, GK_REAL_MAX / (gk_real)4));
    TEST_ASSERT_EQUAL_MEMORY(&copy, &s, sizeof s); /* state unchanged by every error */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_step(&s, (gk_real)0.5, (gk_real)0.3)); /* still usable */
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_cvg_get(&s, NULL));
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID, gk_cvg_get_after(&s, nanv, x));
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID, gk_cvg_eval(&s, nanv, x));
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_cvg_wave_params(&s, (gk_cvg_wave_frame)7, 0, &wv));
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE,
                          gk_cvg_wave_params(&s, GK_CVG_WAVE_PICKOFF, (gk_real)-1, &wv));
    /* uninitialised instance */
    memset(&un, 0xA5, sizeof un);
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_cvg_step(&un, (gk_real)1, (gk_real)0));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_cvg_get(&un, x));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_cvg_eval(&un, (gk_real)0, x));
    /* init: bad config (GK_E_CONFIG for every rejected field, NaN/Inf included), the
     * instance untouched */
    memset(&un, 0xA5, sizeof un);
    copy = un;
    cfg.K = (gk_real)1.5;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_cvg_init(&un, &cfg));
    cfg.K = (gk_real)-0.8;
    cfg.omega = 0;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_cvg_init(&un, &cfg));
    cfg.omega = nanv;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_cvg_init(&un, &cfg));
    cfg.omega = inf;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_cvg_init(&un, &cfg));
    cfg.omega = (gk_real)1;
    cfg.K = nanv;
    TEST_ASSERT_EQUAL_INT(GK_E_CONFIG, gk_cvg_init(&un, &cfg));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_cvg_init(&un, NULL));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_cvg_init(NULL, &cfg));
    TEST_ASSERT_EQUAL_MEMORY(&copy, &un, sizeof un);
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_cvg_step(&un, (gk_real)1, (gk_real)0));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_cvg_set_state(&un, 0, x0r, 0));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_cvg_reset(&un));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_cvg_phi(&un, (gk_real)1, 0, 0, P, NULL));
    /* set_state: bad initial state, state unchanged */
    gk_cvg_config_default(&cfg);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_init(&un, &cfg));
    copy = un;
    x0r[2] = inf;
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID, gk_cvg_set_state(&un, 0, x0r, 0));
    x0r[2] = 0;
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID, gk_cvg_set_state(&un, nanv, x0r, 0));
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID, gk_cvg_set_state(&un, 0, x0r, inf));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_cvg_set_state(&un, 0, NULL, 0));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_cvg_set_state(NULL, 0, x0r, 0));
    {
        /* y' = x' - K W J x overflows */
        gk_real big[4] = {0, GK_REAL_MAX, GK_REAL_MAX, 0};
        TEST_ASSERT_EQUAL_INT(GK_E_OVERFLOW, gk_cvg_set_state(&un, 0, big, (gk_real)-4));
    }
    TEST_ASSERT_EQUAL_MEMORY(&copy, &un, sizeof un);
    /* a fresh instance has no segment for eval */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_set_state(&un, 0, x0r, 0));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_cvg_eval(&un, (gk_real)0, x));
    TEST_ASSERT_EQUAL_INT(GK_E_RANGE, gk_cvg_phi(&un, (gk_real)0, 0, 0, P, NULL));
    TEST_ASSERT_EQUAL_INT(GK_E_INVALID, gk_cvg_phi(&un, nanv, 0, 0, P, NULL));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_cvg_phi(&un, (gk_real)1, 0, 0, NULL, NULL));
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_cvg_phi(NULL, (gk_real)1, 0, 0, P, NULL));
    /* a corrupted derived constant (valid magic) is GK_E_NOT_INIT, not a fault */
    copy = un;
    copy.par.o2h = 0;
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_cvg_step(&copy, (gk_real)1, (gk_real)0));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_cvg_phi(&copy, (gk_real)1, 0, 0, P, NULL));
    copy = un;
    copy.par.kappa = (gk_real)-1;
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_cvg_step_linear(&copy, (gk_real)1, 0, (gk_real)1));
}

/* Every member of two instances equal (padding excluded: a struct assignment such as the
 * info record need not copy padding bytes, e.g. after a short enum on the Arm EABI). */
static void assert_same_state(const gk_cvg *a, const gk_cvg *b)
{
    TEST_ASSERT_EQUAL_UINT32(a->magic, b->magic);
    TEST_ASSERT_EQUAL_MEMORY(&a->par, &b->par, sizeof a->par); /* reals only: no padding */
    TEST_ASSERT_TRUE(a->t_hi == b->t_hi && a->t_lo == b->t_lo);
    TEST_ASSERT_EQUAL_MEMORY(a->y, b->y, sizeof a->y);
    TEST_ASSERT_EQUAL_MEMORY(a->yd, b->yd, sizeof a->yd);
    TEST_ASSERT_TRUE(a->g_hi == b->g_hi && a->g_lo == b->g_lo && a->w == b->w);
    TEST_ASSERT_EQUAL_MEMORY(a->s_y, b->s_y, sizeof a->s_y);
    TEST_ASSERT_EQUAL_MEMORY(a->s_yd, b->s_yd, sizeof a->s_yd);
    TEST_ASSERT_TRUE(a->s_ghi == b->s_ghi && a->s_glo == b->s_glo && a->s_w0 == b->s_w0 &&
                     a->s_w1 == b->s_w1 && a->s_h == b->s_h);
    TEST_ASSERT_EQUAL_INT(a->has_seg, b->has_seg);
    TEST_ASSERT_EQUAL_INT(a->info.method, b->info.method);
    TEST_ASSERT_EQUAL_UINT(a->info.substeps, b->info.substeps);
}

/* Module shape: init sets the configuration only (x = 0, t = 0, rate 0, gamma 0, no segment);
 * set_state sets the initial condition; reset returns to the post-init state. */
static void test_init_set_state_reset(void)
{
    gk_cvg_config cfg;
    gk_cvg s, fresh;
    gk_real x[4], yy[4], g, t;
    const gk_real x0[4] = {GK_R(1.0), GK_R(0.5), GK_R(-0.25), GK_R(2.0)};
    gk_cvg_info info;
    int i;
    gk_cvg_config_default(&cfg);
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_cvg_config_default(NULL));
    TEST_ASSERT_DOUBLE_WITHIN(1e-7, -0.8, (double)cfg.K);
    TEST_ASSERT_DOUBLE_WITHIN(1e-6, 6.0 / sqrt(5.0), (double)cfg.omega);
    memset(&s, 0x5A, sizeof s);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_init(&s, &cfg));
    TEST_ASSERT_EQUAL_UINT32(GK_MAGIC_CVG, s.magic); /* first member */
    TEST_ASSERT_TRUE((void *)&s == (void *)&s.magic);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_get(&s, x));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_get_rotating(&s, yy, &g));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_time(&s, &t));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_last_info(&s, &info));
    for (i = 0; i < 4; i++) {
        TEST_ASSERT_TRUE(x[i] == GK_R(0.0));
        TEST_ASSERT_TRUE(yy[i] == GK_R(0.0));
    }
    TEST_ASSERT_TRUE(g == GK_R(0.0) && t == GK_R(0.0));
    TEST_ASSERT_EQUAL_INT(GK_CVG_M_NONE, info.method);
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_cvg_eval(&s, 0, x));
    fresh = s;
    /* the initial condition: read back through get (gamma = 0: x = y, x' as given) */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_set_state(&s, GK_R(2.5), x0, GK_R(0.75)));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_get(&s, x));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_time(&s, &t));
    TEST_ASSERT_TRUE(t == GK_R(2.5));
    for (i = 0; i < 4; i++) TEST_ASSERT_DOUBLE_WITHIN(1e-6, (double)x0[i], (double)x[i]);
    /* y' = x' - K W J x: y1' = v1 + K W x2, y2' = v2 - K W x1 (written out) */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_get_rotating(&s, yy, &g));
    TEST_ASSERT_DOUBLE_WITHIN(1e-6, -0.25 + (-0.8) * 0.75 * 0.5, (double)yy[2]);
    TEST_ASSERT_DOUBLE_WITHIN(1e-6, 2.0 - (-0.8) * 0.75 * 1.0, (double)yy[3]);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_step(&s, GK_R(0.5), GK_R(0.75)));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_eval(&s, GK_R(0.25), x));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_reset(&s));
    assert_same_state(&fresh, &s);
    TEST_ASSERT_EQUAL_INT(GK_E_NULL, gk_cvg_reset(NULL));
    /* set_state after steps forgets the segment */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_set_state(&s, 0, x0, 0));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_step(&s, GK_R(0.5), GK_R(0.75)));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_set_state(&s, 0, x0, 0));
    TEST_ASSERT_EQUAL_INT(GK_E_NOT_INIT, gk_cvg_eval(&s, 0, x));
}

/* Inputs and outputs aliasing the instance (a pool or union reused): init with cfg inside the
 * instance is GK_E_ALIAS with the instance byte-identical (it used to return GK_OK with a wrong
 * state); set_state with x0 inside the instance gives the same state as from a copy; outputs
 * inside the instance are GK_E_ALIAS and the instance is unchanged. */
static void test_alias(void)
{
    union {
        gk_cvg s;
        gk_cvg_config c;
        gk_real r[8];
    } u;
    gk_cvg ref, before;
    gk_cvg_config cfg;
    gk_real x0[4], out[4];
    gk_cvg_wave wv;
    gk_cvg_info info;
    int i;
    memset(&u, 0, sizeof u);
    cfg.K = GK_R(-0.5);
    cfg.omega = GK_R(3.0);
    u.c = cfg;
    before = u.s;
    TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_cvg_init(&u.s, &u.c));
    TEST_ASSERT_EQUAL_MEMORY(&before, &u.s, sizeof u.s);
    /* a config at the end of the instance's storage overlaps too */
    TEST_ASSERT_EQUAL_INT(
        GK_E_ALIAS,
        gk_cvg_init(&u.s, (const gk_cvg_config *)(const void *)((const char *)&u.s + sizeof u.s -
                                                                sizeof cfg)));
    /* the same configuration from separate storage */
    memset(&ref, 0, sizeof ref);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_init(&ref, &cfg));
    memset(&u, 0, sizeof u); /* same padding bytes as ref */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_init(&u.s, &cfg));
    /* x0 inside the instance: its current bytes are the input */
    for (i = 0; i < 4; i++) x0[i] = u.r[4 + i];
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_set_state(&ref, GK_R(1.0), x0, GK_R(0.5)));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_set_state(&u.s, GK_R(1.0), &u.r[4], GK_R(0.5)));
    assert_same_state(&ref, &u.s);
    {
        const gk_real x1[4] = {GK_R(1.0), GK_R(-2.0), GK_R(0.5), GK_R(0.25)};
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_set_state(&ref, GK_R(0.0), x1, GK_R(0.5)));
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_set_state(&u.s, GK_R(0.0), x1, GK_R(0.5)));
    }
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_step(&ref, GK_R(0.5), GK_R(0.5)));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_step(&u.s, GK_R(0.5), GK_R(0.5)));
    assert_same_state(&ref, &u.s);
    /* outputs overlapping the instance */
    TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_cvg_get(&u.s, &u.r[2]));
    TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_cvg_get_after(&u.s, 0, &u.r[2]));
    TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_cvg_eval(&u.s, GK_R(0.25), &u.r[2]));
    TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_cvg_get_rotating(&u.s, &u.r[2], out));
    TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_cvg_get_rotating(&u.s, out, &u.r[3]));
    TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_cvg_time(&u.s, &u.r[1]));
    TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_cvg_phi(&u.s, GK_R(1.0), 0, 0, &u.r[1], NULL));
    TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_cvg_wave_params(&u.s, GK_CVG_WAVE_PICKOFF, 0,
                                                         (gk_cvg_wave *)(void *)&u.r[0]));
    TEST_ASSERT_EQUAL_INT(GK_E_ALIAS, gk_cvg_last_info(&u.s, (gk_cvg_info *)(void *)&u.r[0]));
    assert_same_state(&ref, &u.s);
    /* and not overlapping: fine */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_get(&u.s, out));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_wave_params(&u.s, GK_CVG_WAVE_PICKOFF, 0, &wv));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_last_info(&u.s, &info));
}

/* Lynch's parameters of large and tiny finite states: computed without intermediate overflow
 * or underflow. Before the fix, x1 = sqrt(0.75 * max) gave GK_OK with amp = +Inf (E + sqrt(R^2 +
 * S^2) overflowed); 1e-200 states gave theta = 0 and amp = 0. Reference: the formulas in long
 * double on the state divided by its scale (components of order 1, so no range problem even
 * where long double is double), then amp, quad times the scale and E, Q, R, S times its
 * square. */
static void check_wave(const gk_real x[4], gk_real scale, gk_real nu, const gk_cvg_wave *w)
{
    long double sc = (long double)scale;
    long double a1 = x[0] / sc, a2 = x[1] / sc, b1 = x[2] / sc / nu, b2 = x[3] / sc / nu;
    long double E = a1 * a1 + a2 * a2 + b1 * b1 + b2 * b2;
    long double R = a1 * a1 - a2 * a2 + b1 * b1 - b2 * b2, S = 2 * (a1 * a2 + b1 * b2);
    long double Q = 2 * (a1 * b2 - a2 * b1);
    long double amp = sqrtl(0.5L * (E + sqrtl(R * R + S * S)));
    double th = (double)(0.25L * atan2l(S, R)), qd = (double)(sc * (Q / (2 * amp)));
    double rel = GK_REAL_IS_FLOAT ? 1e-5 : 1e-12;
    /* E, Q, R, S are quadratic: for tiny states they underflow (truly); amp, quad, theta not */
    double qabs = GK_REAL_IS_FLOAT ? (double)FLT_MIN : DBL_MIN;
    double Es = (double)(sc * (sc * E)), ampd = (double)(sc * amp);
    TEST_ASSERT_TRUE(gk_finite(w->amp) && gk_finite(w->E));
    TEST_ASSERT_DOUBLE_WITHIN(rel * ampd, ampd, (double)w->amp);
    TEST_ASSERT_DOUBLE_WITHIN(rel * Es + qabs, Es, (double)w->E);
    TEST_ASSERT_DOUBLE_WITHIN(rel * Es + qabs, (double)(sc * (sc * Q)), (double)w->Q);
    TEST_ASSERT_DOUBLE_WITHIN(rel * Es + qabs, (double)(sc * (sc * R)), (double)w->R);
    TEST_ASSERT_DOUBLE_WITHIN(rel * Es + qabs, (double)(sc * (sc * S)), (double)w->S);
    TEST_ASSERT_DOUBLE_WITHIN(rel * ampd, qd, (double)w->quad);
    TEST_ASSERT_DOUBLE_WITHIN(rel * 10, th, (double)w->theta);
}

static void test_wave_no_intermediate_overflow(void)
{
    const gk_real big = GK_SQRT(GK_R(0.75) * GK_REAL_MAX);
#ifdef GK_REAL_FLOAT
    const gk_real tiny = GK_R(1e-30), small_nu = GK_R(1e-30);
#else
    const gk_real tiny = GK_R(1e-200), small_nu = GK_R(1e-300);
#endif
    gk_real xs[4][4] = {{big, 0, 0, 0},
                        {GK_R(0.5) * big, GK_R(0.5) * big, GK_R(0.25) * big, GK_R(-0.5) * big},
                        {tiny, tiny, 0, 0},
                        {GK_R(3.0) * tiny, -tiny, GK_R(2.0) * tiny, tiny}};
    gk_cvg_wave w;
    gk_cvg s;
    gk_cvg_config cfg;
    int i;
    for (i = 0; i < 4; i++) {
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_wave_of(xs[i], GK_R(1.0), &w));
        check_wave(xs[i], i < 2 ? big : tiny, GK_R(1.0), &w);
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_wave_of(xs[i], GK_R(2.5), &w));
        check_wave(xs[i], i < 2 ? big : tiny, GK_R(2.5), &w);
    }
    /* pure x1 displacement: amp = |x1| exactly, theta = 0; x1 = x2: theta = pi/8 */
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_wave_of(xs[0], GK_R(1.0), &w));
    TEST_ASSERT_DOUBLE_WITHIN(1e-6 * (double)big, (double)big, (double)w.amp);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_wave_of(xs[2], GK_R(1.0), &w));
    TEST_ASSERT_DOUBLE_WITHIN(1e-6, TEST_PI / 8, (double)w.theta);
    /* true overflow of E stays GK_E_OVERFLOW, out unchanged */
    {
        gk_real ov[4] = {GK_REAL_MAX, 0, 0, 0};
        gk_cvg_wave keep = w;
        TEST_ASSERT_EQUAL_INT(GK_E_OVERFLOW, gk_cvg_wave_of(ov, GK_R(1.0), &w));
        TEST_ASSERT_EQUAL_MEMORY(&keep, &w, sizeof w);
        ov[0] = 0;
        ov[2] = GK_R(1.0);
        TEST_ASSERT_EQUAL_INT(GK_E_OVERFLOW, gk_cvg_wave_of(ov, small_nu, &w));
    }
    /* reached from a propagated state: the instance's wave parameters */
    gk_cvg_config_default(&cfg);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_init(&s, &cfg));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_set_state(&s, 0, xs[0], 0));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_step(&s, GK_R(0.25), 0));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_wave_params(&s, GK_CVG_WAVE_PICKOFF, 0, &w));
    TEST_ASSERT_TRUE(gk_finite(w.amp));
    /* free oscillation at nu = omega keeps amp = |x1(0)| */
    TEST_ASSERT_DOUBLE_WITHIN((GK_REAL_IS_FLOAT ? 1e-5 : 1e-12) * (double)big, (double)big,
                              (double)w.amp);
}

/* gamma stays in [-pi/2, pi/2] (as rounded: |gamma| <= GK_PI/2) after long steps: 2e5 random
 * segments with |K h (w0 + w1)/4| up to ~2e5 rad. Before the fix the float build left the
 * interval by up to 2.3e-3 rad (the quotient hi/pi rounded to the wrong integer near the
 * boundary, no second pass). */
static void test_gamma_reduced_after_long_steps(void)
{
    gk_cvg_config cfg;
    gk_cvg s;
    const gk_real x0[4] = {GK_R(1.0), 0, 0, 0};
    unsigned long long st = 0x9E3779B97F4A7C15ull;
    double worst = 0.0;
    int i, bad = 0;
    gk_cvg_config_default(&cfg);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_init(&s, &cfg));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_set_state(&s, 0, x0, 0));
    for (i = 0; i < 200000; i++) {
        double u1, u2, u3, h, w0, w1;
        gk_real yy[4], g;
        gk_status r;
        st = st * 6364136223846793005ull + 1442695040888963407ull;
        u1 = (double)(st >> 11) / 9007199254740992.0;
        st = st * 6364136223846793005ull + 1442695040888963407ull;
        u2 = (double)(st >> 11) / 9007199254740992.0;
        st = st * 6364136223846793005ull + 1442695040888963407ull;
        u3 = (double)(st >> 11) / 9007199254740992.0;
        h = pow(10.0, -1.0 + 6.0 * u1); /* 0.1 .. 1e5 */
        w0 = -4.0 + 8.0 * u2;           /* below the critical rate 4.47: bounded solution */
        w1 = (i & 3) ? w0 : -4.0 + 8.0 * u3;
        r = gk_cvg_step_linear(&s, (gk_real)h, (gk_real)w0, (gk_real)w1);
        if (r != GK_OK) { /* a linear segment too long for the sub-step bound */
            TEST_ASSERT_EQUAL_INT(GK_E_RANGE, r);
            r = gk_cvg_step(&s, (gk_real)h, (gk_real)w0);
            TEST_ASSERT_EQUAL_INT(GK_OK, r);
        }
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_get_rotating(&s, yy, &g));
        if (!(GK_FABS(g) <= GK_R(0.5) * GK_PI)) bad++;
        if (fabs((double)g) - 0.5 * (double)GK_PI > worst)
            worst = fabs((double)g) - 0.5 * (double)GK_PI;
        if ((i & 1023) == 0) /* keep the amplitude near 1 (energy drifts over many segments) */
            TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_set_state(&s, 0, x0, (gk_real)w1));
    }
    if (bad)
        printf("gamma outside [-pi/2, pi/2]: %d of 200000, worst excess %.3g rad\n", bad, worst);
    TEST_ASSERT_EQUAL_INT(0, bad);
}

/* gamma stays reduced and compensated: 1e5 segments with a constant rate give the pattern
 * angle K W t / 2 mod pi/2 to rounding of the accumulated time (comoving, release from rest) */
static void test_gamma_long_run(void)
{
    const double x0[4] = {1.0, 0.0, 0.0, 0.0};
    const double W = 1.25, h = 0.0625; /* h exact in binary: t = k*h exactly */
    gk_cvg s = make(W, x0);
    gk_cvg_wave wv;
    double t, th, d;
    int k;
    for (k = 0; k < 100000; k++)
        TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_step(&s, (gk_real)h, (gk_real)W));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_cvg_wave_params(&s, GK_CVG_WAVE_COMOVING, 0, &wv));
    t = 100000 * h;
    th = 0.5 * (double)(gk_real)K0 * W * t; /* K as stored (float build: K rounded) */
    d = (double)wv.theta - th;
    d -= (TEST_PI / 2) * floor(d / (TEST_PI / 2) + 0.5);
    /* per-segment rounding of gamma's increment (~eps * 0.04) and of the reduction, compensated:
     * the error stays at a few eps * |gamma| ~ 1e-12 (double) */
    TEST_ASSERT_DOUBLE_WITHIN(GK_REAL_IS_FLOAT ? 5e-3 : 1e-10, 0.0, d);
}

/* The library's own sin/cos (Cody-Waite reduction + polynomials) against the host libm in
 * double. Arguments: log-uniform |x| in [1e-6, 1e9] (double) / [1e-6, 1e5] (float) from a fixed
 * LCG, and the neighbours of k pi/2 (cancellation in the reduction). Tolerances: in the exact
 * reduction range (|x| <= 1e6 double / 6000 float) 4 eps absolute = reduction rounding (~1 ulp
 * of r) + polynomial rounding (~1 ulp) + the reference's own rounding, with margin (measured
 * against 40-digit arithmetic: 0.5 eps double, 0.64 eps float); beyond it the fmod by the
 * rounded 2 pi adds |x| |2pi~ - 2pi| / (2 pi) = 3.9e-17 |x| (float 2.8e-8 |x|), bounded here
 * by 5e-17 |x| (float 3e-8 |x|). Dropping P2 of the three-part pi/2 makes errors of
 * k * 6e-11 (double) and fails this test. */
static void test_sincos_reduction(void)
{
    const double eps = GK_REAL_IS_FLOAT ? 1.1920929e-7 : 2.220446049250313e-16;
    const double xmax_exact = GK_REAL_IS_FLOAT ? 6000.0 : 1e6;
    const double lgmax = GK_REAL_IS_FLOAT ? 5.0 : 9.0;
    const double fm = GK_REAL_IS_FLOAT ? 3e-8 : 5e-17;
    unsigned long long st = 88172645463325252ull;
    double worst = 0.0;
    int i;
    for (i = 0; i < 4000; i++) {
        double u, xd, tol, es, ec;
        gk_real x, sn, cs;
        st = st * 6364136223846793005ull + 1442695040888963407ull;
        u = (double)(st >> 11) / 9007199254740992.0;
        if (i < 3000)
            xd = pow(10.0, -6.0 + (lgmax + 6.0) * u) * ((i & 1) ? -1.0 : 1.0);
        else /* next to k pi/2, k up to ~6e5 (double) / 3800 (float) */
            xd = floor(u * (GK_REAL_IS_FLOAT ? 3800.0 : 6e5)) * 1.5707963267948966 +
                 (double)((i % 7) - 3) * 1e-9;
        x = (gk_real)xd;
        xd = (double)x; /* the argument actually passed */
        gki_cvg_sincos(x, &sn, &cs);
        tol = 4.0 * eps + (fabs(xd) > xmax_exact ? fm * fabs(xd) : 0.0);
        es = fabs((double)sn - sin(xd));
        ec = fabs((double)cs - cos(xd));
        if (es / tol > worst) worst = es / tol;
        if (ec / tol > worst) worst = ec / tol;
        TEST_ASSERT_DOUBLE_WITHIN(tol, sin(xd), (double)sn);
        TEST_ASSERT_DOUBLE_WITHIN(tol, cos(xd), (double)cs);
    }
    TEST_ASSERT_TRUE(worst <= 1.0);
    {
        gk_real sn, cs;
        gki_cvg_sincos(GK_R(0.0), &sn, &cs);
        TEST_ASSERT_TRUE(sn == GK_R(0.0) && cs == GK_R(1.0));
    }
}

/* Regime map of the B1 WCET contract (tools/docs/cvg-c.md): mid rate below / near / at the
 * critical rate / above it, or a segment starting or ending at it, |c|/w^2 from 1e-9 to 10,
 * h*w from 1e-3 to 1000 (float: 100), solutions up to e^650 (float e^80). Every call returns
 * GK_OK within GK_CVG_WCET_SUBSTEPS Taylor sub-steps; where the solution stays O(1) the
 * Wronskian det Phi = 1 holds to 1e-9 (float 1e-3): a cheap consistency check of every path
 * (the accuracy against the mpmath oracle is host_tests/py/test_cvg_regime_wcet.py). */
static void test_b1_regime_wcet(void)
{
    static const double mids[4] = {0.5, 0.99, 1.0, 2.0};
    static const double acs[8] = {1e-9, 1e-6, 1e-4, 1e-3, 1e-2, 3e-2, 0.1, 1.0};
    static const double hws[7] = {1e-3, 1e-2, 0.1, 1.0, 10.0, 100.0, 1000.0};
    const double om = om0(), wc = om / sqrt(1.0 - K0 * K0), kap = 1.0 - K0 * K0;
    const double gmax = GK_REAL_IS_FLOAT ? 80.0 : 650.0;
    gk_cvg_config cfg;
    unsigned ir, ic, ih, sg, ncell = 0u, maxsub = 0u;
    gk_cvg_config_default(&cfg);
    for (ir = 0; ir < 6; ir++)
        for (ih = 0; ih < (GK_REAL_IS_FLOAT ? 6u : 7u); ih++)
            for (ic = 0; ic < 8; ic++)
                for (sg = 0; sg < 2; sg++) {
                    double h = hws[ih] / om, c = (sg ? -1.0 : 1.0) * acs[ic] * om * om, w0, w1;
                    double grow = 0.0, t;
                    gk_real P[4];
                    gk_cvg_info info;
                    gk_status st;
                    int k;
                    gk_cvg ps = make_cfg(&cfg);
                    if (ir < 4) {
                        w0 = mids[ir] * wc - 0.5 * c * h;
                    } else {
                        w0 = ir == 4 ? wc : wc - c * h;
                    }
                    w1 = w0 + c * h;
                    for (k = 0; k < 400; k++) { /* growth exponent, midpoint rule */
                        double w = w0 + c * h * (k + 0.5) / 400.0, q = om * om - kap * w * w;
                        if (q < 0.0) grow += sqrt(-q) * h / 400.0;
                    }
                    if (grow > gmax || (gk_real)w0 == (gk_real)w1) continue;
                    st = gk_cvg_phi(&ps, (gk_real)h, (gk_real)w0, (gk_real)w1, P, &info);
                    TEST_ASSERT_EQUAL_INT(GK_OK, st);
                    TEST_ASSERT_TRUE(info.substeps <= GK_CVG_WCET_SUBSTEPS);
                    if (info.substeps > maxsub) maxsub = info.substeps;
                    t = fabs((double)P[0]) + fabs((double)P[3]) + om * fabs((double)P[1]) +
                        fabs((double)P[2]) / om;
                    if (t < 10.0)
                        TEST_ASSERT_DOUBLE_WITHIN(GK_REAL_IS_FLOAT ? 1e-3 : 1e-9, 1.0,
                                                  (double)P[0] * (double)P[3] -
                                                      (double)P[1] * (double)P[2]);
                    ncell++;
                }
    TEST_ASSERT_TRUE(ncell > (GK_REAL_IS_FLOAT ? 300u : 500u));
    TEST_ASSERT_TRUE(maxsub > 0u); /* the map does reach the Taylor paths */
}

int main(void)
{
    UNITY_BEGIN();
    RUN_TEST(test_constant_rate_closed_form);
    RUN_TEST(test_constant_and_linear_rate_vs_rk4_eq1);
    RUN_TEST(test_bryan_precession);
    RUN_TEST(test_b0_regimes);
    RUN_TEST(test_b1_regimes);
    RUN_TEST(test_b1_regime_wcet);
    RUN_TEST(test_rate_step_impulse);
    RUN_TEST(test_eval_inside_segment);
    RUN_TEST(test_bad_input);
    RUN_TEST(test_gamma_long_run);
    RUN_TEST(test_init_set_state_reset);
    RUN_TEST(test_alias);
    RUN_TEST(test_wave_no_intermediate_overflow);
    RUN_TEST(test_gamma_reduced_after_long_steps);
    RUN_TEST(test_sincos_reduction);
    return UNITY_END();
}
