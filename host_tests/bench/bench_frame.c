/* bench_frame.c - cost of the C frame codec: pack, unpack (ID/DLC/CRC/counter) and the bare
 * CRC-8, ns per frame on the host, measured side by side in one run. */
#include <stdio.h>
#include <time.h>

#include "gyrokit/frame.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(void)
{
    enum { N = 2000000 };
    gk_frame_tx tx;
    gk_frame_rx rx;
    gk_can_frame f;
    gk_frame_data d;
    volatile unsigned sink = 0;
    double t0, t_pack, t_unpack, t_crc;
    long i;
    gk_frame_tx_config tc;
    gk_frame_rx_config rc;
    gk_frame_tx_config_default(&tc);
    gk_frame_rx_config_default(&rc);
    if (gk_frame_tx_init(&tx, &tc) != GK_OK || gk_frame_rx_init(&rx, &rc) != GK_OK) return 1;
    t0 = now();
    for (i = 0; i < N; ++i) {
        gk_frame_pack(&tx, GK_FRAME_TFG_RATE, (gk_real)(i % 8000) * GK_R(0.1), GK_R(-2.5), 0u, &f);
        sink += f.data[0];
    }
    t_pack = (now() - t0) / N;
    gk_frame_tx_reset(&tx);
    t0 = now();
    for (i = 0; i < N; ++i) {
        gk_frame_pack(&tx, GK_FRAME_TFG_RATE, (gk_real)(i % 8000) * GK_R(0.1), GK_R(-2.5), 0u, &f);
        sink += (unsigned)gk_frame_unpack(&rx, &f, &d);
    }
    t_unpack = (now() - t0) / N - t_pack;
    t0 = now();
    for (i = 0; i < N; ++i) {
        f.data[3] = (uint8_t)i;
        sink += gk_frame_crc(f.data, 0x20u);
    }
    t_crc = (now() - t0) / N;
    printf("frame codec (%s build, host): pack %.1f ns, unpack+checks %.1f ns, frame CRC %.1f ns "
           "per frame (%u)\n",
           GK_REAL_NAME, 1e9 * t_pack, 1e9 * t_unpack, 1e9 * t_crc, sink & 1u);
    printf("at 8000 frames/s the codec costs %.4f %% of one host core\n",
           100.0 * 8000.0 * (t_pack + t_unpack));
    return 0;
}
