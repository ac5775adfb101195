/* cli_util.c - option parsing, strict number parsing, checked input and output for the gyrokit
 * CLI (conventions in cli_util.h). */
#include "cli_util.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

/* output failure of the running command: set by gk_cli_printf, read by gk_cli_finish */
static int out_failed;
static int out_errno;

void gk_cli_getopt_begin(void)
{
#if defined(__GLIBC__)
    optind = 0; /* glibc: full re-initialisation (argument permutation state included) */
#else
    optind = 1;
#endif
    opterr = 0;
}

int gk_cli_getopt(const char *cmd, int argc, char **argv, const char *shortopts,
                  const struct option *longopts)
{
    char spec[64];
    int longidx = -1, c;
    /* ':' first: a missing value returns ':' instead of printing glibc's message */
    if (strlen(shortopts) + 3 > sizeof spec) return GK_CLI_OPT_ERROR;
    strcpy(spec, ":h");
    strcat(spec, shortopts);
    opterr = 0;
    c = getopt_long(argc, argv, spec, longopts, &longidx);
    if (c == '?' || c == ':') {
        /* the offending word: a long option is argv[optind - 1]; a short one is -<optopt> */
        const char *word = (optind >= 1 && optind <= argc) ? argv[optind - 1] : NULL;
        char shortname[3] = {'-', '?', '\0'};
        if (word == NULL || strncmp(word, "--", 2) != 0) {
            shortname[1] = (optopt > ' ' && optopt < 127) ? (char)optopt : '?';
            word = shortname;
        }
        gk_cli_usage_error(cmd,
                           c == ':'                                     ? "option needs a value"
                           : (optopt != 0 && strchr(word, '=') != NULL) ? "option takes no value"
                                                                        : "unknown option",
                           word);
        return GK_CLI_OPT_ERROR;
    }
    return c;
}

int gk_cli_version(const char *cmd)
{
    gk_cli_printf("gyrokit %s %s (real type %s)\n", cmd, gk_version(), gk_real_name());
    return gk_cli_finish(cmd, GK_EXIT_OK);
}

int gk_cli_parse_real(const char *s, double *out)
{
    char *end = NULL;
    double v;
    if (s == NULL || out == NULL) return -1;
    while (*s == ' ' || *s == '\t') s++;
    if (*s == '\0') return -1;
    errno = 0;
    v = strtod(s, &end);
    if (end == s) return -1;
    while (*end == ' ' || *end == '\t') end++;
    if (*end != '\0' || !isfinite(v)) return -1;
    /* ERANGE: overflow (HUGE_VAL, rejected above as not finite) or underflow: a subnormal or
     * zero result is the correctly rounded value of a finite number, accepted */
    if (errno == ERANGE && !(fabs(v) < DBL_MIN)) return -1;
    *out = v;
    return 0;
}

int gk_cli_parse_long(const char *s, long lo, long hi, long *out)
{
    char *end = NULL;
    long v;
    if (s == NULL || out == NULL || *s == '\0') return -1;
    errno = 0;
    v = strtol(s, &end, 10);
    if (end == s || *end != '\0' || errno == ERANGE || v < lo || v > hi) return -1;
    *out = v;
    return 0;
}

int gk_cli_parse_list(const char *s, double *out, size_t n)
{
    char buf[512];
    char *p, *tok;
    size_t k = 0;
    if (s == NULL || strlen(s) >= sizeof buf) return -1;
    strcpy(buf, s);
    p = buf;
    for (;;) {
        char *comma = strchr(p, ',');
        if (comma) *comma = '\0';
        tok = p;
        if (k >= n || gk_cli_parse_real(tok, &out[k]) != 0) return -1;
        k++;
        if (!comma) break;
        p = comma + 1;
    }
    return k == n ? 0 : -1;
}

int gk_cli_read_line(FILE *f, char *buf, size_t size)
{
    size_t len;
    if (fgets(buf, (int)size, f) == NULL) return 0;
    len = strlen(buf);
    if (len > 0 && buf[len - 1] == '\n') {
        buf[--len] = '\0';
    } else if (!feof(f)) {
        int c;
        while ((c = fgetc(f)) != EOF && c != '\n') {
        }
        return -1;
    }
    if (len > 0 && buf[len - 1] == '\r') buf[--len] = '\0';
    return 1;
}

const char *gk_cli_input_name(const char *path)
{
    return (path == NULL || strcmp(path, "-") == 0) ? "<stdin>" : path;
}

int gk_cli_open_input(const char *cmd, const char *path, FILE **f)
{
    if (path == NULL || strcmp(path, "-") == 0) {
        *f = stdin;
        return 0;
    }
    errno = 0;
    *f = fopen(path, "r");
    if (*f == NULL) {
        fprintf(stderr, "gyrokit %s: cannot open '%s': %s\n", cmd, path,
                strerror(errno ? errno : EIO));
        return GK_EXIT_INPUT;
    }
    return 0;
}

int gk_cli_input_error(const char *cmd, const char *path, FILE *f)
{
    if (f != NULL && ferror(f)) {
        int e = errno ? errno : EIO;
        fprintf(stderr, "gyrokit %s: error reading '%s': %s\n", cmd, gk_cli_input_name(path),
                strerror(e));
        return GK_EXIT_INPUT;
    }
    return 0;
}

void gk_cli_close_input(FILE *f)
{
    if (f != NULL && f != stdin) fclose(f);
}

int gk_cli_printf(const char *fmt, ...)
{
    va_list ap;
    int r;
    va_start(ap, fmt);
    errno = 0;
    r = vfprintf(stdout, fmt, ap);
    va_end(ap);
    if (r < 0) {
        if (!out_failed) out_errno = errno ? errno : EIO;
        out_failed = 1;
        return -1;
    }
    return 0;
}

int gk_cli_out_failed(void)
{
    if (!out_failed && ferror(stdout)) {
        out_failed = 1;
        out_errno = errno ? errno : EIO;
    }
    return out_failed;
}

int gk_cli_finish(const char *cmd, int rc)
{
    int failed;
    errno = 0;
    if (fflush(stdout) != 0 && !out_failed) {
        out_failed = 1;
        out_errno = errno ? errno : EIO;
    }
    if (!out_failed && ferror(stdout)) {
        out_failed = 1;
        out_errno = EIO;
    }
    failed = out_failed;
    if (failed) {
        fprintf(stderr, "gyrokit%s%s: cannot write standard output: %s\n", cmd ? " " : "",
                cmd ? cmd : "", strerror(out_errno));
        clearerr(stdout);
    }
    out_failed = 0;
    out_errno = 0;
    return failed ? GK_EXIT_INPUT : rc;
}

int gk_cli_usage_error(const char *cmd, const char *msg, const char *arg)
{
    if (arg)
        fprintf(stderr, "gyrokit %s: %s: '%s' (try 'gyrokit %s --help')\n", cmd, msg, arg, cmd);
    else
        fprintf(stderr, "gyrokit %s: %s (try 'gyrokit %s --help')\n", cmd, msg, cmd);
    return GK_EXIT_USAGE;
}

const char *gk_cli_option_value(const char *cmd, int argc, char **argv, int *i)
{
    if (*i + 1 >= argc) {
        gk_cli_usage_error(cmd, "option needs a value", argv[*i]);
        return NULL;
    }
    *i += 1;
    return argv[*i];
}
