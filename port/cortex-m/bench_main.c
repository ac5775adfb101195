/*
 * bench_main.c - instructions per call of the library's hot paths on Cortex-M, measured under
 * `qemu-system-arm -icount shift=0` (see tools/docs/firmware.md, "Instruction counts").
 *
 * Clock: with -icount shift=0, QEMU's virtual clock advances exactly 1 ns per executed guest
 * instruction (and does not depend on the host). The CMSDK APB timer 0 of the mps2 boards
 * counts down at the 25 MHz system clock, i.e. one tick per 40 ns = per 40 instructions.
 * A device register read ends QEMU's translation block in icount mode, so the value read is
 * exact at that instruction.
 *
 * Method: a loop of N calls is timed for N = N1 and N = N2; the per-call figure is the slope
 * (I(N2) - I(N1)) / (N2 - N1), which cancels the timer reads and loop set-up. Quantisation of
 * each reading is one tick (40 instructions), so the slope is exact to 80/(N2-N1) instructions.
 * "gross" counts everything one loop iteration executes (loop control, argument set-up, call,
 * the function, return); "net" subtracts the gross figure of the same loop calling an empty
 * non-inlined function, so it is the function's own instructions plus its argument set-up.
 *
 * Validation (run first, the image exits 1 if it fails): an assembly loop of exactly two
 * instructions per iteration (subs; bne) must measure 2.000 instructions per iteration.
 * This also catches a run without -icount.
 *
 * Modules are included when their header exists (__has_include); missing ones are reported.
 */
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <math.h>

#include "gyrokit/gk_common.h"

#if defined(__has_include)
#if __has_include("gyrokit/frame.h")
#include "gyrokit/frame.h"
#define BENCH_HAVE_FRAME 1
#endif
#if __has_include("gyrokit/fm.h")
#include "gyrokit/fm.h"
#define BENCH_HAVE_FM 1
#endif
#if __has_include("gyrokit/tfg.h")
#include "gyrokit/tfg.h"
#define BENCH_HAVE_TFG 1
#endif
#if __has_include("gyrokit/fm_track.h")
#include "gyrokit/fm_track.h"
#define BENCH_HAVE_FM_TRACK 1
#endif
#if __has_include("gyrokit/cvg.h")
#include "gyrokit/cvg.h"
#define BENCH_HAVE_CVG 1
#endif
#endif

#define T0_CTRL (*(volatile uint32_t *)0x40000000u)
#define T0_VALUE (*(volatile uint32_t *)0x40000004u)
#define T0_RELOAD (*(volatile uint32_t *)0x40000008u)
#define INSN_PER_TICK 40u /* 1 ns per instruction (icount shift=0) / 25 MHz timer */

#define N1 320u /* multiples of 320 = lcm(16 frames, 10 decimation, 64 samples) */
#define N2 6720u

typedef void (*bench_fn)(uint32_t n);

static volatile int sink_i;
static volatile gk_real sink_r;
static gk_real b_r, b_s, b_q; /* outputs of the single calls */
static int b_ready;
static int bench_failed;

static uint32_t ticks(void) { return T0_VALUE; }

/* Instructions executed by fn(n) (timer reads included; they cancel in the slope). */
static uint64_t measure(bench_fn fn, uint32_t n)
{
    uint32_t a, b;
    a = ticks();
    fn(n);
    b = ticks();
    return (uint64_t)(uint32_t)(a - b) * INSN_PER_TICK;
}

static double slope_n(bench_fn fn, uint32_t n1, uint32_t n2)
{
    uint64_t i1 = measure(fn, n1);
    uint64_t i2 = measure(fn, n2);
    return (double)(int64_t)(i2 - i1) / (double)(n2 - n1);
}

static double slope(bench_fn fn) { return slope_n(fn, N1, N2); }

/* ---- calibration ---- */
static void __attribute__((noinline)) cal_loop(uint32_t n)
{
    __asm__ volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(n) : : "cc");
}

/* ---- baseline: the loop with a call of an empty function ---- */
static void __attribute__((noinline)) nop_fn(void) { __asm__ volatile(""); }
static void __attribute__((noinline)) base_loop(uint32_t n)
{
    uint32_t i;
    for (i = 0; i < n; ++i) {
        nop_fn();
    }
}

static double base_per_iter;

static void report(const char *what, bench_fn fn, const char *note)
{
    double g = slope(fn);
    printf("  %-44s gross %8.1f  net %8.1f  %s\n", what, g, g - base_per_iter, note);
}

/* ---- measured stack depth (cross-check of `make stack`) ----
 * The 4 KiB below the current stack pointer are painted, fn() makes one call of the hot path
 * after recording its own stack pointer (g_call_sp, its frame complete) just before the call,
 * and the lowest overwritten word gives the library's depth: g_call_sp - lowest address.
 * Nothing else runs (no interrupts are enabled), so the painted area is otherwise untouched. */
