/*
 * fm_track.c - mode-frequency tracker: one type-2 phase-locked loop per mode.
 *
 * Per sample and mode: one Goertzel step at the fixed guess frequency (s = x + 2cos(w) s1 - s2).
 * Per block of D samples and mode: the block's mixing sum from the two Goertzel states, one
 * complex product with the nearest 1/32 turn of the reference phase (upper 32 bits of the
 * exact 64-bit phase accumulator, by table), a short atan form as phase detector with the rest
 * of the reference phase subtracted, the loop update, the lock indicator. No libm call on the
 * sample or block path. See include/gyrokit/fm_track.h
 * and tools/docs/fm-track-design.md.
 */
#include "gyrokit/fm_track.h"

#include "gk_internal.h"

/* Loop quantities are held in phase units: the detector output e and the lock indicator in
 * turns * 2^37 ("u37", the fine reference angle (int32_t)(ph << 5) needs no scaling), the loop
 * frequency nu and the phase steps in turns * 2^32 per output interval ("u32"). */
#define FT_TWO32 GK_R(4294967296.0)
#define FT_K32 GK_R(683565275.57643158978229477)      /* u32 per rad, 2^32/(2 pi) */
#define FT_K37 GK_R(21874088818.445810873033433)      /* u37 per rad, 2^37/(2 pi) */
#define FT_U37_PI2 GK_R(34359738368.0)                /* pi/2 in u37 (2^35) */
#define FT_U37_PI GK_R(68719476736.0)                 /* pi in u37 (2^36) */
#define FT_U37_2PI GK_R(137438953472.0)               /* 2 pi in u37 (2^37) */
#define FT_LOCK_U (GK_FM_TRACK_LOCK_RAD * FT_K37)     /* lock threshold in u37 */
#define FT_UNLOCK_U (GK_FM_TRACK_UNLOCK_RAD * FT_K37) /* unlock threshold in u37 */
/* tracking range: |nu| <= pi/2 rad per output interval = fout/4 */
#define FT_NU_MAX GK_R(1.5707963267948966192)
/* Limit of |p| + |q| summed over the modes: beyond it GK_E_OVERFLOW (keeps every later
 * product finite) */
#define FT_S_MAX (GK_REAL_MAX / GK_R(1048576.0))
/* The whole-block path's stricter test: p0^2 + q0^2 + p1^2 + q1^2 <= 2^100 implies
 * |p0| + |q0| + |p1| + |q1| <= 2 * 2^50 <= FT_S_MAX (Cauchy-Schwarz) and fails for non-finite
 * states; a block that fails it is redone by the general path, which applies FT_S_MAX. */
#define FT_S2_HOT GK_R(1.2676506002282294014967e30)

/* cos(2 pi (k - 8)/32), k = 0..40: sin(2 pi k/32) is entry k, cos(2 pi k/32) entry k + 8 */
static const gk_real ft_cos41[41] = {GK_R(0.0),
                                     GK_R(0.195090322016128267848),
                                     GK_R(0.382683432365089771728),
                                     GK_R(0.555570233019602224743),
                                     GK_R(0.707106781186547524401),
                                     GK_R(0.831469612302545237079),
                                     GK_R(0.923879532511286756128),
                                     GK_R(0.980785280403230449126),
                                     GK_R(1.0),
                                     GK_R(0.980785280403230449126),
                                     GK_R(0.923879532511286756128),
                                     GK_R(0.831469612302545237079),
                                     GK_R(0.707106781186547524401),
                                     GK_R(0.555570233019602224743),
                                     GK_R(0.382683432365089771728),
                                     GK_R(0.195090322016128267848),
                                     GK_R(0.0),
                                     GK_R(-0.195090322016128267848),
                                     GK_R(-0.382683432365089771728),
                                     GK_R(-0.555570233019602224743),
                                     GK_R(-0.707106781186547524401),
                                     GK_R(-0.831469612302545237079),
                                     GK_R(-0.923879532511286756128),
                                     GK_R(-0.980785280403230449126),
                                     GK_R(-1.0),
                                     GK_R(-0.980785280403230449126),
                                     GK_R(-0.923879532511286756128),
                                     GK_R(-0.831469612302545237079),
                                     GK_R(-0.707106781186547524401),
                                     GK_R(-0.555570233019602224743),
                                     GK_R(-0.382683432365089771728),
                                     GK_R(-0.195090322016128267848),
                                     GK_R(0.0),
                                     GK_R(0.195090322016128267848),
                                     GK_R(0.382683432365089771728),
                                     GK_R(0.555570233019602224743),
                                     GK_R(0.707106781186547524401),
                                     GK_R(0.831469612302545237079),
                                     GK_R(0.923879532511286756128),
                                     GK_R(0.980785280403230449126),
                                     GK_R(1.0)};

