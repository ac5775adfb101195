/* cmd_cvg.c - gyrokit cvg: propagate the ring CVG (eq. 1) over a sampled rate profile.
 *
 *   gyrokit cvg [--method step|step-mid|linear] [--K K] [--omega W] [--x0 X1,X2,V1,V2]
 *               [--dt DT] RATE.csv|-
 *
 * RATE.csv (`-`: stdin): header "t,omega", then one knot "t,omega" per line, t strictly increasing.
 * Output: "t,x1,x2,v1,v2", one row per knot (or per t0 + k*DT <= tN with --dt), %.17g.
 * Where the velocity jumps at a knot (step methods) the value after the jump is printed. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_util.h"
#include "gyrokit/cvg.h"

#define CMD "cvg"

static void help(void)
{
    gk_cli_printf(
        "usage: gyrokit cvg [--method step|step-mid|linear] [--K K] [--omega W]\n"
        "                   [--x0 X1,X2,V1,V2] [--dt DT] RATE.csv|-\n"
        "\n"
        "Propagates the ring CVG equations of motion (coupling factor K, natural\n"
        "frequency W) exactly over the segments of a sampled angular rate.\n"
        "RATE.csv ('-': stdin): header 't,omega', one knot per line, t strictly increasing\n"
        "(any spacing).\n"
        "  linear    rate linear between knots (default)\n"
        "  step      rate omega_j on [t_j, t_j+1)\n"
        "  step-mid  rate (omega_j + omega_j+1)/2 on [t_j, t_j+1)\n"
        "Defaults: K = -0.8, W = 6/sqrt(5), x0 = 1,0,0,0 (velocity at t0 at the rate of the\n"
        "first segment). Output: 't,x1,x2,v1,v2', one row per knot, or with --dt one row at\n"
        "every t0 + k*DT <= tN; where the velocity jumps at a knot the value after the jump\n"
        "is printed (%%.17g).\n"
        "  -h, --help  this text    --version  version and real type\n"
        "Options also take the form --opt=value.\n"
        "Exit: 0 ok, 2 usage, 3 unreadable file, bad input line, numerical error or output\n"
        "that could not be written.\n");
}

typedef struct {
    double *t, *w;
    size_t n, cap;
} knots;

static int push(knots *k, double t, double w)
{
    if (k->n == k->cap) {
        size_t nc = k->cap ? 2 * k->cap : 256;
        double *nt = realloc(k->t, nc * sizeof *nt);
        double *nw;
        if (!nt) return -1;
        k->t = nt;
        nw = realloc(k->w, nc * sizeof *nw);
        if (!nw) return -1;
        k->w = nw;
        k->cap = nc;
    }
    k->t[k->n] = t;
    k->w[k->n] = w;
    k->n++;
    return 0;
}

static int bad_line(const char *file, long line, const char *msg)
{
    fprintf(stderr, "gyrokit cvg: %s:%ld: %s\n", gk_cli_input_name(file), line, msg);
    return GK_EXIT_INPUT;
}

static int read_rates(const char *file, knots *k)
{
    char buf[1024];
    FILE *f = NULL;
    long line = 0;
    int r;
    if (gk_cli_open_input(CMD, file, &f) != 0) return GK_EXIT_INPUT;
    while ((r = gk_cli_read_line(f, buf, sizeof buf)) != 0) {
        char *comma;
        double t, w;
        line++;
        if (r < 0) {
            gk_cli_close_input(f);
            return bad_line(file, line, "line too long");
        }
        if (line == 1) {
            char *p = buf;
            while (*p == ' ' || *p == '\t') p++;
            if (strncmp(p, "\xEF\xBB\xBF", 3) == 0) p += 3;
            if (strcmp(p, "t,omega") != 0) {
                gk_cli_close_input(f);
                return bad_line(file, line, "header must be 't,omega'");
            }
            continue;
        }
        if (buf[0] == '\0' || strspn(buf, " \t") == strlen(buf)) {
            gk_cli_close_input(f);
            return bad_line(file, line, "empty line");
        }
        comma = strchr(buf, ',');
        if (!comma || strchr(comma + 1, ',')) {
            gk_cli_close_input(f);
            return bad_line(file, line, "expected two fields 't,omega'");
        }
        *comma = '\0';
        if (gk_cli_parse_real(buf, &t) || gk_cli_parse_real(comma + 1, &w)) {
            gk_cli_close_input(f);
            return bad_line(file, line, "not a finite number");
        }
        if (k->n > 0 && !(t > k->t[k->n - 1])) {
            gk_cli_close_input(f);
            return bad_line(file, line, "t must be strictly increasing");
        }
        if (push(k, t, w)) {
            gk_cli_close_input(f);
            fprintf(stderr, "gyrokit cvg: out of memory\n");
            return GK_EXIT_INPUT;
        }
    }
    r = gk_cli_input_error(CMD, file, f);
    gk_cli_close_input(f);
    if (r != 0) return r;
    if (line == 0) return bad_line(file, 1, "empty file (header 't,omega' expected)");
    if (k->n < 2) return bad_line(file, line, "at least two knots are needed");
    return GK_EXIT_OK;
}

static int print_row(double t, const gk_real x[4])
{
    return gk_cli_printf("%.17g,%.17g,%.17g,%.17g,%.17g\n", t, (double)x[0], (double)x[1],
                         (double)x[2], (double)x[3]);
}

enum { OPT_METHOD = GK_CLI_OPT_FIRST, OPT_K, OPT_OMEGA, OPT_X0, OPT_DT };

static const struct option long_opts[] = {
    {"method", required_argument, NULL, OPT_METHOD}, {"K", required_argument, NULL, OPT_K},
    {"omega", required_argument, NULL, OPT_OMEGA},   {"x0", required_argument, NULL, OPT_X0},
    {"dt", required_argument, NULL, OPT_DT},         GK_CLI_STD_OPTIONS,
};

int gk_cmd_cvg(int argc, char **argv)
{
    const char *file = NULL, *method = "linear";
    double K = -0.8, om = 2.6832815729997476, dt = 0.0, x0d[4] = {1.0, 0.0, 0.0, 0.0};
    int have_dt = 0, i, c, rc, mode;
    knots k = {NULL, NULL, 0, 0};
    gk_cvg_config cfg;
    gk_cvg s;
    gk_real x0[4], x[4];
    gk_status st;
    size_t j, nout = 0;

    gk_cli_getopt_begin();
    while ((c = gk_cli_getopt(CMD, argc, argv, "", long_opts)) != -1) {
        const char *v = optarg;
        double val;
        switch (c) {
        case GK_CLI_OPT_ERROR:
            return GK_EXIT_USAGE;
        case GK_CLI_OPT_HELP:
            help();
            return gk_cli_finish(CMD, GK_EXIT_OK);
        case GK_CLI_OPT_VERSION:
            return gk_cli_version(CMD);
        case OPT_METHOD:
            if (strcmp(v, "step") && strcmp(v, "step-mid") && strcmp(v, "linear"))
                return gk_cli_usage_error(CMD, "--method must be step, step-mid or linear", v);
            method = v;
            break;
        case OPT_X0:
            if (gk_cli_parse_list(v, x0d, 4))
                return gk_cli_usage_error(CMD, "--x0 needs four numbers X1,X2,V1,V2", v);
            break;
        default:
            if (gk_cli_parse_real(v, &val))
                return gk_cli_usage_error(CMD, "not a finite number", v);
            if (c == OPT_K) {
                if (!(val >= -1.0 && val <= 1.0))
                    return gk_cli_usage_error(CMD, "--K must be in [-1, 1]", v);
                K = val;
            } else if (c == OPT_OMEGA) {
                if (!(val > 0.0)) return gk_cli_usage_error(CMD, "--omega must be > 0", v);
                om = val;
            } else {
                if (!(val > 0.0)) return gk_cli_usage_error(CMD, "--dt must be > 0", v);
                dt = val;
                have_dt = 1;
            }
            break;
        }
    }
    if (optind < argc) file = argv[optind];
    if (optind + 1 < argc)
        return gk_cli_usage_error(CMD, "only one RATE.csv is accepted", argv[optind + 1]);
    if (!file) return gk_cli_usage_error(CMD, "RATE.csv (or - for stdin) is required", NULL);
    rc = read_rates(file, &k);
    if (rc != GK_EXIT_OK) goto done;
    mode = strcmp(method, "linear") == 0 ? 0 : strcmp(method, "step") == 0 ? 1 : 2;

    cfg.K = (gk_real)K;
    cfg.omega = (gk_real)om;
    for (i = 0; i < 4; i++) x0[i] = (gk_real)x0d[i];
    {
        double wa = mode == 2 ? 0.5 * (k.w[0] + k.w[1]) : k.w[0];
        st = gk_cvg_init(&s, &cfg);
        if (st != GK_OK) {
            fprintf(stderr, "gyrokit cvg: configuration: %s\n", gk_status_str(st));
            rc = GK_EXIT_USAGE;
            goto done;
        }
        st = gk_cvg_set_state(&s, (gk_real)k.t[0], x0, (gk_real)wa);
        if (st != GK_OK) {
            fprintf(stderr, "gyrokit cvg: initial state: %s\n", gk_status_str(st));
            rc = GK_EXIT_INPUT;
            goto done;
        }
    }
    if (gk_cli_printf("t,x1,x2,v1,v2\n")) goto write_failed;
    if (!have_dt) {
        gk_cvg_get(&s, x);
        if (print_row(k.t[0], x)) goto write_failed;
    } else {
        /* first output time t0 */
        nout = 0;
        if (!((k.t[k.n - 1] - k.t[0]) / dt <= 1e7)) {
            fprintf(stderr, "gyrokit cvg: --dt %.17g: more than 1e7 output rows\n", dt);
            rc = GK_EXIT_USAGE;
            goto done;
        }
    }
    for (j = 0; j + 1 < k.n; j++) {
        double h = k.t[j + 1] - k.t[j], wa, wb;
        if (mode == 0) {
            wa = k.w[j];
            wb = k.w[j + 1];
        } else if (mode == 1) {
            wa = wb = k.w[j];
        } else {
            wa = wb = 0.5 * (k.w[j] + k.w[j + 1]);
        }
        st = gk_cvg_step_linear(&s, (gk_real)h, (gk_real)wa, (gk_real)wb);
        if (st != GK_OK) {
            /* data line of knot j+1 is file line j+3 (header is line 1) */
            fprintf(stderr, "gyrokit cvg: %s:%lu: segment [%.17g, %.17g]: %s\n",
                    gk_cli_input_name(file), (unsigned long)(j + 3), k.t[j], k.t[j + 1],
                    gk_status_str(st));
            rc = GK_EXIT_INPUT;
            goto done;
        }
        if (!have_dt) {
            if (j + 2 < k.n) {
                double wn = mode == 0   ? k.w[j + 1]
                            : mode == 1 ? k.w[j + 1]
                                        : 0.5 * (k.w[j + 1] + k.w[j + 2]);
                gk_cvg_get_after(&s, (gk_real)wn, x);
            } else {
                gk_cvg_get(&s, x);
            }
            if (print_row(k.t[j + 1], x)) goto write_failed;
        } else {
            /* outputs t0 + m*DT in [t_j, t_j+1) (last segment: up to tN inclusive, with a
             * relative slack of 1e-9 DT so that an exact multiple is not lost to rounding) */
            int last = j + 2 == k.n;
            for (;;) {
                double to = k.t[0] + (double)nout * dt, tau;
                if (last) {
                    if (to > k.t[j + 1] + 1e-9 * dt) break;
                    if (to > k.t[j + 1]) to = k.t[j + 1];
                } else if (!(to < k.t[j + 1])) {
                    break;
                }
                tau = to - k.t[j];
                if (tau < 0.0) tau = 0.0;
                if (tau > h) tau = h;
                st = gk_cvg_eval(&s, (gk_real)tau, x);
                if (st != GK_OK) {
                    fprintf(stderr, "gyrokit cvg: %s:%lu: output at t = %.17g: %s\n",
                            gk_cli_input_name(file), (unsigned long)(j + 3), to, gk_status_str(st));
                    rc = GK_EXIT_INPUT;
                    goto done;
                }
                if (print_row(to, x)) goto write_failed;
                nout++;
                if (nout > 100000000u) break;
            }
        }
    }
    rc = GK_EXIT_OK;
    goto done;
write_failed:
    rc = GK_EXIT_INPUT; /* gk_cli_finish names the failure */
done:
    free(k.t);
    free(k.w);
    return gk_cli_finish(CMD, rc);
}
