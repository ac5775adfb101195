/* cmd_can_stream.c - `gyrokit can-stream`: the C-only firmware path onto Linux SocketCAN.
 *
 *   gyrokit can-stream --channel IF [--model tfg|load] [--rate-hz R] [--duration S] [--fast]
 *                      [--rate-dps X]
 *   gyrokit can-stream --channel IF --receive [--count N] [--timeout S]
 *
 * tfg: a synthetic TFG sense signal x[n] = X cos(2 pi f0 n/fs) + Q sin(2 pi f0 n/fs)
 *      (fs = 50 kHz, f0 = 10 kHz, X = --rate-dps, Q = 2.5) goes through the C demodulator
 *      (100 Hz 4th order, scale 1, so rate = X deg/s, quad = Q deg/s once settled); every
 *      fs/R samples the latest output is packed as GK_TFG_RATE, a status frame at 10 Hz.
 * load: R frames/s of every frame type (values from a fixed LCG), sent in 1 ms batches.
 * --receive: counts frames with the C receiver (gk_frame_unpack*: ID, DLC, CRC, counter;
 *      with --period ID=MS also the deadlines, gk_frame_rx_tick, at each frame's kernel
 *      receive time, SO_TIMESTAMP) and reports the kernel's receive-queue drops (SO_RXQ_OVFL;
 *      any drop fails). --rcvbuf BYTES and --slow-us US (sleep after each read) make a slow
 *      receiver for tests.
 * Exit: 0 ok, 2 usage, 3 socket error or (receive) a lost/repeated/reordered/corrupt frame
 * or fewer than N frames.
 */
#define _GNU_SOURCE 1 /* SO_RCVBUFFORCE, sendmmsg/recvmmsg in the SocketCAN port */
#include <errno.h>
#include <stdlib.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "cli_util.h"
#include "gyrokit/frame.h"
#include "gyrokit/tfg.h"

/* The SocketCAN port is compiled as part of this subcommand (no separate build rule). */
#include "../linux/gk_socketcan.c"

#define CMD "can-stream"
#define FS_HZ 50000L
#define F0_HZ 10000.0

static void help(void)
{
    gk_cli_printf(
        "usage: gyrokit can-stream --channel IF [--model tfg|load] [--rate-hz R]\n"
        "                          [--duration S] [--fast] [--rate-dps X]\n"
        "       gyrokit can-stream --channel IF --receive [--count N] [--timeout S]\n"
        "                          [--period ID=MS]...\n"
        "\n"
        "Sends gyrokit frames (C frame codec) on a SocketCAN interface, or receives and\n"
        "checks them (ID, DLC, E2E profile 2 CRC and counter, deadlines) with the C receiver.\n"
        "  --model tfg   synthetic sense signal through the C TFG demodulator (default)\n"
        "  --model load  R frames/s of every frame type\n"
        "  --rate-hz R   frame rate (tfg: must divide 50000; default 1000; load: 1..20000)\n"
        "  --duration S  seconds (default 1)      --fast  do not pace in real time\n"
        "  --rate-dps X  tfg input rate amplitude (default 100)\n"
        "  --count N     receive: stop after N frames   --timeout S  idle timeout (2 s)\n"
        "  --period ID=MS  receive: expected period of frame ID (e.g. 0x110=1); a missed\n"
        "                deadline (1.5 periods without a new frame) is reported and fails\n"
        "  --rcvbuf B    receive: socket receive buffer, bytes (default 8 MiB)\n"
        "  --slow-us US  receive: sleep US microseconds after each read (a slow receiver)\n"
        "  -h, --help    this text                      --version  version and real type\n"
        "Receive reports the frames the kernel dropped from a full receive queue\n"
        "(SO_RXQ_OVFL, 'kernel-drops'). Options also take the form --opt=value.\n"
        "Exit: 0 ok, 2 usage, 3 socket error, (receive) a lost/repeated/wrong-sequence/\n"
        "corrupt frame, a missed deadline, a kernel drop or fewer than N frames, or output\n"
        "that could not be written.\n");
}

static void sleep_until(double t)
{
    double now = gk_socketcan_now();
    if (t > now) {
        struct timespec ts;
        double d = t - now;
        ts.tv_sec = (time_t)d;
        ts.tv_nsec = (long)((d - (double)ts.tv_sec) * 1e9);
        nanosleep(&ts, NULL);
    }
}

static int send_frame(gk_socketcan *s, const gk_can_frame *f, unsigned long *sent)
{
    int r = gk_socketcan_send(s, f, 2000);
    if (r != 0) {
        fprintf(stderr, "gyrokit %s: send failed: %s\n", CMD, strerror(-r));
        return GK_EXIT_INPUT;
    }
    (*sent)++;
    return 0;
}

