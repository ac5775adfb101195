/* gk_socketcan.c - Linux SocketCAN port (see gk_socketcan.h). On other systems every call
 * returns -ENOSYS. Compiled into the gyrokit CLI through port/cli/cmd_can_stream.c. */
#ifndef _GNU_SOURCE
#define _GNU_SOURCE 1 /* sendmmsg, recvmmsg */
#endif
#include "gk_socketcan.h"

#include <errno.h>
#include <string.h>
#include <time.h>

#ifdef __linux__
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>
#include <sys/time.h>
#ifndef SO_RCVBUFFORCE
#define SO_RCVBUFFORCE 33 /* asm-generic/socket.h */
#endif
#ifndef SO_RXQ_OVFL
#define SO_RXQ_OVFL 40 /* asm-generic/socket.h */
#endif
#ifndef SO_MEMINFO
#define SO_MEMINFO 55 /* asm-generic/socket.h; Linux >= 4.12 */
#endif
#define GK_SK_MEMINFO_DROPS 8 /* linux/sock_diag.h: index of the drop counter */
#define GK_SK_MEMINFO_VARS 9
#endif

double gk_socketcan_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#ifdef __linux__

int gk_socketcan_open(gk_socketcan *s, const char *ifname)
{
    struct sockaddr_can addr;
    unsigned int idx;
    int fd;
    if (!s || !ifname) return -EINVAL;
    s->fd = -1;
    s->retries = 0;
    s->have_ovfl = 0;
    s->have_ts = 0;
    s->drops = 0;
    idx = if_nametoindex(ifname);
    if (idx == 0) return -errno;
    fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (fd < 0) return -errno;
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = (int)idx;
    if (bind(fd, (struct sockaddr *)&addr, sizeof addr) < 0) {
        int e = errno;
        close(fd);
        return -e;
    }
    s->fd = fd;
    {
        int on = 1;
        s->have_ovfl = setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) == 0;
        s->have_ts = setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) == 0;
    }
    return 0;
}

uint32_t gk_socketcan_drops(gk_socketcan *s)
{
    uint32_t mi[GK_SK_MEMINFO_VARS];
    socklen_t len = sizeof mi;
    if (!s || s->fd < 0) return 0;
    memset(mi, 0, sizeof mi);
    if (getsockopt(s->fd, SOL_SOCKET, SO_MEMINFO, mi, &len) == 0 &&
        len >= (socklen_t)((GK_SK_MEMINFO_DROPS + 1) * sizeof(uint32_t)) &&
        mi[GK_SK_MEMINFO_DROPS] > s->drops)
        s->drops = mi[GK_SK_MEMINFO_DROPS];
    return s->drops;
}

int gk_socketcan_set_rcvbuf(gk_socketcan *s, int bytes)
{
    if (!s || s->fd < 0 || bytes <= 0) return -EINVAL;
    /* SO_RCVBUFFORCE (root) passes rmem_max; fall back to SO_RCVBUF */
    if (setsockopt(s->fd, SOL_SOCKET, SO_RCVBUFFORCE, &bytes, sizeof bytes) == 0) return 0;
    if (setsockopt(s->fd, SOL_SOCKET, SO_RCVBUF, &bytes, sizeof bytes) == 0) return 0;
    return -errno;
}

