/*
 * tfg_demod.c - synchronous sense demodulator of a tuning-fork gyroscope.
 *
 * Structure (see include/gyrokit/tfg.h and tools/docs/tfg-demod.md):
 *   exact 64-bit phase accumulator + recursive rotator re-seeded every GK_TFG_NCO_RESEED samples
 *   -> mixing by 2cos/2sin -> integrate-and-dump over D samples -> order-N Butterworth at fs/D
 *   (trapezoidal state-variable sections, corner raised to cancel the boxcar droop at cutoff).
 */
#include "gyrokit/tfg.h"

#include "gk_internal.h"

#ifdef GK_REAL_FLOAT
#define TFG_FREXP(x, e) frexpf((x), (e))
#define TFG_MANT_BITS 24
#else
#define TFG_FREXP(x, e) frexp((x), (e))
#define TFG_MANT_BITS 53
#endif

#define TFG_TWO64 GK_R(18446744073709551616.0)
#define TFG_TWO32 GK_R(4294967296.0)

/* Signed value of a 64-bit turn count in [-0.5, 0.5) turns, as gk_real. */
static gk_real turns_signed(uint64_t u)
{
    if (u & ((uint64_t)1 << 63)) {
        uint64_t neg = (~u) + 1u;
        return -((gk_real)neg / TFG_TWO64);
    }
    return (gk_real)u / TFG_TWO64;
}

/* round(f0/fs * 2^64) for 0 < f0 < fs/2, computed exactly from the binary mantissas. */
static uint64_t phase_increment(gk_real f0, gk_real fs)
{
    int e0 = 0, es = 0, k, nbits;
    gk_real m0 = TFG_FREXP(f0, &e0);
    gk_real ms = TFG_FREXP(fs, &es);
    uint64_t M0 = (uint64_t)GK_LDEXP(m0, TFG_MANT_BITS);
    uint64_t Ms = (uint64_t)GK_LDEXP(ms, TFG_MANT_BITS);
    uint64_t q, rem;
    /* f0/fs = (M0/Ms) * 2^(e0-es); want floor(M0/Ms * 2^(64+e0-es+1)) then round. */
    nbits = 64 + e0 - es + 1;
    if (nbits < 0) return 0u;
    q = M0 / Ms;
    rem = M0 % Ms;
    for (k = 0; k < nbits && k < 66; k++) {
        rem <<= 1;
        q <<= 1;
        if (rem >= Ms) {
            rem -= Ms;
            q |= 1u;
        }
    }
    return (q >> 1) + (q & 1u);
}

/* Phase offset phi (rad) as turns * 2^64. */
static uint64_t phase_offset(gk_real phi)
{
    gk_real t = phi / GK_TWO_PI;
    gk_real hi, lo;
    uint32_t h, l;
    t -= GK_FLOOR(t);
    if (!(t >= GK_R(0.0)) || t >= GK_R(1.0)) t = GK_R(0.0);
    hi = GK_FLOOR(t * TFG_TWO32);
    lo = (t * TFG_TWO32 - hi) * TFG_TWO32;
    if (hi >= TFG_TWO32) hi = TFG_TWO32 - GK_R(1.0);
    if (lo < GK_R(0.0)) lo = GK_R(0.0);
    if (lo >= TFG_TWO32) lo = TFG_TWO32 - GK_R(1.0);
    h = (uint32_t)hi;
    l = (uint32_t)lo;
    return ((uint64_t)h << 32) | (uint64_t)l;
}

/* Boxcar (integrate-and-dump) magnitude at frac = frac(f D/fs) folded, and f/fs. */
static gk_real box_mag(gk_real frac_u, gk_real f_over_fs, uint32_t D)
{
    gk_real den;
    if (D == 1u) return GK_R(1.0);
    den = (gk_real)D * GK_SIN(GK_PI * f_over_fs);
    if (den == GK_R(0.0)) return GK_R(1.0);
    return GK_FABS(GK_SIN(GK_PI * frac_u)) / GK_FABS(den);
}

