/* cli_util.h - conventions shared by the gyrokit CLI's subcommands (host code, not firmware).
 *
 * Every subcommand follows the same rules (a new cmd_*.c uses these helpers to do so):
 *  - options are parsed with getopt_long: `--opt value` and `--opt=value` (and, for the
 *    one-letter ones, `-o value`), `-h`/`--help`, `--version`, `--` ends the options;
 *    options and operands may be mixed. Parse with gk_cli_getopt() and a table that ends with
 *    GK_CLI_STD_OPTIONS; an unknown option or a missing value prints one line and exits 2.
 *  - an input file operand `-` (or no operand where the command says so) means stdin:
 *    gk_cli_open_input(); a file that cannot be opened or read is reported with its name and
 *    the system's reason (strerror(errno)), exit 3.
 *  - every write to stdout goes through gk_cli_printf() (or is followed by a
 *    gk_cli_out_failed() check); gk_cli_finish() flushes and checks stdout before the command
 *    returns: a failed write (full disk, closed pipe, /dev/full) prints
 *    "gyrokit <cmd>: cannot write standard output: <reason>" and exits 3.
 *  - reals are read with gk_cli_parse_real(): any finite number strtod accepts, subnormal
 *    numbers (1e-310) included; NaN, Inf and overflow (1e999) are rejected.
 *  - reals are printed with %.17g (GK_CLI_REAL_FMT): a double printed so reads back exactly.
 */
#ifndef GYROKIT_CLI_UTIL_H
#define GYROKIT_CLI_UTIL_H

#include <getopt.h>
#include <stddef.h>
#include <stdio.h>

#include "gyrokit/gk_common.h"

/* Exit codes of every subcommand. */
#define GK_EXIT_OK 0
#define GK_EXIT_USAGE 2 /* bad command line: message on stderr */
#define GK_EXIT_INPUT 3 /* bad/unreadable input, numerical error, or output write failure */

/* printf format of one real: enough digits that the value reads back exactly. */
#define GK_CLI_REAL_FMT "%.17g"

/* getopt_long values of the options every subcommand has. */
#define GK_CLI_OPT_HELP 'h'
#define GK_CLI_OPT_VERSION 0x100
/* the first value free for a subcommand's own long-only options */
#define GK_CLI_OPT_FIRST 0x101
/* GK_CLI_OPT_ERROR: gk_cli_getopt() printed a usage error, return GK_EXIT_USAGE */
#define GK_CLI_OPT_ERROR (-2)
/* last entries of every long-option table */
#define GK_CLI_STD_OPTIONS                                                                         \
    {"help", no_argument, NULL, GK_CLI_OPT_HELP},                                                  \
        {"version", no_argument, NULL, GK_CLI_OPT_VERSION},                                        \
    {                                                                                              \
        NULL, 0, NULL, 0                                                                           \
    }

/* Start parsing a new argv (resets getopt's state; call once before the gk_cli_getopt loop). */
void gk_cli_getopt_begin(void);
/* getopt_long(argc, argv, shortopts, longopts) with the CLI's messages: returns the option's
 * value, -1 after the last option (operands are then argv[optind..argc-1]), or
 * GK_CLI_OPT_ERROR after printing "gyrokit <cmd>: unknown option '...'" or
 * "... option needs a value: '...'". shortopts need not list 'h' (added). The value of an
 * option is in `optarg`. */
int gk_cli_getopt(const char *cmd, int argc, char **argv, const char *shortopts,
                  const struct option *longopts);

/* Print "gyrokit <cmd> <version> (real type <t>)" (checked), return gk_cli_finish(cmd, 0). */
int gk_cli_version(const char *cmd);

/* Strict parse of one finite real: the whole string must be a number (leading/trailing blanks
 * allowed). Subnormal results are accepted; an underflow to zero gives 0; NaN, Inf and
 * overflow are rejected. 0 on success. */
int gk_cli_parse_real(const char *s, double *out);
/* Strict parse of a decimal integer in [lo, hi]. 0 on success. */
int gk_cli_parse_long(const char *s, long lo, long hi, long *out);
/* Parse exactly n comma-separated finite reals ("1,0,0,0"). 0 on success. */
int gk_cli_parse_list(const char *s, double *out, size_t n);

/* Reads one line (without the newline, CR stripped) into buf. Returns 1 on a line, 0 at EOF
 * (or a read error: check gk_cli_input_error()), -1 when the line does not fit in the buffer. */
int gk_cli_read_line(FILE *f, char *buf, size_t size);

/* Open an input file operand: NULL or "-" is stdin (name "<stdin>"). On failure prints
 * "gyrokit <cmd>: cannot open '<path>': <strerror(errno)>" and returns GK_EXIT_INPUT. */
int gk_cli_open_input(const char *cmd, const char *path, FILE **f);
/* Display name of an input operand ("<stdin>" for NULL or "-"). */
const char *gk_cli_input_name(const char *path);
/* After reading: if f had a read error prints "gyrokit <cmd>: error reading '<name>': <reason>"
 * and returns GK_EXIT_INPUT, else 0. */
int gk_cli_input_error(const char *cmd, const char *path, FILE *f);
/* Close an input opened by gk_cli_open_input (stdin is left open). */
void gk_cli_close_input(FILE *f);

/* printf to stdout; returns 0, or -1 after a failed write (remembered for gk_cli_finish). */
int gk_cli_printf(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;
/* Non-zero once a write to stdout has failed (a loop can stop early). */
int gk_cli_out_failed(void);
/* Flush stdout and check every write of the command: returns rc when all output was written,
 * else prints "gyrokit <cmd>: cannot write standard output: <reason>" and returns
 * GK_EXIT_INPUT (cmd NULL: "gyrokit: ..."). Resets the failure flag (the next command starts clean). */
int gk_cli_finish(const char *cmd, int rc);

/* Print a usage error "gyrokit <cmd>: <msg>[: '<arg>'] (try ...)" and return GK_EXIT_USAGE. */
int gk_cli_usage_error(const char *cmd, const char *msg, const char *arg);

/* Superseded by gk_cli_getopt (kept for code not yet converted): the value following argv[*i]
 * or NULL (and a usage error printed) when it is missing. Advances *i. */
const char *gk_cli_option_value(const char *cmd, int argc, char **argv, int *i);

#endif
