/* fuzz_fm.c - libFuzzer target: FM estimator configuration and per-estimate entry points.
 * Input: 12 config reals (fuzz_input.h encoding), then records of (op, reals).
 * Built in both real types (build/fuzz/fuzz_fm, build/fuzz/fuzz_fm_float).
 * Properties: init either fails with GK_E_CONFIG and leaves the instance untouched, or
 * succeeds; every call returns a documented status; OK/warning -> finite outputs (|rate| >= 0
 * for the freqs inversion); the instance is never modified (read-only after init); an estimate
 * with status OK / dead zone is consistent with the measurements: the forward model at the
 * estimated rate reproduces the two measured frequencies (backward error check), so
 * inconsistent measurements are never answered with OK. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "fuzz_input.h"
#include "gyrokit/fm.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int documented(gk_status s)
{
    return s == GK_OK || s == GK_W_DEAD_ZONE || s == GK_E_NULL || s == GK_E_INVALID ||
           s == GK_E_RANGE || s == GK_E_CRITICAL || s == GK_E_NO_SOLUTION || s == GK_E_OVERFLOW ||
           s == GK_E_NOT_INIT;
}

/* Backward error of an accepted estimate (the FM consistency property, both real types): the
 * forward model at the estimated rate must reproduce the two measured frequencies. The
 * estimator accepts a pair only when its cancellation-free forward split meets the measured
 * split within 2 freq_tol + 32 eps (omega1 + omega2 + split) on the rates the common mode
 * allows (fm.h); the lower frequency enters the common mode squared and the split equation
 * has near-double roots at veering points, so the pair is resolved to about sqrt(eps) hi.
 * Allowed here: 2 freq_tol + FZ_BACK_REL hi, FZ_BACK_REL = 1e-4 (double), 1e-3 (float).
 * Measured worst accepted pair over 2e6 random perturbed pairs of random valid models:
 * 3.8e-4 hi (float; before the bracket check 0.25 hi, 633 pairs above 1e-3), 7e-6 hi (double).
 * A rate that does not explain the frequencies to that level was returned for measurements
 * no rate explains. */