/* log of the Butterworth magnitude 1/sqrt(1 + w^(2N)), overflow-free. */
static gk_real log_bw(gk_real w, int order)
{
    gk_real n2 = (gk_real)(2 * order);
    if (w <= GK_R(1.0)) return GK_R(-0.5) * GK_LOG1P(GK_POW(w, n2));
    return -(gk_real)order * GK_LOG(w) - GK_R(0.5) * GK_LOG1P(GK_POW(GK_R(1.0) / w, n2));
}

/* log|H| of the designed filter given the folded fraction u = frac(f D/fs) in [0, 0.5] and
 * f/fs. Returns a very negative number on a boxcar null. */
static gk_real log_response(const gk_tfg_demod *d, gk_real frac_u, gk_real f_over_fs)
{
    gk_real b = box_mag(frac_u, f_over_fs, d->cfg.decim);
    gk_real om, w;
    if (!(b > GK_R(0.0))) return -GK_REAL_MAX;
    om = GK_TAN(GK_PI * frac_u);
    w = GK_FABS(om) / d->sec[0].g;
    if (!gk_finite(w)) return -GK_REAL_MAX;
    return GK_LOG(b) + log_bw(w, d->cfg.order);
}

static void reseed(gk_tfg_demod *d)
{
    gk_real a = GK_TWO_PI * turns_signed(d->ph);
    d->c = GK_COS(a);
    d->s = GK_SIN(a);
}

static void design(gk_tfg_demod *d)
{
    const gk_tfg_demod_config *cfg = &d->cfg;
    gk_real fout = cfg->fs_hz / (gk_real)cfg->decim;
    gk_real g = GK_TAN(GK_PI * cfg->cutoff_hz / fout);
    gk_real b = box_mag(cfg->cutoff_hz / fout, cfg->cutoff_hz / cfg->fs_hz, cfg->decim);
    int k, n = cfg->order, ns = 0;
    /* |B(fc)|^2 / (1 + (g/g')^(2N)) = 1/2  =>  g' = g * (2 b^2 - 1)^(-1/(2N)). */
    if (cfg->decim > 1u)
        g = g * GK_POW(GK_R(2.0) * b * b - GK_R(1.0), GK_R(-1.0) / (gk_real)(2 * n));
    for (k = 1; k <= n / 2; k++) {
        gk_real r = GK_SIN((gk_real)(2 * k - 1) * GK_PI / (gk_real)(2 * n)); /* damping */
        gk_tfg_section *s = &d->sec[ns++];
        s->second = 1;
        s->g = g;
        s->k = GK_R(2.0) * r + g;
        s->h = GK_R(1.0) / (GK_R(1.0) + GK_R(2.0) * r * g + g * g);
    }
    if (n % 2) {
        gk_tfg_section *s = &d->sec[ns++];
        s->second = 0;
        s->g = g;
        s->k = GK_R(0.0);
        s->h = g / (GK_R(1.0) + g);
    }
    d->nsec = ns;
}

static void clear_state(gk_tfg_demod *d)
{
    int k;
    d->ph = d->ph0;
    reseed(d);
    d->acc_i = GK_R(0.0);
    d->acc_q = GK_R(0.0);
    d->blk_left = d->cfg.decim;
    d->nco_left = GK_TFG_NCO_RESEED;
    for (k = 0; k < d->nsec; k++) {
        d->sec[k].s1[0] = d->sec[k].s1[1] = GK_R(0.0);
        d->sec[k].s2[0] = d->sec[k].s2[1] = GK_R(0.0);
    }
}

