/*
 * startup.c - minimal Cortex-M startup for the QEMU mps2 boards (AN386: Cortex-M4F,
 * AN500: Cortex-M7). Vector table, reset handler (.data copy, .bss clear, FPU
 * enable through CPACR), fault handlers that report through semihosting and exit
 * with a non-zero status so that a crash can never look like a passing test. Test images
 * also link watchdog.c (instruction-count watchdog on SysTick, started before main).
 *
 * Target-only file: not part of libgyrokit.
 */
#include <stdint.h>
#include <stdlib.h>
#include "semihost.h"

/* Symbols provided by the linker script (sections.ld). */
extern uint32_t __stack_top;
extern uint32_t __data_load;
extern uint32_t __data_start;
extern uint32_t __data_end;
extern uint32_t __bss_start__;
extern uint32_t __bss_end__;
extern uint32_t __xbss_start__;
extern uint32_t __xbss_end__;

/* Called as a hosted main with argc = 1 and a NULL-terminated argv, so that test programs
 * declared either as main(void) or main(int, char **) see defined arguments. */
int main(int argc, char **argv);
void Reset_Handler(void);
void Default_Handler(void);
void HardFault_Handler(void);
void gk_fault_report(const uint32_t *frame, uint32_t exc_return);
void SysTick_Handler(void) __attribute__((weak, alias("Default_Handler")));
/* Test images link watchdog.c, which starts the instruction-count watchdog here. */
void gk_watchdog_start(void) __attribute__((weak));
void gk_watchdog_start(void) {}

/* newlib/rdimon: opens the semihosting stdin/stdout/stderr handles. */
extern void initialise_monitor_handles(void);

/* -nostartfiles drops crti/crtn; newlib's __libc_init/fini_array still call these. */
void _init(void);
void _fini(void);
void _init(void) {}
void _fini(void) {}

#define SCB_CPACR (*(volatile uint32_t *)0xE000ED88u)
#define SCB_ICSR (*(volatile uint32_t *)0xE000ED04u)
#define SCB_CFSR (*(volatile uint32_t *)0xE000ED28u)
#define SCB_HFSR (*(volatile uint32_t *)0xE000ED2Cu)
#define SCB_MMFAR (*(volatile uint32_t *)0xE000ED34u)
#define SCB_BFAR (*(volatile uint32_t *)0xE000ED38u)
#define SCB_SHCSR (*(volatile uint32_t *)0xE000ED24u)

void Reset_Handler(void)
{
    uint32_t *src = &__data_load;
    uint32_t *dst = &__data_start;

    /* Full access to CP10/CP11 (the FPU) before any floating-point instruction. */
    SCB_CPACR |= (0xFu << 20);
    __asm__ volatile("dsb\n\tisb" ::: "memory");

    /* Enable the configurable faults so they are reported precisely, not escalated. */
    SCB_SHCSR |= (1u << 16) | (1u << 17) | (1u << 18); /* MemManage, BusFault, UsageFault */

    while (dst < &__data_end) {
        *dst++ = *src++;
    }
    for (dst = &__bss_start__; dst < &__bss_end__; ++dst) {
        *dst = 0u;
    }
    for (dst = &__xbss_start__; dst < &__xbss_end__; ++dst) {
        *dst = 0u;
    }

    initialise_monitor_handles();
    gk_watchdog_start();
    {
        static char prog[] = "gyrokit-target-test";
        static char *args[] = {prog, (char *)0};
        exit(main(1, args)); /* flushes stdio, then _exit() -> SYS_EXIT_EXTENDED */
    }
}

static void put_hex(const char *name, uint32_t v)
{
    static const char hex[] = "0123456789abcdef";
    char buf[32];
    unsigned i = 0u;
    int b;
    while (name[i] != '\0' && i < 16u) {
        buf[i] = name[i];
        ++i;
    }
    buf[i++] = '=';
    buf[i++] = '0';
    buf[i++] = 'x';
    for (b = 28; b >= 0; b -= 4) {
        buf[i++] = hex[(v >> (unsigned)b) & 0xFu];
    }
    buf[i++] = ' ';
    buf[i] = '\0';
    gk_sh_write0(buf);
}

/* Called with the stacked exception frame: r0 r1 r2 r3 r12 lr pc xpsr. */
void gk_fault_report(const uint32_t *frame, uint32_t exc_return)
{
    gk_sh_write0("\n*** CPU FAULT: ");
    put_hex("exc", SCB_ICSR & 0x1FFu);
    put_hex("pc", frame[6]);
    put_hex("lr", frame[5]);
    put_hex("cfsr", SCB_CFSR);
    put_hex("hfsr", SCB_HFSR);
    put_hex("mmfar", SCB_MMFAR);
    put_hex("bfar", SCB_BFAR);
    put_hex("exc_return", exc_return);
    gk_sh_write0("\n");
    gk_sh_exit(125);
}

__attribute__((naked)) void HardFault_Handler(void)
{
    __asm__ volatile("tst lr, #4\n\t"
                     "ite eq\n\t"
                     "mrseq r0, msp\n\t"
                     "mrsne r0, psp\n\t"
                     "mov r1, lr\n\t"
                     "b gk_fault_report\n\t");
}

void Default_Handler(void)
{
    gk_sh_write0("\n*** unexpected exception ");
    put_hex("exc", SCB_ICSR & 0x1FFu);
    gk_sh_write0("\n");
    gk_sh_exit(126);
}

typedef void (*gk_vector)(void);

/* 16 system vectors + 32 device interrupts (none is enabled by the tests). */
/* clang-format off */
__attribute__((section(".isr_vector"), used)) const gk_vector gk_vector_table[16 + 32] = {
    (gk_vector)(uintptr_t)&__stack_top,
    Reset_Handler,
    HardFault_Handler, /* NMI */
    HardFault_Handler, /* HardFault */
    HardFault_Handler, /* MemManage */
    HardFault_Handler, /* BusFault */
    HardFault_Handler, /* UsageFault */
    0, 0, 0, 0,
    Default_Handler,   /* SVCall */
    Default_Handler,   /* DebugMon */
    0,
    Default_Handler,   /* PendSV */
    SysTick_Handler,   /* SysTick (watchdog.c in test images) */
    Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler,
};
/* clang-format on */
