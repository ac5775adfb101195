/* test_prop_tfg.c - stateful property tests of the TFG demodulator and the capacitance model
 * (tfg.h).
 *
 * Demodulator: a seeded random sequence of block calls (internal NCO and external reference),
 * single samples, queries, resets and re-inits, valid and hostile, on a subject instance. The
 * twin receives exactly what the contract says the subject consumed:
 *  - a block call reports n_used: the twin is fed x[0 .. n_used-1] (the consumed prefix: all
 *    of it on success, the samples before a non-finite one, none on GK_E_BUFFER, GK_E_ALIAS,
 *    GK_E_NULL, GK_E_NOT_INIT), internal-NCO prefixes sometimes split in two calls (results
 *    do not depend on how the caller splits its blocks);
 *  - a single sample is consumed unless the call fails;
 * and must deliver bit-identical outputs (count, rate, quad, settled_from) and end in the same
 * state, compared member by member after every call. Hostile calls: NaN/Inf samples and
 * references, samples large enough to overflow, too small output capacity, NULL pointers,
 * the output descriptor or arrays inside the instance, invalid configurations, a configuration
 * inside the instance (also overlapping its end), corrupted fields (magic, decim, the block
 * and segment counters, the section counts, the settling counter: GK_E_NOT_INIT, nothing
 * written), responses at hostile and subnormal frequencies.
 * Capacitance model: valid and hostile forward / invert / gain / linearize calls on a subject
 * and its twin (valid calls only), outputs bit for bit, the instance never changed; corrupted
 * magic, invalid and aliased re-init.
 * Count: prop_common.h (2e4 calls per model here, 1e6 in make test-long). */
#include <math.h>
#include <stddef.h>

#include "gyrokit/tfg.h"
/* on the boards: 1500 calls cost 2.2e8 instructions on the M4F (its soft double cos() in the
 * test's signal), under a quarter of the 1e9 budget */
#define PROP_TARGET_CALLS 1500L
#include "prop_common.h"

void setUp(void) {}
void tearDown(void) {}

#define NX 160
#define NOUT (NX + 8)

typedef struct demod_box {
    gk_tfg_demod d;
    unsigned char tail[sizeof(gk_tfg_demod_config)];
} demod_box;

static void same_demod(const gk_tfg_demod *a, const gk_tfg_demod *b)
{
    int i;
    EQ_I(a, b, magic);
    EQ_I(a, b, decim);
    EQ_I(a, b, blk_left);
    EQ_I(a, b, seg_off);
    EQ_I(a, b, seg_len);
    EQ_I(a, b, settle_n);
    EQ_I(a, b, n_done);
    EQ_I(a, b, order);
    EQ_I(a, b, nsec);
    EQ_I(a, b, nsec2);
    EQ_I(a, b, ph0);
    EQ_I(a, b, path);
    if (a->path == (uint8_t)GK_TFG_PATH_TABLE) {
        if (a->seg.tab != b->seg.tab) PROP_FAIL("member seg.tab differs (line %d)", __LINE__);
    } else {
        EQ_I(a, b, seg.ph);
    }
    EQ_I(a, b, inc);
    EQ_R(a, b, fs_hz);
    EQ_R(a, b, g);
    EQ_R(a, b, gain);
    EQ_R(a, b, cr);
    EQ_R(a, b, sr);
    EQ_R(a, b, pr);
    EQ_R(a, b, pi);
    EQ_R(a, b, acc_i);
    EQ_R(a, b, acc_q);
    for (i = 0; i < (GK_TFG_MAX_ORDER + 1) / 2; i++) {
        EQ_R(a, b, sec[i].k);
        EQ_R(a, b, sec[i].h);
        EQ_R(a, b, sec[i].s1[0]);
        EQ_R(a, b, sec[i].s1[1]);
        EQ_R(a, b, sec[i].s2[0]);
        EQ_R(a, b, sec[i].s2[1]);
    }
}

