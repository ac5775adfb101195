/*
 * app_main.c - reference firmware application of the TFG sense channel (make target-app).
 *
 * Runs the sense channel the way a gyro firmware does, on the emulated mps2-an386 board
 * (Cortex-M4F, float build of the library):
 *
 *   ADC -> DMA (circular buffer of two halves) -> half/full-transfer interrupt
 *       -> gk_tfg_demod_process_i16() on the completed half (table path, 1 kHz outputs)
 *       -> one CAN frame per output (pack_rate_frame(), the only frame-codec call site)
 *       -> TX ring (single producer: the interrupt; single consumer: the main loop)
 *   main loop: drains the TX ring into a candump -L log on the host (semihosting).
 *
 * Linearised channel (the record's per-gyro readouts dC_L, dC_R, a second 2-channel converter
 * on the same DMA events): each sample pair -> gk_tfg_cap_linearize() (inverse of the
 * parallel-plate model of both gyros, eqs. A1-A2, by its fast path fitted at init over the
 * converter's whole range) -> gk_tfg_demod_process() (a second
 * instance, table path) -> one text line per output (REC_LIN_LOG), compared on the host with
 * the same pipeline. Its cost is counted and printed apart from the main channel's.
 *
 * The ADC is the record written by gen_record.py (gyrosim's TFG plant model with a sense-axis
 * vibration burst, quantised to int16); the "DMA" copies it from the host file (semihosting)
 * into the half that the "interrupt" is not using, then raises the half-complete event, which
 * the main loop dispatches to the handler as an interrupt would (this emulation has no ADC or
 * DMA peripheral; the handler's code is what a real DMA ISR runs).
 *
 * CPU budget: the instructions of every handler invocation are counted with the CMSDK timer
 * under qemu -icount shift=0 (1 ns of virtual time per instruction, 40 instructions per timer
 * tick at 25 MHz), and printed as instructions per second of signal and the load this is on a
 * 168 MHz Cortex-M4 at one instruction per cycle.
 *
 * Files (host paths relative to the emulator's working directory, set at build time):
 * APP_RECORD (the int16 record) in, APP_LOG (the candump -L log) out.
 */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "gyrokit/frame.h"
#include "gyrokit/tfg.h"
#include "record.h"

#define T0_CTRL (*(volatile uint32_t *)0x40000000u)
#define T0_VALUE (*(volatile uint32_t *)0x40000004u)
#define T0_RELOAD (*(volatile uint32_t *)0x40000008u)
#define INSN_PER_TICK 40u

#define DECIM 200u                       /* 200 kHz -> 1 kHz outputs (10 carrier periods) */
#define HALF 1000u                       /* DMA half buffer: 5 ms, 5 outputs */
#define OUT_PER_HALF (HALF / DECIM)
#define RING 64u                         /* TX ring, power of two */
#define TAB_T 200u                       /* mixing-table period: lcm(DECIM, fs/f0 = 20) */

/* ---- state shared by the interrupt and the main loop ---- */
static int16_t dma_buf[2][HALF];         /* written by the DMA, read by the ISR */
static gk_can_frame tx_ring[RING];
static volatile uint32_t tx_head;        /* written by the ISR only */
static volatile uint32_t tx_tail;        /* written by the main loop only */
static volatile uint32_t tx_dropped;

/* ---- the linearised channel ---- */
static int16_t dma_lr[2][2u * HALF];     /* interleaved L, R codes */
static gk_real lin_x[HALF];              /* linearised samples of one half */
static gk_tfg_demod demod_lin;
static gk_real demod_lin_work[GK_TFG_WORK_LEN(TAB_T, DECIM)];
static gk_tfg_cap cap;
#define LIN_RING (4u * OUT_PER_HALF) /* outputs of the linearised channel, whole halves */
static gk_real lin_rate[LIN_RING], lin_quad[LIN_RING];
static volatile uint32_t lin_head;       /* written by the ISR only */
static uint32_t lin_errors;
static uint64_t lin_insns;