#define PAINT_WORDS 1024u
#define PAINT 0xA5C3E1F7u
static volatile uint32_t g_call_sp;
#define RECORD_SP()                                                                                \
    do {                                                                                           \
        uint32_t sp_;                                                                              \
        __asm__ volatile("mov %0, sp" : "=r"(sp_));                                                \
        g_call_sp = sp_;                                                                           \
    } while (0)
static uint32_t __attribute__((noinline)) stack_used(void (*fn)(void))
{
    uint32_t sp, i, used = 0;
    volatile uint32_t *lo;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    lo = (volatile uint32_t *)(uintptr_t)(sp - 4u * PAINT_WORDS);
    for (i = 0; i < PAINT_WORDS; ++i) {
        lo[i] = PAINT;
    }
    fn();
    for (i = 0; i < PAINT_WORDS; ++i) {
        if (lo[i] != PAINT) {
            used = g_call_sp - (uint32_t)(uintptr_t)&lo[i];
            break;
        }
    }
    return used;
}

static void report_stack(const char *what, void (*fn)(void))
{
    printf("  %-44s stack used %4u bytes (measured below the call)\n", what,
           (unsigned)stack_used(fn));
}

/* ---- frame ---- */
#ifdef BENCH_HAVE_FRAME
static gk_frame_tx b_tx;
static gk_frame_rx b_rx;
static gk_can_frame b_frames[16];
static gk_frame_data b_data;

static void __attribute__((noinline)) frame_pack_loop(uint32_t n)
{
    uint32_t i;
    for (i = 0; i < n; ++i) {
        sink_i = (int)gk_frame_pack(&b_tx, GK_FRAME_TFG_RATE, GK_R(12.5), GK_R(-3.25), 0u,
                                    &b_frames[i & 15u]);
    }
}

static void __attribute__((noinline)) frame_unpack_loop(uint32_t n)
{
    uint32_t i;
    for (i = 0; i < n; ++i) {
        /* The 16 stored frames carry consecutive alive counters 0..15: every unpack is an
         * in-sequence frame (GK_E2E_OK), the normal receive path. */
        sink_i = (int)gk_frame_unpack(&b_rx, &b_frames[i & 15u], &b_data);
    }
}

static void __attribute__((noinline)) frame_pack_once(void)
{
    RECORD_SP();
    sink_i =
        (int)gk_frame_pack(&b_tx, GK_FRAME_TFG_RATE, GK_R(12.5), GK_R(-3.25), 0u, &b_frames[0]);
}
static void __attribute__((noinline)) frame_unpack_once(void)
{
    RECORD_SP();
    sink_i = (int)gk_frame_unpack(NULL, &b_frames[0], &b_data);
}

static void bench_frame(void)
{
    uint32_t i;
    int st = 0;
    gk_frame_tx_config tc;
    gk_frame_rx_config rc;
    st |= (int)gk_frame_tx_config_default(&tc);
    st |= (int)gk_frame_rx_config_default(&rc);
    rc.max_delta = 3u;
    st |= (int)gk_frame_tx_init(&b_tx, &tc);
    st |= (int)gk_frame_rx_init(&b_rx, &rc);
    for (i = 0; i < 16u; ++i) {
        st |=
            (int)gk_frame_pack(&b_tx, GK_FRAME_TFG_RATE, GK_R(12.5), GK_R(-3.25), 0u, &b_frames[i]);
    }
    report("frame pack (TFG rate frame, CRC-8)", frame_pack_loop, "");
    report_stack("frame pack", frame_pack_once);
    st |= (int)gk_frame_rx_reset(&b_rx);
    st |= (int)gk_frame_unpack(&b_rx, &b_frames[15], &b_data); /* prime: next expected is 0 */
    report("frame unpack (checks ID, DLC, CRC, counter)", frame_unpack_loop, "");
    report_stack("frame unpack", frame_unpack_once);
    sink_i = (int)b_rx.e2e;
    if (st != 0 || b_rx.e2e != GK_E2E_OK) {
        printf("  frame: unexpected status %d / seq %d\n", st, (int)b_rx.e2e);
        bench_failed = 1;
    }
}
#endif

/* ---- FM estimate ---- */
#ifdef BENCH_HAVE_FM
static gk_fm b_fm;
static gk_real b_wa, b_wb;

static void __attribute__((noinline)) fm_freqs_loop(uint32_t n)
{
    uint32_t i;
    gk_real r = 0, s = 0;
    for (i = 0; i < n; ++i) {
        sink_i = (int)gk_fm_rate_from_freqs(&b_fm, b_wa, b_wb, &r, &s);
    }
    sink_r = r + s;
}

static void __attribute__((noinline)) fm_split_loop(uint32_t n)
{
    uint32_t i;
    gk_real r = 0, s = 0;
    for (i = 0; i < n; ++i) {
        sink_i = (int)gk_fm_rate_from_split(&b_fm, b_wb - b_wa, &r, &s);
    }
    sink_r = r + s;
}