static gk_tfg_demod_config random_config(prop_rng *r)
{
    static const uint32_t decims[] = {1, 1, 2, 3, 5, 8, 16, 50, 64, 65, 100};
    gk_tfg_demod_config c;
    double nyq_out, f0;
    (void)gk_tfg_demod_config_default(&c);
    c.fs_hz = prop_uni(r, 8000.0, 50000.0);
    c.decim = decims[prop_below(r, (uint32_t)(sizeof decims / sizeof decims[0]))];
    nyq_out = (double)c.fs_hz / (2.0 * (double)c.decim);
    /* 2 f0 + cutoff < fs/(2D), cutoff < f0 */
    f0 = nyq_out * (double)prop_uni(r, 0.05, 0.45);
    c.f0_hz = (gk_real)f0;
    c.cutoff_hz = (gk_real)(f0 * (double)prop_uni(r, 0.02, 0.2));
    c.order = 1 + (int)prop_below(r, GK_TFG_MAX_ORDER);
    c.phase_rad = prop_uni(r, -3.0, 3.0);
    c.scale = prop_uni(r, 0.5, 3.0);
    c.settle_tol = prop_uni(r, 1e-3, 0.1);
    return c;
}

static gk_real sample_value(prop_rng *r, long n)
{
    return GK_R(0.8) * (gk_real)cos(0.37 * (double)n) + prop_uni(r, -0.2, 0.2);
}

typedef struct demod_result {
    gk_status st;
    size_t n_out, n_used, settled_from;
    gk_real rate[NOUT], quad[NOUT];
} demod_result;

static void run_block(gk_tfg_demod *d, const gk_real *x, const gk_real *ri, const gk_real *rq,
                      size_t n, size_t cap, demod_result *res)
{
    gk_tfg_demod_out o;
    memset(res->rate, 0x3C, sizeof res->rate);
    memset(res->quad, 0x3C, sizeof res->quad);
    o.rate = res->rate;
    o.quad = res->quad;
    o.cap = cap;
    o.n_out = o.n_used = o.settled_from = 12345u;
    res->st =
        ri ? gk_tfg_demod_process_ext(d, x, ri, rq, n, &o) : gk_tfg_demod_process(d, x, n, &o);
    res->n_out = o.n_out;
    res->n_used = o.n_used;
    res->settled_from = o.settled_from;
}

static void compare_results(const demod_result *a, const demod_result *b)
{
    PROP_CHECK(a->n_out == b->n_out);
    PROP_CHECK(a->settled_from == b->settled_from);
    prop_same_reals(a->rate, b->rate, a->n_out, "rate");
    prop_same_reals(a->quad, b->quad, a->n_out, "quad");
}

