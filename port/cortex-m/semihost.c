/*
 * semihost.c - exit status and raw console output through ARM semihosting.
 *
 * newlib's rdimon provides the stdio back end (SYS_OPEN ":tt", SYS_WRITE, ...).
 * _exit() is overridden here: on A32/T32 the plain SYS_EXIT (0x18) only carries
 * a reason code, so an application exit status would be lost. SYS_EXIT_EXTENDED
 * (0x20, semihosting v2, implemented by QEMU >= 4.x) takes the block
 * {ADP_Stopped_ApplicationExit, status} and QEMU exits with that status.
 * If a host does not implement 0x20 the call returns, and we fall back to
 * SYS_EXIT with RunTimeError for a non-zero status (the host exits with 1).
 */
#include "semihost.h"

void _exit(int status) __attribute__((noreturn));

void gk_sh_write0(const char *s) { (void)gk_semihost(GK_SH_SYS_WRITE0, (uintptr_t)s); }

void gk_sh_exit(int status)
{
    volatile uint32_t block[2];
    block[0] = GK_SH_ADP_STOPPED_APPLICATION_EXIT;
    block[1] = (uint32_t)status;
    (void)gk_semihost(GK_SH_SYS_EXIT_EXTENDED, (uintptr_t)block);
    (void)gk_semihost(GK_SH_SYS_EXIT, status == 0 ? GK_SH_ADP_STOPPED_APPLICATION_EXIT
                                                  : GK_SH_ADP_STOPPED_RUNTIME_ERROR);
    for (;;) {
    }
}

/* Replaces rdimon's _exit (called by exit() after stdio has been flushed). */
void _exit(int status) { gk_sh_exit(status); }