static void __attribute__((noinline)) fm_freqs_once(void)
{
    RECORD_SP();
    sink_i = (int)gk_fm_rate_from_freqs(&b_fm, b_wa, b_wb, &b_r, &b_s);
}
static void __attribute__((noinline)) fm_split_once(void)
{
    RECORD_SP();
    sink_i = (int)gk_fm_rate_from_split(&b_fm, b_wb - b_wa, &b_r, &b_s);
}

static void bench_fm(void)
{
    gk_fm_config c;
    gk_real r = 0, s = 0;
    int st;
    (void)gk_fm_config_default(&c);
    /* A mode-split device: 10.45 kHz drive, 10.14 kHz sense (rad/s), couplings ~2. */
    c.omega1 = GK_R(65650.0);
    c.omega2 = GK_R(63700.0);
    c.c1 = GK_R(1.99);
    c.c3 = GK_R(1.97);
    c.c2 = GK_R(-0.98);
    c.c4 = GK_R(-1.01);
    st = (int)gk_fm_init(&b_fm, &c);
    /* Frequencies of the model at 1000 rad/s: outside the dead zone of this mismatched device
     * (sensitivity ~1 there), so the estimate takes its normal GK_OK path. */
    st |= (int)gk_fm_forward(&b_fm, GK_R(1000.0), &b_wa, &b_wb);
    st |= (int)gk_fm_rate_from_freqs(&b_fm, b_wa, b_wb, &r, &s);
    if (st != 0) {
        printf("  fm: set-up status %d\n", st);
        bench_failed = 1;
        return;
    }
    report("FM estimate: gk_fm_rate_from_freqs (1000 rad/s)", fm_freqs_loop, "");
    report("FM estimate: gk_fm_rate_from_split", fm_split_loop, "");
    report_stack("gk_fm_rate_from_freqs", fm_freqs_once);
    report_stack("gk_fm_rate_from_split", fm_split_once);
}
#endif

/* ---- TFG demodulator ---- */
#ifdef BENCH_HAVE_TFG
static gk_tfg_demod b_dm;
static gk_real b_x[64];

static void __attribute__((noinline)) tfg_sample_loop(uint32_t n)
{
    uint32_t i;
    gk_real r = 0, q = 0;
    int ready = 0;
    for (i = 0; i < n; ++i) {
        sink_i = (int)gk_tfg_demod_sample(&b_dm, b_x[i & 63u], &r, &q, &ready);
    }
    sink_r = r + q + (gk_real)ready;
}

static int tfg_setup(uint32_t decim)
{
    gk_tfg_demod_config c;
    uint32_t i;
    (void)gk_tfg_demod_config_default(&c);
    c.fs_hz = GK_R(200000.0);
    c.f0_hz = GK_R(3125.0); /* 64 samples per period: b_x holds one whole period */
    c.cutoff_hz = GK_R(100.0);
    c.order = 4;
    c.decim = decim;
    for (i = 0; i < 64u; ++i) {
        b_x[i] = (gk_real)(0.5 * sin(2.0 * 3.14159265358979323846 * (double)i / 64.0));
    }
    return (int)gk_tfg_demod_init(&b_dm, &c);
}

static void bench_tfg_single(void);
static void bench_tfg_retune(void);

static void __attribute__((noinline)) tfg_sample_once(void)
{
    RECORD_SP();
    sink_i = (int)gk_tfg_demod_sample(&b_dm, b_x[0], &b_r, &b_q, &b_ready);
}

/* Block API: blocks of TFG_BLK samples, per input sample (slope over block calls / TFG_BLK).
 * fs = 200 kHz, f0 = 10 kHz (20 samples per carrier period), cutoff 100 Hz, order 4; the
 * table path with a work buffer (the mixing table of one phase period), the NCO path without. */
#define TFG_BLK 1024u
#define TFG_WORK_T 200u
enum { IN_REAL, IN_I16, IN_I32 };
static gk_real b_blk[TFG_BLK];
static int16_t b_blk16[TFG_BLK];
static int32_t b_blk32[TFG_BLK];
static gk_real b_rate[TFG_BLK], b_quad[TFG_BLK];
static gk_real b_work[GK_TFG_WORK_LEN(TFG_WORK_T, 1u)];
static gk_tfg_adc b_adc;
static int b_kind;

static int tfg_setup_cfg(uint32_t decim, int table, gk_real fc)
{
    gk_tfg_demod_config c;
    uint32_t i;
    (void)gk_tfg_demod_config_default(&c);
    c.fs_hz = GK_R(200000.0);
    c.f0_hz = GK_R(10000.0);
    c.cutoff_hz = fc;
    c.order = 4;
    c.decim = decim;
    if (table) {
        c.work = b_work;
        c.work_len = sizeof b_work / sizeof b_work[0];
    }
    for (i = 0; i < TFG_BLK; ++i) {
        double v = 0.5 * cos(2.0 * 3.14159265358979323846 * (double)i / 20.0 + 0.3);
        b_blk[i] = (gk_real)v;
        b_blk16[i] = (int16_t)(v * 30000.0);
        b_blk32[i] = (int32_t)(v * 4.0e6);
    }
    (void)gk_tfg_adc_default(&b_adc);
    b_adc.scale = GK_R(1.0) / GK_R(30000.0);
    b_adc.offset = GK_R(12.0);
    return (int)gk_tfg_demod_init(&b_dm, &c);
}

