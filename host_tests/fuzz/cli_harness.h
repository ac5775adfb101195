/* cli_harness.h - drive a CLI subcommand gk_cmd_<name>(argc, argv) from fuzz bytes.
 * Input: the first line holds the arguments after the subcommand name, separated by spaces
 * (at most 24); a token "@FILE" is replaced by the path of a file holding the rest of the input,
 * otherwise the rest of the input is the subcommand's stdin. stdout and stderr go to /dev/null
 * during the call (the FILE pointers are swapped, so libFuzzer's own output is unaffected).
 * Property: the exit code is one of the documented ones (0, 2, 3), nothing crashes. */
#ifndef GK_FUZZ_CLI_HARNESS_H
#define GK_FUZZ_CLI_HARNESS_H

#define _GNU_SOURCE
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "cli_util.h"

static FILE *fz_devnull;
static int fz_memfd = -1;

static int fz_run_cli(int (*cmd)(int, char **), const char *name, const uint8_t *data, size_t size)
{
    char argbuf[1024], path[64];
    char *argv[26];
    int argc = 0, rc;
    size_t n = 0;
    const uint8_t *rest;
    size_t nrest;
    FILE *in, *so = stdout, *se = stderr, *si = stdin;
    char *tok, *save = NULL;

    if (!fz_devnull) fz_devnull = fopen("/dev/null", "w");
    if (fz_memfd < 0) fz_memfd = memfd_create("gk_fuzz_input", 0);
    if (!fz_devnull || fz_memfd < 0) abort();
    while (n < size && data[n] != '\n' && n < sizeof argbuf - 1) n++;
    memcpy(argbuf, data, n);
    argbuf[n] = '\0';
    rest = data + (n < size ? n + 1 : n);
    nrest = size - (size_t)(rest - data);
    argv[argc++] = (char *)name;
    for (tok = strtok_r(argbuf, " ", &save); tok && argc < 25; tok = strtok_r(NULL, " ", &save))
        argv[argc++] = tok;
    argv[argc] = NULL;
    snprintf(path, sizeof path, "/proc/self/fd/%d", fz_memfd);
    {
        int k;
        for (k = 1; k < argc; k++)
            if (strcmp(argv[k], "@FILE") == 0) argv[k] = path;
    }
    if (ftruncate(fz_memfd, 0) != 0 || pwrite(fz_memfd, rest, nrest, 0) != (ssize_t)nrest) abort();
    in = fmemopen((void *)(nrest ? rest : (const uint8_t *)""), nrest ? nrest : 1, "r");
    if (!in) abort();
    if (!nrest) (void)fgetc(in); /* empty stdin */
    stdout = fz_devnull;
    stderr = fz_devnull;
    stdin = in;
    rc = cmd(argc, argv);
    fflush(fz_devnull);
    stdout = so;
    stderr = se;
    stdin = si;
    fclose(in);
    if (rc != GK_EXIT_OK && rc != GK_EXIT_USAGE && rc != GK_EXIT_INPUT) {
        fprintf(stderr, "%s: undocumented exit code %d\n", name, rc);
        abort();
    }
    return rc;
}

#endif
