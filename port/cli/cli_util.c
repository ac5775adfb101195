/* cli_util.c - strict number parsing and line reading for the gyrokit CLI. */
#include "cli_util.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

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
    if (*end != '\0' || errno == ERANGE || !isfinite(v)) return -1;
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
