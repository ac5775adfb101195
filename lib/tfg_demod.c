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
    gk_real b = box_mag(frac_u, f_over_fs, d->decim);
    gk_real om, w;
    if (!(b > GK_R(0.0))) return -GK_REAL_MAX;
    om = GK_TAN(GK_PI * frac_u);
    w = GK_FABS(om) / d->g;
    if (!gk_finite(w)) return -GK_REAL_MAX;
    return GK_LOG(b) + log_bw(w, (int)d->order);
}

/* cos/sin of the phase of in-segment offset e, from the exact accumulator (libm). */
static void phasor_at(const gk_tfg_demod *d, uint32_t e, gk_real *c, gk_real *s)
{
    gk_real a = GK_TWO_PI * turns_signed(d->ph_seg + d->inc * (uint64_t)e);
    *c = GK_COS(a);
    *s = GK_SIN(a);
}

/* In-segment offset of the next flush point: the next block end or the segment end. */
static uint32_t next_flush(const gk_tfg_demod *d)
{
    uint32_t e = d->seg_off + d->blk_left;
    return (e < d->seg_len ? e : d->seg_len) - 1u;
}

/* Pre-warped integrator gain of the droop-compensated Butterworth (all sections share it):
 * |B(fc)|^2 / (1 + (g/g')^(2N)) = 1/2  =>  g' = g * (2 b^2 - 1)^(-1/(2N)). */
static gk_real corner_gain(gk_real fs, gk_real fc, uint32_t D, int n)
{
    gk_real fout = fs / (gk_real)D;
    gk_real g = GK_TAN(GK_PI * fc / fout);
    if (D > 1u) {
        gk_real b = box_mag(fc / fout, fc / fs, D);
        g = g * GK_POW(GK_R(2.0) * b * b - GK_R(1.0), GK_R(-1.0) / (gk_real)(2 * n));
    }
    return g;
}

/* Section coefficients for order n and gain g (validated by the caller). */
static void design(gk_tfg_demod *d, int n, gk_real g)
{
    int k, ns = 0;
    for (k = 1; k <= n / 2; k++) {
        gk_real r = GK_SIN((gk_real)(2 * k - 1) * GK_PI / (gk_real)(2 * n)); /* damping */
        gk_tfg_section *s = &d->sec[ns++];
        s->k = GK_R(2.0) * r + g;
        s->h = GK_R(1.0) / (GK_R(1.0) + GK_R(2.0) * r * g + g * g);
    }
    d->nsec2 = (uint8_t)ns;
    if (n % 2) {
        gk_tfg_section *s = &d->sec[ns++];
        s->k = GK_R(0.0);
        s->h = g / (GK_R(1.0) + g);
    }
    d->nsec = (uint8_t)ns;
}