static void __attribute__((noinline)) tfg_block_loop(uint32_t n)
{
    uint32_t i;
    gk_tfg_demod_out o;
    o.rate = b_rate;
    o.quad = b_quad;
    o.cap = TFG_BLK;
    for (i = 0; i < n; ++i) {
        if (b_kind == IN_REAL)
            sink_i = (int)gk_tfg_demod_process(&b_dm, b_blk, TFG_BLK, &o);
        else if (b_kind == IN_I16)
            sink_i = (int)gk_tfg_demod_process_i16(&b_dm, b_blk16, TFG_BLK, &b_adc, &o);
        else
            sink_i = (int)gk_tfg_demod_process_i32(&b_dm, b_blk32, TFG_BLK, &b_adc, &o);
    }
    sink_r = b_rate[0];
}

static void __attribute__((noinline)) tfg_block_once(void)
{
    gk_tfg_demod_out o;
    o.rate = b_rate;
    o.quad = b_quad;
    o.cap = TFG_BLK;
    RECORD_SP();
    if (b_kind == IN_REAL)
        sink_i = (int)gk_tfg_demod_process(&b_dm, b_blk, TFG_BLK, &o);
    else
        sink_i = (int)gk_tfg_demod_process_i16(&b_dm, b_blk16, TFG_BLK, &b_adc, &o);
}

static void report_block(uint32_t decim, int table, int kind, int clip)
{
    static const char *const kname[2][3] = {
        {"", " int16 (no clip count)", " int32 (no clip count)"}, {"", " int16", " int32"}};
    char name[72];
    double g;
    int st = tfg_setup_cfg(decim, table, GK_R(100.0));
    gk_tfg_demod_path path = GK_TFG_PATH_NCO;
    (void)gk_tfg_demod_mode(&b_dm, &path);
    if (st != 0 || (table && path != GK_TFG_PATH_TABLE)) {
        printf("  tfg: block set-up failed for decim %u (status %d, path %d)\n", (unsigned)decim,
               st, (int)path);
        bench_failed = 1;
        return;
    }
    b_kind = kind;
    b_adc.count_clip = clip;
    /* 4 and 24 blocks of 1024 samples: exact to 80/(20*1024) instructions per sample */
    g = slope_n(tfg_block_loop, 4u, 24u) / (double)TFG_BLK;
    snprintf(name, sizeof name, "demod block%s per sample (order 4, decim %u%s)", kname[clip][kind],
             (unsigned)decim, table ? "" : ", NCO path");
    printf("  %-44s gross %8.2f  net %8.2f  %s\n", name, g, g,
           table ? "table path, blocks of 1024" : "no work buffer, blocks of 1024");
    printf("  demod block%s order 4 decim %u%s: %.2f instructions/sample\n", kname[clip][kind],
           (unsigned)decim, table ? "" : " (NCO path)", g);
}

/* Single-sample call with no output due: decim 200 (one output per 200 calls), the two
 * slope runs (10 and 150 calls) stay inside the first block, so no call completes an output. */
static void __attribute__((noinline)) tfg_sample_nout_loop(uint32_t n)
{
    uint32_t i;
    gk_real r = 0, q = 0;
    int ready = 0;
    for (i = 0; i < n; ++i) {
        sink_i = (int)gk_tfg_demod_sample(&b_dm, b_blk[i & 1023u], &r, &q, &ready);
    }
    sink_r = r + q + (gk_real)ready;
}

static void bench_tfg(void)
{
    uint32_t k;
    double g;
    static const uint32_t ds[3] = {1u, 10u, 20u};
    for (k = 0; k < 3u; ++k) {
        report_block(ds[k], 1, IN_REAL, 1);
    }
    for (k = 1; k < 3u; ++k) {
        report_block(ds[k], 1, IN_I16, 1);
        report_block(ds[k], 1, IN_I16, 0);
        report_block(ds[k], 1, IN_I32, 1);
        report_block(ds[k], 1, IN_I32, 0);
    }
    for (k = 1; k < 3u; ++k) {
        report_block(ds[k], 0, IN_REAL, 1);
    }
    (void)tfg_setup_cfg(20u, 1, GK_R(100.0));
    b_kind = IN_REAL;
    report_stack("gk_tfg_demod_process", tfg_block_once);
    (void)tfg_setup_cfg(20u, 1, GK_R(100.0));
    b_kind = IN_I16;
    report_stack("gk_tfg_demod_process_i16", tfg_block_once);
    if (tfg_setup_cfg(200u, 1, GK_R(40.0)) != 0) {
        printf("  tfg: set-up failed for decim 200\n");
        bench_failed = 1;
    } else {
        g = slope_n(tfg_sample_nout_loop, 10u, 150u);
        printf("  %-44s gross %8.1f  net %8.1f  %s\n", "demod sample, no output due (table path)",
               g, g - base_per_iter, "order 4, decim 200; exact to +-0.6");
    }
    bench_tfg_single();
    bench_tfg_retune();
}