static void demod_sequence(uint64_t seed, long n, prop_tally *t, long *n_samples)
{
    prop_rng r = {seed};
    static demod_box box;
    static gk_tfg_demod twin;
    static gk_real x[NX], ri[NX], rq[NX];
    static demod_result ra, rb, rc;
    gk_tfg_demod_config cfg = random_config(&r);
    long i, tick = 0;
    memset(&box, 0x5A, sizeof box);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&box.d, &cfg));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_demod_init(&twin, &cfg));
    for (i = 0; i < n; i++) {
        gk_tfg_demod *a = &box.d;
        gk_status sa = GK_OK;
        uint32_t op = prop_below(&r, 100);
        int hostile = prop_below(&r, 3) == 0;
        prop_step = i;
        if (op < 45) { /* block calls */
            size_t m = prop_below(&r, NX + 1), cap = NOUT, k;
            int ext = prop_below(&r, 3) == 0, with_rq = prop_below(&r, 4) != 0;
            for (k = 0; k < m; k++) {
                x[k] = sample_value(&r, tick + (long)k);
                ri[k] = (gk_real)cos(0.37 * (double)(tick + (long)k));
                rq[k] = (gk_real)sin(0.37 * (double)(tick + (long)k));
            }
            prop_op = ext ? "process_ext" : "process";
            if (hostile && m > 0) {
                uint32_t how = prop_below(&r, 6);
                size_t at = prop_below(&r, (uint32_t)m);
                if (how == 0) {
                    x[at] = prop_hostile_real(&r);
                } else if (how == 1 && ext) {
                    (with_rq && prop_below(&r, 2) ? rq : ri)[at] = prop_hostile_real(&r);
                } else if (how == 2) {
                    x[at] = prop_below(&r, 2) ? GK_REAL_MAX : -GK_REAL_MAX;
                    if (at + 1 < m) x[at + 1] = x[at];
                } else if (how == 3) {
                    cap = prop_below(&r, 3); /* likely too small: GK_E_BUFFER */
                } else if (how == 4) {
                    /* NULL or aliased arguments: nothing consumed */
                    gk_tfg_demod_out o, *po = &o;
                    uint32_t w = prop_below(&r, 4);
                    o.rate = ra.rate;
                    o.quad = ra.quad;
                    o.cap = NOUT;
                    if (w == 0) {
                        prop_op = "process(NULL x)";
                        sa = gk_tfg_demod_process(a, NULL, m, &o);
                        PROP_STATUS(sa, GK_E_NULL);
                    } else if (w == 1) {
                        prop_op = "process_ext(NULL ri)";
                        sa = gk_tfg_demod_process_ext(a, x, NULL, rq, m, &o);
                        PROP_STATUS(sa, GK_E_NULL);
                    } else {
                        if (w == 2) {
                            prop_op = "process(rate[] inside the instance)";
                            o.rate = (gk_real *)(void *)&a->acc_i;
                        } else {
                            prop_op = "process(descriptor inside the instance)";
                            po = (gk_tfg_demod_out *)(void *)((unsigned char *)a +
                                                              offsetof(gk_tfg_demod, fs_hz));
                        }
                        {
                            gk_tfg_demod saved = *a;
                            sa = gk_tfg_demod_process(a, x, m, po);
                            /* rate[] inside: only when the call would write an output */
                            if (w == 3 || sa == GK_E_ALIAS) {
                                PROP_STATUS(sa, GK_E_ALIAS);
                                if (w == 3) *a = saved; /* the test wrote o into it */
                            } else {
                                /* no output due: consumed normally; replay on the twin */
                                PROP_CHECK(sa >= 0 || sa == GK_E_OVERFLOW);
                                run_block(&twin, x, NULL, NULL, o.n_used, NOUT, &rb);
                            }
                        }
                    }
                    prop_count(t, sa);
                    same_demod(a, &twin);
                    tick += (long)m;
                    continue;
                } else {
                    /* a block ending exactly on / just before an output */
                    m = a->blk_left <= NX ? a->blk_left - (prop_below(&r, 2) ? 1u : 0u) : m;
                }
            }
            run_block(a, x, ext ? ri : NULL, ext && with_rq ? rq : NULL, m, cap, &ra);
            sa = ra.st;
            PROP_CHECK(sa == GK_OK || sa == GK_W_NOT_SETTLED || sa == GK_E_INVALID ||
                       sa == GK_E_OVERFLOW || sa == GK_E_BUFFER);
            PROP_CHECK(ra.n_used <= m && ra.n_out <= cap);
            if (sa == GK_OK || sa == GK_W_NOT_SETTLED) PROP_CHECK(ra.n_used == m);
            if (sa == GK_E_BUFFER) PROP_CHECK(ra.n_used == 0 && ra.n_out == 0);
            if (sa == GK_OK) PROP_CHECK(ra.settled_from == 0 || ra.n_out == 0);
            if (sa == GK_OK || sa == GK_W_NOT_SETTLED) {
                size_t k2;
                for (k2 = 0; k2 < ra.n_out; k2++)
                    PROP_CHECK(prop_finite(ra.rate[k2]) &&
                               (prop_finite(ra.quad[k2]) || (ext && !with_rq)));
            }
            /* the twin: the consumed prefix */
            if (!ext && ra.n_used > 1 && prop_below(&r, 3) == 0) {
                size_t cut = 1 + prop_below(&r, (uint32_t)(ra.n_used - 1)), k2;
                run_block(&twin, x, NULL, NULL, cut, NOUT, &rb);
                run_block(&twin, x + cut, NULL, NULL, ra.n_used - cut, NOUT, &rc);
                PROP_CHECK(rb.n_out + rc.n_out == ra.n_out);
                for (k2 = 0; k2 < rc.n_out && rb.n_out + k2 < NOUT; k2++) {
                    rb.rate[rb.n_out + k2] = rc.rate[k2];
                    rb.quad[rb.n_out + k2] = rc.quad[k2];
                }
                rb.settled_from =
                    rb.settled_from < rb.n_out ? rb.settled_from : rb.n_out + rc.settled_from;
                rb.n_out += rc.n_out;
                rb.n_used += rc.n_used;
            } else {
                run_block(&twin, x, ext ? ri : NULL, ext && with_rq ? rq : NULL, ra.n_used, NOUT,
                          &rb);
            }
            if (rb.n_used != ra.n_used)
                PROP_FAIL("twin consumed %u of the %u samples the subject consumed (status %d, "
                          "twin %d)",
                          (unsigned)rb.n_used, (unsigned)ra.n_used, (int)sa, (int)rb.st);
            compare_results(&ra, &rb);
            *n_samples += (long)ra.n_used;
            tick += (long)m;
        } else if (op < 65) { /* single samples */
            gk_real xv = hostile ? prop_hostile_real(&r) : sample_value(&r, tick);
            gk_real r1 = GK_R(7.0), q1 = GK_R(7.0), r2 = GK_R(7.0), q2 = GK_R(7.0);
            int rd1 = 5, rd2 = 5;
            prop_op = "sample";
            if (hostile && prop_below(&r, 4) == 0) {
                /* rate NULL: GK_E_NULL on every call, nothing written or consumed */
                const uint32_t bl0 = a->blk_left, so0 = a->seg_off;
                sa = gk_tfg_demod_sample(a, xv, NULL, &q1, &rd1);
                PROP_STATUS(sa, GK_E_NULL);
                PROP_CHECK(rd1 == 5);
                if (a->blk_left != bl0 || a->seg_off != so0)
                    PROP_FAIL("sample with rate NULL returned GK_E_NULL and was consumed");
            } else {
                sa = gk_tfg_demod_sample(a, xv, &r1, &q1, &rd1);
                PROP_CHECK(sa == GK_OK || sa == GK_W_NOT_SETTLED || sa == GK_E_INVALID ||
                           sa == GK_E_OVERFLOW);
                if (!prop_finite(xv)) PROP_STATUS(sa, GK_E_INVALID);
                if (sa == GK_E_OVERFLOW) {
                    /* by design either not consumed (the mixing sum) or consumed with the
                     * block dropped (the filter input): the twin sees the same call and must
                     * make the same choice */
                    PROP_STATUS(gk_tfg_demod_sample(&twin, xv, &r2, &q2, &rd2), sa);
                    PROP_CHECK(rd1 == 0 && rd2 == 0);
                } else if (sa >= 0) {
                    PROP_STATUS(gk_tfg_demod_sample(&twin, xv, &r2, &q2, &rd2), sa);
                    PROP_CHECK(rd1 == rd2);
                    if (rd1) PROP_CHECK(prop_same_real(r1, r2) && prop_same_real(q1, q2));
                    (*n_samples)++;
                } else {
                    PROP_CHECK(rd1 == 0);
                    if (a->seg_off != twin.seg_off || a->blk_left != twin.blk_left)
                        PROP_FAIL("sample %.9g failed with status %d and was consumed", (double)xv,
                                  (int)sa);
                }
            }
            tick++;
        } else if (op < 75) { /* queries */
            uint32_t n1 = 1, n2 = 2;
            gk_real v1 = GK_R(7.0), v2 = GK_R(7.0), f;
            switch (prop_below(&r, 3)) {
            case 0:
                prop_op = "settling";
                sa = gk_tfg_demod_settling(a, &n1);
                PROP_STATUS(gk_tfg_demod_settling(&twin, &n2), sa);
                PROP_CHECK(n1 == n2);
                break;
            case 1:
                prop_op = "output_rate";
                sa = gk_tfg_demod_output_rate(a, &v1);
                PROP_STATUS(gk_tfg_demod_output_rate(&twin, &v2), sa);
                PROP_CHECK(prop_same_real(v1, v2) && prop_finite(v1) && v1 > GK_R(0.0));
                break;
            default:
                prop_op = "response";
                f = hostile ? prop_hostile_real(&r) : prop_uni(&r, 0.0, 0.5) * a->fs_hz;
                if (hostile && prop_below(&r, 3) == 0) f = a->fs_hz * prop_uni(&r, 0.51, 2.0);
                sa = gk_tfg_demod_response(a, f, &v1);
                PROP_STATUS(gk_tfg_demod_response(&twin, f, &v2), sa);
                if (!prop_finite(f)) PROP_STATUS(sa, GK_E_INVALID);
                if (sa == GK_OK) {
                    PROP_CHECK(prop_same_real(v1, v2));
                    PROP_CHECK(prop_finite(v1) && v1 >= GK_R(0.0) && v1 <= GK_R(1.0001));
                    if (f >= GK_R(0.0) && f < GK_R(1e-30)) /* subnormal or tiny: |H| = 1 */
                        PROP_CHECK(fabs((double)v1 - 1.0) < 1e-5);
                }
                break;
            }
        } else if (op < 80) {
            prop_op = "reset";
            sa = gk_tfg_demod_reset(a);
            PROP_STATUS(sa, GK_OK);
            PROP_STATUS(gk_tfg_demod_reset(&twin), GK_OK);
        } else if (op < 88) { /* init / re-init */
            gk_tfg_demod_config c = random_config(&r);
            prop_op = "init";
            if (!hostile) {
                sa = gk_tfg_demod_init(a, &c);
                PROP_STATUS(sa, GK_OK);
                PROP_STATUS(gk_tfg_demod_init(&twin, &c), GK_OK);
            } else {
                uint32_t how = prop_below(&r, 4);
                if (how == 0) {
                    prop_op = "init(NULL cfg)";
                    sa = gk_tfg_demod_init(a, NULL);
                    PROP_STATUS(sa, GK_E_NULL);
                } else if (how == 1) {
                    prop_op = "init(invalid cfg)";
                    switch (prop_below(&r, 6)) {
                    case 0:
                        c.fs_hz = prop_hostile_real(&r);
                        break;
                    case 1:
                        c.f0_hz = c.fs_hz;
                        break;
                    case 2:
                        c.cutoff_hz = c.f0_hz * GK_R(1.5);
                        break;
                    case 3:
                        c.decim = prop_below(&r, 2) ? 0u : GK_TFG_DECIM_MAX + 1u;
                        break;
                    case 4:
                        c.order = prop_below(&r, 2) ? 0 : GK_TFG_MAX_ORDER + 1;
                        break;
                    default:
                        c.scale = prop_below(&r, 2) ? GK_R(0.0) : prop_hostile_real(&r);
                        break;
                    }
                    sa = gk_tfg_demod_init(a, &c);
                    PROP_CHECK(sa == GK_E_CONFIG || sa == GK_OK);
                    if (sa == GK_OK) PROP_STATUS(gk_tfg_demod_init(&twin, &c), GK_OK);
                } else {
                    gk_tfg_demod saved = *a;
                    unsigned char snap[sizeof(demod_box)];
                    size_t off = how == 2 ? (size_t)prop_below(
                                                &r, (uint32_t)(sizeof(gk_tfg_demod) - sizeof c + 1))
                                          : sizeof(gk_tfg_demod) - 1 - prop_below(&r, sizeof c - 1);
                    unsigned char *at = (unsigned char *)&box + off;
                    prop_op = "init(cfg inside the instance)";
                    memcpy(at, &c, sizeof c);
                    memcpy(snap, &box, sizeof box);
                    sa = gk_tfg_demod_init(a, (const gk_tfg_demod_config *)(const void *)at);
                    PROP_STATUS(sa, GK_E_ALIAS);
                    PROP_CHECK(memcmp(snap, &box, sizeof box) == 0);
                    *a = saved;
                }
            }
        } else { /* a corrupted field: GK_E_NOT_INIT from every processing call, unchanged */
            gk_tfg_demod saved = *a, corrupt;
            gk_real xs[3] = {GK_R(0.1), GK_R(0.2), GK_R(0.3)}, rr, qq;
            int rd = 0;
            uint32_t which = prop_below(&r, 9);
            prop_op = "corrupted instance";
            switch (which) {
            case 0:
                a->magic ^= 1u << prop_below(&r, 32);
                break;
            case 1:
                a->decim = prop_below(&r, 2) ? 0u : GK_TFG_DECIM_MAX + 1u;
                break;
            case 2:
                a->blk_left = prop_below(&r, 2) ? 0u : a->decim + 1u;
                break;
            case 3:
                a->seg_off = a->seg_len + prop_below(&r, 5);
                break;
            case 4:
                a->seg_len = a->seg_len + 1u;
                break;
            case 5:
                a->nsec = (uint8_t)((GK_TFG_MAX_ORDER + 1) / 2 + 1);
                break;
            case 6:
                a->nsec2 = (uint8_t)(a->nsec + 1u);
                break;
            case 7:
                a->n_done = a->settle_n + 1u;
                break;
            default:
                a->seg_len = 0u;
                break;
            }
            corrupt = *a;
            switch (prop_below(&r, 4)) {
            case 0: {
                gk_tfg_demod_out o = {ra.rate, ra.quad, NOUT, 0, 0, 0, 0};
                prop_op = "process (corrupted)";
                sa = gk_tfg_demod_process(a, xs, 3, &o);
                break;
            }
            case 1: {
                gk_tfg_demod_out o = {ra.rate, ra.quad, NOUT, 0, 0, 0, 0};
                prop_op = "process_ext (corrupted)";
                sa = gk_tfg_demod_process_ext(a, xs, xs, NULL, 3, &o);
                break;
            }
            case 2:
                prop_op = "reset (corrupted)";
                sa = gk_tfg_demod_reset(a);
                break;
            default:
                prop_op = "sample (corrupted)";
                /* between flush points only the magic, the block counter (1 < blk_left <=
                 * decim) and the segment offset (table path: below the table's length seg_len;
                 * NCO path: below GK_TFG_NCO_RESEED) are checked (tfg.h); decim above its
                 * maximum, the section counts, the settling counter and the segment length
                 * are checked at the next flush point (within seg_len samples) */
                if (which != 0u && corrupt.blk_left > 1u && corrupt.blk_left <= corrupt.decim &&
                    (corrupt.path == (uint8_t)GK_TFG_PATH_TABLE
                         ? corrupt.seg_off + 1u < corrupt.seg_len
                         : corrupt.seg_off + 1u < GK_TFG_NCO_RESEED)) {
                    sa = gk_tfg_demod_reset(a);
                    break;
                }
                sa = gk_tfg_demod_sample(a, xs[0], &rr, &qq, &rd);
                break;
            }
            PROP_STATUS(sa, GK_E_NOT_INIT);
            same_demod(a, &corrupt);
            *a = saved;
        }
        prop_count(t, sa);
        same_demod(a, &twin);
    }
}