/* ---- state of the ISR only ---- */
static gk_tfg_demod demod;
static gk_real demod_work[GK_TFG_WORK_LEN(TAB_T, DECIM)];
static gk_tfg_adc adc;
static gk_frame_tx ftx;
static uint32_t n_out_total, n_clip_total, n_errors;
static uint64_t isr_insns;

static uint32_t ticks(void) { return T0_VALUE; }

/* The one place that knows the frame codec: a rate frame from one demodulator output. */
static gk_status pack_rate_frame(gk_real rate_dps, gk_real quad_dps, int not_settled,
                                 gk_can_frame *out)
{
    const uint8_t flags = not_settled ? (uint8_t)GK_FRAME_FLAG_WARN : (uint8_t)0u;
    return gk_frame_pack(&ftx, GK_FRAME_TFG_RATE, rate_dps, quad_dps, flags, out);
}

static void ring_push(const gk_can_frame *f)
{
    const uint32_t h = tx_head;
    if (h - tx_tail >= RING) {
        tx_dropped++;
        return;
    }
    tx_ring[h & (RING - 1u)] = *f;
    tx_head = h + 1u; /* publish after the frame is written */
}

/* DMA half/full-transfer interrupt: demodulate the completed half, queue its frames. */
static void dma_half_isr(unsigned half)
{
    const uint32_t t0 = ticks();
    gk_real rate[OUT_PER_HALF], quad[OUT_PER_HALF];
    gk_tfg_demod_out out;
    gk_status st;
    size_t k;
    out.rate = rate;
    out.quad = quad;
    out.cap = OUT_PER_HALF;
    st = gk_tfg_demod_process_i16(&demod, dma_buf[half], HALF, &adc, &out);
    if (st != GK_OK && st != GK_W_NOT_SETTLED) n_errors++;
    for (k = 0; k < out.n_out; k++) {
        gk_can_frame f;
        if (pack_rate_frame(rate[k], quad[k], k < out.settled_from, &f) >= GK_OK) ring_push(&f);
        else n_errors++;
    }
    n_out_total += (uint32_t)out.n_out;
    n_clip_total += (uint32_t)out.n_clip;
    isr_insns += (uint64_t)(uint32_t)(t0 - ticks()) * INSN_PER_TICK;
}

/* The same DMA event for the per-gyro channels: linearise each sample pair, demodulate. */
static void dma_half_isr_lin(unsigned half)
{
    const uint32_t t0 = ticks();
    const int16_t *c = dma_lr[half];
    gk_tfg_demod_out out;
    gk_status st;
    size_t j;
    for (j = 0; j < HALF; j++) {
        const gk_real l = (gk_real)REC_LR_LSB * ((gk_real)c[2u * j] - (gk_real)REC_LR_OFFSET);
        const gk_real r = (gk_real)REC_LR_LSB * ((gk_real)c[2u * j + 1u] - (gk_real)REC_LR_OFFSET);
        if (gk_tfg_cap_linearize(&cap, l, r, &lin_x[j]) != GK_OK) {
            lin_x[j] = (gk_real)0.0;
            lin_errors++;
        }
    }
    out.rate = &lin_rate[lin_head % LIN_RING];
    out.quad = &lin_quad[lin_head % LIN_RING];
    out.cap = OUT_PER_HALF; /* whole halves: never wraps inside one */
    st = gk_tfg_demod_process(&demod_lin, lin_x, HALF, &out);
    if (st != GK_OK && st != GK_W_NOT_SETTLED) lin_errors++;
    lin_head += (uint32_t)out.n_out;
    lin_insns += (uint64_t)(uint32_t)(t0 - ticks()) * INSN_PER_TICK;
}

/* Main loop side: one frame as a candump -L line; the time stamp is the output's time. */
static void log_frame(FILE *f, const gk_can_frame *fr, uint32_t k)
{
    const double t = (double)(k + 1u) * (double)DECIM / REC_FS_HZ;
    unsigned i;
    fprintf(f, "(%.6f) can0 %03X#", t, (unsigned)fr->id);
    for (i = 0; i < fr->dlc; i++) fprintf(f, "%02X", fr->data[i]);
    fputc('\n', f);
}