/* Run-time retune (NCO path): alternately f0 - 1 Hz and f0 + 1 Hz, with and without a phase. */
static void __attribute__((noinline)) tfg_retune_loop(uint32_t n)
{
    uint32_t i;
    for (i = 0; i < n; ++i) {
        sink_i = (int)gk_tfg_demod_retune(&b_dm, (i & 1u) ? GK_R(10001.0) : GK_R(9999.0));
    }
}

static void __attribute__((noinline)) tfg_retune_phase_loop(uint32_t n)
{
    uint32_t i;
    for (i = 0; i < n; ++i) {
        sink_i = (int)gk_tfg_demod_retune_phase(&b_dm, (i & 1u) ? GK_R(10001.0) : GK_R(9999.0),
                                                (gk_real)(i & 63u) * GK_R(0.015625));
    }
}

static void __attribute__((noinline)) tfg_retune_phase_once(void)
{
    RECORD_SP();
    sink_i = (int)gk_tfg_demod_retune_phase(&b_dm, GK_R(10001.0), GK_R(0.25));
}

static void bench_tfg_retune(void)
{
    gk_tfg_demod_config c;
    (void)gk_tfg_demod_config_default(&c);
    c.fs_hz = GK_R(200000.0);
    c.f0_hz = GK_R(10000.0);
    c.order = 4;
    c.decim = 20u;
    c.retune_hz = GK_R(5.0);
    if (gk_tfg_demod_init(&b_dm, &c) != GK_OK) {
        printf("  tfg: set-up failed for the retune bench\n");
        bench_failed = 1;
        return;
    }
    report("demod retune (frequency)", tfg_retune_loop, "NCO path, f0 +- 1 Hz");
    report("demod retune_phase (frequency and phase)", tfg_retune_phase_loop,
           "NCO path, f0 +- 1 Hz");
    report_stack("gk_tfg_demod_retune_phase", tfg_retune_phase_once);
}

static void bench_tfg_single(void)
{
    int st = tfg_setup(1u);
    if (st != 0) {
        printf("  tfg: set-up failed for decim 1 (status %d)\n", st);
        bench_failed = 1;
        return;
    }
    report("demod input sample (order 4, decim 1)", tfg_sample_loop, "output every sample");
    report_stack("gk_tfg_demod_sample", tfg_sample_once);
    st = tfg_setup(10u);
    if (st != 0) {
        printf("  tfg: set-up failed for decim 10 (status %d)\n", st);
        bench_failed = 1;
        return;
    }
    report("demod input sample (order 4, decim 10)", tfg_sample_loop, "mean; output 1 in 10");
}
#endif

/* ---- FM mode-frequency tracker ---- */
#ifdef BENCH_HAVE_FM_TRACK
/* Both pickoffs carry a 6250 Hz tone at 200 kHz (two whole periods in 64 samples), so the
 * loops run locked at their guesses; each loop iteration processes one block of BT_BLK input
 * sample pairs (a multiple of D = 10, 20 and 40): the per-sample figure is the gross per-call slope
 * divided by BT_BLK (call and status handling included). */
#define BT_BLK 160u
static gk_fm_track b_ft;
static gk_real b_ftx[BT_BLK + 64u], b_fty[BT_BLK + 64u];
static gk_fm_track_out b_fto[BT_BLK];
static gk_fm_track_buf b_ftb;

static void __attribute__((noinline)) ft_block_loop(uint32_t n)
{
    uint32_t i;
    for (i = 0; i < n; ++i) {
        b_ftb.out = b_fto;
        b_ftb.cap = BT_BLK;
        sink_i = (int)gk_fm_track_process(&b_ft, b_ftx + ((i * BT_BLK) & 63u),
                                          b_fty + ((i * BT_BLK) & 63u), BT_BLK, &b_ftb);
    }
}

static void __attribute__((noinline)) ft_sample_loop(uint32_t n)
{
    uint32_t i;
    gk_fm_track_out o;
    int ready = 0;
    for (i = 0; i < n; ++i) {
        sink_i = (int)gk_fm_track_sample(&b_ft, b_ftx[i & 63u], b_fty[i & 63u], &o, &ready);
    }
    sink_r = o.f_hz[0] + (gk_real)ready;
}

static void __attribute__((noinline)) ft_block_once(void)
{
    RECORD_SP();
    b_ftb.out = b_fto;
    b_ftb.cap = BT_BLK;
    sink_i = (int)gk_fm_track_process(&b_ft, b_ftx, b_fty, BT_BLK, &b_ftb);
}