static void test_demod_twin_sequences(void)
{
    prop_tally t = {0, 0, 0, 0};
    char extra[96];
    long per = prop_calls / 4 > 0 ? prop_calls / 4 : 1, ns = 0;
    int k;
    for (k = 0; k < 4; k++) demod_sequence(0x7F600000u + (uint64_t)k, per, &t, &ns);
    snprintf(extra, sizeof extra, "in 4 sequences of %ld; %ld samples consumed", per, ns);
    prop_report("tfg demod", &t, extra);
}

/* ---- capacitance model ---- */

static void same_cap(const gk_tfg_cap *a, const gk_tfg_cap *b)
{
    EQ_I(a, b, magic);
    EQ_R(a, b, d1_m);
    EQ_R(a, b, d2_m);
    EQ_R(a, b, e4);
    EQ_R(a, b, dd);
    EQ_R(a, b, inv_q);
    EQ_R(a, b, rm1);
    EQ_R(a, b, gain);
    EQ_R(a, b, kt);
    EQ_R(a, b, ferr);
    EQ_I(a, b, nfast);
}

typedef struct cap_box {
    gk_tfg_cap c;
    unsigned char tail[sizeof(gk_tfg_cap_config)];
} cap_box;

static gk_tfg_cap_config random_cap_config(prop_rng *r)
{
    gk_tfg_cap_config c;
    (void)gk_tfg_cap_config_default(&c);
    if (prop_below(r, 2)) {
        c.d1_m = prop_uni(r, 0.5e-6, 5e-6);
        c.d2_m = c.d1_m * prop_uni(r, 1.01, 20.0);
        c.eps_as = prop_uni(r, 1e-20, 1e-18);
    }
    return c;
}

