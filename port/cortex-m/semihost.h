/*
 * semihost.h - the few ARM semihosting operations the target images use directly.
 * Console output of printf/putchar goes through newlib's rdimon (also semihosting);
 * these helpers are for the exit status and for messages from fault handlers.
 */
#ifndef GK_PORT_SEMIHOST_H
#define GK_PORT_SEMIHOST_H

#include <stdint.h>

#define GK_SH_SYS_WRITE0 0x04u
#define GK_SH_SYS_EXIT 0x18u
#define GK_SH_SYS_EXIT_EXTENDED 0x20u
#define GK_SH_ADP_STOPPED_APPLICATION_EXIT 0x20026u
#define GK_SH_ADP_STOPPED_RUNTIME_ERROR 0x20023u

/* One semihosting call: operation in r0, argument pointer/value in r1, result in r0. */
static inline uint32_t gk_semihost(uint32_t op, uintptr_t arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register uintptr_t r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

/* Writes a NUL-terminated string to the host console (unbuffered). */
void gk_sh_write0(const char *s);

/* Ends the emulation with this exit status; never returns. */
void gk_sh_exit(int status) __attribute__((noreturn));

#endif
