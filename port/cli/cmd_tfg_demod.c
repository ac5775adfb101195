/* cmd_tfg_demod.c - `gyrokit tfg-demod`: synchronous demodulation of a TFG sense signal.
 *
 *   gyrokit tfg-demod --fs FS --f0 F0 [--phase DEG] [--cutoff HZ] [--order N] [--decim D]
 *                     [--scale S] [--settle-tol TOL]  < in.csv  > out.csv
 *
 * Input CSV: header `t,sense`, one row per input sample (t in s, sense in any unit).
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

static void help(FILE *f)
{
    fprintf(f,
            "usage: gyrokit tfg-demod --fs FS --f0 F0 [--phase DEG] [--cutoff HZ] [--order N]\n"
            "                         [--decim D] [--scale S] [--settle-tol TOL]\n"
            "                         < in.csv > out.csv\n"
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
            "  --order N     Butterworth order 1.." TFG_STR(GK_TFG_MAX_ORDER) " (this build), default 4\n"
            "  --decim D     decimation factor >= 1, default 1 (HZ < FS/(4*D); mixing products\n"
            "                folding into the passband attenuated by >= 40 dB)\n"
            "  --scale S     output scale factor, default 1\n"
            "  --settle-tol TOL  settling tolerance (relative step error), default 0.001\n"
            "\n"
            "stdin: CSV with header 't,sense'; stdout: CSV with header 't,rate,quad,settled'\n"
            "(one row per output sample, %%.17g; settled 0 until the filter's start-up step\n"
            "response is within TOL of its final value). Exit: 0 ok, 2 usage, 3 bad input line.\n");
}

int gk_cmd_tfg_demod(int argc, char **argv)
{
    gk_tfg_demod_config cfg;
    gk_tfg_demod d;
    gk_status st;
    char line[512];
    double fs = 0, f0 = 0, phase_deg = 0, cutoff = 100, scale = 1, settle_tol = 1e-3;
    long order = 4, decim = 1;
    int have_fs = 0, have_f0 = 0, i, r;
    unsigned long lineno = 1;

    for (i = 1; i < argc; i++) {
        const char *o = argv[i];
        const char *v;
        if (strcmp(o, "--help") == 0 || strcmp(o, "-h") == 0) {
            help(stdout);
            return GK_EXIT_OK;
        }
        if (strcmp(o, "--fs") && strcmp(o, "--f0") && strcmp(o, "--phase") &&
            strcmp(o, "--cutoff") && strcmp(o, "--order") && strcmp(o, "--decim") &&
            strcmp(o, "--scale") && strcmp(o, "--settle-tol"))
            return gk_cli_usage_error(CMD, "unknown option", o);
        v = gk_cli_option_value(CMD, argc, argv, &i);
        if (!v) return GK_EXIT_USAGE;
        if (strcmp(o, "--order") == 0) {
            if (gk_cli_parse_long(v, GK_TFG_ORDER_MIN, GK_TFG_MAX_ORDER, &order))
                return gk_cli_usage_error(
                    CMD, "--order must be an integer in 1.." TFG_STR(GK_TFG_MAX_ORDER), v);
        } else if (strcmp(o, "--decim") == 0) {
            if (gk_cli_parse_long(v, 1, (long)GK_TFG_DECIM_MAX, &decim))
                return gk_cli_usage_error(CMD, "--decim must be an integer in 1..1000000", v);
        } else {
            double x;
            if (gk_cli_parse_real(v, &x)) return gk_cli_usage_error(CMD, "not a finite number", v);
            if (strcmp(o, "--fs") == 0) {
                fs = x;
                have_fs = 1;
            } else if (strcmp(o, "--f0") == 0) {
                f0 = x;
                have_f0 = 1;
            } else if (strcmp(o, "--phase") == 0) {
                phase_deg = x;
            } else if (strcmp(o, "--cutoff") == 0) {
                cutoff = x;
            } else if (strcmp(o, "--settle-tol") == 0) {
                settle_tol = x;
            } else {
                scale = x;
            }
        }
    }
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

    r = gk_cli_read_line(stdin, line, sizeof line);
    if (r != 1 || strcmp(line, "t,sense") != 0) {
        fprintf(stderr, "gyrokit %s: line 1: expected the header 't,sense'\n", CMD);
        return GK_EXIT_INPUT;
    }
    printf("t,rate,quad,settled\n");
    for (;;) {
        char *comma;
        double t, x;
        gk_real rate, quad;
        int ready;
        r = gk_cli_read_line(stdin, line, sizeof line);
        lineno++;
        if (r == 0) break;
        if (r < 0) {
            fprintf(stderr, "gyrokit %s: line %lu: line too long\n", CMD, lineno);
            return GK_EXIT_INPUT;
        }
        if (line[0] == '\0') continue; /* tolerate blank lines */
        comma = strchr(line, ',');
        if (!comma) {
            fprintf(stderr, "gyrokit %s: line %lu: expected 't,sense', got '%s'\n", CMD, lineno,
                    line);
            return GK_EXIT_INPUT;
        }
        *comma = '\0';
        if (gk_cli_parse_real(line, &t) || gk_cli_parse_real(comma + 1, &x)) {
            fprintf(stderr, "gyrokit %s: line %lu: not two finite numbers: '%s,%s'\n", CMD,
                    lineno, line, comma + 1);
            return GK_EXIT_INPUT;
        }
        st = gk_tfg_demod_sample(&d, (gk_real)x, &rate, &quad, &ready);
        if (st < 0) {
            fprintf(stderr, "gyrokit %s: line %lu: sample %s rejected: %s\n", CMD, lineno,
                    comma + 1, gk_status_str(st));
            return GK_EXIT_INPUT;
        }
        if (ready)
            printf("%.17g,%.17g,%.17g,%d\n", t, (double)rate, (double)quad,
                   st == GK_W_NOT_SETTLED ? 0 : 1);
    }
    if (fflush(stdout) != 0) return GK_EXIT_INPUT;
    return GK_EXIT_OK;
}