static int ft_setup(uint32_t decim)
{
    gk_fm_track_config c;
    uint32_t i;
    int st;
    (void)gk_fm_track_config_default(&c);
    c.fs_hz = GK_R(200000.0);
    c.f_hz[0] = GK_R(6250.0);
    c.f_hz[1] = GK_R(6250.0);
    c.bw_hz = GK_R(20.0);
    c.decim = decim;
    c.modes = 2u;
    for (i = 0; i < BT_BLK + 64u; ++i) {
        b_ftx[i] = (gk_real)(0.5 * sin(2.0 * 3.14159265358979323846 * (double)i / 32.0));
        b_fty[i] = (gk_real)(0.3 * cos(2.0 * 3.14159265358979323846 * (double)i / 32.0));
    }
    st = (int)gk_fm_track_init(&b_ft, &c);
    b_ftb.out = b_fto;
    b_ftb.cap = BT_BLK;
    /* settle: 0.5 s of input (lock is reached in ~0.02 s at 20 Hz) */
    for (i = 0; i < 625u && st >= 0; ++i) {
        b_ftb.out = b_fto;
        b_ftb.cap = BT_BLK;
        st = (int)gk_fm_track_process(&b_ft, b_ftx + ((i * BT_BLK) & 63u),
                                      b_fty + ((i * BT_BLK) & 63u), BT_BLK, &b_ftb);
    }
    return st;
}

static void bench_fm_track(void)
{
    static const uint32_t decims[3] = {10u, 20u, 40u};
    char line[96];
    uint32_t k;
    for (k = 0; k < 3u; ++k) {
        const uint32_t D = decims[k];
        double g;
        int st = ft_setup(D);
        if (st != 0) {
            printf("  fm_track: set-up failed for decim %u (status %d, 0 = locked)\n", (unsigned)D,
                   st);
            bench_failed = 1;
            return;
        }
        g = slope(ft_block_loop);
        snprintf(line, sizeof line, "FM tracker, 2 modes, decim %u, %u-sample block", (unsigned)D,
                 (unsigned)BT_BLK);
        printf("  %-44s gross %8.1f  per input sample %6.2f  (target <= 30)\n", line, g,
               g / (double)BT_BLK);
        /* the same figure per input sample, in the budget checker's form */
        snprintf(line, sizeof line, "FM tracker per input sample (2 modes, decim %u)", (unsigned)D);
        printf("  %-44s gross %8.2f  net %8.2f  %u-sample blocks\n", line, g / (double)BT_BLK,
               g / (double)BT_BLK, (unsigned)BT_BLK);
        if (k == 0u) {
            report("FM tracker, 2 modes, decim 10, sample call", ft_sample_loop, "mean per sample");
            report_stack("gk_fm_track_process", ft_block_once);
        }
    }
    printf("  FM tracker: sizeof(gk_fm_track) = %u bytes\n", (unsigned)sizeof(gk_fm_track));
}
#endif

/* ---- CVG propagator ---- */
#ifdef BENCH_HAVE_CVG
static gk_cvg b_cvg;
static gk_real b_h;

static void __attribute__((noinline)) cvg_b0_loop(uint32_t n)
{
    uint32_t i;
    for (i = 0; i < n; ++i) {
        sink_i = (int)gk_cvg_step(&b_cvg, b_h, GK_R(0.01));
    }
}

static void __attribute__((noinline)) cvg_b1_loop(uint32_t n)
{
    uint32_t i;
    /* Alternating up/down ramps, each starting at the current rate (no rate step). */
    for (i = 0; i < n; ++i) {
        if (i & 1u) {
            sink_i = (int)gk_cvg_step_linear(&b_cvg, b_h, GK_R(0.011), GK_R(0.01));
        } else {
            sink_i = (int)gk_cvg_step_linear(&b_cvg, b_h, GK_R(0.01), GK_R(0.011));
        }
    }
}

static void __attribute__((noinline)) cvg_b0_once(void)
{
    RECORD_SP();
    sink_i = (int)gk_cvg_step(&b_cvg, b_h, GK_R(0.01));
}

static void __attribute__((noinline)) cvg_b1_once(void)
{
    RECORD_SP();
    sink_i = (int)gk_cvg_step_linear(&b_cvg, b_h, GK_R(0.01), GK_R(0.011));
}

static int cvg_setup(void)
{
    gk_cvg_config c;
    /* standing wave of unit amplitude along x1, rate 0.01 (dimensionless, omega = 2.68) */
    static const gk_real x0[4] = {GK_R(1.0), GK_R(0.0), GK_R(0.0), GK_R(0.0)};
    int st = (int)gk_cvg_config_default(&c);
    st |= (int)gk_cvg_init(&b_cvg, &c);
    st |= (int)gk_cvg_set_state(&b_cvg, GK_R(0.0), x0, GK_R(0.01));
    return st;
}

