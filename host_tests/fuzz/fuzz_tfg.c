/* fuzz_tfg.c - libFuzzer target: TFG demodulator configuration, per-sample and block entry
 * points, and the capacitance linearisation.
 * Properties: init fails with a documented code and leaves the instance untouched, or
 * succeeds; an output delivered with GK_OK is finite; a rejected sample (any error) is not
 * consumed: feeding only the accepted samples, in one block, to a fresh instance gives
 * bit-identical outputs (so an error leaves the instance exactly usable); reset gives a fresh
 * instance. GK_E_OVERFLOW either rejects the samples (their sum overflowed; not consumed) or
 * drops a completed block whose filter input would overflow (consumed, no output); n_used of
 * gk_tfg_demod_process tells which. Settling: exactly the first K outputs after init/reset
 * (K from gk_tfg_demod_settling) are flagged GK_W_NOT_SETTLED, whatever the mix of calls, and
 * a block call's settled_from says which. A configuration inside the instance's storage is
 * refused with GK_E_ALIAS, bytes unchanged. Capacitance: init validates once (GK_OK or
 * GK_E_CONFIG, instance unchanged on error); OK -> finite, |v| < d1, and
 * forward(invert(dc)) ~ dc. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_input.h"
#include "gyrokit/tfg.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define NMAX 512

/* Real-type dependent bounds. FZ_TINY: below it a value (or v/d1) is treated as a denormal
 * (no relative accuracy). FZ_HUGE: a finite sample far above any physical one (the saturated
 * stretch). Round trip forward(invert(dc)) ~ dc: relative error bound; in float it follows
 * the condition number of the forward model, 2 v^2/(d1^2 - v^2) (<= 1000 for |v| < 0.999 d1),
 * times the few-eps accuracy of the inverse (32 eps allowed). */
#if GK_REAL_IS_FLOAT
#define FZ_TINY 1e-30
#define FZ_HUGE 1e37
#define FZ_RT_TOL(v, d1)                                                                           \
    (32.0 * (double)GK_REAL_EPSILON * (1.0 + 2.0 * (v) * (v) / (((d1) - (v)) * ((d1) + (v)))))
#else
#define FZ_TINY 1e-290
#define FZ_HUGE 1e307
#define FZ_RT_TOL(v, d1) 1e-9
#endif

static void fuzz_cap(fz_in *in)
{
    gk_tfg_cap_config c;
    static gk_tfg_cap cap, snap;
    gk_real v = 0, dc = 0, back = 0, lin = 0;
    gk_status s;
    c.eps_as = (gk_real)fz_real(in);
    c.d1_m = (gk_real)fz_real(in);
    c.d2_m = (gk_real)fz_real(in);
    memset(&cap, 0x5C, sizeof cap);
    snap = cap;
    s = gk_tfg_cap_init(&cap, &c);
    FZ_CHECK(s == GK_OK || s == GK_E_CONFIG);
    if (s != GK_OK) {
        FZ_CHECK(memcmp(&cap, &snap, sizeof cap) == 0);
        FZ_CHECK(gk_tfg_cap_invert(&cap, 1, &v) == GK_E_NOT_INIT);
        return;
    }
    dc = (gk_real)fz_real(in);
    s = gk_tfg_cap_invert(&cap, dc, &v);
    FZ_CHECK(s == GK_OK || s == GK_E_INVALID);
    if (s == GK_OK) {
        FZ_CHECK(isfinite(v) && fabs((double)v) < (double)c.d1_m);
        if (gk_tfg_cap_forward(&cap, v, &back) == GK_OK &&
            fabs((double)v) > FZ_TINY * (double)c.d1_m &&
            fabs((double)dc) > FZ_TINY && /* no denormals */
            fabs((double)v) < 0.999 * (double)c.d1_m)
            FZ_CHECK(fabs((double)(back - dc)) <=
                     FZ_RT_TOL(fabs((double)v), (double)c.d1_m) * fabs((double)dc));
    }
    s = gk_tfg_cap_linearize(&cap, dc, (gk_real)fz_real(in), &lin);
    FZ_CHECK(s == GK_OK || s == GK_E_INVALID || s == GK_E_OVERFLOW);
    if (s == GK_OK) FZ_CHECK(isfinite(lin));
    s = gk_tfg_cap_gain(&cap, &lin);
    FZ_CHECK(s == GK_OK);
    FZ_CHECK(isfinite(lin) && lin > 0);
}

/* Flags of `no` outputs produced when `before` had been produced since init/reset: the
 * index of the first settled one. */