static gk_real g_x[FS_HZ];
static gk_real g_rate[FS_HZ];
static gk_real g_quad[FS_HZ];

static int run_tfg(gk_socketcan *s, long rate_hz, double duration, int fast, double x_amp,
                   unsigned long *sent)
{
    gk_tfg_demod d;
    gk_tfg_demod_config cfg;
    gk_frame_tx tx;
    gk_frame_tx_config tc;
    gk_frame_status st;
    gk_can_frame f;
    long block = FS_HZ / rate_hz, k, n_ticks = (long)(duration * (double)rate_hz + 0.5);
    long status_every = rate_hz >= 10 ? rate_hz / 10 : 1;
    unsigned long long n = 0;
    double t0 = gk_socketcan_now();
    gk_tfg_demod_config_default(&cfg);
    cfg.fs_hz = (gk_real)FS_HZ;
    cfg.f0_hz = (gk_real)F0_HZ;
    gk_frame_tx_config_default(&tc);
    if (gk_tfg_demod_init(&d, &cfg) != GK_OK || gk_frame_tx_init(&tx, &tc) != GK_OK) {
        fprintf(stderr, "gyrokit %s: demodulator or transmitter init failed\n", CMD);
        return GK_EXIT_INPUT;
    }
    memset(&st, 0, sizeof st);
    st.source = GK_FRAME_SRC_TFG;
    for (k = 0; k < n_ticks; ++k) {
        gk_tfg_demod_out out;
        size_t n_out, i;
        gk_status ds, ps;
        uint8_t flags;
        for (i = 0; i < (size_t)block; ++i, ++n) {
            /* phase from the exact fraction (n * f0 / fs) mod 1, f0/fs = 1/5 */
            double ph = 6.283185307179586 * (double)(n % 5u) / 5.0;
            g_x[i] = (gk_real)(x_amp * cos(ph) + 2.5 * sin(ph));
        }
        out.rate = g_rate;
        out.quad = g_quad;
        out.cap = (size_t)block;
        ds = gk_tfg_demod_process(&d, g_x, (size_t)block, &out);
        n_out = out.n_out;
        /* the frame carries the block's last output: settled when settled_from < n_out */
        if (ds == GK_W_NOT_SETTLED && out.settled_from < n_out) ds = GK_OK;
        flags = ds < 0 ? GK_FRAME_FLAG_ERR : (ds > 0 ? GK_FRAME_FLAG_WARN : 0u);
        st.last_status = (int8_t)ds;
        st.cond = (uint8_t)(st.cond | gk_frame_cond_of(ds));
        if (ds < 0 && st.err_count < 65535u) st.err_count++;
        if (ds > 0 && st.warn_count < 65535u) st.warn_count++;
        ps = gk_frame_pack(&tx, GK_FRAME_TFG_RATE, n_out ? g_rate[n_out - 1] : GK_R(0.0),
                           n_out ? g_quad[n_out - 1] : GK_R(0.0), flags, &f);
        if (ps < 0) {
            fprintf(stderr, "gyrokit %s: pack failed (%s)\n", CMD, gk_status_str(ps));
            return GK_EXIT_INPUT;
        }
        if (ps > 0) {
            st.cond = (uint8_t)(st.cond | gk_frame_cond_of(ps));
            if (st.warn_count < 65535u) st.warn_count++;
        }
        if (!fast) sleep_until(t0 + (double)(k + 1) / (double)rate_hz);
        if (send_frame(s, &f, sent)) return GK_EXIT_INPUT;
        if (k % status_every == status_every - 1) {
            if (gk_frame_pack_status(&tx, &st, &f) != GK_OK) return GK_EXIT_INPUT;
            st.cond = 0u;
            if (send_frame(s, &f, sent)) return GK_EXIT_INPUT;
        }
    }
    return 0;
}