static void cvg_case(const char *what, bench_fn fn, void (*once)(void), gk_real h)
{
    gk_cvg_info info;
    char line[96];
    int st;
    b_h = h;
    if (cvg_setup() != 0) {
        printf("  cvg: set-up failed\n");
        bench_failed = 1;
        return;
    }
    fn(2u);
    st = sink_i;
    (void)gk_cvg_last_info(&b_cvg, &info);
    snprintf(line, sizeof line, "%s h=%.2f", what, (double)h);
    report(line, fn, "");
    printf("      method %u (%s), %u Taylor sub-steps, status %d\n", (unsigned)info.method,
           info.method == GK_CVG_M_TRIG     ? "cos/sin"
           : info.method == GK_CVG_M_HYP    ? "cosh/sinh"
           : info.method == GK_CVG_M_SERIES ? "even series"
           : info.method == GK_CVG_M_TAYLOR ? "Taylor"
           : info.method == GK_CVG_M_WKB    ? "WKB"
           : info.method == GK_CVG_M_HYBRID ? "Taylor + WKB"
                                            : "?",
           info.substeps, st);
    if (st < 0) {
        bench_failed = 1;
    }
    report_stack(line, once);
}

/* B1 over the regime map of the WCET contract (tools/docs/cvg-c.md), one call per cell: mid rate
 * 0.5/0.99/1/2 Wc or a segment starting/ending at Wc, |c|/w^2 1e-9..10 (both signs), h*w
 * 1e-3..1000 (float: ..100), solutions up to e^650 (float e^80). Per call: the slope of
 * (set_state + step) minus that of set_state alone. B0 = the median gk_cvg_step over h*w
 * 0.1..100. Instruction counts (QEMU -icount), not cycles. */
static gk_real m_h, m_w0, m_w1;
static const gk_real m_x0[4] = {GK_R(1.0), GK_R(0.0), GK_R(0.0), GK_R(0.0)};
static float m_b1[760];
static float m_b0[48];

static void __attribute__((noinline)) cvg_cell1_loop(uint32_t n)
{
    uint32_t i;
    for (i = 0; i < n; ++i) {
        sink_i = (int)gk_cvg_set_state(&b_cvg, GK_R(0.0), m_x0, m_w0);
        sink_i = (int)gk_cvg_step_linear(&b_cvg, m_h, m_w0, m_w1);
    }
}

static void __attribute__((noinline)) cvg_cell0_loop(uint32_t n)
{
    uint32_t i;
    for (i = 0; i < n; ++i) {
        sink_i = (int)gk_cvg_set_state(&b_cvg, GK_R(0.0), m_x0, m_w0);
        sink_i = (int)gk_cvg_step(&b_cvg, m_h, m_w0);
    }
}

static void __attribute__((noinline)) cvg_set_loop(uint32_t n)
{
    uint32_t i;
    for (i = 0; i < n; ++i) sink_i = (int)gk_cvg_set_state(&b_cvg, GK_R(0.0), m_x0, m_w0);
}

static float median_f(float *v, unsigned n)
{
    unsigned i, j;
    for (i = 1; i < n; i++) { /* insertion sort */
        float x = v[i];
        for (j = i; j > 0 && v[j - 1] > x; j--) v[j] = v[j - 1];
        v[j] = x;
    }
    return n ? (n & 1u ? v[n / 2] : 0.5f * (v[n / 2 - 1] + v[n / 2])) : 0.0f;
}

static void cvg_regime_map(void)
{
    static const double mids[4] = {0.5, 0.99, 1.0, 2.0};
    static const double acs[9] = {1e-9, 1e-6, 1e-4, 1e-3, 1e-2, 3e-2, 0.1, 1.0, 10.0};
    static const double hws[7] = {1e-3, 1e-2, 0.1, 1.0, 10.0, 100.0, 1000.0};
    static const double h0s[7] = {0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0};
    static const double f0s[6] = {0.1, 0.5, 0.9, 0.99, 1.01, 1.5};
    static const char *rn[6] = {"below", "near", "across", "above", "start", "end"};
    const double om = 6.0 / sqrt(5.0), wc = om / 0.6, kap = 0.36;
    const double gmax = sizeof(gk_real) == sizeof(float) ? 80.0 : 650.0;
    const unsigned nh = sizeof(gk_real) == sizeof(float) ? 6u : 7u;
    unsigned ir, ic, ih, sg, n1 = 0u, n1m = 0u, n0 = 0u, wi = 0u;
    double base, worst = 0.0, B0, med, wcell[3] = {0.0, 0.0, 0.0};
    if (cvg_setup() != 0) {
        printf("  cvg: set-up failed\n");
        bench_failed = 1;
        return;
    }
    m_w0 = GK_R(0.0);
    base = slope_n(cvg_set_loop, 1u, 3u);
    for (ih = 0; ih < 7; ih++)
        for (ic = 0; ic < 6; ic++) {
            m_h = (gk_real)(h0s[ih] / om);
            m_w0 = (gk_real)(f0s[ic] * wc);
            m_b0[n0++] = (float)(slope_n(cvg_cell0_loop, 1u, 3u) - base);
        }
    for (ir = 0; ir < 6; ir++)
        for (ih = 0; ih < nh; ih++)
            for (ic = 0; ic < 9; ic++)
                for (sg = 0; sg < 2; sg++) {
                    double h = hws[ih] / om, c = (sg ? -1.0 : 1.0) * acs[ic] * om * om, w0;
                    double grow = 0.0, ins;
                    int k;
                    w0 = ir < 4 ? mids[ir] * wc - 0.5 * c * h : (ir == 4 ? wc : wc - c * h);
                    for (k = 0; k < 200; k++) {
                        double w = w0 + c * h * (k + 0.5) / 200.0, q = om * om - kap * w * w;
                        if (q < 0.0) grow += sqrt(-q) * h / 200.0;
                    }
                    m_h = (gk_real)h;
                    m_w0 = (gk_real)w0;
                    m_w1 = (gk_real)(w0 + c * h);
                    if (grow > gmax || m_w0 == m_w1 || n1 >= 760u) continue;
                    cvg_cell1_loop(1u);
                    if (sink_i != (int)GK_OK) {
                        printf("  cvg regime map: status %d at %s c/w^2=%g h*w=%g\n", sink_i,
                               rn[ir], (sg ? -1.0 : 1.0) * acs[ic], hws[ih]);
                        bench_failed = 1;
                        continue;
                    }
                    ins = slope_n(cvg_cell1_loop, 1u, 3u) - base;
                    if (ins > worst) {
                        worst = ins;
                        wi = ir;
                        wcell[0] = (sg ? -1.0 : 1.0) * acs[ic];
                        wcell[1] = hws[ih];
                    }
                    if (hws[ih] >= 0.1 && hws[ih] <= 100.0) m_b1[n1m++] = (float)ins;
                    n1++;
                }
    B0 = median_f(m_b0, n0);
    med = median_f(m_b1, n1m);
    printf("  cvg B1 regime map: %u cells (%s build)\n", n1,
           sizeof(gk_real) == sizeof(float) ? "float" : "double");
    printf("  cvg B1 worst case: %.0f instructions (B0 %.0f), ratio %.1f, at %s c/w^2=%g h*w=%g\n",
           worst, B0, worst / B0, rn[wi], wcell[0], wcell[1]);
    printf("  cvg B1 median over h*w 0.1..100: %.0f instructions (B0 %.0f), ratio %.2f\n", med, B0,
           med / B0);
}

