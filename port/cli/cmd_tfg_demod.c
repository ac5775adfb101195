/* cmd_tfg_demod.c - `gyrokit tfg-demod`: synchronous demodulation of a TFG sense signal.
 *
 *   gyrokit tfg-demod --fs FS --f0 F0 [--phase DEG] [--cutoff HZ] [--order N] [--decim D]
 *                     [--scale S] [--settle-tol TOL] [--t-tol REL] [IN.csv|-]  > out.csv
 *
 * Input CSV (IN.csv, or stdin when absent or `-`): header `t,sense`, one row per input sample
 * (t in s, sense in any unit). The t column must be the sample times t0 + n/FS: row n may
 * differ from t0 + n/FS by at most REL/FS (REL relative to the sample period, default 0.01),
 * otherwise the line is named and the exit status is 3.
 * Output CSV: header `t,rate,quad,settled`, one row per output sample; t is the t column of the
 * input row whose sample completed the output (input index (k+1)*D - 1); settled is 0 while
 * the demodulator flags the output GK_W_NOT_SETTLED, then 1. Reals printed with %.17g.
 */
#include <stdio.h>
#include <string.h>

#include "cli_util.h"
#include "gyrokit/tfg.h"

#define CMD "tfg-demod"
/* GK_TFG_MAX_ORDER (compile-time maximum order of this build) as a string */
#define TFG_STR_(x) #x
#define TFG_STR(x) TFG_STR_(x)

static void help(void)
{
    gk_cli_printf(
        "usage: gyrokit tfg-demod --fs FS --f0 F0 [--phase DEG] [--cutoff HZ] [--order N]\n"
        "                         [--decim D] [--scale S] [--settle-tol TOL] [--t-tol REL]\n"
        "                         [IN.csv|-] > out.csv\n"
        "\n"
        "Demodulates a tuning-fork gyroscope sense signal: mixes with 2cos/2sin of\n"
        "2*pi*F0*t + DEG (t = n/FS), integrate-and-dump over D samples, order-N Butterworth\n"
        "low-pass (-3 dB at HZ) at FS/D, times S. A*cos(.) + B*sin(.) gives rate = S*A,\n"
        "quad = S*B.\n"
        "\n"
        "  --fs FS       input sample rate (Hz), required\n"
        "  --f0 F0       reference frequency (Hz), required, 0 < F0 < FS/2\n"
        "  --phase DEG   reference phase (degrees), default 0\n"
        "  --cutoff HZ   low-pass -3 dB corner (Hz), default 100 (HZ < F0)\n"
        "  --order N     Butterworth order 1.." TFG_STR(
            GK_TFG_MAX_ORDER) " (this build), default 4\n"
                              "  --decim D     decimation factor >= 1, default 1 (HZ < FS/(4*D); "
                              "mixing products\n"
                              "                folding into the passband attenuated by >= 40 dB)\n"
                              "  --scale S     output scale factor, default 1\n"
                              "  --settle-tol TOL  settling tolerance (relative step error), "
                              "default 0.001\n"
                              "  --t-tol REL   the t column must be t0 + n/FS within REL/FS (REL "
                              "relative to the\n"
                              "                sample period), default 0.01\n"
                              "  -h, --help    this text             --version  version and real "
                              "type\n"
                              "Options also take the form --opt=value.\n"
                              "\n"
                              "IN.csv (stdin when absent or '-'): CSV with header 't,sense'; "
                              "stdout: CSV with\n"
                              "header 't,rate,quad,settled' (one row per output sample, %%.17g; "
                              "settled 0 until the\n"
                              "filter's start-up step response is within TOL of its final value).\n"
                              "Exit: 0 ok, 2 usage, 3 unreadable or bad input (the line is named), "
                              "a t column that\n"
                              "disagrees with --fs, or output that could not be written.\n");
}

enum {
    OPT_FS = GK_CLI_OPT_FIRST,
    OPT_F0,
    OPT_PHASE,
    OPT_CUTOFF,
    OPT_ORDER,
    OPT_DECIM,
    OPT_SCALE,
    OPT_SETTLE_TOL,
    OPT_T_TOL
};