static void cap_sequence(uint64_t seed, long n, prop_tally *t)
{
    prop_rng r = {seed};
    cap_box box;
    gk_tfg_cap twin;
    gk_tfg_cap_config cfg = random_cap_config(&r);
    long i;
    memset(&box, 0x5A, sizeof box);
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_cap_init(&box.c, &cfg));
    TEST_ASSERT_EQUAL_INT(GK_OK, gk_tfg_cap_init(&twin, &cfg));
    for (i = 0; i < n; i++) {
        gk_tfg_cap *a = &box.c;
        gk_status sa = GK_OK, sb;
        gk_real v1 = GK_R(7.0), v2 = GK_R(7.0);
        uint32_t op = prop_below(&r, 100);
        int hostile = prop_below(&r, 3) == 0;
        prop_step = i;
        if (op < 30) {
            gk_real v = hostile ? (prop_below(&r, 2) ? prop_hostile_real(&r)
                                                     : a->d1_m * prop_uni(&r, 1.0, 3.0))
                                : a->d1_m * prop_uni(&r, -0.999, 0.999);
            prop_op = "forward";
            sa = gk_tfg_cap_forward(a, v, &v1);
            sb = gk_tfg_cap_forward(&twin, v, &v2);
            if (!prop_finite(v))
                PROP_STATUS(sa, GK_E_INVALID);
            else if (!(fabs((double)v) < (double)a->d1_m))
                PROP_STATUS(sa, GK_E_RANGE);
        } else if (op < 60) {
            gk_real dc = hostile ? prop_hostile_real(&r) : a->gain * a->d1_m * prop_uni(&r, -5, 5);
            prop_op = "invert";
            sa = gk_tfg_cap_invert(a, dc, &v1);
            sb = gk_tfg_cap_invert(&twin, dc, &v2);
            if (!prop_finite(dc)) PROP_STATUS(sa, GK_E_INVALID);
            if (sa == GK_OK) PROP_CHECK(prop_finite(v1) && fabs((double)v1) < (double)a->d1_m);
        } else if (op < 80) {
            gk_real l = hostile ? prop_hostile_real(&r) : a->gain * a->d1_m * prop_uni(&r, -1, 1);
            gk_real rr = a->gain * a->d1_m * prop_uni(&r, -1, 1);
            prop_op = "linearize";
            sa = gk_tfg_cap_linearize(a, l, rr, &v1);
            sb = gk_tfg_cap_linearize(&twin, l, rr, &v2);
            if (!prop_finite(l)) PROP_STATUS(sa, GK_E_INVALID);
            if (sa == GK_OK) PROP_CHECK(prop_finite(v1));
        } else if (op < 85) {
            prop_op = "gain";
            sa = hostile ? gk_tfg_cap_gain(a, NULL) : gk_tfg_cap_gain(a, &v1);
            sb = hostile ? gk_tfg_cap_gain(&twin, NULL) : gk_tfg_cap_gain(&twin, &v2);
            PROP_STATUS(sa, hostile ? GK_E_NULL : GK_OK);
        } else if (op < 95) {
            gk_tfg_cap_config c = random_cap_config(&r);
            prop_op = "init";
            if (!hostile) {
                sa = gk_tfg_cap_init(a, &c);
                PROP_STATUS(sa, GK_OK);
                PROP_STATUS(gk_tfg_cap_init(&twin, &c), GK_OK);
            } else if (prop_below(&r, 2)) {
                prop_op = "init(invalid cfg)";
                if (prop_below(&r, 2))
                    c.d2_m = c.d1_m * prop_uni(&r, 0.5, 1.00001);
                else
                    c.eps_as = prop_below(&r, 2) ? GK_R(-1.0) / GK_R(0.0) * GK_R(0.0)
                                                 : -prop_uni(&r, 0.0, 1e-18);
                sa = gk_tfg_cap_init(a, &c);
                PROP_STATUS(sa, GK_E_CONFIG);
            } else {
                gk_tfg_cap saved = *a;
                unsigned char snap[sizeof(cap_box)];
                size_t off = sizeof(gk_tfg_cap) - 1 - prop_below(&r, sizeof(gk_tfg_cap) - 1);
                unsigned char *at = (unsigned char *)&box + off;
                prop_op = "init(cfg inside the instance)";
                memcpy(at, &c, sizeof c);
                memcpy(snap, &box, sizeof box);
                sa = gk_tfg_cap_init(a, (const gk_tfg_cap_config *)(const void *)at);
                PROP_STATUS(sa, GK_E_ALIAS);
                PROP_CHECK(memcmp(snap, &box, sizeof box) == 0);
                *a = saved;
            }
            v1 = v2;
            sb = sa;
        } else { /* corrupted magic */
            gk_tfg_cap saved = *a;
            prop_op = "corrupted instance";
            a->magic ^= 1u << prop_below(&r, 32);
            sa = gk_tfg_cap_invert(a, GK_R(0.0), &v1);
            PROP_STATUS(sa, GK_E_NOT_INIT);
            PROP_STATUS(gk_tfg_cap_reset(a), GK_E_NOT_INIT);
            *a = saved;
            v1 = v2;
            sb = sa;
        }
        PROP_STATUS(sa, sb);
        PROP_CHECK(prop_same_real(v1, v2));
        prop_count(t, sa);
        same_cap(a, &twin);
    }
}

static void test_cap_twin_sequences(void)
{
    prop_tally t = {0, 0, 0, 0};
    char extra[64];
    long per = prop_calls / 4 > 0 ? prop_calls / 4 : 1;
    int k;
    for (k = 0; k < 4; k++) cap_sequence(0xCA900000u + (uint64_t)k, per, &t);
    snprintf(extra, sizeof extra, "in 4 sequences of %ld", per);
    prop_report("tfg cap", &t, extra);
}

int main(int argc, char **argv)
{
    prop_parse_count(argc, argv);
    UNITY_BEGIN();
    RUN_TEST(test_demod_twin_sequences);
    RUN_TEST(test_cap_twin_sequences);
    return UNITY_END();
}