static void bench_cvg(void)
{
    cvg_regime_map();
    cvg_case("CVG B0 segment (constant rate)", cvg_b0_loop, cvg_b0_once, GK_R(0.1));
    cvg_case("CVG B0 segment (constant rate)", cvg_b0_loop, cvg_b0_once, GK_R(0.05));
    cvg_case("CVG B1 segment (linear rate)", cvg_b1_loop, cvg_b1_once, GK_R(0.1));
    cvg_case("CVG B1 segment (linear rate)", cvg_b1_loop, cvg_b1_once, GK_R(1.0));
    cvg_case("CVG B1 segment (linear rate)", cvg_b1_loop, cvg_b1_once, GK_R(10.0));
}
#endif

int main(void)
{
    double cal;
    T0_CTRL = 0u;
    T0_RELOAD = 0xFFFFFFFFu;
    T0_VALUE = 0xFFFFFFFFu;
    T0_CTRL = 1u; /* enable, no interrupt */

    printf("gyrokit instruction counts (%s, gk_real = %s, library -Os)\n",
#if defined(__ARM_FP) && (__ARM_FP & 8)
           "FPU with double precision",
#else
           "FPU single precision only",
#endif
           GK_REAL_NAME);
    /* 2 x 10^6 iterations: one tick of quantisation is 2e-5 instructions per iteration. */
    cal = slope_n(cal_loop, 10000u, 1010000u);
    printf("  calibration: 2-instruction loop measures %.5f instructions/iteration %s\n", cal,
           (cal > 1.9999 && cal < 2.0001) ? "(ok)" : "(WRONG: run under -icount shift=0)");
    if (!(cal > 1.9999 && cal < 2.0001)) {
        return 1;
    }
    base_per_iter = slope(base_loop);
    printf("  baseline: loop + call/return of an empty function = %.2f instructions\n",
           base_per_iter);
    printf("  per call (slope over %u calls; exact to +-%.2f instructions):\n", (unsigned)(N2 - N1),
           80.0 / (double)(N2 - N1));
#ifdef BENCH_HAVE_CVG
    bench_cvg();
#else
    printf("  CVG B0/B1 segment: not measured (include/gyrokit/cvg.h absent)\n");
#endif
#ifdef BENCH_HAVE_TFG
    bench_tfg();
#else
    printf("  demodulator: not measured (include/gyrokit/tfg.h absent)\n");
#endif
#ifdef BENCH_HAVE_FM
    bench_fm();
#else
    printf("  FM estimate: not measured (include/gyrokit/fm.h absent)\n");
#endif
#ifdef BENCH_HAVE_FM_TRACK
    bench_fm_track();
#else
    printf("  FM tracker: not measured (include/gyrokit/fm_track.h absent)\n");
#endif
#ifdef BENCH_HAVE_FRAME
    bench_frame();
#else
    printf("  frame pack/unpack: not measured (include/gyrokit/frame.h absent)\n");
#endif
    return bench_failed;
}