/* Boxcar gain at the mixing image 2 f of a guess with phase increment inc (turns * 2^64):
 * C = (1/D) sum_{m<D} exp(j 2 w m) = exp(j w (D-1)) sin(D w)/(D sin w), w = 2 pi inc/2^64.
 * Every trigonometric argument is reduced to [-pi, pi) through the exact integer phase. */
static void image_coef(uint64_t inc, uint32_t D, gk_real *cr, gk_real *ci)
{
    const gk_real w = GK_TWO_PI * gki_turns_signed(inc);
    const gk_real den = (gk_real)D * GK_SIN(w);
    const gk_real g = (den != GK_R(0.0))
                          ? GK_SIN(GK_TWO_PI * gki_turns_signed(inc * (uint64_t)D)) / den
                          : GK_R(0.0);
    const gk_real ang = GK_TWO_PI * gki_turns_signed(inc * (uint64_t)(D - 1u));
    *cr = g * GK_COS(ang);
    *ci = g * GK_SIN(ang);
}

/* -3 dB corner x = w/wn of a second-order transfer with x^2 = b + sqrt(b^2 + 1) (the frequency
 * response: b = 1 - 2 zeta^2; the phase transfer: b = 1 + 2 zeta^2). */
static GK_NOINLINE gk_real corner_x(gk_real b) { return GK_SQRT(b + GK_SQRT(b * b + GK_R(1.0))); }

/* wn / (2 pi bw): the analog frequency response wn^2/(s^2 + 2 zeta wn s + wn^2) is -3.01 dB at
 * x = w/wn with x^2 = 1 - 2 zeta^2 + sqrt((1 - 2 zeta^2)^2 + 1). */
static gk_real corner_ratio(gk_real zeta) { return corner_x(GK_R(1.0) - GK_R(2.0) * zeta * zeta); }

/* Tracking range about a guess f (Hz): fout/4, or less so that f +- range stays inside
 * [f/2, (f + fs/2)/2] (half-way to either band edge). */
static GK_NOINLINE gk_real hold_range(gk_real fs, uint32_t D, gk_real f)
{
    gk_real h = GK_R(0.25) * fs / (gk_real)D;
    if (GK_R(0.5) * f < h) h = GK_R(0.5) * f;
    if (GK_R(0.5) * (GK_R(0.5) * fs - f) < h) h = GK_R(0.5) * (GK_R(0.5) * fs - f);
    return h;
}

typedef struct ft_design {
    gk_real wn, kp, ki, alpha;
} ft_design;

static void loop_design(gk_real fs, uint32_t D, gk_real bw, gk_real zeta, ft_design *d)
{
    const gk_real T = (gk_real)D / fs;
    const gk_real wn = GK_TWO_PI * bw / corner_ratio(zeta);
    const gk_real oma = -GK_EXPM1(-zeta * wn * T); /* 1 - a, a = exp(-zeta wn T) */
    const gk_real a = GK_R(1.0) - oma;
    const gk_real sh = GK_SIN(GK_R(0.5) * wn * GK_SQRT(GK_R(1.0) - zeta * zeta) * T);
    d->wn = wn;
    d->kp = oma * (GK_R(1.0) + a); /* 1 - a^2 */
    /* Ki = 1 + a^2 - 2 a cos(wd T), written without cancellation */
    d->ki = oma * oma + GK_R(4.0) * a * sh * sh;
    d->alpha = oma;
}

static void clear_mode(gk_fm_track_mode *m, uint32_t D)
{
    m->acc = m->inc * (uint64_t)(D - 1u);
    m->p = GK_R(0.0);
    m->q = GK_R(0.0);
    m->nu = GK_R(0.0);
    m->res = GK_R(0.0);
    m->lm = FT_U37_PI2;
    m->amp = GK_R(0.0);
    m->lock = (uint8_t)GK_FM_TRACK_ACQUIRING;
}

static void clear_state(gk_fm_track *t)
{
    uint32_t i;
    t->blk_left = t->decim;
    t->settled = 0u;
    for (i = 0; i < (uint32_t)t->modes; i++) clear_mode(&t->m[i], t->decim);
}

gk_status gk_fm_track_config_default(gk_fm_track_config *cfg)
{
    if (!cfg) return GK_E_NULL;
    cfg->fs_hz = GK_R(0.0);
    cfg->f_hz[0] = GK_R(0.0);
    cfg->f_hz[1] = GK_R(0.0);
    cfg->bw_hz = GK_R(10.0);
    cfg->damping = GK_FM_TRACK_DAMPING_DEFAULT;
    cfg->amp_min = GK_R(0.0);
    cfg->decim = 10u;
    cfg->modes = 2u;
    return GK_OK;
}

static int overlaps(const void *a, size_t na, const void *b, size_t nb)
{
    const uintptr_t pa = (uintptr_t)a, pb = (uintptr_t)b;
    return (pa < pb + nb) & (pb < pa + na);
}