gk_status gk_tfg_demod_config_default(gk_tfg_demod_config *cfg)
{
    if (!cfg) return GK_E_NULL;
    cfg->fs_hz = GK_R(0.0);
    cfg->f0_hz = GK_R(0.0);
    cfg->phase_rad = GK_R(0.0);
    cfg->cutoff_hz = (gk_real)GK_TFG_CUTOFF_DEFAULT_HZ;
    cfg->order = GK_TFG_ORDER_DEFAULT;
    cfg->decim = 1u;
    cfg->scale = GK_R(1.0);
    return GK_OK;
}

gk_status gk_tfg_demod_init(gk_tfg_demod *d, const gk_tfg_demod_config *cfg)
{
    gk_tfg_demod t;
    gk_real fout;
    if (!d || !cfg) return GK_E_NULL;
    if (!gk_finite(cfg->fs_hz) || !gk_finite(cfg->f0_hz) || !gk_finite(cfg->phase_rad) ||
        !gk_finite(cfg->cutoff_hz) || !gk_finite(cfg->scale))
        return GK_E_INVALID;
    if (!(cfg->fs_hz > GK_R(0.0)) || !(cfg->f0_hz > GK_R(0.0)) ||
        !(cfg->f0_hz < GK_R(0.5) * cfg->fs_hz) || !(cfg->cutoff_hz > GK_R(0.0)))
        return GK_E_RANGE;
    if (cfg->order < GK_TFG_ORDER_MIN || cfg->order > GK_TFG_ORDER_MAX) return GK_E_RANGE;
    if (cfg->decim < 1u || cfg->decim > GK_TFG_DECIM_MAX) return GK_E_RANGE;
    if (cfg->scale == GK_R(0.0)) return GK_E_RANGE;
    fout = cfg->fs_hz / (gk_real)cfg->decim;
    if (!(cfg->cutoff_hz < cfg->f0_hz)) return GK_E_CONFIG;

    t.magic = GK_MAGIC_TFG;
    t.cfg = *cfg;
    t.inc = phase_increment(cfg->f0_hz, cfg->fs_hz);
    if (t.inc == 0u) return GK_E_RANGE;
    t.ph0 = phase_offset(cfg->phase_rad);
    t.cr = GK_COS(GK_TWO_PI * turns_signed(t.inc));
    t.sr = GK_SIN(GK_TWO_PI * turns_signed(t.inc));
    t.gain = GK_R(2.0) * cfg->scale / (gk_real)cfg->decim;
    t.nsec = 0;
    design(&t);
    if (!gk_finite(t.sec[0].g) || !(t.sec[0].g > GK_R(0.0)) || !gk_finite(t.gain))
        return GK_E_NUMERIC;

    /* The image band 2 f0 +- cutoff must lie below the output Nyquist frequency, where the
     * designed response never exceeds the analog Butterworth promise. Above it, the image of
     * in-band content would fold back into the passband (it then meets only the boxcar). */
    if (!(GK_R(2.0) * cfg->f0_hz + cfg->cutoff_hz < GK_R(0.5) * fout)) return GK_E_CONFIG;
    clear_state(&t);
    *d = t;
    return GK_OK;
}

static int valid(const gk_tfg_demod *d) { return d->magic == GK_MAGIC_TFG; }

gk_status gk_tfg_demod_reset(gk_tfg_demod *d)
{
    if (!d) return GK_E_NULL;
    if (!valid(d)) return GK_E_NOT_INIT;
    clear_state(d);
    return GK_OK;
}

gk_status gk_tfg_demod_output_rate(const gk_tfg_demod *d, gk_real *fout_hz)
{
    if (!d || !fout_hz) return GK_E_NULL;
    if (!valid(d)) return GK_E_NOT_INIT;
    *fout_hz = d->cfg.fs_hz / (gk_real)d->cfg.decim;
    return GK_OK;
}

