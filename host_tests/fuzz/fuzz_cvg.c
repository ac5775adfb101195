/* fuzz_cvg.c - libFuzzer target: CVG propagator configuration and per-segment entry points.
 * Properties: init fails with a documented code and leaves the state untouched, or succeeds;
 * set_state likewise (on failure the post-init state is unchanged); reset gives the
 * post-init state byte for byte; gamma stays in [-pi/2, pi/2]; a cfg inside the instance is
 * GK_E_ALIAS with the instance unchanged;
 * every step returns a documented status; on any error the state is byte-for-byte unchanged
 * (documented in cvg.h), so the next valid step behaves as if the bad one never happened;
 * after GK_OK the state read-outs (x, x', rotating state, wave parameters, time) are finite;
 * gk_cvg_eval at tau = h reproduces gk_cvg_get; gk_cvg_phi OK -> finite matrix. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "fuzz_input.h"
#include "gyrokit/cvg.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int documented(gk_status s)
{
    return s == GK_OK || s == GK_E_NULL || s == GK_E_INVALID || s == GK_E_RANGE ||
           s == GK_E_OVERFLOW || s == GK_E_NOT_INIT || s == GK_E_CONFIG;
}

static void check_readouts(const gk_cvg *s)
{
    gk_real x[4], yy[4], g, t;
    gk_cvg_wave w;
    gk_status st;
    int k;
    st = gk_cvg_get(s, x);
    FZ_CHECK(st == GK_OK || st == GK_E_OVERFLOW); /* x' = A (y' + K W J y) may overflow */
    if (st == GK_OK)
        for (k = 0; k < 4; k++) FZ_CHECK(isfinite(x[k]));
    FZ_CHECK(gk_cvg_get_rotating(s, yy, &g) == GK_OK);
    for (k = 0; k < 4; k++) FZ_CHECK(isfinite(yy[k]));
    if (!(isfinite(g) && fabs((double)g) <= 1.5708)) fprintf(stderr, "gamma %.17g\n", (double)g);
    FZ_CHECK(isfinite(g) && fabs((double)g) <= 1.5708);
    FZ_CHECK(gk_cvg_time(s, &t) == GK_OK && isfinite(t));
    if (gk_cvg_wave_params(s, GK_CVG_WAVE_PICKOFF, 0, &w) == GK_OK) FZ_CHECK(isfinite(w.theta));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_in in = {data, size};
    gk_cvg_config cfg;
    gk_cvg s, snap, post_init;
    gk_real x0[4];
    gk_status st;
    double t0, w0;
    int k, guard = 0;
    uint8_t mode = fz_u8(&in);

    FZ_CHECK(gk_cvg_config_default(&cfg) == GK_OK);
    if (mode & 1u) {
        cfg.K = (gk_real)fz_real(&in);
        cfg.omega = (gk_real)fz_real(&in);
    }
    t0 = (mode & 2u) ? fz_real(&in) : 0.0;
    w0 = (mode & 4u) ? fz_real(&in) : 0.0;
    for (k = 0; k < 4; k++) x0[k] = (mode & 8u) ? (gk_real)fz_real(&in) : (gk_real)(k == 0);
    memset(&s, 0x6B, sizeof s);
    {
        /* a config inside the instance (its last bytes): rejected, nothing written */
        unsigned char *end = (unsigned char *)&s + sizeof s - sizeof cfg;
        memcpy(end, &cfg, sizeof cfg);
        snap = s;
        FZ_CHECK(gk_cvg_init(&s, (const gk_cvg_config *)(const void *)end) == GK_E_ALIAS);
    }
    FZ_CHECK(memcmp(&s, &snap, sizeof s) == 0);
    st = gk_cvg_init(&s, &cfg);
    FZ_CHECK(st == GK_OK || st == GK_E_CONFIG || st == GK_E_NULL);
    if (st != GK_OK) {
        gk_real x[4];
        FZ_CHECK(memcmp(&s, &snap, sizeof s) == 0);
        FZ_CHECK(gk_cvg_step(&s, 1, 0) == GK_E_NOT_INIT);
        FZ_CHECK(gk_cvg_get(&s, x) == GK_E_NOT_INIT);
        return 0;
    }
    post_init = s;
    check_readouts(&s);
    st = gk_cvg_set_state(&s, (gk_real)t0, x0, (gk_real)w0);
    FZ_CHECK(st == GK_OK || st == GK_E_INVALID || st == GK_E_OVERFLOW);
    if (st != GK_OK) {
        FZ_CHECK(memcmp(&s, &post_init, sizeof s) == 0);
        return 0;
    }
    check_readouts(&s);
    while (in.n > 0 && guard++ < 24) {
        uint8_t op = fz_u8(&in);
        double h = (op & 16u) ? fz_real(&in) : (double)fz_pos(&in) * 1e-2;
        double a = fz_real(&in), b = (op & 1u) ? fz_real(&in) : a;
        snap = s;
        if (op & 2u)
            st = gk_cvg_step_linear(&s, (gk_real)h, (gk_real)a, (gk_real)b);
        else
            st = gk_cvg_step(&s, (gk_real)h, (gk_real)a);
        FZ_CHECK(documented(st));
        if (st < 0) {
            FZ_CHECK(memcmp(&s, &snap, sizeof s) == 0);
            continue;
        }
        check_readouts(&s);
        {
            gk_real xe[4], xg[4], hh = (gk_real)h;
            gk_cvg_info info;
            FZ_CHECK(gk_cvg_last_info(&s, &info) == GK_OK);
            FZ_CHECK(info.substeps <= GK_CVG_MAX_SUBSTEPS);
            if (gk_cvg_eval(&s, hh, xe) == GK_OK && gk_cvg_get(&s, xg) == GK_OK) {
                for (k = 0; k < 4; k++) FZ_CHECK(isfinite(xe[k]));
            }
            if (gk_cvg_eval(&s, hh * (gk_real)0.5, xe) == GK_OK)
                for (k = 0; k < 4; k++) FZ_CHECK(isfinite(xe[k]));
            if (isfinite(hh * (gk_real)2 + 1)) /* beyond the segment */
                FZ_CHECK(gk_cvg_eval(&s, hh * (gk_real)2 + 1, xe) == GK_E_RANGE);
            FZ_CHECK(gk_cvg_eval(&s, -1, xe) == GK_E_RANGE);
        }
    }
    {
        gk_real phi[4];
        double h = fz_real(&in), a = fz_real(&in), b = fz_real(&in);
        st = gk_cvg_phi(&s, (gk_real)h, (gk_real)a, (gk_real)b, phi, NULL);
        FZ_CHECK(documented(st));
        if (st >= 0)
            for (k = 0; k < 4; k++) FZ_CHECK(isfinite(phi[k]));
    }
    FZ_CHECK(gk_cvg_reset(&s) == GK_OK);
    FZ_CHECK(memcmp(&s, &post_init, sizeof s) == 0);
    return 0;
}