/* Mixing-sum map and Goertzel coefficient of a guess with phase increment inc into m; returns
 * the image gain |C|. The block sum T = p - exp(-j w) q (Goertzel) and, with the image removed,
 * (T - C conj(T)) (2/D)/(1 - |C|^2) are linear in (p, q): m holds that map. */
typedef struct ft_mc {
    uint64_t inc;
    gk_real f0, numax, kc, ka, kb, kg, kd;
} ft_mc; /* a mode's set-up, built by init before anything is written */

static gk_real mode_coef(ft_mc *m, uint64_t inc, uint32_t D)
{
    const gk_real w = GK_TWO_PI * gki_turns_signed(inc);
    const gk_real cw = GK_COS(w), sw = GK_SIN(w);
    gk_real cr, ci, G, c2;
    image_coef(inc, D, &cr, &ci);
    c2 = cr * cr + ci * ci;
    G = GK_R(2.0) / ((gk_real)D * (GK_R(1.0) - c2));
    m->kc = GK_R(2.0) * cw;
    m->ka = (GK_R(1.0) - cr) * G;
    m->kb = -((GK_R(1.0) - cr) * cw + ci * sw) * G;
    m->kg = -ci * G;
    m->kd = ((GK_R(1.0) + cr) * sw + ci * cw) * G;
    return GK_SQRT(c2);
}

gk_status gk_fm_track_init(gk_fm_track *t, const gk_fm_track_config *cfg)
{
    ft_mc mc[GK_FM_TRACK_MODES_MAX];
    gk_real fs, fout, img = GK_R(0.0);
    ft_design d;
    uint32_t i, D, M;
    if (!t || !cfg) return GK_E_NULL;
    if (overlaps(t, sizeof *t, cfg, sizeof *cfg)) return GK_E_ALIAS;
    M = cfg->modes;
    D = cfg->decim;
    fs = cfg->fs_hz;
    if (M < 1u || M > GK_FM_TRACK_MODES_MAX || D < 1u || D > GK_FM_TRACK_DECIM_MAX)
        return GK_E_CONFIG;
    if (!gk_finite(fs) || !gk_finite(cfg->bw_hz) || !gk_finite(cfg->damping) ||
        !gk_finite(cfg->amp_min) || !(fs > GK_R(0.0)) || !(cfg->bw_hz > GK_R(0.0)) ||
        !(cfg->amp_min >= GK_R(0.0)) || !(cfg->damping >= GK_FM_TRACK_DAMPING_MIN) ||
        !(cfg->damping <= GK_FM_TRACK_DAMPING_MAX))
        return GK_E_CONFIG;
    fout = fs / (gk_real)D;
    if (!(cfg->bw_hz * (gk_real)GK_FM_TRACK_BW_RATIO_MIN <= fout)) return GK_E_CONFIG;
    for (i = 0; i < GK_FM_TRACK_MODES_MAX; i++) {
        /* an unused mode: guess 0, increment 0, range 0 */
        ft_mc *const m = &mc[i];
        const gk_real f = (i < M) ? cfg->f_hz[i] : GK_R(0.0);
        gk_real g;
        m->inc = 0u;
        m->f0 = f;
        m->numax = GK_R(0.0);
        if (i < M) {
            if (!gk_finite(f) || !(f > GK_R(0.0)) || !(f < GK_R(0.5) * fs)) return GK_E_CONFIG;
            m->inc = gki_phase_increment(f, fs);
            if (m->inc == 0u) return GK_E_CONFIG;
            m->numax = hold_range(fs, D, f) / (fout / FT_TWO32);
        }
        g = mode_coef(m, m->inc, D);
        if (!(g <= GK_FM_TRACK_IMAGE_MAX)) return GK_E_CONFIG;
        if (g > img) img = g;
    }
    loop_design(fs, D, cfg->bw_hz, cfg->damping, &d);
    /* |nu + Kp e| < pi keeps the per-block phase step inside an int32 of turns*2^32 */
    if (!gk_finite(d.kp) || !gk_finite(d.ki) || !(d.kp > GK_R(0.0)) || !(d.ki > GK_R(0.0)) ||
        !(FT_NU_MAX + d.kp * GK_PI < GK_R(0.99) * GK_PI) || !(d.alpha > GK_R(0.0)))
        return GK_E_CONFIG;

    /* everything validated: build the instance */
    t->magic = GK_MAGIC_FM_TRACK;
    t->decim = D;
    t->modes = (uint8_t)M;
    t->pad_[0] = t->pad_[1] = 0u;
    t->fs_hz = fs;
    t->bw_hz = cfg->bw_hz;
    t->zeta = cfg->damping;
    t->kp = d.kp * GK_R(0.03125); /* u32 step per u37 error */
    t->ki = d.ki * GK_R(0.03125);
    t->alpha = d.alpha;
    t->hzpr = fout / FT_TWO32; /* Hz per u32 per output interval */
    t->droop = (GK_R(1.0) - GK_R(1.0) / ((gk_real)D * (gk_real)D)) / (GK_R(24.0) * FT_K32 * FT_K32);
    t->amp_min = cfg->amp_min;
    t->wn = d.wn;
    t->img = img;
    for (i = 0; i < GK_FM_TRACK_MODES_MAX; i++) {
        gk_fm_track_mode *const m = &t->m[i];
        const ft_mc *const c = &mc[i];
        m->inc = c->inc;
        m->dinc = c->inc * (uint64_t)D;
        m->f0 = c->f0;
        m->numax = c->numax;
        m->kc = c->kc;
        m->ka = c->ka;
        m->kb = c->kb;
        m->kg = c->kg;
        m->kd = c->kd;
        m->pad_[0] = m->pad_[1] = m->pad_[2] = 0u;
        clear_mode(m, D);
    }
    clear_state(t);
    return GK_OK;
}