gk_status gk_tfg_demod_response(const gk_tfg_demod *d, gk_real f_hz, gk_real *mag)
{
    gk_real u, l;
    if (!d || !mag) return GK_E_NULL;
    if (!valid(d)) return GK_E_NOT_INIT;
    if (!gk_finite(f_hz)) return GK_E_INVALID;
    if (f_hz < GK_R(0.0) || f_hz > GK_R(0.5) * d->cfg.fs_hz) return GK_E_RANGE;
    u = f_hz * (gk_real)d->cfg.decim / d->cfg.fs_hz;
    u -= GK_FLOOR(u);
    if (u > GK_R(0.5)) u = GK_R(1.0) - u;
    l = log_response(d, u, f_hz / d->cfg.fs_hz);
    *mag = (l <= -GK_REAL_MAX) ? GK_R(0.0) : GK_EXP(l);
    return GK_OK;
}

/* Butterworth cascade on one decimated (rate, quad) pair. */
static void lowpass(gk_tfg_demod *d, gk_real ui, gk_real uq, gk_real *yi, gk_real *yq)
{
    int k;
    for (k = 0; k < d->nsec; k++) {
        gk_tfg_section *s = &d->sec[k];
        if (s->second) {
            gk_real hi = (ui - s->k * s->s1[0] - s->s2[0]) * s->h;
            gk_real hq = (uq - s->k * s->s1[1] - s->s2[1]) * s->h;
            gk_real vi = s->g * hi, vq = s->g * hq;
            gk_real bi = vi + s->s1[0], bq = vq + s->s1[1];
            gk_real wi = s->g * bi, wq = s->g * bq;
            s->s1[0] = bi + vi;
            s->s1[1] = bq + vq;
            ui = wi + s->s2[0];
            uq = wq + s->s2[1];
            s->s2[0] = ui + wi;
            s->s2[1] = uq + wq;
        } else {
            gk_real vi = (ui - s->s1[0]) * s->h, vq = (uq - s->s1[1]) * s->h;
            ui = vi + s->s1[0];
            uq = vq + s->s1[1];
            s->s1[0] = ui + vi;
            s->s1[1] = uq + vq;
        }
    }
    *yi = ui;
    *yq = uq;
}

/* Accumulate m samples starting at the current phasor (internal or external reference). */
static void accumulate(gk_tfg_demod *d, const gk_real *x, const gk_real *ri, const gk_real *rq,
                       uint32_t m)
{
    gk_real ai = d->acc_i, aq = d->acc_q, c = d->c, s = d->s;
    const gk_real cr = d->cr, sr = d->sr;
    uint32_t j;
    if (!ri) {
        for (j = 0; j < m; j++) {
            gk_real xv = x[j];
            gk_real cn = c * cr - s * sr;
            ai += xv * c;
            aq += xv * s;
            s = s * cr + c * sr;
            c = cn;
        }
    } else {
        for (j = 0; j < m; j++) {
            gk_real cn = c * cr - s * sr;
            ai += x[j] * ri[j];
            if (rq) aq += x[j] * rq[j];
            s = s * cr + c * sr;
            c = cn;
        }
    }
    d->acc_i = ai;
    d->acc_q = aq;
    d->c = c;
    d->s = s;
}

static int sample_ok(const gk_real *x, const gk_real *ri, const gk_real *rq, uint32_t j)
{
    if (!gk_finite(x[j])) return 0;
    if (ri && !gk_finite(ri[j])) return 0;
    if (rq && !gk_finite(rq[j])) return 0;
    return 1;
}