static int run_load(gk_socketcan *s, long rate_hz, double duration, int fast, unsigned long *sent)
{
    gk_frame_tx tx;
    gk_frame_tx_config tc;
    gk_can_frame batch[GK_SOCKETCAN_BATCH];
    unsigned nb = 0;
    gk_frame_status st = {0u, GK_FRAME_SRC_NONE, 0, 0u, 0u, 0u};
    unsigned long total = (unsigned long)(duration * (double)rate_hz + 0.5), i;
    unsigned per_batch = rate_hz >= 1000 ? (unsigned)(rate_hz / 1000) : 1u;
    double dt = (double)per_batch / (double)rate_hz, t0 = gk_socketcan_now();
    if (per_batch > GK_SOCKETCAN_BATCH) per_batch = GK_SOCKETCAN_BATCH;
    unsigned int lcg = 12345u;
    gk_frame_tx_config_default(&tc);
    if (gk_frame_tx_init(&tx, &tc) != GK_OK) return GK_EXIT_INPUT;
    for (i = 0; i < total; ++i) {
        int type = (int)(i % 6u);
        if (!fast && i % per_batch == 0) sleep_until(t0 + (double)(i / per_batch) * dt);
        if (type == (int)GK_FRAME_STATUS) {
            st.err_count = (uint16_t)(i & 0xFFFFu);
            if (gk_frame_pack_status(&tx, &st, &batch[nb]) != GK_OK) return GK_EXIT_INPUT;
        } else {
            gk_real mn, mx, sc, a;
            lcg = lcg * 1103515245u + 12345u;
            if (gk_frame_signal_range((gk_frame_type)type, GK_FRAME_SIG_A, &mn, &mx, &sc) != GK_OK)
                return GK_EXIT_INPUT;
            a = mn + (mx - mn) * (gk_real)((lcg >> 8) & 0xFFFFu) / (gk_real)65536.0;
            if (gk_frame_pack(&tx, (gk_frame_type)type, a, (gk_real)(type)*GK_R(0.5), 0u,
                              &batch[nb]) < 0)
                return GK_EXIT_INPUT;
        }
        if (++nb == per_batch || i + 1 == total) {
            /* one system call per batch (sendmmsg) */
            int r = gk_socketcan_send_batch(s, batch, nb, 2000);
            if (r != 0) {
                fprintf(stderr, "gyrokit %s: send failed: %s\n", CMD, strerror(-r));
                return GK_EXIT_INPUT;
            }
            *sent += nb;
            nb = 0;
        }
    }
    return 0;
}

/* Receive clock of the port: the kernel's frame timestamps are CLOCK_REALTIME
 * (SO_TIMESTAMP); without them the read time on the monotonic clock. */
static double rx_clock(const gk_socketcan *s)
{
    if (s->have_ts) {
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
    }
    return gk_socketcan_now();
}

static uint32_t rx_us(double t, double t0)
{
    /* us since start (wraps after 71 min; the receiver takes differences modulo 2^32) */
    double d = t > t0 ? (t - t0) * 1e6 : 0.0;
    return (uint32_t)(unsigned long long)d;
}

static int run_receive(gk_socketcan *s, long count, double timeout,
                       const uint32_t period_us[GK_FRAME_TYPE_COUNT], long slow_us)
{
    gk_frame_rx rx;
    gk_frame_rx_config rc;
    unsigned long n = 0, ok = 0, lost = 0, rep = 0, reord = 0, crc = 0, dlc = 0, idn = 0;
    unsigned long late = 0, drops;
    int started = 0, t;
    double t0 = rx_clock(s);
    gk_frame_rx_config_default(&rc); /* max_delta 7, late_pct 50 */
    for (t = 0; t < (int)GK_FRAME_TYPE_COUNT; ++t) rc.period_us[t] = period_us[t];
    if (gk_frame_rx_init(&rx, &rc) != GK_OK) {
        fprintf(stderr, "gyrokit %s: receiver configuration rejected\n", CMD);
        return GK_EXIT_USAGE;
    }
    while (count <= 0 || (long)n < count) {
        gk_can_frame fr[GK_SOCKETCAN_BATCH];
        double ts[GK_SOCKETCAN_BATCH];
        uint32_t lm = 0u;
        int got =
                gk_socketcan_recv_batch_ts(s, fr, ts, GK_SOCKETCAN_BATCH, (int)(timeout * 1000.0)),
            j;
        if (got < 0) {
            fprintf(stderr, "gyrokit %s: receive failed: %s\n", CMD, strerror(-got));
            return GK_EXIT_INPUT;
        }
        if (got == 0) {
            /* idle timeout: the deadlines that passed meanwhile, then stop */
            if (gk_frame_rx_tick(&rx, rx_us(rx_clock(s), t0), &lm) == GK_E_COUNTER) {
                for (t = 0; t < (int)GK_FRAME_TYPE_COUNT; ++t) late += (lm >> t) & 1u;
            }
            break;
        }
        started = 1;
        for (j = 0; j < got; ++j) {
            gk_frame_data dd;
            gk_frame_status ss;
            const gk_can_frame *f = &fr[j];
            gk_status r;
            n++;
            /* deadline monitoring at this frame's own receive time */
            if (gk_frame_rx_tick(&rx, rx_us(ts[j], t0), &lm) == GK_E_COUNTER) {
                for (t = 0; t < (int)GK_FRAME_TYPE_COUNT; ++t) late += (lm >> t) & 1u;
            }
            r = (f->id == GK_FRAME_ID_STATUS) ? gk_frame_unpack_status(&rx, f, &ss)
                                              : gk_frame_unpack(&rx, f, &dd);
            if (r == GK_OK) {
                ok++;
            } else if (r == GK_E_COUNTER) {
                if (rx.e2e == GK_E2E_OKSOMELOST)
                    lost += rx.lost;
                else if (rx.e2e == GK_E2E_REPEATED)
                    rep++;
                else
                    reord++;
            } else if (r == GK_E_CRC) {
                crc++;
            } else if (r == GK_E_DLC) {
                dlc++;
            } else {
                idn++;
            }
        }
        if (slow_us > 0) {
            struct timespec sl;
            sl.tv_sec = (time_t)(slow_us / 1000000L);
            sl.tv_nsec = (slow_us % 1000000L) * 1000L;
            nanosleep(&sl, NULL);
        }
    }
    drops = (unsigned long)gk_socketcan_drops(s);
    gk_cli_printf(
        "received %lu ok %lu lost %lu repeated %lu wrongsequence %lu crc %lu dlc %lu id %lu "
        "deadlines-missed %lu kernel-drops %lu%s\n",
        n, ok, lost, rep, reord, crc, dlc, idn, late, drops,
        s->have_ovfl ? "" : " (SO_RXQ_OVFL not available: drops read from SO_MEMINFO)");
    if (drops > 0)
        fprintf(stderr,
                "gyrokit %s: the kernel dropped %lu frames (receive queue full: the "
                "receiver was slower than the bus)\n",
                CMD, drops);
    if (!started || (count > 0 && (long)n < count) || lost || rep || reord || crc || dlc || idn ||
        late || drops)
        return GK_EXIT_INPUT;
    return GK_EXIT_OK;
}

