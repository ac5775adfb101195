/* cmd_fm_track.c - `gyrokit fm-track`: track the two mode frequencies of an FM gyroscope from
 * its pickoff samples.
 *
 *   gyrokit fm-track --fs FS --f1 HZ --f2 HZ [--bw HZ] [--decim D] [FILE|-]  > out.csv
 *
 * Input CSV (FILE, or stdin when absent or `-`): header `t,x,y`, one row per input sample (t in s, x and y the two
 * pickoffs in any unit). Output CSV: header `t,f1_hz,f2_hz,locked`, one row per output (every D
 * input rows); t is the t column of the input row that completed the output, locked is 1 when
 * both modes are locked. Reals printed with %.17g.
 */
#include <stdio.h>
#include <string.h>

#include "cli_util.h"
#include "gyrokit/fm_track.h"

#define CMD "fm-track"

static void help(void)
{
    gk_cli_printf(
        "usage: gyrokit fm-track --fs FS --f1 HZ --f2 HZ [--bw HZ] [--decim D] [FILE|-]\n"
        "\n"
        "Tracks the two mode frequencies of an FM gyroscope from its pickoffs x (mode 1)\n"
        "and y (mode 2): one phase-locked loop per mode (Goertzel mixing at the guess,\n"
        "integrate-and-dump over D samples, type-2 loop at FS/D).\n"
        "\n"
        "  --fs FS      input sample rate (Hz), required\n"
        "  --f1 HZ      initial guess of mode 1 (Hz), required\n"
        "  --f2 HZ      initial guess of mode 2 (Hz), required\n"
        "  --bw HZ      loop bandwidth: -3 dB corner of the frequency response (Hz),\n"
        "               default 10, at most FS/(20*D)\n"
        "  --decim D    decimation factor 1..1024, default 10\n"
        "  -h, --help   this text     --version  version and real type\n"
        "Options also take the form --opt=value.\n"
        "\n"
        "input: CSV with header 't,x,y' from FILE or stdin (absent or '-'); stdout: CSV with\n"
        "header 't,f1_hz,f2_hz,locked' (one row per output, %%.17g; locked = 1 when both\n"
        "modes are locked). Exit: 0 ok, 2 usage, 3 unreadable file, bad input line,\n"
        "numerical error or output that could not be written.\n");
}

enum { OPT_FS = GK_CLI_OPT_FIRST, OPT_F1, OPT_F2, OPT_BW, OPT_DECIM };

static const struct option long_opts[] = {
    {"fs", required_argument, NULL, OPT_FS},       {"f1", required_argument, NULL, OPT_F1},
    {"f2", required_argument, NULL, OPT_F2},       {"bw", required_argument, NULL, OPT_BW},
    {"decim", required_argument, NULL, OPT_DECIM}, GK_CLI_STD_OPTIONS,
};

/* Splits "a,b,c" into three finite reals. 0 on success. */
static int parse3(char *line, double *a, double *b, double *c)
{
    char *c1 = strchr(line, ','), *c2;
    if (!c1) return 1;
    c2 = strchr(c1 + 1, ',');
    if (!c2) return 1;
    *c1 = '\0';
    *c2 = '\0';
    return gk_cli_parse_real(line, a) || gk_cli_parse_real(c1 + 1, b) ||
           gk_cli_parse_real(c2 + 1, c);
}

static int track_stream(gk_fm_track *tr, FILE *in, const char *path);

