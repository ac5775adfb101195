/*
 * tfg_demod.c - synchronous sense demodulator of a tuning-fork gyroscope.
 *
 * Structure (see include/gyrokit/tfg.h and tools/docs/tfg-demod.md):
 *   exact 64-bit phase accumulator, segment phasors from libm every GK_TFG_NCO_RESEED samples,
 *   Horner mixing sums inside a segment -> mixing by 2cos/2sin -> integrate-and-dump over D samples -> order-N Butterworth at fs/D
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
    gk_real a = GK_TWO_PI * turns_signed(d->ph_seg);
    d->c0 = GK_COS(a);
    d->s0 = GK_SIN(a);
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
    d->nsec2 = ns;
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
    d->ph_seg = d->ph0;
    reseed(d);
    d->tr = GK_R(0.0);
    d->ti = GK_R(0.0);
    d->acc_i = GK_R(0.0);
    d->acc_q = GK_R(0.0);
    d->blk_left = d->cfg.decim;
    d->seg_off = 0u;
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
    uint32_t k;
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
    for (k = 0; k < GK_TFG_NCO_RESEED; k++) {
        gk_real a = GK_TWO_PI * turns_signed(t.inc * (uint64_t)k);
        t.wc[k] = GK_COS(a);
        t.ws[k] = GK_SIN(a);
    }
    t.gain = GK_R(2.0) * cfg->scale / (gk_real)cfg->decim;
    /* NCO segment: a whole number of output blocks when D <= 64, so that segment ends never
     * split a block (one mixing chunk per output) */
    t.seg_len = cfg->decim <= GK_TFG_NCO_RESEED
                    ? cfg->decim * (GK_TFG_NCO_RESEED / cfg->decim)
                    : GK_TFG_NCO_RESEED;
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

/* Butterworth cascade on one decimated (rate, quad) pair: second-order TPT state-variable
 * sections, then the first-order one when the order is odd. */
static void lowpass(gk_tfg_demod *d, gk_real ui, gk_real uq, gk_real *yi, gk_real *yq)
{
    gk_tfg_section *s = d->sec;
    gk_tfg_section *const end2 = d->sec + d->nsec2;
    gk_real u[2];
    int c;
    u[0] = ui;
    u[1] = uq;
    for (; s < end2; s++) {
        const gk_real g = s->g, kk = s->k, h = s->h;
        for (c = 0; c < 2; c++) {
            const gk_real a1 = s->s1[c], a2 = s->s2[c];
            const gk_real hp = (u[c] - kk * a1 - a2) * h;
            const gk_real v = g * hp;
            const gk_real bp = v + a1;
            const gk_real w = g * bp;
            u[c] = w + a2;
            s->s1[c] = bp + v;
            s->s2[c] = u[c] + w;
        }
    }
    if (d->nsec > d->nsec2) {
        const gk_real h = s->h;
        for (c = 0; c < 2; c++) {
            const gk_real a1 = s->s1[c];
            const gk_real v = (u[c] - a1) * h;
            u[c] = v + a1;
            s->s1[c] = u[c] + v;
        }
    }
    *yi = u[0];
    *yq = u[1];
}

/* One Horner step of the mixing sum: T <- T exp(-j w) + x (w = 2 pi f0/fs). */
#define TFG_HORNER_STEP(xv)                                                                        \
    do {                                                                                           \
        const gk_real nr_ = tr * cr + ti * sr + (xv);                                              \
        ti = ti * cr - tr * sr;                                                                    \
        tr = nr_;                                                                                  \
    } while (0)

/* Add the Horner sum (tr, ti) to the accumulators: sum x exp(j theta) = exp(j theta_last) T,
 * exp(j theta_last) = exp(j theta_seg) exp(j w (seg_off - 1)). */
static void flush(gk_tfg_demod *d)
{
    const uint32_t e = d->seg_off - 1u;
    const gk_real c0 = d->c0, s0 = d->s0, we = d->wc[e], wf = d->ws[e];
    const gk_real er = c0 * we - s0 * wf, ei = s0 * we + c0 * wf;
    d->acc_i += er * d->tr - ei * d->ti;
    d->acc_q += er * d->ti + ei * d->tr;
    d->tr = GK_R(0.0);
    d->ti = GK_R(0.0);
}

static int sample_ok(const gk_real *x, const gk_real *ri, const gk_real *rq, uint32_t j)
{
    if (!gk_finite(x[j])) return 0;
    if (ri && !gk_finite(ri[j])) return 0;
    if (rq && !gk_finite(rq[j])) return 0;
    return 1;
}

/* External-reference mixing of m samples straight into the accumulators. */
static void mix_ext(gk_tfg_demod *d, const gk_real *x, const gk_real *ri, const gk_real *rq,
                    uint32_t m)
{
    gk_real ai = d->acc_i, aq = d->acc_q;
    uint32_t j;
    for (j = 0; j < m; j++) ai += x[j] * ri[j];
    if (rq)
        for (j = 0; j < m; j++) aq += x[j] * rq[j];
    d->acc_i = ai;
    d->acc_q = aq;
}

/* Produce one output from the accumulators. */
static void emit(gk_tfg_demod *d, int no_quad, gk_real *rate, gk_real *quad, size_t k)
{
    gk_real yi, yq;
    lowpass(d, d->acc_i * d->gain, d->acc_q * d->gain, &yi, &yq);
    if (no_quad) yq = (gk_real)NAN;
    if (rate) rate[k] = yi;
    if (quad) quad[k] = yq;
    d->acc_i = GK_R(0.0);
    d->acc_q = GK_R(0.0);
}