static int setup(void)
{
    gk_tfg_demod_config c;
    gk_frame_tx_config fc;
    gk_real atten = 0;
    gk_tfg_demod_path path = GK_TFG_PATH_NCO;
    gk_status st;
    (void)gk_tfg_demod_config_default(&c);
    c.fs_hz = (gk_real)REC_FS_HZ;
    c.f0_hz = (gk_real)REC_F0_HZ;
    c.phase_rad = (gk_real)REC_PHASE_RAD;
    c.cutoff_hz = (gk_real)100.0;
    c.order = 4;
    c.decim = DECIM;
    c.scale = (gk_real)REC_SCALE;
    c.work = demod_work;
    c.work_len = sizeof demod_work / sizeof demod_work[0];
    st = gk_tfg_demod_alias_check(&c, &atten);
    printf("app_tfg: demodulator fs %.0f Hz, f0 %.0f Hz, decim %u, cutoff 100 Hz, order 4: "
           "alias rejection %.2f dB (%s)\n", (double)c.fs_hz, (double)c.f0_hz, (unsigned)DECIM,
           (double)atten, gk_status_str(st));
    st = gk_tfg_demod_init(&demod, &c);
    if (st != GK_OK) return (int)st;
    (void)gk_tfg_demod_mode(&demod, &path);
    {
        /* FNV-1a of the mixing table (computed at init without libm), for the host comparison */
        const uint8_t *b = (const uint8_t *)demod_work;
        uint32_t h = 2166136261u;
        size_t i;
        for (i = 0; i < sizeof demod_work; i++) h = (h ^ b[i]) * 16777619u;
        printf("app_tfg: %s path, work buffer %u B, instance %u B, table hash %08x\n",
               path == GK_TFG_PATH_TABLE ? "table" : "NCO", (unsigned)sizeof demod_work,
               (unsigned)sizeof demod, (unsigned)h);
    }
    (void)gk_tfg_adc_default(&adc);
    adc.scale = (gk_real)REC_ADC_LSB;
    adc.offset = (gk_real)REC_ADC_OFFSET;
    (void)gk_frame_tx_config_default(&fc);
    st = gk_frame_tx_init(&ftx, &fc);
    if (st != GK_OK) return (int)st;
    {
        /* the linearised channel: capacitance model of the record's sensor, its calibration */
        gk_tfg_cap_config cc;
        (void)gk_tfg_cap_config_default(&cc);
        cc.eps_as = (gk_real)REC_EPS_AS;
        cc.d1_m = (gk_real)REC_D1_M;
        cc.d2_m = (gk_real)REC_D2_M;
        st = gk_tfg_cap_init(&cap, &cc);
        if (st != GK_OK) return (int)st;
        {
            /* fast path over the converter's whole range: the largest |v|/d1 of a code,
             * exact inverse of the end codes, 1 % margin (a readout is never outside it,
             * so every sample costs the fast path's fixed count) */
            gk_real v_lo, v_hi, xm;
            st = gk_tfg_cap_invert(
                &cap, (gk_real)REC_LR_LSB * ((gk_real)INT16_MIN - (gk_real)REC_LR_OFFSET), &v_lo);
            if (st != GK_OK) return (int)st;
            st = gk_tfg_cap_invert(
                &cap, (gk_real)REC_LR_LSB * ((gk_real)INT16_MAX - (gk_real)REC_LR_OFFSET), &v_hi);
            if (st != GK_OK) return (int)st;
            xm = (-v_lo > v_hi ? -v_lo : v_hi) / cc.d1_m * (gk_real)1.01;
            cc.fast_range = xm < (gk_real)GK_TFG_CAP_FAST_RANGE_DEFAULT
                                ? xm
                                : (gk_real)GK_TFG_CAP_FAST_RANGE_DEFAULT;
            st = gk_tfg_cap_init(&cap, &cc);
            if (st != GK_OK) return (int)st;
        }
        c.phase_rad = (gk_real)REC_LIN_PHASE_RAD;
        c.scale = (gk_real)REC_LIN_SCALE;
        c.work = demod_lin_work;
        c.work_len = sizeof demod_lin_work / sizeof demod_lin_work[0];
        st = gk_tfg_demod_init(&demod_lin, &c);
    }
    return (int)st;
}

