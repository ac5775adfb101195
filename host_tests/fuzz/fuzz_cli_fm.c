/* fuzz_cli_fm.c - libFuzzer target: `gyrokit fm` end to end (option parsing and its input
 * parser) through gk_cmd_fm(); input format in cli_harness.h. Property: exit code 0, 2 or 3,
 * no crash, no sanitizer report. */
#include "cli_harness.h"

int gk_cmd_fm(int argc, char **argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    (void)fz_run_cli(gk_cmd_fm, "fm", data, size);
    return 0;
}