static const struct option long_opts[] = {
    {"fs", required_argument, NULL, OPT_FS},
    {"f0", required_argument, NULL, OPT_F0},
    {"phase", required_argument, NULL, OPT_PHASE},
    {"cutoff", required_argument, NULL, OPT_CUTOFF},
    {"order", required_argument, NULL, OPT_ORDER},
    {"decim", required_argument, NULL, OPT_DECIM},
    {"scale", required_argument, NULL, OPT_SCALE},
    {"settle-tol", required_argument, NULL, OPT_SETTLE_TOL},
    {"t-tol", required_argument, NULL, OPT_T_TOL},
    GK_CLI_STD_OPTIONS,
};

static int demod_stream(gk_tfg_demod *d, FILE *in, const char *path, double fs, double t_tol);

int gk_cmd_tfg_demod(int argc, char **argv)
{
    gk_tfg_demod_config cfg;
    gk_tfg_demod d;
    gk_status st;
    double fs = 0, f0 = 0, phase_deg = 0, cutoff = 100, scale = 1, settle_tol = 1e-3;
    double t_tol = 0.01;
    long order = 4, decim = 1;
    int have_fs = 0, have_f0 = 0, c, rc;
    const char *path = NULL;
    FILE *in = NULL;

    gk_cli_getopt_begin();
    while ((c = gk_cli_getopt(CMD, argc, argv, "", long_opts)) != -1) {
        double x = 0.0;
        if (c == GK_CLI_OPT_ERROR) return GK_EXIT_USAGE;
        if (c == GK_CLI_OPT_HELP) {
            help();
            return gk_cli_finish(CMD, GK_EXIT_OK);
        }
        if (c == GK_CLI_OPT_VERSION) return gk_cli_version(CMD);
        if (c == OPT_ORDER) {
            if (gk_cli_parse_long(optarg, GK_TFG_ORDER_MIN, GK_TFG_MAX_ORDER, &order))
                return gk_cli_usage_error(
                    CMD, "--order must be an integer in 1.." TFG_STR(GK_TFG_MAX_ORDER), optarg);
            continue;
        }
        if (c == OPT_DECIM) {
            if (gk_cli_parse_long(optarg, 1, (long)GK_TFG_DECIM_MAX, &decim))
                return gk_cli_usage_error(CMD, "--decim must be an integer in 1..1000000", optarg);
            continue;
        }
        if (gk_cli_parse_real(optarg, &x))
            return gk_cli_usage_error(CMD, "not a finite number", optarg);
        switch (c) {
        case OPT_FS:
            fs = x;
            have_fs = 1;
            break;
        case OPT_F0:
            f0 = x;
            have_f0 = 1;
            break;
        case OPT_PHASE:
            phase_deg = x;
            break;
        case OPT_CUTOFF:
            cutoff = x;
            break;
        case OPT_SETTLE_TOL:
            settle_tol = x;
            break;
        case OPT_T_TOL:
            if (!(x >= 0.0 && x <= 0.5))
                return gk_cli_usage_error(CMD, "--t-tol must be in [0, 0.5]", optarg);
            t_tol = x;
            break;
        default:
            scale = x;
            break;
        }
    }
    if (optind < argc) path = argv[optind];
    if (optind + 1 < argc)
        return gk_cli_usage_error(CMD, "only one input file is accepted", argv[optind + 1]);
    if (!have_fs || !have_f0) return gk_cli_usage_error(CMD, "--fs and --f0 are required", NULL);

    gk_tfg_demod_config_default(&cfg);
    cfg.fs_hz = (gk_real)fs;
    cfg.f0_hz = (gk_real)f0;
    cfg.phase_rad = (gk_real)(phase_deg * (3.14159265358979323846 / 180.0));
    cfg.cutoff_hz = (gk_real)cutoff;
    cfg.order = (int)order;
    cfg.decim = (uint32_t)decim;
    cfg.scale = (gk_real)scale;
    cfg.settle_tol = (gk_real)settle_tol;
    st = gk_tfg_demod_init(&d, &cfg);
    if (st != GK_OK) {
        gk_real atten = 0;
        (void)gk_tfg_demod_alias_check(&cfg, &atten);
        if (atten == atten && atten < cfg.alias_floor_db) {
            fprintf(stderr,
                    "gyrokit %s: invalid configuration (%s): alias rejection %.2f dB < %.0f dB: "
                    "a mixing product (f0 +- cutoff or 2*f0 +- cutoff) folds into the passband "
                    "at fs/decim with too little attenuation; choose decim so that fs/decim "
                    "divides f0 (whole carrier periods per output), or lower the cutoff\n",
                    CMD, gk_status_str(st), (double)atten, (double)cfg.alias_floor_db);
        } else {
            fprintf(stderr,
                    "gyrokit %s: invalid configuration (%s): need fs > 0, 0 < f0 < fs/2, "
                    "0 < cutoff < f0, cutoff < fs/(4*decim), scale != 0, "
                    "0 < settle-tol <= 0.5\n",
                    CMD, gk_status_str(st));
        }
        return GK_EXIT_USAGE;
    }

    rc = gk_cli_open_input(CMD, path, &in);
    if (rc != 0) return rc;
    rc = demod_stream(&d, in, path, fs, t_tol);
    if (rc == GK_EXIT_OK) rc = gk_cli_input_error(CMD, path, in);
    gk_cli_close_input(in);
    return gk_cli_finish(CMD, rc);
}