static gk_status run(gk_tfg_demod *d, const gk_real *x, const gk_real *ri, const gk_real *rq,
                     size_t n, gk_real *rate, gk_real *quad, size_t cap, size_t *n_out,
                     size_t *n_used)
{
    size_t i = 0, nout = 0, want;
    gk_status st = GK_OK;
    const uint32_t D = d->cfg.decim;
    /* outputs this block completes */
    want = (n >= d->blk_left) ? 1u + (n - d->blk_left) / D : 0u;
    if (want > cap) {
        if (n_out) *n_out = 0;
        if (n_used) *n_used = 0;
        return GK_E_BUFFER;
    }
    while (i < n) {
        uint32_t m = d->blk_left < d->nco_left ? d->blk_left : d->nco_left;
        gk_real si = d->acc_i, sq = d->acc_q, sc = d->c, ss = d->s;
        if ((size_t)m > n - i) m = (uint32_t)(n - i);
        accumulate(d, x + i, ri ? ri + i : NULL, rq ? rq + i : NULL, m);
        if (!gk_finite(d->acc_i) || !gk_finite(d->acc_q)) {
            uint32_t j = 0;
            d->acc_i = si;
            d->acc_q = sq;
            d->c = sc;
            d->s = ss;
            while (j < m && sample_ok(x + i, ri ? ri + i : NULL, rq ? rq + i : NULL, j)) j++;
            st = (j < m) ? GK_E_INVALID : GK_E_OVERFLOW;
            if (st == GK_E_OVERFLOW) j = 0;
            m = j; /* consume the good prefix (if any), then stop */
            if (m > 0u) accumulate(d, x + i, ri ? ri + i : NULL, rq ? rq + i : NULL, m);
        }
        i += m;
        d->blk_left -= m;
        d->nco_left -= m;
        d->ph += d->inc * (uint64_t)m;
        if (d->nco_left == 0u) {
            reseed(d);
            d->nco_left = GK_TFG_NCO_RESEED;
        }
        if (d->blk_left == 0u) {
            gk_real yi, yq;
            lowpass(d, d->acc_i * d->gain, d->acc_q * d->gain, &yi, &yq);
            if (ri && !rq) yq = (gk_real)NAN;
            if (rate) rate[nout] = yi;
            if (quad) quad[nout] = yq;
            nout++;
            d->acc_i = GK_R(0.0);
            d->acc_q = GK_R(0.0);
            d->blk_left = D;
        }
        if (st != GK_OK) break;
    }
    if (n_out) *n_out = nout;
    if (n_used) *n_used = i;
    return st;
}

gk_status gk_tfg_demod_process(gk_tfg_demod *d, const gk_real *x, size_t n, gk_real *rate,
                               gk_real *quad, size_t cap, size_t *n_out, size_t *n_used)
{
    if (!d || !n_out || (!x && n > 0u)) return GK_E_NULL;
    if (!valid(d)) return GK_E_NOT_INIT;
    return run(d, x, NULL, NULL, n, rate, quad, cap, n_out, n_used);
}

gk_status gk_tfg_demod_process_ext(gk_tfg_demod *d, const gk_real *x, const gk_real *ri,
                                   const gk_real *rq, size_t n, gk_real *rate, gk_real *quad,
                                   size_t cap, size_t *n_out, size_t *n_used)
{
    if (!d || !n_out || ((!x || !ri) && n > 0u)) return GK_E_NULL;
    if (!valid(d)) return GK_E_NOT_INIT;
    if (n == 0u) {
        *n_out = 0;
        if (n_used) *n_used = 0;
        return GK_OK;
    }
    return run(d, x, ri, rq, n, rate, quad, cap, n_out, n_used);
}

gk_status gk_tfg_demod_sample(gk_tfg_demod *d, gk_real x, gk_real *rate, gk_real *quad,
                              int *ready)
{
    gk_real r = GK_R(0.0), q = GK_R(0.0);
    size_t no = 0;
    gk_status st;
    if (!d || !rate || !quad || !ready) return GK_E_NULL;
    if (!valid(d)) return GK_E_NOT_INIT;
    *ready = 0;
    if (!gk_finite(x)) return GK_E_INVALID;
    st = run(d, &x, NULL, NULL, 1u, &r, &q, 1u, &no, NULL);
    if (st == GK_OK && no == 1u) {
        *rate = r;
        *quad = q;
        *ready = 1;
    }
    return st;
}