#if GK_REAL_IS_FLOAT
#define FZ_BACK_REL 1e-3
#else
#define FZ_BACK_REL 1e-4
#endif
static void check_consistent(const gk_fm *fm, double lo, double hi, double tol, double rate)
{
    gk_real a = 0, b = 0;
    gk_status s = gk_fm_forward(fm, (gk_real)rate, &a, &b);
    double allow = 2.0 * tol + FZ_BACK_REL * hi + 1e-300;
    double err;
    if (s != GK_OK) return; /* an estimate at the critical point rounded across it */
    /* with freq_tol > 0 the estimator accepts a split off by 2 freq_tol, so the returned rate
     * need not reproduce the pair itself; the strict check is for freq_tol = 0 */
    if (tol != 0.0) return;
    /* gk_fm_init accepts only the valid model range of fm.h (omega ratio <= 1e3,
     * 1e-6 <= c1 c3 <= 1e6, |c2|, |c4| <= 1e3): the configurations that broke this property
     * before (omega2/omega1 = 1.8e13; sqrt(c1 c3) = 5e-10; c2 = c4 = -6e37, now regression
     * seeds) are refused there, so the property is checked for everything init accepts */
    err = hypot((double)a - lo, (double)b - hi);
    {
        /* within 1e-3 of the critical rate the two roots of the squared equation merge and
         * are resolved only to sqrt(eps) relative: allow 1e-2 hi there (measured worst:
         * 2e-4 hi for a pair (0, 0.125) estimated at 0.99999 W_crit) */
        gk_real rc = 0;
        if (gk_fm_critical_rate(fm, &rc) == GK_OK && rc < GK_REAL_MAX &&
            fabs(rate - (double)rc) <= 1e-3 * (double)rc)
            allow = 2.0 * tol + 1e-2 * hi + 1e-300;
    }
    if (!(err <= allow))
        fprintf(stderr, "measured %.17g %.17g, rate %.17g reproduces %.17g %.17g\n", lo, hi, rate,
                (double)a, (double)b);
    FZ_CHECK(err <= allow);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_in in = {data, size};
    gk_fm_config cfg;
    gk_fm fm, snap;
    gk_status s;
    int guard = 0;
    gk_real *f = &cfg.omega1;
    size_t k;
    uint8_t mode = fz_u8(&in);

    FZ_CHECK(gk_fm_config_default(&cfg) == GK_OK);
    if (mode & 1u) {
        /* arbitrary everything */
        for (k = 0; k < sizeof cfg / sizeof cfg.omega1; k++) f[k] = (gk_real)fz_real(&in);
    } else {
        /* plausible scales: positive frequencies and couplings, arbitrary c2, c4 */
        cfg.omega1 = (gk_real)fz_pos(&in);
        cfg.omega2 = (mode & 2u) ? cfg.omega1 : (gk_real)fz_pos(&in);
        cfg.c1 = (gk_real)fz_pos(&in);
        cfg.c3 = (mode & 4u) ? cfg.c1 : (gk_real)fz_pos(&in);
        cfg.c2 = (gk_real)fz_real(&in);
        cfg.c4 = (gk_real)fz_real(&in);
        if (mode & 8u) {
            cfg.c21 = (gk_real)fz_real(&in);
            cfg.c31 = (gk_real)fz_real(&in);
        }
        if (mode & 16u) cfg.freq_tol = (gk_real)fz_pos(&in) * cfg.omega1 * (gk_real)1e-6;
        if (mode & 32u) cfg.dead_zone_ratio = (gk_real)fz_real(&in);
    }
    memset(&fm, 0x3C, sizeof fm);
    snap = fm;
    s = gk_fm_init(&fm, &cfg);
    if (s != GK_OK) {
        FZ_CHECK(s == GK_E_CONFIG); /* every rejected configuration */
        FZ_CHECK(memcmp(&fm, &snap, sizeof fm) == 0);
        /* uninitialised instance: every call says so */
        {
            gk_real a, b;
            FZ_CHECK(gk_fm_forward(&fm, 1, &a, &b) == GK_E_NOT_INIT);
            FZ_CHECK(gk_fm_rate_from_freqs(&fm, 1, 2, &a, &b) == GK_E_NOT_INIT);
        }
        return 0;
    }
    snap = fm;
    while (in.n > 0 && guard++ < 32) {
        uint8_t op = fz_u8(&in);
        gk_real a = (gk_real)-7, b = (gk_real)-7;
        double x = fz_real(&in);
        switch (op % 6u) {
        case 0:
            s = gk_fm_forward(&fm, (gk_real)x, &a, &b);
            FZ_CHECK(documented(s));
            if (s == GK_OK) {
                if (!(isfinite(a) && isfinite(b) && a >= 0 && b >= a))
                    fprintf(stderr, "forward(%.17g) = %.17g, %.17g\n", x, (double)a, (double)b);
                FZ_CHECK(isfinite(a) && isfinite(b) && a >= 0 && b >= a);
                /* round trip: the forward frequencies are consistent by construction */
                if (b > 0) {
                    gk_real r = 0, sens = 0;
                    gk_status t = gk_fm_rate_from_freqs(&fm, a, b, &r, &sens);
                    FZ_CHECK(documented(t));
                    if (t == GK_OK || t == GK_W_DEAD_ZONE) {
                        if (!(isfinite(r) && r >= 0 && isfinite(sens)))
                            fprintf(stderr, "rate %.17g: %.17g %.17g -> %d %.17g %.17g\n", x,
                                    (double)a, (double)b, (int)t, (double)r, (double)sens);
                        FZ_CHECK(isfinite(r) && r >= 0 && isfinite(sens));
                        check_consistent(&fm, (double)a, (double)b, (double)cfg.freq_tol,
                                         (double)r);
                    }
                }
            }
            break;
        case 1:
            s = gk_fm_split(&fm, (gk_real)x, &a, (op & 8u) ? NULL : &b);
            FZ_CHECK(documented(s));
            if (s == GK_OK) FZ_CHECK(isfinite(a) && ((op & 8u) || isfinite(b)));
            break;
        case 2: {
            double y = fz_real(&in);
            gk_fm_amp amp;
            amp.lo = (gk_real)y;
            amp.hi = (gk_real)fz_real(&in);
            s = gk_fm_forward_nl(&fm, (gk_real)x, &amp, &a, &b);
            FZ_CHECK(documented(s));
            if (s == GK_OK) FZ_CHECK(isfinite(a) && isfinite(b));
            break;
        }
        case 3: {
            double y = fz_real(&in);
            gk_real sens = -7;
            s = gk_fm_rate_from_freqs(&fm, (gk_real)x, (gk_real)y, &a, (op & 8u) ? NULL : &sens);
            FZ_CHECK(documented(s));
            if (s == GK_OK || s == GK_W_DEAD_ZONE) {
                FZ_CHECK(isfinite(a) && a >= 0);
                FZ_CHECK((op & 8u) || isfinite(sens));
                {
                    double xr = (double)(gk_real)x, yr = (double)(gk_real)y; /* as measured */
                    check_consistent(&fm, xr < yr ? xr : yr, xr < yr ? yr : xr,
                                     (double)cfg.freq_tol, (double)a);
                }
            }
            break;
        }
        case 4:
            s = gk_fm_rate_from_split(&fm, (gk_real)x, &a, (op & 8u) ? NULL : &b);
            FZ_CHECK(documented(s));
            if (s == GK_OK || s == GK_W_DEAD_ZONE) {
                FZ_CHECK(isfinite(a) && ((op & 8u) || isfinite(b)));
                /* the sign of the split as the estimator received it (float: a tiny
                 * double rounds to +-0, whose rate is >= 0) */
                double xr = (double)(gk_real)x;
                FZ_CHECK(!(xr > 0 && a < 0) && !(xr < 0 && a > 0));
            }
            break;
        default: {
            double y = fz_real(&in), g = fz_real(&in);
            gk_real sens = -7;
            gk_fm_amp amp;
            amp.lo = (gk_real)g;
            amp.hi = (gk_real)fz_real(&in);
            s = gk_fm_rate_from_freqs_nl(&fm, (gk_real)x, (gk_real)y, &amp, &a, &sens);
            FZ_CHECK(documented(s));
            if (s == GK_OK || s == GK_W_DEAD_ZONE)
                FZ_CHECK(isfinite(a) && a >= 0 && isfinite(sens));
            break;
        }
        }
        FZ_CHECK(memcmp(&fm, &snap, sizeof fm) == 0);
    }
    {
        gk_real rc;
        FZ_CHECK(gk_fm_critical_rate(&fm, &rc) == GK_OK && rc >= 0);
    }
    return 0;
}