/* Cheap re-check of what processing relies on. */
static int valid(const gk_fm_track *t)
{
    return t->magic == GK_MAGIC_FM_TRACK && (t->modes == 1u || t->modes == 2u) && t->decim >= 1u &&
           t->decim <= GK_FM_TRACK_DECIM_MAX && t->blk_left >= 1u && t->blk_left <= t->decim;
}

gk_status gk_fm_track_reset(gk_fm_track *t)
{
    if (!t) return GK_E_NULL;
    if (!valid(t)) return GK_E_NOT_INIT;
    clear_state(t);
    return GK_OK;
}

/* Goertzel steps of one mode over m samples from the states (*pp, *pq) = (s[n-1], s[n-2]):
 * s_n = x_n + kc s_{n-1} - s_{n-2}. The general path (partial blocks, one mode, re-runs). */
static void goertzel_n(const gk_real *x, uint32_t m, gk_real kc, gk_real *pp, gk_real *pq)
{
    gk_real p = *pp, q = *pq;
    uint32_t j;
    for (j = 0; j < m; j++) {
        const gk_real nv = (x[j] + kc * p) - q;
        q = p;
        p = nv;
    }
    *pp = p;
    *pq = q;
}

/* sqrt(1 + u) for u in [0, 1] without libm: a quadratic first guess (|error| <= 4e-3, and
 * <= 0.05 u^2) and Newton steps s <- (s + (1 + u)/s)/2 (error squared each step: 2 steps reach
 * float rounding, 3 double rounding). Off the locked path. */
static gk_real sqrt1p(gk_real u)
{
    const gk_real v = GK_R(1.0) + u;
    gk_real s = GK_R(1.0) + u * (GK_R(0.5) - GK_R(0.0857864376269) * u);
    s = GK_R(0.5) * (s + v / s);
    s = GK_R(0.5) * (s + v / s);
#ifndef GK_REAL_FLOAT
    s = 0.5 * (s + v / s);
#endif
    return s;
}


/* atan2(q, i) (rad, |error| <= 0.005) and |(i, q)| for any (i, q) (acquisition, slips), minus
 * the rest x (u37) of the reference phase, wrapped into [-pi, pi] (u37). Out of line: one copy
 * for both modes, off the locked path. */
typedef struct ft_det {
    gk_real e, mag; /* phase error (u37), amplitude (returned in registers) */
} ft_det;

static GK_NOINLINE ft_det phase_det_wide(gk_real i, gk_real q, gk_real x)
{
    const gk_real ax = GK_FABS(i), ay = GK_FABS(q);
    const gk_real big = (ax >= ay) ? ax : ay;
    gk_real r, a;
    ft_det d;
    d.e = GK_R(0.0); /* no signal: no error */
    d.mag = GK_R(0.0);
    if (big == GK_R(0.0)) return d;
    r = ((ax >= ay) ? ay : ax) / big;
    a = r / (GK_R(1.0) + GK_R(0.28125) * r * r);
    d.mag = big * sqrt1p(r * r);
    if (ax < ay) a = GK_R(1.5707963267948966192) - a;
    if (i < GK_R(0.0)) a = GK_PI - a;
    a = ((q < GK_R(0.0)) ? -a : a) * FT_K37 - x;
    if (a > FT_U37_PI) a -= FT_U37_2PI;
    if (a < -FT_U37_PI) a += FT_U37_2PI;
    d.e = a;
    return d;
}

/* Expanded into each of block_end()'s two modes (offsets constant there). */
#if defined(__GNUC__)
#define FT_INLINE __attribute__((always_inline)) inline
#else
#define FT_INLINE inline
#endif