static gk_status run(gk_tfg_demod *d, const gk_real *x, const gk_real *ri, const gk_real *rq,
                     size_t n, gk_real *rate, gk_real *quad, size_t cap, size_t *n_out,
                     size_t *n_used)
{
    size_t i = 0, nout = 0, want;
    gk_status st = GK_OK;
    const uint32_t D = d->cfg.decim, L = d->seg_len;
    const gk_real cr = d->cr, sr = d->sr;
    /* outputs this block completes */
    want = (n >= d->blk_left) ? 1u + (n - d->blk_left) / D : 0u;
    if (want > cap) {
        if (n_out) *n_out = 0;
        if (n_used) *n_used = 0;
        return GK_E_BUFFER;
    }
    /* the Horner sum is anchored at the last sample it consumed: flush it before mixing
     * externally referenced samples in between */
    if (ri && (d->tr != GK_R(0.0) || d->ti != GK_R(0.0))) flush(d);
    while (i < n) {
        uint32_t m = L - d->seg_off;
        if (d->blk_left < m) m = d->blk_left;
        if ((size_t)m > n - i) m = (uint32_t)(n - i);
        if (!ri) {
            gk_real tr, ti;
            int pass;
            /* second pass only after a non-finite sample: mix the good prefix, then stop */
            for (pass = 0; pass < 2; pass++) {
                const gk_real *xp = x + i;
                const gk_real *const xe = xp + (m & ~3u);
                tr = d->tr;
                ti = d->ti;
                while (xp < xe) {
                    TFG_HORNER_STEP(xp[0]);
                    TFG_HORNER_STEP(xp[1]);
                    TFG_HORNER_STEP(xp[2]);
                    TFG_HORNER_STEP(xp[3]);
                    xp += 4;
                }
                if (m & 2u) {
                    TFG_HORNER_STEP(xp[0]);
                    TFG_HORNER_STEP(xp[1]);
                    xp += 2;
                }
                if (m & 1u) TFG_HORNER_STEP(xp[0]);
                /* (a - a) + (b - b) is 0 for finite a, b and NaN otherwise (never overflows) */
                if ((tr - tr) + (ti - ti) == GK_R(0.0)) break;
                if (pass == 1) {
                    /* the finite prefix itself overflows: consume nothing */
                    st = GK_E_OVERFLOW;
                    m = 0u;
                    tr = d->tr;
                    ti = d->ti;
                    break;
                }
                {
                    uint32_t j = 0;
                    while (j < m && gk_finite(x[i + j])) j++;
                    st = (j < m) ? GK_E_INVALID : GK_E_OVERFLOW;
                    m = (st == GK_E_OVERFLOW) ? 0u : j;
                }
            }
            d->tr = tr;
            d->ti = ti;
        } else {
            const gk_real si = d->acc_i, sq = d->acc_q;
            mix_ext(d, x + i, ri + i, rq ? rq + i : NULL, m);
            if (!gk_finite(d->acc_i) || !gk_finite(d->acc_q)) {
                uint32_t j = 0;
                d->acc_i = si;
                d->acc_q = sq;
                while (j < m && sample_ok(x + i, ri + i, rq ? rq + i : NULL, j)) j++;
                st = (j < m) ? GK_E_INVALID : GK_E_OVERFLOW;
                m = (st == GK_E_OVERFLOW) ? 0u : j;
                if (m > 0u) mix_ext(d, x + i, ri + i, rq ? rq + i : NULL, m);
                if (!gk_finite(d->acc_i) || !gk_finite(d->acc_q)) {
                    d->acc_i = si; /* the finite prefix itself overflows: consume nothing */
                    d->acc_q = sq;
                    st = GK_E_OVERFLOW;
                    m = 0u;
                }
            }
        }
        i += m;
        d->blk_left -= m;
        d->seg_off += m;
        if (m > 0u && (d->blk_left == 0u || d->seg_off == L)) {
            if (!ri) {
                /* sum x exp(j theta) = exp(j theta_last) T (see flush) */
                const uint32_t e = d->seg_off - 1u;
                const gk_real c0 = d->c0, s0 = d->s0, we = d->wc[e], wf = d->ws[e];
                const gk_real er = c0 * we - s0 * wf, ei = s0 * we + c0 * wf;
                const gk_real tr = d->tr, ti = d->ti;
                d->acc_i += er * tr - ei * ti;
                d->acc_q += er * ti + ei * tr;
                d->tr = GK_R(0.0);
                d->ti = GK_R(0.0);
            }
            if (d->seg_off == L) {
                d->ph_seg += d->inc * (uint64_t)L;
                d->seg_off = 0u;
                reseed(d);
            }
            if (d->blk_left == 0u) {
                if (!(GK_FABS(d->acc_i * d->gain) <= GK_REAL_MAX / GK_R(1048576.0) &&
                      GK_FABS(d->acc_q * d->gain) <= GK_REAL_MAX / GK_R(1048576.0))) {
                    /* the filter input would overflow (saturated input or huge scale): drop
                     * this block's sum, keep the filter state, report GK_E_OVERFLOW */
                    d->acc_i = GK_R(0.0);
                    d->acc_q = GK_R(0.0);
                    d->blk_left = D;
                    st = GK_E_OVERFLOW;
                    break;
                }
                emit(d, ri && !rq, rate, quad, nout);
                nout++;
                d->blk_left = D;
            }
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