static size_t settled_from(uint32_t K, size_t before, size_t no)
{
    size_t left = before < (size_t)K ? (size_t)K - before : 0u;
    return left < no ? left : no;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_in in = {data, size};
    gk_tfg_demod_config cfg;
    static gk_tfg_demod d, fresh, snap;
    static gk_real acc[NMAX], out_r[NMAX], out_q[NMAX], ref_r[NMAX], ref_q[NMAX];
    size_t nacc = 0, nout = 0, k;
    size_t ntot = 0; /* outputs produced since init */
    uint32_t K = 0;
    int ambiguous = 0;
    gk_status s;
    uint8_t mode = fz_u8(&in);
    int guard = 0;

    if (mode >= 0xF0u) {
        fuzz_cap(&in);
        return 0;
    }
    FZ_CHECK(gk_tfg_demod_config_default(&cfg) == GK_OK);
    if (mode & 1u) {
        cfg.fs_hz = (gk_real)fz_real(&in);
        cfg.f0_hz = (gk_real)fz_real(&in);
        cfg.phase_rad = (gk_real)fz_real(&in);
        cfg.cutoff_hz = (gk_real)fz_real(&in);
        cfg.scale = (gk_real)fz_real(&in);
    } else {
        cfg.fs_hz = (gk_real)(1000.0 * (1 + fz_u8(&in)));
        cfg.f0_hz = cfg.fs_hz * (gk_real)(fz_u8(&in) + 1) / (gk_real)600.0;
        cfg.phase_rad = (gk_real)fz_real(&in);
        cfg.cutoff_hz = cfg.f0_hz * (gk_real)(fz_u8(&in) + 1) / (gk_real)300.0;
        cfg.scale = (mode & 2u) ? (gk_real)fz_real(&in) : (gk_real)1.0;
    }
    cfg.order = (int)(fz_u8(&in) % 11u) - 1;
    cfg.decim = (mode & 4u) ? fz_u32(&in) : (uint32_t)(1u + fz_u8(&in) % 16u);
    if (mode & 8u) {
        /* the table path where the phase has a period (f0/fs = k/600 above): a work buffer */
        static gk_real work[GK_TFG_WORK_LEN(GK_TFG_TABLE_MAX, 1u)];
        cfg.work = work;
        cfg.work_len = sizeof work / sizeof work[0];
    }
    {
        /* the same configuration inside the instance's storage */
        static union {
            gk_tfg_demod d;
            gk_tfg_demod_config c;
        } u, ub;
        memset(&u, 0x77, sizeof u);
        u.c = cfg;
        ub = u;
        FZ_CHECK(gk_tfg_demod_init(&u.d, &u.c) == GK_E_ALIAS);
        FZ_CHECK(memcmp(&u, &ub, sizeof u) == 0);
    }
    memset(&d, 0x77, sizeof d);
    snap = d;
    s = gk_tfg_demod_init(&d, &cfg);
    if (s != GK_OK) {
        int ready;
        gk_real r, q;
        FZ_CHECK(s == GK_E_CONFIG);
        FZ_CHECK(memcmp(&d, &snap, sizeof d) == 0);
        FZ_CHECK(gk_tfg_demod_sample(&d, 1, &r, &q, &ready) == GK_E_NOT_INIT);
        return 0;
    }
    FZ_CHECK(gk_tfg_demod_settling(&d, &K) == GK_OK);
    fresh = d;
    while (in.n > 0 && guard++ < 400 && nacc + 8 <= NMAX && nout + 8 <= NMAX) {
        uint8_t op = fz_u8(&in);
        if ((op & 7u) == 7u) {
            /* a block through gk_tfg_demod_process */
            gk_real x[8], r[8], q[8];
            gk_tfg_demod_out o;
            size_t m = (size_t)(op >> 5), no, nu;
            for (k = 0; k < m; k++) x[k] = (gk_real)fz_real(&in);
            o.rate = r;
            o.quad = q;
            o.cap = 8;
            s = gk_tfg_demod_process(&d, x, m, &o);
            no = o.n_out;
            nu = o.n_used;
            FZ_CHECK(s == GK_OK || s == GK_W_NOT_SETTLED || s == GK_E_INVALID ||
                     s == GK_E_OVERFLOW);
            FZ_CHECK(nu <= m && no <= m);
            FZ_CHECK(o.settled_from == settled_from(K, ntot, no));
            if (s >= 0) FZ_CHECK((s == GK_W_NOT_SETTLED) == (o.settled_from > 0u));
            ntot += no;
            for (k = 0; k < nu && nacc < NMAX; k++) acc[nacc++] = x[k];
            for (k = 0; k < no && nout < NMAX; k++) {
                if (s >= 0) FZ_CHECK(isfinite(r[k]) && isfinite(q[k]));
                out_r[nout] = r[k];
                out_q[nout++] = q[k];
            }
        } else {
            gk_real x = (gk_real)fz_real(&in), r = 0, q = 0;
            int ready = 0;
            if (op & 8u) x = (gk_real)((op & 16u) ? FZ_HUGE : -FZ_HUGE); /* saturated stretch */
            if (op & 32u) {
                /* through the block API (n_used says whether it was consumed) */
                gk_tfg_demod_out o;
                size_t no, nu;
                o.rate = &r;
                o.quad = &q;
                o.cap = 1;
                s = gk_tfg_demod_process(&d, &x, 1, &o);
                no = o.n_out;
                nu = o.n_used;
                FZ_CHECK(s == GK_OK || s == GK_W_NOT_SETTLED || s == GK_E_INVALID ||
                         s == GK_E_OVERFLOW);
                FZ_CHECK(nu <= 1 && no <= nu);
                FZ_CHECK(o.settled_from == settled_from(K, ntot, no));
                ntot += no;
                if (nu == 1) acc[nacc++] = x;
                if (no == 1 && nout < NMAX) {
                    FZ_CHECK(s >= 0 && isfinite(r) && isfinite(q));
                    out_r[nout] = r;
                    out_q[nout++] = q;
                }
                continue;
            }
            s = gk_tfg_demod_sample(&d, x, &r, &q, &ready);
            FZ_CHECK(s == GK_OK || s == GK_W_NOT_SETTLED || s == GK_E_INVALID ||
                     s == GK_E_OVERFLOW);
            if (s == GK_E_OVERFLOW) ambiguous = 1;
            if (s >= 0) {
                FZ_CHECK((s == GK_W_NOT_SETTLED) == (ready && ntot < (size_t)K));
                if (ready) ntot++;
                acc[nacc++] = x;
                if (ready && nout < NMAX) {
                    FZ_CHECK(isfinite(r) && isfinite(q));
                    out_r[nout] = r;
                    out_q[nout++] = q;
                }
            } else {
                FZ_CHECK(ready == 0);
            }
        }
    }
    /* replay the accepted samples on a fresh copy in as few blocks as the overflow drops allow */
    if (!ambiguous) {
        size_t no = 0, nu = 0, pos = 0, got = 0;
        int rounds = 0;
        snap = fresh;
        while (pos < nacc && rounds++ < NMAX + 1) {
            gk_tfg_demod_out o;
            o.rate = ref_r + got;
            o.quad = ref_q + got;
            o.cap = NMAX - got;
            s = gk_tfg_demod_process(&snap, acc + pos, nacc - pos, &o);
            no = o.n_out;
            nu = o.n_used;
            FZ_CHECK(s == GK_OK || s == GK_W_NOT_SETTLED || s == GK_E_OVERFLOW);
            got += no;
            pos += nu;
            if (s == GK_E_OVERFLOW && nu == 0) {
                fprintf(stderr, "replay stopped at %zu of %zu\n", pos, nacc);
                break;
            } /* a sum that overflowed: not consumed */
        }
        no = got;
        FZ_CHECK(pos == nacc);
        {
            if (!(no >= nout || nout == NMAX))
                fprintf(stderr, "nacc %zu nout %zu replay %zu\n", nacc, nout, no);
            FZ_CHECK(no >= nout || nout == NMAX);
            for (k = 0; k < nout && k < no; k++) {
                FZ_CHECK(memcmp(&ref_r[k], &out_r[k], sizeof(gk_real)) == 0);
                FZ_CHECK(memcmp(&ref_q[k], &out_q[k], sizeof(gk_real)) == 0);
            }
        }
    }
    /* reset gives the fresh instance */
    FZ_CHECK(gk_tfg_demod_reset(&d) == GK_OK);
    {
        int ready = 0, ready2 = 0;
        gk_real r1 = 0, q1 = 0, r2 = 0, q2 = 0;
        snap = fresh;
        for (k = 0; k < 40; k++) {
            gk_real x = (gk_real)cos(0.3 * (double)k);
            gk_status s1 = gk_tfg_demod_sample(&d, x, &r1, &q1, &ready);
            gk_status s2 = gk_tfg_demod_sample(&snap, x, &r2, &q2, &ready2);
            FZ_CHECK(s1 == s2 && (s1 == GK_OK || s1 == GK_W_NOT_SETTLED ||
                                  s1 == GK_E_OVERFLOW)); /* huge scale */
            FZ_CHECK(ready == ready2);
            if (ready) FZ_CHECK(r1 == r2 && q1 == q2 && isfinite(r1));
        }
    }
    return 0;
}
