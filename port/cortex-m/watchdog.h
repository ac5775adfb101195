/*
 * watchdog.h - instruction-count watchdog of the emulated target tests (test images only).
 *
 * Under `qemu-system-arm -icount shift=0` the virtual clock advances 1 ns per executed guest
 * instruction, and SysTick (processor clock, 25 MHz on the mps2 boards) ticks once per 40
 * instructions, independent of the host's speed or load. watchdog.c starts SysTick before
 * main(), tracks each Unity test case (RUN_TEST is routed through it by the linker option
 * --wrap=UnityDefaultTestRun) and stops the run with exit status GK_WD_EXIT and the line
 * "*** INSTRUCTION BUDGET EXCEEDED: <test> ..." when a test case runs past its budget.
 *
 * Budgets come from the semihosting command line (run_target_tests.py passes them from
 * port/cortex-m/test_budgets.txt): "wd=<N>" is the default budget of every test case in
 * instructions, "wd.<test>=<N>" the budget of one test case. A running test case is checked
 * every GK_WD_PERIOD_INSNS instructions (so a hang stops within that of its budget), and a
 * finished one exactly, against its instruction count.
 *
 * Test files shared with the host include this header under #ifdef GK_TARGET_WATCHDOG (defined
 * for the target builds of host_tests/test_*.c only). A count taken around a call includes the
 * SysTick handler when its interrupt falls inside (some tens of instructions, at most once per
 * GK_WD_PERIOD_INSNS): a WCET check allows for it.
 */
#ifndef GK_PORT_WATCHDOG_H
#define GK_PORT_WATCHDOG_H

#include <stdint.h>

#define GK_WD_EXIT 123                      /* exit status of a test over its budget */
#define GK_WD_PERIOD_INSNS 10000000u        /* watchdog check interval, instructions */
#define GK_WD_DEFAULT_BUDGET 20000000000ull /* per test case when no wd= is given */

/* Instructions executed since the watchdog started (exact under -icount shift=0). */
uint64_t gk_wd_icount(void);

/* Sets the budget of the running test case, in instructions from its start (a test may
 * tighten or widen its own bound; the next RUN_TEST gets its configured budget again). */
void gk_wd_set_budget(uint64_t instructions);

#endif