/* --period ID=MS: expected period of a frame ID for the receiver's deadline monitoring. */
static int parse_period(const char *val, uint32_t period_us[GK_FRAME_TYPE_COUNT])
{
    char *end = NULL;
    unsigned long id = strtoul(val, &end, 0);
    double ms;
    gk_frame_type t;
    if (end == val || *end != '=') return -1;
    if (gk_frame_type_of((uint32_t)id, &t) != GK_OK) return -1;
    if (gk_cli_parse_real(end + 1, &ms) || !(ms > 0.0 && ms * 1000.0 <= 1e9)) return -1;
    period_us[t] = (uint32_t)(ms * 1000.0 + 0.5);
    if (period_us[t] == 0u) period_us[t] = 1u;
    return 0;
}

enum {
    OPT_FAST = GK_CLI_OPT_FIRST,
    OPT_RECEIVE,
    OPT_CHANNEL,
    OPT_MODEL,
    OPT_RATE_HZ,
    OPT_COUNT,
    OPT_DURATION,
    OPT_RATE_DPS,
    OPT_TIMEOUT,
    OPT_PERIOD,
    OPT_RCVBUF,
    OPT_SLOW_US
};

static const struct option long_opts[] = {
    {"fast", no_argument, NULL, OPT_FAST},
    {"receive", no_argument, NULL, OPT_RECEIVE},
    {"channel", required_argument, NULL, OPT_CHANNEL},
    {"model", required_argument, NULL, OPT_MODEL},
    {"rate-hz", required_argument, NULL, OPT_RATE_HZ},
    {"count", required_argument, NULL, OPT_COUNT},
    {"duration", required_argument, NULL, OPT_DURATION},
    {"rate-dps", required_argument, NULL, OPT_RATE_DPS},
    {"timeout", required_argument, NULL, OPT_TIMEOUT},
    {"period", required_argument, NULL, OPT_PERIOD},
    {"rcvbuf", required_argument, NULL, OPT_RCVBUF},
    {"slow-us", required_argument, NULL, OPT_SLOW_US},
    GK_CLI_STD_OPTIONS,
};