/* Phase error (u37) and amplitude of the block sum T' against the reference phase ph
 * (turns * 2^32): T' is rotated by the nearest 1/32 turn of ph (table), giving z, and the rest
 * of ph, x = (int32_t)(ph << 5) u37 (|x| <= pi/32), is subtracted from arg z. In the sector
 * |arg z| < atan(1/8) (every locked block: |e| is small), r = Im z/Re z: arg z by the [3/2]
 * Pade form r (15 + 4 r^2)/(15 + 9 r^2) in double (|error| <= 1.1e-8 rad), by the series
 * r - r^3/3 + r^5/5 in float (|error| <= r^7/7 <= 6.8e-8 rad), and |z| = Re z sqrt(1 + r^2) by
 * its series to r^6 in double (relative error <= 2.3e-9), to r^4 in float (<= 2.4e-7);
 * elsewhere phase_det_wide(), the result wrapped into [-pi, pi]. */
static FT_INLINE ft_det phase_det(uint32_t ph, gk_real tr, gk_real ti)
{
    const uint32_t k = (ph + 0x04000000u) >> 27; /* 0..32 */
    const gk_real *const e = &ft_cos41[k];
    const gk_real ct = e[8], st = e[0];
    const gk_real x = (gk_real)(int32_t)(ph << 5);
    const gk_real zi = ct * tr + st * ti, zq = ct * ti - st * tr;
    if (GK_R(0.125) * zi > GK_FABS(zq)) {
        const gk_real r = zq / zi, u = r * r;
        ft_det d;
#ifdef GK_REAL_FLOAT
        d.mag = zi + (zi * u) * (GK_R(0.5) - GK_R(0.125) * u);
        d.e =
            r * (FT_K37 + u * (FT_K37 * GK_R(-0.33333333333333333333) + u * (FT_K37 * GK_R(0.2)))) -
            x;
#else
        d.mag = zi + (zi * u) * (0.5 + u * (-0.125 + 0.0625 * u));
        d.e = r * (FT_K37 + (FT_K37 * 0.26666666666666666667) * u) / (1.0 + 0.6 * u) - x;
#endif
        return d;
    }
    return phase_det_wide(zi, zq, x);
}

/* End of a block for mode k, Goertzel states (p, q): image-free mixing sum, detector, loop,
 * lock; writes the mode's fields of *o. Returns bit 0 of the mode's lock state (1: LOCKED). */
static FT_INLINE unsigned mode_end(const gk_fm_track *t, gk_fm_track_mode *m, gk_real p, gk_real q,
                                   gk_fm_track_out *o, uint32_t k)
{
    /* T' = (T - C conj(T)) (2/D)/(1 - |C|^2), T = sum x_n exp(j w (N-1-n)) = p - exp(-j w) q */
    gk_real nu, lm, a, df;
    uint8_t lock = m->lock;
    /* e: arg of exp(-j theta_last) T' (u37) */
    const ft_det d =
        phase_det((uint32_t)(m->acc >> 32), m->ka * p + m->kb * q, m->kg * p + m->kd * q);
    const gk_real e = d.e;
    nu = m->nu + t->ki * e;
    lm = m->lm + t->alpha * (GK_FABS(e) - m->lm);
    if (GK_FABS(nu) > m->numax) {
        /* edge of the tracking range: clamp, indicator back to its no-signal value */
        nu = GK_COPYSIGN(m->numax, nu);
        lm = FT_U37_PI2;
    }
    m->nu = nu;
    m->lm = lm;
    {
        /* phase step in turns * 2^32, the truncation residual carried to the next block, so
         * the applied phase equals the sum of the loop's steps to within 2^-32 turn */
        const gk_real v = (m->res + t->kp * e) + nu;
        const int32_t iv = (int32_t)v;
        m->res = v - (gk_real)iv;
        m->acc += m->dinc + ((uint64_t)(uint32_t)iv << 32);
    }
    a = d.mag + (d.mag * (t->droop * nu)) * nu; /* m->amp: set by the caller from *o */
    if (lock == (uint8_t)GK_FM_TRACK_LOCKED) {
        if (lm > FT_UNLOCK_U || a < t->amp_min) lock = (uint8_t)GK_FM_TRACK_LOST;
    } else if (lm < FT_LOCK_U && a >= t->amp_min) {
        lock = (uint8_t)GK_FM_TRACK_LOCKED;
    }
    m->lock = (uint8_t)lock;
    df = nu * t->hzpr;
    o->df_hz[k] = df;
    o->f_hz[k] = m->f0 + df;
    o->amp[k] = a;
    o->lock[k] = (gk_fm_track_lock)lock;
    return lock & 1u;
}

/* End of a block of M modes (states p0, q0 of mode 0, p1, q1 of mode 1): one output and its
 * all-locked flag (LOCKED is 1, ACQUIRING 0, LOST 2: the AND of bit 0 of the states is set iff
 * all are LOCKED), also returned. One function for both paths; each caller copies the last
 * output's flag and amplitudes to t->settled and the modes' amp (see ft_keep_last()). */
