/*
 * trace_main.c - independent check of the instruction counts of bench_main.c: one
 * gk_frame_pack() call between two calls of trace_mark(), run under
 * `qemu-system-arm -singlestep -d exec,nochain` (one logged translation block per executed
 * instruction); trace_count.py counts the logged instructions between the two marks and
 * attributes them to functions.
 */
#include "gyrokit/gk_common.h"
#if defined(__has_include)
#if __has_include("gyrokit/frame.h")
#include "gyrokit/frame.h"
#define TRACE_HAVE_FRAME 1
#endif
#endif

void trace_mark(void);
void __attribute__((noinline)) trace_mark(void) { __asm__ volatile(""); }

int main(void)
{
#ifdef TRACE_HAVE_FRAME
    static gk_frame_tx tx;
    static gk_can_frame f;
    gk_frame_tx_config tc;
    int st;
    st = (int)gk_frame_tx_config_default(&tc);
    st |= (int)gk_frame_tx_init(&tx, &tc);
    st |= (int)gk_frame_pack(&tx, GK_FRAME_TFG_RATE, GK_R(12.5), GK_R(-3.25), 0u, &f);
    trace_mark();
    st |= (int)gk_frame_pack(&tx, GK_FRAME_TFG_RATE, GK_R(12.5), GK_R(-3.25), 0u, &f);
    trace_mark();
    return st;
#else
    trace_mark();
    trace_mark();
    return 0;
#endif
}
