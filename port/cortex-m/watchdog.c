/*
 * watchdog.c - instruction-count watchdog of the emulated target tests (see watchdog.h).
 * Target-only file, linked into the Unity test images (not into libgyrokit, not into the
 * benchmark images, whose counts an interrupt would disturb).
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "semihost.h"
#include "watchdog.h"

typedef void (*gk_wd_test_fn)(void);
void __real_UnityDefaultTestRun(gk_wd_test_fn func, const char *name, int line);
void __wrap_UnityDefaultTestRun(gk_wd_test_fn func, const char *name, int line);
void SysTick_Handler(void);
void gk_watchdog_start(void);

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define INSN_PER_TICK 40u /* 1 ns per instruction, SysTick at the 25 MHz processor clock */
#define RELOAD_TICKS (GK_WD_PERIOD_INSNS / INSN_PER_TICK)

#define GK_SH_SYS_GET_CMDLINE 0x15u
#define MAX_RULES 64

static char g_cmdline[2048];
static struct {
    const char *name;
    uint64_t budget;
} g_rules[MAX_RULES];
static unsigned g_nrules;
static uint64_t g_default = GK_WD_DEFAULT_BUDGET;
static volatile uint64_t g_periods; /* completed SysTick periods */
static volatile uint64_t g_test_start;
static volatile uint64_t g_test_budget;
static const char *volatile g_test_name;
static uint64_t g_worst;
static const char *g_worst_name;

static int streq(const char *a, const char *b)
{
    while (*a != '\0' && *a == *b) {
        ++a;
        ++b;
    }
    return *a == *b;
}

static uint64_t parse_u64(const char *s)
{
    uint64_t v = 0u;
    while (*s >= '0' && *s <= '9') {
        v = v * 10u + (uint64_t)(*s - '0');
        ++s;
    }
    return v;
}

/* Splits "prog wd=N wd.test_x=N ..." into rules (in place). */
static void parse_cmdline(void)
{
    volatile uint32_t block[2];
    char *p = g_cmdline;
    block[0] = (uint32_t)(uintptr_t)g_cmdline;
    block[1] = sizeof g_cmdline - 1u;
    if (gk_semihost(GK_SH_SYS_GET_CMDLINE, (uintptr_t)block) != 0u) {
        return;
    }
    g_cmdline[sizeof g_cmdline - 1u] = '\0';
    while (*p != '\0') {
        char *tok;
        while (*p == ' ') {
            ++p;
        }
        tok = p;
        while (*p != '\0' && *p != ' ') {
            ++p;
        }
        if (*p == ' ') {
            *p++ = '\0';
        }
        if (tok[0] == 'w' && tok[1] == 'd') {
            if (tok[2] == '=') {
                g_default = parse_u64(tok + 3);
            } else if (tok[2] == '.' && g_nrules < MAX_RULES) {
                char *eq = tok + 3;
                while (*eq != '\0' && *eq != '=') {
                    ++eq;
                }
                if (*eq == '=') {
                    *eq = '\0';
                    g_rules[g_nrules].name = tok + 3;
                    g_rules[g_nrules].budget = parse_u64(eq + 1);
                    ++g_nrules;
                }
            }
        }
    }
}

uint64_t gk_wd_icount(void)
{
    uint64_t periods;
    uint32_t cvr;
    do { /* a consistent pair across a reload */
        periods = g_periods;
        cvr = SYST_CVR;
    } while (periods != g_periods);
    return periods * GK_WD_PERIOD_INSNS + (uint64_t)(RELOAD_TICKS - 1u - cvr) * INSN_PER_TICK;
}

void gk_wd_set_budget(uint64_t instructions) { g_test_budget = instructions; }

static void put_u64(uint64_t v)
{
    char buf[24];
    unsigned i = sizeof buf - 1u;
    buf[i] = '\0';
    do {
        buf[--i] = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v != 0u && i > 0u);
    gk_sh_write0(&buf[i]);
}

static void over_budget(uint64_t used)
{
    gk_sh_write0("\n*** INSTRUCTION BUDGET EXCEEDED: ");
    gk_sh_write0(g_test_name);
    gk_sh_write0(" ran ");
    put_u64(used);
    gk_sh_write0(" instructions, budget ");
    put_u64(g_test_budget);
    gk_sh_write0(" (port/cortex-m/test_budgets.txt)\n");
    gk_sh_exit(GK_WD_EXIT);
}

/* Every GK_WD_PERIOD_INSNS instructions: stops a test case that is still running past its
 * budget (a hang included). */
void SysTick_Handler(void)
{
    uint64_t used;
    g_periods = g_periods + 1u;
    if (g_test_name == NULL) {
        return;
    }
    used = gk_wd_icount() - g_test_start;
    if (used > g_test_budget) {
        over_budget(used);
    }
}

/* At the end of a test case: the exact count against the budget (a case shorter than one
 * watchdog period is checked here). */
static void finish_test(void)
{
    if (g_test_name != NULL) {
        uint64_t used = gk_wd_icount() - g_test_start;
        if (used > g_test_budget) {
            over_budget(used);
        }
        /* One line per test case (run_target_tests.py keeps them in <suite>.icount). */
        printf("watchdog: test %s: %llu instructions (budget %llu)\n", g_test_name,
               (unsigned long long)used, (unsigned long long)g_test_budget);
        if (used > g_worst) {
            g_worst = used;
            g_worst_name = g_test_name;
        }
    }
}

void __wrap_UnityDefaultTestRun(gk_wd_test_fn func, const char *name, int line)
{
    unsigned i;
    uint64_t budget = g_default;
    finish_test();
    for (i = 0; i < g_nrules; ++i) {
        if (streq(g_rules[i].name, name)) {
            budget = g_rules[i].budget;
        }
    }
    g_test_budget = budget;
    g_test_start = gk_wd_icount();
    g_test_name = name;
    __real_UnityDefaultTestRun(func, name, line);
    finish_test();
    g_test_name = NULL;
}

static void report_at_exit(void)
{
    /* Read by run_target_tests.py (icount column). */
    printf("watchdog: %llu instructions in total; longest test case %s: %llu instructions\n",
           (unsigned long long)gk_wd_icount(), g_worst_name != NULL ? g_worst_name : "-",
           (unsigned long long)g_worst);
}

/* Called by Reset_Handler before main (strong definition of startup.c's weak hook). */
void gk_watchdog_start(void)
{
    parse_cmdline();
    SYST_RVR = RELOAD_TICKS - 1u;
    SYST_CVR = 0u;
    SYST_CSR = 0x7u; /* enable, interrupt, processor clock */
    (void)atexit(report_at_exit);
}
