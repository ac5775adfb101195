/* cmd_fm.c - `gyrokit fm`: FM gyroscope forward model and rate estimator.
 *
 *   gyrokit fm --omega1 W1 --omega2 W2 --c1 C1 --c2 C2 --c3 C3 --c4 C4
 *              (--rate OMEGA | --freqs WA,WB | --split S) [--batch] [options]
 *
 * --rate  prints "wn1,wn2"                       (rad/s)
 * --freqs prints "omega,sensitivity,status"      (|Omega| in rad/s)
 * --split prints "omega,sensitivity,status"      (signed Omega)
 * With --batch (or the mode option's value "-", or no value) one input per
 * stdin line ("OMEGA", "WA,WB" or "S"), one output line each. A line that cannot be
 * parsed or inverted prints "nan,nan" / "nan,nan,<status>", is named on stderr,
 * and makes the exit status 3.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_util.h"
#include "gyrokit/fm.h"

#define CMD "fm"

enum fm_mode { MODE_NONE, MODE_RATE, MODE_FREQS, MODE_SPLIT };

static void fm_help(void)
{
    gk_cli_printf(
        "usage: gyrokit fm --omega1 W1 --omega2 W2 --c1 C1 --c2 C2 --c3 C3 --c4 C4\n"
        "                  (--rate OMEGA | --freqs WA,WB | --split S) [--batch]\n"
        "                  [--c21 X --c31 X --c22 X --c32 X --gamma G]\n"
        "                  [--freq-tol TOL] [--dead-zone-ratio ETA]\n"
        "\n"
        "FM gyroscope reduced-order model p'' + c1 W q' + (omega1^2 + c2 W^2) p = 0,\n"
        "q'' - c3 W p' + (omega2^2 + c4 W^2) q = 0. Frequencies and rates in rad/s.\n"
        "  --rate OMEGA   print wn1,wn2 (natural frequencies, wn1 <= wn2)\n"
        "  --freqs WA,WB  print omega,sensitivity,status: |Omega| from two measured\n"
        "                 frequencies (either order); with --gamma G the nonlinear\n"
        "                 shift for vector amplitude G of both modes is removed first\n"
        "  --split S      print omega,sensitivity,status: signed Omega from the\n"
        "                 signed split S = w_ccw - w_cw\n"
        "  --batch        read one input per stdin line instead (the mode option then\n"
        "                 takes no value, or '-'), one output line each\n"
        "  --freq-tol TOL measurement tolerance (rad/s) of the two-frequency consistency\n"
        "                 test, default 0: the test always allows 32 ulps of the real type\n"
        "                 on top (rounding of the forward model, the inversion and the\n"
        "                 inputs), so a pair printed by --rate (%%.17g: it reads back\n"
        "                 exactly) inverts back to its rate. Give TOL for measured\n"
        "                 frequencies (e.g. their resolution).\n"
        "  -h, --help     this text     --version  version and real type\n"
        "Options also take the form --opt=value. Output reals: %%.17g.\n"
        "status: ok, dead_zone (estimate valid but insensitive), critical,\n"
        "no_solution, range. Exit: 0 ok, 2 usage error, 3 input/numerical error or\n"
        "output that could not be written.\n");
}

static const char *status_word(gk_status st)
{
    switch (st) {
    case GK_OK:
        return "ok";
    case GK_W_DEAD_ZONE:
        return "dead_zone";
    case GK_E_CRITICAL:
        return "critical";
    case GK_E_NO_SOLUTION:
        return "no_solution";
    case GK_E_RANGE:
        return "range";
    case GK_E_INVALID:
        return "invalid";
    case GK_E_OVERFLOW:
        return "overflow";
    default:
        return "error";
    }
}

/* Process one input; returns 0 if OK/warning, 3 otherwise. */
static int fm_one(const gk_fm *fm, enum fm_mode mode, const char *in, int have_gamma, double gamma,
                  long line)
{
    double v[2];
    gk_real a = 0, b = 0;
    gk_status st;
    char where[64];

    if (line > 0) {
        snprintf(where, sizeof where, "line %ld", line);
    } else {
        snprintf(where, sizeof where, "input");
    }
    if (mode == MODE_RATE) {
        if (gk_cli_parse_real(in, &v[0]) != 0) {
            gk_cli_printf("nan,nan\n");
            fprintf(stderr, "gyrokit fm: %s: not a finite rate: '%s'\n", where, in);
            return GK_EXIT_INPUT;
        }
        st = gk_fm_forward(fm, (gk_real)v[0], &a, &b);
        if (st != GK_OK) {
            gk_cli_printf("nan,nan\n");
            fprintf(stderr, "gyrokit fm: %s: rate '%s': %s\n", where, in, gk_status_str(st));
            return GK_EXIT_INPUT;
        }
        return gk_cli_printf("%.17g,%.17g\n", (double)a, (double)b) ? GK_EXIT_INPUT : GK_EXIT_OK;
    }
    if (mode == MODE_FREQS) {
        if (gk_cli_parse_list(in, v, 2) != 0) {
            gk_cli_printf("nan,nan,invalid\n");
            fprintf(stderr, "gyrokit fm: %s: expected two frequencies WA,WB: '%s'\n", where, in);
            return GK_EXIT_INPUT;
        }
        if (have_gamma) {
            gk_fm_amp amp; /* --gamma G: vector amplitude G of both modes */
            amp.lo = (gk_real)gamma;
            amp.hi = (gk_real)gamma;
            st = gk_fm_rate_from_freqs_nl(fm, (gk_real)v[0], (gk_real)v[1], &amp, &a, &b);
        } else {
            st = gk_fm_rate_from_freqs(fm, (gk_real)v[0], (gk_real)v[1], &a, &b);
        }
    } else {
        if (gk_cli_parse_real(in, &v[0]) != 0) {
            gk_cli_printf("nan,nan,invalid\n");
            fprintf(stderr, "gyrokit fm: %s: not a finite split: '%s'\n", where, in);
            return GK_EXIT_INPUT;
        }
        st = gk_fm_rate_from_split(fm, (gk_real)v[0], &a, &b);
    }
    if (st < 0) {
        gk_cli_printf("nan,nan,%s\n", status_word(st));
        fprintf(stderr, "gyrokit fm: %s: '%s': %s\n", where, in, gk_status_str(st));
        return GK_EXIT_INPUT;
    }
    return gk_cli_printf("%.17g,%.17g,%s\n", (double)a, (double)b, status_word(st)) ? GK_EXIT_INPUT
                                                                                    : GK_EXIT_OK;
}

