/* fuzz_cli_tfg_demod.c - libFuzzer target: `gyrokit tfg-demod` end to end (option parsing and its input
 * parser) through gk_cmd_tfg_demod(); input format in cli_harness.h. Property: exit code 0, 2 or 3,
 * no crash, no sanitizer report. */
#include "cli_harness.h"

int gk_cmd_tfg_demod(int argc, char **argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    (void)fz_run_cli(gk_cmd_tfg_demod, "tfg-demod", data, size);
    return 0;
}
