/* gk_socketcan.h - Linux SocketCAN port of the gyrokit frame codec (host/Linux code, not
 * firmware): a CAN_RAW socket bound to one interface, sending and receiving gk_can_frame. */
#ifndef GYROKIT_PORT_SOCKETCAN_H
#define GYROKIT_PORT_SOCKETCAN_H

#include "gyrokit/frame.h"

#include <stdint.h>

typedef struct gk_socketcan {
    int fd;                /* -1 when closed */
    unsigned long retries; /* ENOBUFS/EAGAIN retries of gk_socketcan_send */
    int have_ovfl;         /* SO_RXQ_OVFL enabled: drops reported with received frames */
    int have_ts;           /* SO_TIMESTAMP enabled: per-frame kernel receive times */
    uint32_t drops;        /* frames the kernel dropped on this socket's receive queue
                                (full queue), the largest SO_RXQ_OVFL count seen so far */
} gk_socketcan;

/* Open a CAN_RAW socket on interface ifname (e.g. "vcan0"), with SO_RXQ_OVFL (the kernel's
 * receive-queue drop counter arrives with every received frame) and SO_TIMESTAMP (each
 * frame's kernel receive time); either may be unavailable (have_ovfl / have_ts 0).
 * 0 or -errno. */
int gk_socketcan_open(gk_socketcan *s, const char *ifname);

/* Send one classic frame; retries on a full TX queue (ENOBUFS/EAGAIN) for up to
 * timeout_ms. 0 or -errno (-ETIMEDOUT when the queue stayed full). */
int gk_socketcan_send(gk_socketcan *s, const gk_can_frame *f, int timeout_ms);

/* Largest batch of the batch calls. */
#define GK_SOCKETCAN_BATCH 64

/* Send n <= GK_SOCKETCAN_BATCH frames with as few system calls as possible (sendmmsg),
 * retrying a full TX queue for up to timeout_ms. 0 or -errno. */
int gk_socketcan_send_batch(gk_socketcan *s, const gk_can_frame *f, unsigned n, int timeout_ms);

/* Wait up to timeout_ms for frames, then read all that are queued (recvmmsg, at most max
 * <= GK_SOCKETCAN_BATCH). Returns the number read, 0 on timeout, -errno on error. Updates
 * s->drops from the frames' SO_RXQ_OVFL counts. */
int gk_socketcan_recv_batch(gk_socketcan *s, gk_can_frame *f, int max, int timeout_ms);

/* The same, with each frame's receive time in t_s[i] (seconds, CLOCK_REALTIME: the kernel's
 * SO_TIMESTAMP; the read time on the monotonic clock when the kernel gave none). */
int gk_socketcan_recv_batch_ts(gk_socketcan *s, gk_can_frame *f, double *t_s, int max,
                               int timeout_ms);

/* Kernel receive-queue drops of the socket: SO_RXQ_OVFL count seen with received frames,
 * or, when newer, SO_MEMINFO's drop counter (read now). */
uint32_t gk_socketcan_drops(gk_socketcan *s);

/* Receive one frame within timeout_ms: 1 got one, 0 timeout, -errno on error. */
int gk_socketcan_recv(gk_socketcan *s, gk_can_frame *f, int timeout_ms);

/* Enlarge the socket receive buffer (SO_RCVBUFFORCE when permitted, else SO_RCVBUF), so a
 * slow reader does not drop frames in bursts. 0 or -errno. */
int gk_socketcan_set_rcvbuf(gk_socketcan *s, int bytes);

void gk_socketcan_close(gk_socketcan *s);

/* Monotonic clock in seconds. */
double gk_socketcan_now(void);

#endif
