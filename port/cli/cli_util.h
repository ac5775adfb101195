/* cli_util.h - helpers shared by the gyrokit CLI's subcommands (host code, not firmware). */
#ifndef GYROKIT_CLI_UTIL_H
#define GYROKIT_CLI_UTIL_H

#include <stddef.h>
#include <stdio.h>

#include "gyrokit/gk_common.h"

/* Exit codes of every subcommand. */
#define GK_EXIT_OK 0
#define GK_EXIT_USAGE 2 /* bad command line: message on stderr */
#define GK_EXIT_INPUT 3 /* bad input data or numerical error: names the line/value */

/* Strict parse of one finite real: the whole string must be a number. 0 on success. */
int gk_cli_parse_real(const char *s, double *out);
/* Strict parse of a decimal integer in [lo, hi]. 0 on success. */
int gk_cli_parse_long(const char *s, long lo, long hi, long *out);
/* Parse exactly n comma-separated finite reals ("1,0,0,0"). 0 on success. */
int gk_cli_parse_list(const char *s, double *out, size_t n);

/* Reads one line (without the newline, CR stripped) into buf. Returns 1 on a line, 0 at EOF,
 * -1 when the line does not fit in the buffer. */
int gk_cli_read_line(FILE *f, char *buf, size_t size);

/* Print a usage error "gyrokit <cmd>: <msg>" and return GK_EXIT_USAGE. */
int gk_cli_usage_error(const char *cmd, const char *msg, const char *arg);

/* Shared options table helper: returns the value following argv[*i] or NULL (and prints a usage
 * error) when it is missing. Advances *i. */
const char *gk_cli_option_value(const char *cmd, int argc, char **argv, int *i);

#endif