struct fm_real_opt {
    const char *name;
    gk_real *dst;
    int required;
    int seen;
};

#define FM_NREAL 12
enum { OPT_BATCH = GK_CLI_OPT_FIRST, OPT_RATE, OPT_FREQS, OPT_SPLIT, OPT_GAMMA, OPT_REAL0 };

/* the reals of struct fm_real_opt, in its order (val OPT_REAL0 + index) */
static const struct option long_opts[] = {
    {"batch", no_argument, NULL, OPT_BATCH},
    {"rate", required_argument, NULL, OPT_RATE},
    {"freqs", required_argument, NULL, OPT_FREQS},
    {"split", required_argument, NULL, OPT_SPLIT},
    {"gamma", required_argument, NULL, OPT_GAMMA},
    {"omega1", required_argument, NULL, OPT_REAL0 + 0},
    {"omega2", required_argument, NULL, OPT_REAL0 + 1},
    {"c1", required_argument, NULL, OPT_REAL0 + 2},
    {"c2", required_argument, NULL, OPT_REAL0 + 3},
    {"c3", required_argument, NULL, OPT_REAL0 + 4},
    {"c4", required_argument, NULL, OPT_REAL0 + 5},
    {"c21", required_argument, NULL, OPT_REAL0 + 6},
    {"c31", required_argument, NULL, OPT_REAL0 + 7},
    {"c22", required_argument, NULL, OPT_REAL0 + 8},
    {"c32", required_argument, NULL, OPT_REAL0 + 9},
    {"freq-tol", required_argument, NULL, OPT_REAL0 + 10},
    {"dead-zone-ratio", required_argument, NULL, OPT_REAL0 + 11},
    GK_CLI_STD_OPTIONS,
};

/* Options into opts/mode/...; returns -1 to go on, else the exit code. */
static int parse_args(int argc, char **argv, struct fm_real_opt *opts, enum fm_mode *mode,
                      const char **value, int *batch, int *have_gamma, double *gamma)
{
    int c;
    gk_cli_getopt_begin();
    while ((c = gk_cli_getopt(CMD, argc, argv, "", long_opts)) != -1) {
        double d;
        switch (c) {
        case GK_CLI_OPT_ERROR:
            return GK_EXIT_USAGE;
        case GK_CLI_OPT_HELP:
            fm_help();
            return gk_cli_finish(CMD, GK_EXIT_OK);
        case GK_CLI_OPT_VERSION:
            return gk_cli_version(CMD);
        case OPT_BATCH:
            *batch = 1;
            break;
        case OPT_RATE:
        case OPT_FREQS:
        case OPT_SPLIT:
            if (*mode != MODE_NONE)
                return gk_cli_usage_error(CMD, "give only one of --rate, --freqs, --split",
                                          argv[optind - 1]);
            *mode = c == OPT_RATE ? MODE_RATE : c == OPT_FREQS ? MODE_FREQS : MODE_SPLIT;
            *value = optarg;
            break;
        case OPT_GAMMA:
            if (gk_cli_parse_real(optarg, gamma) != 0 || *gamma < 0.0)
                return gk_cli_usage_error(CMD, "--gamma needs a finite amplitude >= 0", optarg);
            *have_gamma = 1;
            break;
        default:
            if (c < OPT_REAL0 || c >= OPT_REAL0 + FM_NREAL) return GK_EXIT_USAGE;
            if (gk_cli_parse_real(optarg, &d) != 0)
                return gk_cli_usage_error(CMD, "not a finite number", optarg);
            *opts[c - OPT_REAL0].dst = (gk_real)d;
            opts[c - OPT_REAL0].seen = 1;
            break;
        }
    }
    if (optind < argc) return gk_cli_usage_error(CMD, "unexpected argument", argv[optind]);
    return -1;
}