static int demod_stream(gk_tfg_demod *d, FILE *in, const char *path, double fs, double t_tol)
{
    const char *name = gk_cli_input_name(path);
    char line[512];
    unsigned long lineno = 1, n = 0;
    double t0 = 0.0;
    int r = gk_cli_read_line(in, line, sizeof line);
    if (r != 1 || strcmp(line, "t,sense") != 0) {
        if (ferror(in)) return GK_EXIT_OK; /* reported by the caller */
        fprintf(stderr, "gyrokit %s: %s:1: expected the header 't,sense'\n", CMD, name);
        return GK_EXIT_INPUT;
    }
    if (gk_cli_printf("t,rate,quad,settled\n")) return GK_EXIT_INPUT;
    for (;;) {
        char *comma;
        double t, x;
        gk_real rate, quad;
        gk_status st;
        int ready;
        r = gk_cli_read_line(in, line, sizeof line);
        lineno++;
        if (r == 0) break;
        if (r < 0) {
            fprintf(stderr, "gyrokit %s: %s:%lu: line too long\n", CMD, name, lineno);
            return GK_EXIT_INPUT;
        }
        if (line[0] == '\0') continue; /* tolerate blank lines */
        comma = strchr(line, ',');
        if (!comma) {
            fprintf(stderr, "gyrokit %s: %s:%lu: expected 't,sense', got '%s'\n", CMD, name, lineno,
                    line);
            return GK_EXIT_INPUT;
        }
        *comma = '\0';
        if (gk_cli_parse_real(line, &t) || gk_cli_parse_real(comma + 1, &x)) {
            fprintf(stderr, "gyrokit %s: %s:%lu: not two finite numbers: '%s,%s'\n", CMD, name,
                    lineno, line, comma + 1);
            return GK_EXIT_INPUT;
        }
        /* the t column against --fs: row n at t0 + n/fs within t_tol sample periods */
        if (n == 0) {
            t0 = t;
        } else {
            double expect = t0 + (double)n / fs, err = (t - expect) * fs;
            if (!(err <= t_tol && err >= -t_tol)) {
                double implied = (t != t0) ? (double)n / (t - t0) : 0.0;
                fprintf(stderr,
                        "gyrokit %s: %s:%lu: t = %.17g, but --fs %.17g puts sample %lu at "
                        "%.17g (off by %.3g sample periods, tolerance --t-tol %g); the t column "
                        "implies a sample rate of %.6g Hz\n",
                        CMD, name, lineno, t, fs, n, expect, err, t_tol, implied);
                return GK_EXIT_INPUT;
            }
        }
        n++;
        st = gk_tfg_demod_sample(d, (gk_real)x, &rate, &quad, &ready);
        if (st < 0) {
            fprintf(stderr, "gyrokit %s: %s:%lu: sample %s rejected: %s\n", CMD, name, lineno,
                    comma + 1, gk_status_str(st));
            return GK_EXIT_INPUT;
        }
        if (ready && gk_cli_printf("%.17g,%.17g,%.17g,%d\n", t, (double)rate, (double)quad,
                                   st == GK_W_NOT_SETTLED ? 0 : 1))
            return GK_EXIT_INPUT;
    }
    return GK_EXIT_OK;
}
