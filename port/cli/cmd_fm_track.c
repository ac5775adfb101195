/* cmd_fm_track.c - `gyrokit fm-track`: track the two mode frequencies of an FM gyroscope from
 * its pickoff samples.
 *
 *   gyrokit fm-track --fs FS --f1 HZ --f2 HZ [--bw HZ] [--decim D] [FILE]  > out.csv
 *
 * Input CSV (FILE, or stdin): header `t,x,y`, one row per input sample (t in s, x and y the two
 * pickoffs in any unit). Output CSV: header `t,f1_hz,f2_hz,locked`, one row per output (every D
 * input rows); t is the t column of the input row that completed the output, locked is 1 when
 * both modes are locked. Reals printed with %.17g.
 */
#include <stdio.h>
#include <string.h>

#include "cli_util.h"
#include "gyrokit/fm_track.h"

#define CMD "fm-track"

static void help(FILE *f)
{
    fprintf(f,
            "usage: gyrokit fm-track --fs FS --f1 HZ --f2 HZ [--bw HZ] [--decim D] [FILE]\n"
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
            "\n"
            "input: CSV with header 't,x,y' from FILE or stdin; stdout: CSV with header\n"
            "'t,f1_hz,f2_hz,locked' (one row per output, %%.17g; locked = 1 when both modes\n"
            "are locked). Exit: 0 ok, 2 usage, 3 bad input line or numerical error.\n");
}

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

int gk_cmd_fm_track(int argc, char **argv)
{
    gk_fm_track_config cfg;
    gk_fm_track tr;
    gk_status st;
    char line[512];
    double fs = 0, f1 = 0, f2 = 0, bw = 10;
    long decim = 10;
    int have_fs = 0, have_f1 = 0, have_f2 = 0, i, r;
    unsigned long lineno = 1;
    const char *path = NULL;
    FILE *in = stdin;

    for (i = 1; i < argc; i++) {
        const char *o = argv[i];
        const char *v;
        double x;
        if (strcmp(o, "--help") == 0 || strcmp(o, "-h") == 0) {
            help(stdout);
            return GK_EXIT_OK;
        }
        if (o[0] != '-' || strcmp(o, "-") == 0) {
            if (path) return gk_cli_usage_error(CMD, "more than one input file", o);
            path = o;
            continue;
        }
        if (strcmp(o, "--fs") && strcmp(o, "--f1") && strcmp(o, "--f2") && strcmp(o, "--bw") &&
            strcmp(o, "--decim"))
            return gk_cli_usage_error(CMD, "unknown option", o);
        v = gk_cli_option_value(CMD, argc, argv, &i);
        if (!v) return GK_EXIT_USAGE;
        if (strcmp(o, "--decim") == 0) {
            if (gk_cli_parse_long(v, 1, (long)GK_FM_TRACK_DECIM_MAX, &decim))
                return gk_cli_usage_error(CMD, "--decim must be an integer in 1..1024", v);
            continue;
        }
        if (gk_cli_parse_real(v, &x)) return gk_cli_usage_error(CMD, "not a finite number", v);
        if (strcmp(o, "--fs") == 0) {
            fs = x;
            have_fs = 1;
        } else if (strcmp(o, "--f1") == 0) {
            f1 = x;
            have_f1 = 1;
        } else if (strcmp(o, "--f2") == 0) {
            f2 = x;
            have_f2 = 1;
        } else {
            bw = x;
        }
    }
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
    if (path && strcmp(path, "-") != 0) {
        in = fopen(path, "r");
        if (!in) {
            fprintf(stderr, "gyrokit %s: cannot open '%s'\n", CMD, path);
            return GK_EXIT_USAGE;
        }
    }

    r = gk_cli_read_line(in, line, sizeof line);
    if (r != 1 || strcmp(line, "t,x,y") != 0) {
        fprintf(stderr, "gyrokit %s: line 1: expected the header 't,x,y'\n", CMD);
        if (in != stdin) fclose(in);
        return GK_EXIT_INPUT;
    }
    printf("t,f1_hz,f2_hz,locked\n");
    for (;;) {
        double t, x, y;
        gk_fm_track_out o;
        int ready;
        r = gk_cli_read_line(in, line, sizeof line);
        lineno++;
        if (r == 0) break;
        if (r < 0) {
            fprintf(stderr, "gyrokit %s: line %lu: line too long\n", CMD, lineno);
            if (in != stdin) fclose(in);
            return GK_EXIT_INPUT;
        }
        if (line[0] == '\0') continue; /* tolerate blank lines */
        if (parse3(line, &t, &x, &y)) {
            fprintf(stderr, "gyrokit %s: line %lu: expected three finite numbers 't,x,y'\n", CMD,
                    lineno);
            if (in != stdin) fclose(in);
            return GK_EXIT_INPUT;
        }
        st = gk_fm_track_sample(&tr, (gk_real)x, (gk_real)y, &o, &ready);
        if (st < 0) {
            fprintf(stderr, "gyrokit %s: line %lu: sample rejected: %s\n", CMD, lineno,
                    gk_status_str(st));
            if (in != stdin) fclose(in);
            return GK_EXIT_INPUT;
        }
        if (ready)
            printf("%.17g,%.17g,%.17g,%d\n", t, (double)o.f_hz[0], (double)o.f_hz[1], o.locked);
    }
    if (in != stdin) fclose(in);
    if (fflush(stdout) != 0) return GK_EXIT_INPUT;
    return GK_EXIT_OK;
}