static GK_NOINLINE int block_end(gk_fm_track *t, gk_real p0, gk_real q0, gk_real p1, gk_real q1,
                                 gk_fm_track_out *o, uint32_t M)
{
    unsigned lk = mode_end(t, &t->m[0], p0, q0, o, 0u);
    if (M == 2u) {
        lk &= mode_end(t, &t->m[1], p1, q1, o, 1u);
    } else {
        o->f_hz[1] = GK_R(0.0);
        o->df_hz[1] = GK_R(0.0);
        o->amp[1] = GK_R(0.0);
        o->lock[1] = GK_FM_TRACK_ACQUIRING;
    }
    o->locked = (int)lk;
    return (int)lk;
}

/* The state that only gk_fm_track_get() and the status of a call without output read: from the
 * last output o. */
static void ft_keep_last(gk_fm_track *t, const gk_fm_track_out *o)
{
    t->settled = (uint8_t)o->locked;
    t->m[0].amp = o->amp[0];
    t->m[1].amp = o->amp[1];
}

/* Four Goertzel steps of both modes (s_new = (x + k s1) - s2, states alternating p/q), the
 * pointers advanced: the unrolled step of the whole-block path. */
#define FT_GOERTZEL4()                                                                             \
    do {                                                                                           \
        q0 = (x[0] + k0 * p0) - q0;                                                                \
        q1 = (y[0] + k1 * p1) - q1;                                                                \
        p0 = (x[1] + k0 * q0) - p0;                                                                \
        p1 = (y[1] + k1 * q1) - p1;                                                                \
        q0 = (x[2] + k0 * p0) - q0;                                                                \
        q1 = (y[2] + k1 * p1) - q1;                                                                \
        p0 = (x[3] + k0 * q0) - p0;                                                                \
        p1 = (y[3] + k1 * q1) - p1;                                                                \
        x += 4;                                                                                    \
        y += 4;                                                                                    \
    } while (0)

/* Both modes over whole blocks from a block start (x -> mode 0, y -> mode 1): the hot path.
 * The same operations in the same order as the general path of run(), so results do not depend
 * on how the input is split. Stops before a block whose states fail the check (the general
 * path redoes it). Returns the blocks done; *lk_all cleared when an output is not locked. */
static GK_NOINLINE size_t run_blocks2(gk_fm_track *t, const gk_real *x, const gk_real *y, size_t nb,
                                      gk_fm_track_out *o, int *lk_all)
{
    const uint32_t D = t->decim;
    const gk_real k0 = t->m[0].kc, k1 = t->m[1].kc, zero = GK_R(0.0);
    gk_fm_track_out *const o0 = o, *const oe = o + nb;
    int all = 1;
    for (; o != oe; o++) {
        gk_real p0, q0, p1, q1;
        /* the first D mod 4 samples from the zero states, with the values of goertzel_n's
         * steps ((x + k s1) - s2 with s2 = +0 is x + k s1 exactly; with s1 = +0 it is x, up to
         * the sign of a zero) */
        p0 = q0 = p1 = q1 = zero;
        if (D & 2u) {
            q0 = x[0];
            q1 = y[0];
            p0 = x[1] + k0 * q0;
            p1 = y[1] + k1 * q1;
            x += 2;
            y += 2;
        }
        if (D & 1u) {
            const gk_real n0 = (x[0] + k0 * p0) - q0, n1 = (y[0] + k1 * p1) - q1;
            q0 = p0;
            q1 = p1;
            p0 = n0;
            p1 = n1;
            x++;
            y++;
        }
        if (D & 4u) FT_GOERTZEL4();
        if (D >= 8u) {
            /* the rest, a multiple of 8 */
            const gk_real *const xe = x + (D & ~7u);
            do {
                FT_GOERTZEL4();
                FT_GOERTZEL4();
            } while (x != xe);
        }
        if (!((p0 * p0 + q0 * q0) + (p1 * p1 + q1 * q1) <= FT_S2_HOT)) break;
        all &= block_end(t, p0, q0, p1, q1, o, 2u);
    }
    if (o != o0) ft_keep_last(t, o - 1);
    *lk_all &= all;
    return (size_t)(o - o0);
}

/* Goertzel states st (as in run()) of the M modes after m more samples; returns the sum of
 * their magnitudes (run()'s limit test). Out of line: run() calls it for a segment and for its
 * finite prefix. */