int main(int argc, char **argv)
{
    FILE *in, *log, *in_lr, *lin_log;
    uint32_t n_done = 0, n_logged = 0, n_lin = 0;
    unsigned half = 0;
    int st;
    (void)argc;
    (void)argv;
    in = fopen(APP_RECORD, "rb");
    log = fopen(APP_LOG, "w");
    in_lr = fopen(REC_LR_PATH, "rb");
    lin_log = fopen(REC_LIN_LOG, "w");
    if (!in || !log || !in_lr || !lin_log) {
        printf("app_tfg: cannot open %s, %s, %s or %s\n", APP_RECORD, APP_LOG, REC_LR_PATH,
               REC_LIN_LOG);
        return 2;
    }
    T0_RELOAD = 0xFFFFFFFFu;
    T0_VALUE = 0xFFFFFFFFu;
    T0_CTRL = 1u;
    st = setup();
    if (st != 0) {
        printf("app_tfg: set-up failed (status %d)\n", st);
        return 1;
    }
    while (n_done < REC_N) {
        /* DMA: fill the next half (the ISR owns the other one), then its interrupt */
        const size_t got = fread(dma_buf[half], sizeof(int16_t), HALF, in);
        const size_t got_lr = fread(dma_lr[half], sizeof(int16_t), 2u * HALF, in_lr);
        if (got != HALF || got_lr != 2u * HALF) break;
        n_done += HALF;
        dma_half_isr(half);
        dma_half_isr_lin(half);
        half ^= 1u;
        /* main loop: drain the TX ring */
        while (tx_tail != tx_head) {
            log_frame(log, &tx_ring[tx_tail & (RING - 1u)], n_logged++);
            tx_tail = tx_tail + 1u;
        }
        while (n_lin != lin_head) {
            fprintf(lin_log, "%u %.9e %.9e\n", (unsigned)n_lin,
                    (double)lin_rate[n_lin % LIN_RING], (double)lin_quad[n_lin % LIN_RING]);
            n_lin++;
        }
    }
    fclose(in);
    fclose(log);
    fclose(in_lr);
    fclose(lin_log);
    {
        const double secs = (double)n_done / REC_FS_HZ;
        const double ips = (double)isr_insns / secs;
        printf("app_tfg: %u samples (%.3f s), %u outputs, %u frames logged, %u dropped, "
               "%u clipped codes, %u errors\n", (unsigned)n_done, secs, (unsigned)n_out_total,
               (unsigned)n_logged, (unsigned)tx_dropped, (unsigned)n_clip_total,
               (unsigned)n_errors);
        printf("app_tfg: CPU budget: %.0f instructions in the DMA handler (demodulation + frame "
               "packing) = %.1f instructions per input sample = %.3e instructions per second "
               "of signal\n", (double)isr_insns, (double)isr_insns / (double)n_done, ips);
        printf("app_tfg: load on a 168 MHz Cortex-M4 at one instruction per cycle (assumed): "
               "%.2f %%\n", 100.0 * ips / 168e6);
        printf("app_tfg: linearised channel: %u outputs, %u errors, %.1f instructions per input "
               "sample (capacitance inverse of both gyros + demodulation) = %.3e instructions "
               "per second of signal, load %.1f %% on the same 168 MHz Cortex-M4\n",
               (unsigned)n_lin, (unsigned)lin_errors, (double)lin_insns / (double)n_done,
               (double)lin_insns / secs, 100.0 * (double)lin_insns / secs / 168e6);
    }
    return (n_errors || lin_errors || tx_dropped || n_done != REC_N || n_lin != n_out_total) ? 1
                                                                                               : 0;
}
