/* fuzz_cli_cvg.c - libFuzzer target: `gyrokit cvg` end to end (option parsing and its input
 * parser) through gk_cmd_cvg(); input format in cli_harness.h. Property: exit code 0, 2 or 3,
 * no crash, no sanitizer report. */
#include "cli_harness.h"

int gk_cmd_cvg(int argc, char **argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Output rows with --dt are (tN - t0)/DT, up to the CLI's limit of 1e7 (each costs a segment
 * evaluation and a printf): inputs asking for more than 2e3 rows are skipped so that one
 * execution stays in the millisecond range. The 1e7 limit itself is tested in pytest. */
static int too_many_rows(const uint8_t *data, size_t size)
{
    char buf[4097], *p, *dtp;
    double dt, lo = 1e308, hi = -1e308;
    size_t n = size < sizeof buf - 1 ? size : sizeof buf - 1;
    memcpy(buf, data, n);
    buf[n] = '\0';
    dtp = strstr(buf, "--dt ");
    p = strchr(buf, '\n');
    if (!dtp || !p || dtp > p) return 0;
    dt = strtod(dtp + 5, NULL);
    for (; p; p = strchr(p + 1, '\n')) {
        double t = strtod(p + 1, NULL);
        if (t < lo) lo = t;
        if (t > hi) hi = t;
    }
    return !(dt > 0) || (hi - lo) / dt > 2e3;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (too_many_rows(data, size)) return 0;
    (void)fz_run_cli(gk_cmd_cvg, "cvg", data, size);
    return 0;
}
