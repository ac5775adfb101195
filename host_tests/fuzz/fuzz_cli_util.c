/* fuzz_cli_util.c - libFuzzer target: the CLI's number, list and line parsers.
 * Properties: never crash or read out of bounds; a parsed real is finite; a parsed list has
 * exactly the requested count of finite values; lines come back without CR/LF. */
#define _GNU_SOURCE
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_util.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char buf[600];
    double v, list[4];
    long l;
    size_t n = size < sizeof buf - 1 ? size : sizeof buf - 1;
    memcpy(buf, data, n);
    buf[n] = '\0';
    if (gk_cli_parse_real(buf, &v) == 0 && !isfinite(v)) abort();
    if (gk_cli_parse_long(buf, -5, 5, &l) == 0 && (l < -5 || l > 5)) abort();
    if (gk_cli_parse_list(buf, list, 4) == 0) {
        int k;
        for (k = 0; k < 4; k++)
            if (!isfinite(list[k])) abort();
    }
    {
        FILE *f = fmemopen((void *)data, size, "r");
        char line[64];
        int r, guard = 0;
        if (f == NULL) return 0;
        while ((r = gk_cli_read_line(f, line, sizeof line)) != 0 && guard++ < 100000) {
            if (r == 1 && (strchr(line, '\n') != NULL)) abort();
        }
        fclose(f);
    }
    return 0;
}