static GK_NOINLINE gk_real segment(const gk_fm_track *t, const gk_real *x, const gk_real *y,
                                   uint32_t m, gk_real *st)
{
    gk_real a = GK_R(0.0);
    uint32_t i;
    for (i = 0; i < (uint32_t)t->modes; i++) {
        st[2u * i] = t->m[i].p;
        st[2u * i + 1u] = t->m[i].q;
        goertzel_n(i ? y : x, m, t->m[i].kc, &st[2u * i], &st[2u * i + 1u]);
        a += GK_FABS(st[2u * i]) + GK_FABS(st[2u * i + 1u]);
    }
    return a;
}

/* The processing loop: whole blocks of both modes through run_blocks2(); otherwise segments of
 * at most the rest of the current block through goertzel_n(), each checked (a failing segment
 * is cut before its first non-finite sample, GK_E_INVALID; a finite one that overflows, or such
 * a prefix, is not consumed, GK_E_OVERFLOW), and at a block end turned into one output. */
static gk_status run(gk_fm_track *t, const gk_real *x, const gk_real *y, size_t n,
                     gk_fm_track_buf *buf, int *all)
{
    const uint32_t M = t->modes, D = t->decim;
    const gk_real *const x0 = x, *const xe = x + n;
    gk_fm_track_out *o = buf->out;
    gk_status status = GK_OK;
    int lk_all = 1;
    while (x < xe && status == GK_OK) {
        uint32_t m = t->blk_left, i, j;
        gk_real st[4]; /* Goertzel states of the segment, [2i] = s[n-1], [2i+1] = s[n-2] */
        if (M == 2u && m == D && (size_t)(xe - x) >= (size_t)D) {
            const size_t nb = (size_t)(xe - x) / D;
            const size_t k = run_blocks2(t, x, y, nb, o, &lk_all);
            x += k * D;
            y += k * D;
            o += k;
            if (k == nb) continue;
        }
        if ((size_t)(xe - x) < (size_t)m) m = (uint32_t)(xe - x);
        for (j = 0; j < 2u; j++) {
            /* pass 0: the segment; pass 1: the prefix before the first non-finite sample */
            if (segment(t, x, y, m, st) <= FT_S_MAX) break;
            if (j == 1u) {
                m = 0u; /* the finite prefix itself overflows */
                status = GK_E_OVERFLOW;
                break;
            }
            i = 0;
            while (i < m && gk_finite(x[i]) && (M == 1u || gk_finite(y[i]))) i++;
            status = (i < m) ? GK_E_INVALID : GK_E_OVERFLOW;
            m = (i < m) ? i : 0u;
        }
        if (status == GK_E_OVERFLOW || (status != GK_OK && m == 0u)) break;
        x += m;
        if (M == 2u) y += m;
        t->blk_left -= m;
        for (i = 0; i < M; i++) {
            t->m[i].p = st[2u * i];
            t->m[i].q = st[2u * i + 1u];
        }
        if (t->blk_left == 0u) {
            const gk_real z = GK_R(0.0);
            lk_all &=
                block_end(t, st[0], st[1], (M == 2u) ? st[2] : z, (M == 2u) ? st[3] : z, o, M);
            ft_keep_last(t, o);
            for (i = 0; i < M; i++) {
                t->m[i].p = GK_R(0.0);
                t->m[i].q = GK_R(0.0);
            }
            t->blk_left = D;
            o++;
        }
    }
    buf->n_out = (size_t)(o - buf->out);
    buf->n_used = (size_t)(x - x0);
    *all = lk_all;
    return status;
}

gk_status gk_fm_track_process(gk_fm_track *t, const gk_real *x, const gk_real *y, size_t n,
                              gk_fm_track_buf *buf)
{
    size_t want;
    gk_status st;
    int all = 1;
    if (!t || !buf) return GK_E_NULL;
    buf->n_out = 0u;
    buf->n_used = 0u;
    if (!valid(t)) return GK_E_NOT_INIT;
    if (n > 0u && (!x || (t->modes == 2u && !y))) return GK_E_NULL;
    if (buf->cap > 0u && !buf->out) return GK_E_NULL;
    if (overlaps(buf, sizeof *buf, t, sizeof *t)) return GK_E_ALIAS;
    if (buf->cap > 0u) {
        const size_t ob = (buf->cap <= SIZE_MAX / sizeof(gk_fm_track_out))
                              ? buf->cap * sizeof(gk_fm_track_out)
                              : SIZE_MAX;
        if (overlaps(buf->out, ob, t, sizeof *t) || overlaps(buf->out, ob, buf, sizeof *buf))
            return GK_E_ALIAS;
        if (n > 0u) {
            const size_t xb = (n <= SIZE_MAX / sizeof(gk_real)) ? n * sizeof(gk_real) : SIZE_MAX;
            if (overlaps(buf->out, ob, x, xb) || (t->modes == 2u && overlaps(buf->out, ob, y, xb)))
                return GK_E_ALIAS;
        }
    }
    if (n > 0u) {
        const size_t xb = (n <= SIZE_MAX / sizeof(gk_real)) ? n * sizeof(gk_real) : SIZE_MAX;
        if (overlaps(x, xb, t, sizeof *t) || (t->modes == 2u && overlaps(y, xb, t, sizeof *t)))
            return GK_E_ALIAS;
    }
    want = (n >= t->blk_left) ? 1u + (n - t->blk_left) / t->decim : 0u;
    if (want > buf->cap) return GK_E_BUFFER;
    st = run(t, x, y, n, buf, &all);
    if (st != GK_OK) return st;
    if (buf->n_out == 0u) return t->settled ? GK_OK : GK_W_NOT_SETTLED;
    return all ? GK_OK : GK_W_NOT_SETTLED;
}