int gk_socketcan_send(gk_socketcan *s, const gk_can_frame *f, int timeout_ms)
{
    struct can_frame cf;
    double t_end;
    if (!s || s->fd < 0 || !f || f->dlc > 8) return -EINVAL;
    memset(&cf, 0, sizeof cf);
    cf.can_id = f->extended ? ((f->id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (f->id & CAN_SFF_MASK);
    cf.can_dlc = f->dlc;
    memcpy(cf.data, f->data, f->dlc);
    t_end = gk_socketcan_now() + 1e-3 * timeout_ms;
    for (;;) {
        ssize_t n = write(s->fd, &cf, sizeof cf);
        if (n == (ssize_t)sizeof cf) return 0;
        if (n < 0 && (errno == ENOBUFS || errno == EAGAIN || errno == EINTR)) {
            struct timespec ts = {0, 200000L}; /* 0.2 ms: let the queue drain */
            s->retries++;
            if (gk_socketcan_now() > t_end) return -ETIMEDOUT;
            nanosleep(&ts, NULL);
            continue;
        }
        return n < 0 ? -errno : -EIO;
    }
}

static void to_can(const gk_can_frame *f, struct can_frame *cf)
{
    memset(cf, 0, sizeof *cf);
    cf->can_id = f->extended ? ((f->id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (f->id & CAN_SFF_MASK);
    cf->can_dlc = f->dlc;
    memcpy(cf->data, f->data, f->dlc);
}

static void from_can(const struct can_frame *cf, gk_can_frame *f)
{
    f->extended = (cf->can_id & CAN_EFF_FLAG) ? 1u : 0u;
    f->id = f->extended ? (cf->can_id & CAN_EFF_MASK) : (cf->can_id & CAN_SFF_MASK);
    f->dlc = cf->can_dlc > 8 ? 8 : cf->can_dlc;
    memset(f->data, 0, sizeof f->data);
    memcpy(f->data, cf->data, f->dlc);
}

int gk_socketcan_send_batch(gk_socketcan *s, const gk_can_frame *f, unsigned n, int timeout_ms)
{
    struct can_frame cf[GK_SOCKETCAN_BATCH];
    struct mmsghdr mh[GK_SOCKETCAN_BATCH];
    struct iovec iov[GK_SOCKETCAN_BATCH];
    unsigned i, done = 0;
    double t_end;
    if (!s || s->fd < 0 || !f || n > GK_SOCKETCAN_BATCH) return -EINVAL;
    memset(mh, 0, sizeof mh);
    for (i = 0; i < n; ++i) {
        if (f[i].dlc > 8) return -EINVAL;
        to_can(&f[i], &cf[i]);
        iov[i].iov_base = &cf[i];
        iov[i].iov_len = sizeof cf[i];
        mh[i].msg_hdr.msg_iov = &iov[i];
        mh[i].msg_hdr.msg_iovlen = 1;
    }
    t_end = gk_socketcan_now() + 1e-3 * timeout_ms;
    while (done < n) {
        int r = sendmmsg(s->fd, &mh[done], n - done, 0);
        if (r > 0) {
            done += (unsigned)r;
            continue;
        }
        if (r < 0 && (errno == ENOBUFS || errno == EAGAIN || errno == EINTR)) {
            struct timespec ts = {0, 200000L};
            s->retries++;
            if (gk_socketcan_now() > t_end) return -ETIMEDOUT;
            nanosleep(&ts, NULL);
            continue;
        }
        return r < 0 ? -errno : -EIO;
    }
    return 0;
}

/* Ancillary data of one received frame: receive time and drop counter. */
#define GK_CTRL_LEN (CMSG_SPACE(sizeof(struct timeval)) + CMSG_SPACE(sizeof(uint32_t)))

int gk_socketcan_recv_batch_ts(gk_socketcan *s, gk_can_frame *f, double *t_s, int max,
                               int timeout_ms)
{
    struct can_frame cf[GK_SOCKETCAN_BATCH];
    struct mmsghdr mh[GK_SOCKETCAN_BATCH];
    struct iovec iov[GK_SOCKETCAN_BATCH];
    union {
        char buf[GK_CTRL_LEN];
        struct cmsghdr align;
    } ctrl[GK_SOCKETCAN_BATCH];
    struct pollfd p;
    double t_read;
    int i, r;
    if (!s || s->fd < 0 || !f || max <= 0 || max > GK_SOCKETCAN_BATCH) return -EINVAL;
    p.fd = s->fd;
    p.events = POLLIN;
    p.revents = 0;
    r = poll(&p, 1, timeout_ms);
    if (r < 0) return errno == EINTR ? 0 : -errno;
    if (r == 0) return 0;
    memset(mh, 0, sizeof mh);
    for (i = 0; i < max; ++i) {
        iov[i].iov_base = &cf[i];
        iov[i].iov_len = sizeof cf[i];
        mh[i].msg_hdr.msg_iov = &iov[i];
        mh[i].msg_hdr.msg_iovlen = 1;
        mh[i].msg_hdr.msg_control = ctrl[i].buf;
        mh[i].msg_hdr.msg_controllen = sizeof ctrl[i].buf;
    }
    r = recvmmsg(s->fd, mh, (unsigned)max, MSG_DONTWAIT, NULL);
    if (r < 0) return (errno == EAGAIN || errno == EINTR) ? 0 : -errno;
    t_read = gk_socketcan_now();
    for (i = 0; i < r; ++i) {
        struct cmsghdr *c;
        if (mh[i].msg_len != sizeof cf[i]) return -EIO;
        from_can(&cf[i], &f[i]);
        if (t_s) t_s[i] = t_read;
        for (c = CMSG_FIRSTHDR(&mh[i].msg_hdr); c != NULL; c = CMSG_NXTHDR(&mh[i].msg_hdr, c)) {
            if (c->cmsg_level != SOL_SOCKET) continue;
            if (c->cmsg_type == SO_TIMESTAMP && t_s &&
                c->cmsg_len >= CMSG_LEN(sizeof(struct timeval))) {
                struct timeval tv;
                memcpy(&tv, CMSG_DATA(c), sizeof tv);
                t_s[i] = (double)tv.tv_sec + 1e-6 * (double)tv.tv_usec;
            } else if (c->cmsg_type == SO_RXQ_OVFL && c->cmsg_len >= CMSG_LEN(sizeof(uint32_t))) {
                uint32_t d;
                memcpy(&d, CMSG_DATA(c), sizeof d);
                if (d > s->drops) s->drops = d;
            }
        }
    }
    return r;
}

int gk_socketcan_recv_batch(gk_socketcan *s, gk_can_frame *f, int max, int timeout_ms)
{
    return gk_socketcan_recv_batch_ts(s, f, NULL, max, timeout_ms);
}

int gk_socketcan_recv(gk_socketcan *s, gk_can_frame *f, int timeout_ms)
{
    struct pollfd p;
    struct can_frame cf;
    ssize_t n;
    int r;
    if (!s || s->fd < 0 || !f) return -EINVAL;
    p.fd = s->fd;
    p.events = POLLIN;
    p.revents = 0;
    r = poll(&p, 1, timeout_ms);
    if (r < 0) return errno == EINTR ? 0 : -errno;
    if (r == 0) return 0;
    n = read(s->fd, &cf, sizeof cf);
    if (n < 0) return -errno;
    if (n != (ssize_t)sizeof cf) return -EIO;
    f->extended = (cf.can_id & CAN_EFF_FLAG) ? 1u : 0u;
    f->id = f->extended ? (cf.can_id & CAN_EFF_MASK) : (cf.can_id & CAN_SFF_MASK);
    f->dlc = cf.can_dlc > 8 ? 8 : cf.can_dlc;
    memset(f->data, 0, sizeof f->data);
    memcpy(f->data, cf.data, f->dlc);
    return 1;
}

void gk_socketcan_close(gk_socketcan *s)
{
    if (s && s->fd >= 0) {
        close(s->fd);
        s->fd = -1;
    }
}

#else /* not Linux */

int gk_socketcan_open(gk_socketcan *s, const char *ifname)
{
    (void)ifname;
    if (s) {
        s->fd = -1;
        s->have_ovfl = 0;
        s->have_ts = 0;
        s->drops = 0;
    }
    return -ENOSYS;
}
int gk_socketcan_send(gk_socketcan *s, const gk_can_frame *f, int timeout_ms)
{
    (void)s;
    (void)f;
    (void)timeout_ms;
    return -ENOSYS;
}
int gk_socketcan_recv(gk_socketcan *s, gk_can_frame *f, int timeout_ms)
{
    (void)s;
    (void)f;
    (void)timeout_ms;
    return -ENOSYS;
}
int gk_socketcan_set_rcvbuf(gk_socketcan *s, int bytes)
{
    (void)s;
    (void)bytes;
    return -ENOSYS;
}
int gk_socketcan_send_batch(gk_socketcan *s, const gk_can_frame *f, unsigned n, int timeout_ms)
{
    (void)s;
    (void)f;
    (void)n;
    (void)timeout_ms;
    return -ENOSYS;
}
int gk_socketcan_recv_batch(gk_socketcan *s, gk_can_frame *f, int max, int timeout_ms)
{
    (void)s;
    (void)f;
    (void)max;
    (void)timeout_ms;
    return -ENOSYS;
}
int gk_socketcan_recv_batch_ts(gk_socketcan *s, gk_can_frame *f, double *t_s, int max,
                               int timeout_ms)
{
    (void)s;
    (void)f;
    (void)t_s;
    (void)max;
    (void)timeout_ms;
    return -ENOSYS;
}
uint32_t gk_socketcan_drops(gk_socketcan *s)
{
    (void)s;
    return 0;
}
void gk_socketcan_close(gk_socketcan *s) { (void)s; }

#endif