static void clear_state(gk_tfg_demod *d)
{
    int k;
    d->ph_seg = d->ph0;
    d->tr = GK_R(0.0);
    d->ti = GK_R(0.0);
    d->acc_i = GK_R(0.0);
    d->acc_q = GK_R(0.0);
    d->blk_left = d->decim;
    d->seg_off = 0u;
    phasor_at(d, next_flush(d), &d->pr, &d->pi);
    for (k = 0; k < (int)d->nsec; k++) {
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
    gk_real fout, g, gain;
    uint64_t inc;
    uint32_t D;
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
    if (cfg->order > GK_TFG_MAX_ORDER) return GK_E_CONFIG; /* not compiled in */
    D = cfg->decim;
    fout = cfg->fs_hz / (gk_real)D;
    if (!(cfg->cutoff_hz < cfg->f0_hz)) return GK_E_CONFIG;
    inc = phase_increment(cfg->f0_hz, cfg->fs_hz);
    if (inc == 0u) return GK_E_RANGE;
    /* The image band 2 f0 +- cutoff must lie below the output Nyquist frequency, where the
     * designed response never exceeds the analog Butterworth promise. Above it, the image of
     * in-band content would fold back into the passband (it then meets only the boxcar). */
    if (!(GK_R(2.0) * cfg->f0_hz + cfg->cutoff_hz < GK_R(0.5) * fout)) return GK_E_CONFIG;
    g = corner_gain(cfg->fs_hz, cfg->cutoff_hz, D, cfg->order);
    gain = GK_R(2.0) * cfg->scale / (gk_real)D;
    if (!gk_finite(g) || !(g > GK_R(0.0)) || !gk_finite(gain)) return GK_E_NUMERIC;

    /* everything validated: build the instance in place */
    d->magic = GK_MAGIC_TFG;
    d->fs_hz = cfg->fs_hz;
    d->decim = D;
    d->order = (uint8_t)cfg->order;
    d->pad_ = 0u;
    d->inc = inc;
    d->ph0 = phase_offset(cfg->phase_rad);
    d->cr = GK_COS(GK_TWO_PI * turns_signed(inc));
    d->sr = GK_SIN(GK_TWO_PI * turns_signed(inc));
    d->g = g;
    d->gain = gain;
    /* NCO segment: a whole number of output blocks when D <= 64, so that segment ends never
     * split a block (one mixing chunk per output); flush points are then the block ends and
     * the phasor advances by e^{j w D} from one to the next (at most 63 times per segment) */
    if (D <= GK_TFG_NCO_RESEED) {
        gk_real a = GK_TWO_PI * turns_signed(inc * (uint64_t)D);
        d->seg_len = D * (GK_TFG_NCO_RESEED / D);
        d->er = GK_COS(a);
        d->ei = GK_SIN(a);
    } else {
        d->seg_len = GK_TFG_NCO_RESEED;
        d->er = GK_R(1.0);
        d->ei = GK_R(0.0);
    }
    design(d, cfg->order, g);
    clear_state(d);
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
    *fout_hz = d->fs_hz / (gk_real)d->decim;
    return GK_OK;
}

gk_status gk_tfg_demod_response(const gk_tfg_demod *d, gk_real f_hz, gk_real *mag)
{
    gk_real u, l;
    if (!d || !mag) return GK_E_NULL;
    if (!valid(d)) return GK_E_NOT_INIT;
    if (!gk_finite(f_hz)) return GK_E_INVALID;
    if (f_hz < GK_R(0.0) || f_hz > GK_R(0.5) * d->fs_hz) return GK_E_RANGE;
    u = f_hz * (gk_real)d->decim / d->fs_hz;
    u -= GK_FLOOR(u);
    if (u > GK_R(0.5)) u = GK_R(1.0) - u;
    l = log_response(d, u, f_hz / d->fs_hz);
    *mag = (l <= -GK_REAL_MAX) ? GK_R(0.0) : GK_EXP(l);
    return GK_OK;
}

/* Butterworth cascade on one decimated (rate, quad) pair, both channels per section in
 * registers: second-order TPT state-variable sections, then the first-order one when the
 * order is odd. */
static inline void lowpass(gk_tfg_demod *d, gk_real ui, gk_real uq, gk_real *yi, gk_real *yq)
{
    gk_tfg_section *s = d->sec;
    gk_tfg_section *const end2 = d->sec + d->nsec2;
    const gk_real g = d->g;
    for (; s < end2; s++) {
        const gk_real kk = s->k, h = s->h;
        const gk_real a1 = s->s1[0], a2 = s->s2[0], b1 = s->s1[1], b2 = s->s2[1];
        const gk_real hp = (ui - kk * a1 - a2) * h, hq = (uq - kk * b1 - b2) * h;
        const gk_real vp = g * hp, vq = g * hq;
        const gk_real bp = vp + a1, bq = vq + b1;
        const gk_real wp = g * bp, wq = g * bq;
        ui = wp + a2;
        uq = wq + b2;
        s->s1[0] = bp + vp;
        s->s1[1] = bq + vq;
        s->s2[0] = ui + wp;
        s->s2[1] = uq + wq;
    }
    if (d->nsec > d->nsec2) {
        const gk_real h = s->h, a1 = s->s1[0], b1 = s->s1[1];
        const gk_real vp = (ui - a1) * h, vq = (uq - b1) * h;
        ui = vp + a1;
        uq = vq + b1;
        s->s1[0] = ui + vp;
        s->s1[1] = uq + vq;
    }
    *yi = ui;
    *yq = uq;
}

/* One Horner step of the mixing sum: T <- T exp(-j w) + x (w = 2 pi f0/fs). */
#define TFG_HORNER_STEP(xv)                                                                        \
    do {                                                                                           \
        const gk_real nr_ = tr * cr + ti * sr + (xv);                                              \
        ti = ti * cr - tr * sr;                                                                    \
        tr = nr_;                                                                                  \
    } while (0)

/* Horner mixing of m samples into (*ptr, *pti). */
static inline void horner(const gk_real *xp, uint32_t m, gk_real cr, gk_real sr, gk_real *ptr,
                   gk_real *pti)
{
    gk_real tr = *ptr, ti = *pti;
    const gk_real *const xe = xp + (m & ~3u);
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
    *ptr = tr;
    *pti = ti;
}

/* Add a pending Horner sum anchored at in-segment offset seg_off - 1 to the accumulators
 * (before externally referenced samples are mixed; phasor from libm). */
static void flush_partial(gk_tfg_demod *d)
{
    gk_real c, s;
    phasor_at(d, d->seg_off - 1u, &c, &s);
    d->acc_i += c * d->tr - s * d->ti;
    d->acc_q += c * d->ti + s * d->tr;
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

/* Start of the next NCO segment (D <= 64: at a block boundary). */
static void next_segment(gk_tfg_demod *d)
{
    d->ph_seg += d->inc * (uint64_t)d->seg_len;
    d->seg_off = 0u;
    phasor_at(d, next_flush(d), &d->pr, &d->pi);
}

/* Move the flush phasor to the next flush point after one was reached (seg_off/blk_left
 * already advanced, blk_left reloaded when an output was due). Depends only on positions. */
static void advance_anchor(gk_tfg_demod *d)
{
    if (d->seg_off == d->seg_len) {
        next_segment(d);
    } else if (d->decim <= GK_TFG_NCO_RESEED) {
        /* next block end, D samples on: rotate by e^{j w D} */
        const gk_real c = d->pr, s = d->pi;
        d->pr = c * d->er - s * d->ei;
        d->pi = s * d->er + c * d->ei;
    } else {
        phasor_at(d, next_flush(d), &d->pr, &d->pi);
    }
}

/* Filter-input limit: keeps the Butterworth states far from overflow. */
#define TFG_U_MAX (GK_REAL_MAX / GK_R(1048576.0))

/* Hot path, internal NCO, D <= 64, called at a block start (blk_left = D, so the Horner sum
 * and the accumulators are 0): up to nblk complete blocks, one mixing run per block straight
 * to the flush point, no per-sample branch. One test on the filter input catches a non-finite
 * sample (NaN/Inf propagate through the sums), a Horner overflow and a filter-input overflow
 * at once; at the first block that fails it, it stops before consuming that block (the caller
 * redoes it the careful way). Returns the number of blocks done. Same operations, in the same
 * order, as the general path of run(), so results do not depend on which path ran. */
static size_t run_blocks(gk_tfg_demod *d, const gk_real *x, size_t nblk, gk_real *rate,
                         gk_real *quad)
{
    const uint32_t D = d->decim, L = d->seg_len;
    const gk_real cr = d->cr, sr = d->sr, gain = d->gain;
    size_t k;
    for (k = 0; k < nblk; k++) {
        gk_real tr = GK_R(0.0), ti = GK_R(0.0), yi, yq;
        const gk_real c = d->pr, s = d->pi;
        gk_real ui, uq;
        horner(x, D, cr, sr, &tr, &ti);
        /* acc (= 0) + exp(j theta_last) T, times 2 scale/D */
        ui = (GK_R(0.0) + (c * tr - s * ti)) * gain;
        uq = (GK_R(0.0) + (c * ti + s * tr)) * gain;
        if (!(GK_FABS(ui) <= TFG_U_MAX && GK_FABS(uq) <= TFG_U_MAX)) break;
        x += D;
        d->seg_off += D;
        if (d->seg_off == L) {
            next_segment(d);
        } else {
            /* next block end, D samples on: rotate by e^{j w D} */
            d->pr = c * d->er - s * d->ei;
            d->pi = s * d->er + c * d->ei;
        }
        lowpass(d, ui, uq, &yi, &yq);
        if (rate) rate[k] = yi;
        if (quad) quad[k] = yq;
    }
    return k;
}

static gk_status run(gk_tfg_demod *d, const gk_real *x, const gk_real *ri, const gk_real *rq,
                     size_t n, gk_real *rate, gk_real *quad, size_t cap, size_t *n_out,
                     size_t *n_used)
{
    size_t i = 0, nout = 0, want;
    gk_status st = GK_OK;
    const uint32_t D = d->decim, L = d->seg_len;
    const gk_real cr = d->cr, sr = d->sr, gain = d->gain;
    const int no_quad = ri && !rq;
    int fast = D <= GK_TFG_NCO_RESEED;
    /* outputs this block completes */
    want = (n >= d->blk_left) ? 1u + (n - d->blk_left) / D : 0u;
    if (want > cap) {
        if (n_out) *n_out = 0;
        if (n_used) *n_used = 0;
        return GK_E_BUFFER;
    }
    /* the Horner sum is anchored at the last sample it consumed: flush it before mixing
     * externally referenced samples in between */
    if (ri && (d->tr != GK_R(0.0) || d->ti != GK_R(0.0))) flush_partial(d);
    while (i < n) {
        if (!ri && fast && d->blk_left == D && n - i >= D) {
            const size_t nb = (n - i) / D;
            const size_t k = run_blocks(d, x + i, nb, rate ? rate + nout : NULL,
                                        quad ? quad + nout : NULL);
            i += k * D;
            nout += k;
            if (k < nb) fast = 0; /* that block goes through the checks below */
            if (i == n) break;
        }
        /* run up to the next flush point (block end or segment end), or the end of the data */
        uint32_t m = L - d->seg_off;
        int full;
        if (d->blk_left < m) m = d->blk_left;
        full = (size_t)m <= n - i;
        if (!full) m = (uint32_t)(n - i);
        if (!ri) {
            gk_real tr = d->tr, ti = d->ti;
            horner(x + i, m, cr, sr, &tr, &ti);
            /* (a - a) + (b - b) is 0 for finite a, b and NaN otherwise (never overflows) */
            if (!((tr - tr) + (ti - ti) == GK_R(0.0))) {
                uint32_t j = 0;
                while (j < m && gk_finite(x[i + j])) j++;
                st = (j < m) ? GK_E_INVALID : GK_E_OVERFLOW;
                m = (st == GK_E_OVERFLOW) ? 0u : j;
                tr = d->tr;
                ti = d->ti;
                horner(x + i, m, cr, sr, &tr, &ti);
                if (!((tr - tr) + (ti - ti) == GK_R(0.0))) {
                    /* the finite prefix itself overflows: consume nothing */
                    st = GK_E_OVERFLOW;
                    m = 0u;
                    tr = d->tr;
                    ti = d->ti;
                }
                full = 0; /* m < distance to the flush point */
            }
            if (full) {
                /* sum x exp(j theta) = exp(j theta_last) T */
                const gk_real c = d->pr, s = d->pi;
                d->acc_i += c * tr - s * ti;
                d->acc_q += c * ti + s * tr;
                d->tr = GK_R(0.0);
                d->ti = GK_R(0.0);
            } else {
                d->tr = tr;
                d->ti = ti;
            }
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
                full = 0;
            }
        }
        i += m;
        d->blk_left -= m;
        d->seg_off += m;
        if (!full) break; /* end of the data, or an error stopped it */
        if (d->blk_left == 0u) {
            const gk_real ui = d->acc_i * gain, uq = d->acc_q * gain;
            d->acc_i = GK_R(0.0);
            d->acc_q = GK_R(0.0);
            d->blk_left = D;
            advance_anchor(d);
            if (!(GK_FABS(ui) <= TFG_U_MAX && GK_FABS(uq) <= TFG_U_MAX)) {
                /* the filter input would overflow (saturated input or huge scale): drop
                 * this block's sum, keep the filter state, report GK_E_OVERFLOW */
                st = GK_E_OVERFLOW;
                break;
            }
            {
                gk_real yi, yq;
                lowpass(d, ui, uq, &yi, &yq);
                if (no_quad) yq = (gk_real)NAN;
                if (rate) rate[nout] = yi;
                if (quad) quad[nout] = yq;
                nout++;
            }
        } else {
            advance_anchor(d); /* segment end inside a block (D > 64) */
        }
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
    if (d->blk_left > 1u && d->seg_off + 1u < d->seg_len) {
        /* not a flush point: one Horner step (the same operation run() does), no output */
        const gk_real cr = d->cr, sr = d->sr;
        gk_real tr = d->tr, ti = d->ti;
        TFG_HORNER_STEP(x);
        if ((tr - tr) + (ti - ti) == GK_R(0.0)) {
            d->tr = tr;
            d->ti = ti;
            d->blk_left--;
            d->seg_off++;
            return GK_OK;
        }
        /* the sum overflows: run() reports it with the state kept */
    }
    st = run(d, &x, NULL, NULL, 1u, &r, &q, 1u, &no, NULL);
    if (st == GK_OK && no == 1u) {
        *rate = r;
        *quad = q;
        *ready = 1;
    }
    return st;
}