int gk_cmd_can_stream(int argc, char **argv)
{
    const char *chan = NULL, *model = "tfg";
    long rate_hz = 1000, count = 0, rcvbuf = 8L << 20, slow_us = 0;
    double duration = 1.0, x_amp = 100.0, timeout = 2.0, v;
    int fast = 0, receive = 0, c, r;
    unsigned long sent = 0;
    uint32_t period_us[GK_FRAME_TYPE_COUNT] = {0u, 0u, 0u, 0u, 0u, 0u};
    gk_socketcan s;
    double t0;
    gk_cli_getopt_begin();
    while ((c = gk_cli_getopt(CMD, argc, argv, "", long_opts)) != -1) {
        long lv;
        switch (c) {
        case GK_CLI_OPT_ERROR:
            return GK_EXIT_USAGE;
        case GK_CLI_OPT_HELP:
            help();
            return gk_cli_finish(CMD, GK_EXIT_OK);
        case GK_CLI_OPT_VERSION:
            return gk_cli_version(CMD);
        case OPT_FAST:
            fast = 1;
            break;
        case OPT_RECEIVE:
            receive = 1;
            break;
        case OPT_CHANNEL:
            chan = optarg;
            break;
        case OPT_MODEL:
            model = optarg;
            break;
        case OPT_PERIOD:
            if (parse_period(optarg, period_us))
                return gk_cli_usage_error(CMD, "--period wants ID=MS with a gyrokit frame ID",
                                          optarg);
            break;
        case OPT_RCVBUF:
        case OPT_SLOW_US:
            if (gk_cli_parse_long(optarg, c == OPT_RCVBUF ? 1 : 0, 1000000000L, &lv))
                return gk_cli_usage_error(CMD, "expected a non-negative integer", optarg);
            if (c == OPT_RCVBUF)
                rcvbuf = lv;
            else
                slow_us = lv;
            break;
        case OPT_RATE_HZ:
        case OPT_COUNT:
            if (gk_cli_parse_long(optarg, 1, 1000000000L, &lv))
                return gk_cli_usage_error(CMD, "expected a positive integer", optarg);
            if (c == OPT_RATE_HZ)
                rate_hz = lv;
            else
                count = lv;
            break;
        default:
            if (gk_cli_parse_real(optarg, &v))
                return gk_cli_usage_error(CMD, "not a number", optarg);
            if (c == OPT_DURATION)
                duration = v;
            else if (c == OPT_RATE_DPS)
                x_amp = v;
            else
                timeout = v;
            break;
        }
    }
    if (optind < argc) return gk_cli_usage_error(CMD, "unexpected argument", argv[optind]);
    if (!chan) return gk_cli_usage_error(CMD, "--channel is required", NULL);
    if (!(duration > 0.0 && duration <= 3600.0))
        return gk_cli_usage_error(CMD, "--duration must be in (0, 3600]", NULL);
    if (!(timeout > 0.0 && timeout <= 3600.0))
        return gk_cli_usage_error(CMD, "--timeout must be in (0, 3600]", NULL);
    if (strcmp(model, "tfg") != 0 && strcmp(model, "load") != 0)
        return gk_cli_usage_error(CMD, "--model must be tfg or load", model);
    if (strcmp(model, "tfg") == 0 && (FS_HZ % rate_hz != 0))
        return gk_cli_usage_error(CMD, "tfg: --rate-hz must divide 50000", NULL);
    if (rate_hz > 20000) return gk_cli_usage_error(CMD, "--rate-hz must be <= 20000", NULL);
    if (!(x_amp > -838.0 && x_amp < 838.0))
        return gk_cli_usage_error(CMD, "--rate-dps must be in (-838, 838)", NULL);
    r = gk_socketcan_open(&s, chan);
    if (r != 0) {
        fprintf(stderr, "gyrokit %s: cannot open %s: %s\n", CMD, chan, strerror(-r));
        return GK_EXIT_INPUT;
    }
    if (receive) {
        if (gk_socketcan_set_rcvbuf(&s, (int)rcvbuf) != 0)
            fprintf(stderr, "gyrokit %s: note: could not set the receive buffer\n", CMD);
        if (!s.have_ovfl) fprintf(stderr, "gyrokit %s: note: SO_RXQ_OVFL not available\n", CMD);
        r = run_receive(&s, count, timeout, period_us, slow_us);
        gk_socketcan_close(&s);
        return gk_cli_finish(CMD, r);
    }
    t0 = gk_socketcan_now();
    r = strcmp(model, "tfg") == 0 ? run_tfg(&s, rate_hz, duration, fast, x_amp, &sent)
                                  : run_load(&s, rate_hz, duration, fast, &sent);
    t0 = gk_socketcan_now() - t0;
    gk_cli_printf("sent %lu frames in %.3f s (%.0f frames/s), queue-full retries %lu\n", sent, t0,
                  t0 > 0 ? (double)sent / t0 : 0.0, s.retries);
    gk_socketcan_close(&s);
    return gk_cli_finish(CMD, r);
}