int gk_cmd_fm_track(int argc, char **argv)
{
    gk_fm_track_config cfg;
    gk_fm_track tr;
    gk_status st;
    double fs = 0, f1 = 0, f2 = 0, bw = 10;
    long decim = 10;
    int have_fs = 0, have_f1 = 0, have_f2 = 0, c, r;
    const char *path = NULL;
    FILE *in = NULL;

    gk_cli_getopt_begin();
    while ((c = gk_cli_getopt(CMD, argc, argv, "", long_opts)) != -1) {
        double x;
        if (c == GK_CLI_OPT_ERROR) return GK_EXIT_USAGE;
        if (c == GK_CLI_OPT_HELP) {
            help();
            return gk_cli_finish(CMD, GK_EXIT_OK);
        }
        if (c == GK_CLI_OPT_VERSION) return gk_cli_version(CMD);
        if (c == OPT_DECIM) {
            if (gk_cli_parse_long(optarg, 1, (long)GK_FM_TRACK_DECIM_MAX, &decim))
                return gk_cli_usage_error(CMD, "--decim must be an integer in 1..1024", optarg);
            continue;
        }
        if (gk_cli_parse_real(optarg, &x))
            return gk_cli_usage_error(CMD, "not a finite number", optarg);
        if (c == OPT_FS) {
            fs = x;
            have_fs = 1;
        } else if (c == OPT_F1) {
            f1 = x;
            have_f1 = 1;
        } else if (c == OPT_F2) {
            f2 = x;
            have_f2 = 1;
        } else {
            bw = x;
        }
    }
    if (optind < argc) path = argv[optind];
    if (optind + 1 < argc)
        return gk_cli_usage_error(CMD, "more than one input file", argv[optind + 1]);
    if (!have_fs || !have_f1 || !have_f2)
        return gk_cli_usage_error(CMD, "--fs, --f1 and --f2 are required", NULL);

    gk_fm_track_config_default(&cfg);
    cfg.fs_hz = (gk_real)fs;
    cfg.f_hz[0] = (gk_real)f1;
    cfg.f_hz[1] = (gk_real)f2;
    cfg.bw_hz = (gk_real)bw;
    cfg.decim = (uint32_t)decim;
    cfg.modes = 2u;
    st = gk_fm_track_init(&tr, &cfg);
    if (st != GK_OK) {
        fprintf(stderr,
                "gyrokit %s: invalid configuration (%s): need fs > 0, 0 < bw <= fs/(20*decim), "
                "f1 and f2 at least fs/(4*decim) inside (0, fs/2), and their mixing image "
                "attenuated (boxcar gain at 2*f <= 0.5)\n",
                CMD, gk_status_str(st));
        return GK_EXIT_USAGE;
    }
    r = gk_cli_open_input(CMD, path, &in);
    if (r != 0) return r;
    r = track_stream(&tr, in, path);
    if (r == GK_EXIT_OK) r = gk_cli_input_error(CMD, path, in);
    gk_cli_close_input(in);
    return gk_cli_finish(CMD, r);
}

static int track_stream(gk_fm_track *tr, FILE *in, const char *path)
{
    const char *name = gk_cli_input_name(path);
    char line[512];
    unsigned long lineno = 1;
    gk_status st;
    int r;
    r = gk_cli_read_line(in, line, sizeof line);
    if (r != 1 || strcmp(line, "t,x,y") != 0) {
        if (ferror(in)) return GK_EXIT_OK; /* reported by the caller */
        fprintf(stderr, "gyrokit %s: %s:1: expected the header 't,x,y'\n", CMD, name);
        return GK_EXIT_INPUT;
    }
    if (gk_cli_printf("t,f1_hz,f2_hz,locked\n")) return GK_EXIT_INPUT;
    for (;;) {
        double t, x, y;
        gk_fm_track_out o;
        int ready;
        r = gk_cli_read_line(in, line, sizeof line);
        lineno++;
        if (r == 0) break;
        if (r < 0) {
            fprintf(stderr, "gyrokit %s: %s:%lu: line too long\n", CMD, name, lineno);
            return GK_EXIT_INPUT;
        }
        if (line[0] == '\0') continue; /* tolerate blank lines */
        if (parse3(line, &t, &x, &y)) {
            fprintf(stderr, "gyrokit %s: %s:%lu: expected three finite numbers 't,x,y'\n", CMD,
                    name, lineno);
            return GK_EXIT_INPUT;
        }
        st = gk_fm_track_sample(tr, (gk_real)x, (gk_real)y, &o, &ready);
        if (st < 0) {
            fprintf(stderr, "gyrokit %s: %s:%lu: sample rejected: %s\n", CMD, name, lineno,
                    gk_status_str(st));
            return GK_EXIT_INPUT;
        }
        if (ready && gk_cli_printf("%.17g,%.17g,%.17g,%d\n", t, (double)o.f_hz[0],
                                   (double)o.f_hz[1], o.locked))
            return GK_EXIT_INPUT;
    }
    return GK_EXIT_OK;
}