int gk_cmd_fm(int argc, char **argv)
{
    gk_fm_config cfg;
    gk_fm fm;
    enum fm_mode mode = MODE_NONE;
    const char *value = NULL;
    int batch = 0, have_gamma = 0, i, nargs = 0, rc = GK_EXIT_OK;
    double gamma = 0.0;
    size_t k;
    gk_status st;
    struct fm_real_opt opts[FM_NREAL];
    char **args;
    static char dash[] = "-";

    (void)gk_fm_config_default(&cfg);
    {
        struct fm_real_opt init[FM_NREAL] = {
            {"--omega1", &cfg.omega1, 1, 0},
            {"--omega2", &cfg.omega2, 1, 0},
            {"--c1", &cfg.c1, 1, 0},
            {"--c2", &cfg.c2, 1, 0},
            {"--c3", &cfg.c3, 1, 0},
            {"--c4", &cfg.c4, 1, 0},
            {"--c21", &cfg.c21, 0, 0},
            {"--c31", &cfg.c31, 0, 0},
            {"--c22", &cfg.c22, 0, 0},
            {"--c32", &cfg.c32, 0, 0},
            {"--freq-tol", &cfg.freq_tol, 0, 0},
            {"--dead-zone-ratio", &cfg.dead_zone_ratio, 0, 0},
        };
        memcpy(opts, init, sizeof opts);
    }

    /* With --batch a mode option may come without a value (last, or followed by another
     * option): give it the value "-" (stdin) before getopt sees it. */
    args = (char **)malloc(sizeof(char *) * (size_t)(2 * argc + 1));
    if (args == NULL) {
        fprintf(stderr, "gyrokit fm: out of memory\n");
        return GK_EXIT_INPUT;
    }
    for (i = 1; i < argc; ++i)
        if (strcmp(argv[i], "--batch") == 0) batch = 1;
    for (i = 0; i < argc; ++i) {
        const char *a = argv[i];
        args[nargs++] = argv[i];
        if (i > 0 && batch &&
            (strcmp(a, "--rate") == 0 || strcmp(a, "--freqs") == 0 || strcmp(a, "--split") == 0) &&
            (i + 1 == argc || strncmp(argv[i + 1], "--", 2) == 0))
            args[nargs++] = dash;
    }
    args[nargs] = NULL;
    rc = parse_args(nargs, args, opts, &mode, &value, &batch, &have_gamma, &gamma);
    free(args);
    if (rc >= 0) return rc;
    rc = GK_EXIT_OK;
    for (k = 0; k < sizeof opts / sizeof opts[0]; ++k) {
        if (opts[k].required && !opts[k].seen) {
            return gk_cli_usage_error(CMD, "missing required option", opts[k].name);
        }
    }
    if (mode == MODE_NONE) {
        return gk_cli_usage_error(CMD, "give one of --rate OMEGA, --freqs WA,WB, --split S", NULL);
    }
    if (batch && value != NULL && strcmp(value, "-") != 0) {
        return gk_cli_usage_error(CMD, "with --batch the inputs come from stdin, not", value);
    }
    if (value != NULL && strcmp(value, "-") == 0) batch = 1; /* '-': stdin, as --batch */
    if (have_gamma && mode != MODE_FREQS) {
        return gk_cli_usage_error(CMD, "--gamma applies to --freqs only", NULL);
    }
    st = gk_fm_init(&fm, &cfg);
    if (st != GK_OK) {
        fprintf(stderr, "gyrokit fm: invalid model coefficients: %s\n", gk_status_str(st));
        return GK_EXIT_INPUT;
    }
    if (!batch) {
        return gk_cli_finish(CMD, fm_one(&fm, mode, value, have_gamma, gamma, 0));
    }
    {
        char buf[1024];
        long line = 0;
        int r;
        while ((r = gk_cli_read_line(stdin, buf, sizeof buf)) != 0) {
            ++line;
            if (r < 0) {
                gk_cli_printf("%s", mode == MODE_RATE ? "nan,nan\n" : "nan,nan,invalid\n");
                fprintf(stderr, "gyrokit fm: line %ld: too long\n", line);
                rc = GK_EXIT_INPUT;
                continue;
            }
            if (fm_one(&fm, mode, buf, have_gamma, gamma, line) != GK_EXIT_OK) {
                rc = GK_EXIT_INPUT;
            }
            if (gk_cli_out_failed()) break; /* reported by gk_cli_finish */
        }
    }
    {
        int e = gk_cli_input_error(CMD, NULL, stdin);
        if (e) rc = e;
    }
    return gk_cli_finish(CMD, rc);
}