gk_status gk_fm_track_sample(gk_fm_track *t, gk_real x, gk_real y, gk_fm_track_out *out, int *ready)
{
    gk_fm_track_out o;
    gk_fm_track_buf b;
    gk_status st;
    if (!t || !out || !ready) return GK_E_NULL;
    if (overlaps(out, sizeof *out, t, sizeof *t) || overlaps(ready, sizeof *ready, t, sizeof *t))
        return GK_E_ALIAS;
    b.out = &o;
    b.cap = 1u;
    st = gk_fm_track_process(t, &x, &y, 1u, &b);
    *ready = (b.n_out == 1u);
    if (*ready) *out = o;
    return st;
}

gk_status gk_fm_track_design(const gk_fm_track *t, gk_fm_track_info *info)
{
    gk_real fout, fn, z, wn, b;
    uint32_t i;
    if (!t || !info) return GK_E_NULL;
    if (!valid(t)) return GK_E_NOT_INIT;
    fout = t->fs_hz / (gk_real)t->decim;
    z = t->zeta;
    wn = t->wn;
    fn = wn / GK_TWO_PI;
    info->fout_hz = fout;
    info->bw_hz = t->bw_hz;
    info->fn_hz = fn;
    info->zeta = z;
    /* phase transfer (2 z wn s + wn^2)/(s^2 + 2 z wn s + wn^2): -3 dB at
     * x^2 = 1 + 2 z^2 + sqrt((1 + 2 z^2)^2 + 1) */
    b = GK_R(1.0) + GK_R(2.0) * z * z;
    info->phase_bw_hz = fn * corner_x(b);
    info->noise_bw_hz = GK_R(0.5) * wn * (z + GK_R(1.0) / (GK_R(4.0) * z));
    info->lock_in_hz = GK_R(2.0) * z * fn;
    info->hold_hz = GK_R(0.25) * fout;
    for (i = 0; i < (uint32_t)t->modes; i++) {
        const gk_real h = hold_range(t->fs_hz, t->decim, t->m[i].f0);
        if (h < info->hold_hz) info->hold_hz = h;
    }
    info->settle_s = GK_LOG(GK_R(1000.0) / GK_SQRT(GK_R(1.0) - z * z)) / (z * wn);
    info->lock_s = GK_LOG(GK_R(1.5707963267948966192) / GK_FM_TRACK_LOCK_RAD) / (z * wn);
    info->min_split_hz = GK_R(4.0) * t->bw_hz;
    info->image_gain = t->img;
    info->kp = t->kp * GK_R(32.0);
    info->ki = t->ki * GK_R(32.0);
    return GK_OK;
}

gk_status gk_fm_track_get(const gk_fm_track *t, uint32_t mode, gk_real *f_hz, gk_real *amp,
                          gk_fm_track_lock *lock)
{
    const gk_fm_track_mode *m;
    if (!t) return GK_E_NULL;
    if (!valid(t)) return GK_E_NOT_INIT;
    if (mode >= (uint32_t)t->modes) return GK_E_RANGE;
    m = &t->m[mode];
    if (f_hz) *f_hz = m->f0 + m->nu * t->hzpr;
    if (amp) *amp = m->amp;
    if (lock) *lock = (gk_fm_track_lock)m->lock;
    return GK_OK;
}

gk_status gk_fm_track_phase(const gk_fm_track *t, uint32_t mode, gk_real *turns, gk_real *f_hz)
{
    const gk_status st = gk_fm_track_get(t, mode, f_hz, NULL, NULL);
    if (st == GK_OK && turns) {
        /* acc is the phase of the block's last sample; the next sample is D - blk_left in */
        const gk_fm_track_mode *m = &t->m[mode];
        const uint64_t ph = m->acc - m->inc * (uint64_t)(t->blk_left - 1u);
        gk_real v = ((gk_real)(uint32_t)(ph >> 32) +
                     (gk_real)(uint32_t)ph * GK_R(2.3283064365386962890625e-10)) *
                    GK_R(2.3283064365386962890625e-10); /* 2^-32 */
        if (v >= GK_R(1.0)) v = GK_R(0.0);
        *turns = v;
    }
    return st;
}
