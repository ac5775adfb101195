"""python -m gyrosim demo: a simulated tuning-fork gyro (100 deg/s input, sense-axis
vibration burst from 2 s to 3 s) demodulated by the C library, framed by the C codec, sent
over CAN (vcan0 when this machine has it, else a python-can virtual bus) and decoded by an
in-process listener; prints the decoded rate live for 5 s, then the summary."""

from __future__ import annotations

import argparse
import os
import sys
import threading
import time

from .. import cbind_frame as cf
from ..binding import LibraryNotBuilt
from . import bridge, firmware


def pick_bus(pref: str):
    """(interface, channel) for the demo: socketcan vcan0 if it exists, else virtual."""
    if pref in ("auto", "socketcan") and os.path.exists("/sys/class/net/vcan0"):
        return "socketcan", "vcan0"
    if pref == "socketcan":
        raise bridge.UsageError("no vcan0 on this machine")
    return "virtual", "gyrokit-demo"


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="gyrosim demo", description=__doc__)
    ap.add_argument("--bus", choices=("auto", "socketcan", "virtual"), default="auto")
    ap.add_argument("--duration", type=float, default=5.0)
    ap.add_argument("--interval", type=float, default=0.25, help="live print period, s")
    ap.add_argument("--log", default=None, metavar="FILE.log")
    a = ap.parse_args(argv)
    if not 1.0 <= a.duration <= 600:
        print("gyrosim demo: --duration must be in [1, 600] s", file=sys.stderr)
        return 2
    try:
        iface, chan = pick_bus(a.bus)
        burst = (0.4 * a.duration, 0.6 * a.duration)
        src = firmware.TfgSource(rate_hz=1000.0, duration=a.duration, burst=burst)
        codec = cf.FrameCodec("double")
        status = firmware.StatusAgg("tfg", codec)
        tx = bridge.open_bus(iface, chan)
        rx = bridge.open_bus(iface, chan)
    except (bridge.UsageError, LibraryNotBuilt, ValueError) as e:
        print(f"gyrosim demo: {e}", file=sys.stderr)
        return 2
    import can

    lst = bridge.Listener()
    series = []
    lock = threading.Lock()

    def on_msg(msg):
        with lock:
            lst.on_message_received(msg)
            if msg.arbitration_id == 0x110 and "TFG_Rate" in lst.latest:
                series.append((time.monotonic(), lst.latest["TFG_Rate"]))

    notifier = can.Notifier(rx, [on_msg], timeout=0.05)
    print(f"gyrokit demo: TFG, 100 deg/s input, sense vibration 0.2 g at 10004 Hz from "
          f"{burst[0]:g} s to {burst[1]:g} s; C demodulator -> C frame codec -> "
          f"{iface}:{chan} -> listener (DBC decode, CRC, counters)")
    if src.stand_in:
        print(f"note: {src.stand_in}")
    t0 = time.monotonic()
    state = {"next": t0 + a.interval}

    def on_tick(tk):
        now = time.monotonic()
        if now >= state["next"]:
            state["next"] = now + a.interval
            with lock:
                r = lst.latest.get("TFG_Rate", float("nan"))
                q = lst.latest.get("TFG_Quad", float("nan"))
                n = lst.received
            vib = "  <- vibration" if burst[0] <= tk.t < burst[1] else ""
            print(f"t={tk.t:5.2f} s  rate {r:+9.4f} deg/s  quad {q:+8.4f} deg/s  "
                  f"frames {n}{vib}", flush=True)

    log = bridge.CandumpLog(a.log, chan) if a.log else None
    every = max(1, int(round(src.rate_hz / 10.0)))
    try:
        stats = bridge.send_ticks(tx, src.ticks(codec, status, every), log=log, on_tick=on_tick)
        deadline = time.monotonic() + 2.0
        while time.monotonic() < deadline:
            with lock:
                if lst.received >= stats["sent"]:
                    break
            time.sleep(0.02)
    finally:
        notifier.stop()
        tx.shutdown()
        rx.shutdown()
        if log is not None:
            log.close()
    lst.summary()
    # rate inside vs outside the burst, as decoded from the bus
    t_rel = [(t - t0, r) for t, r in series]
    inside = [r for t, r in t_rel if burst[0] + 0.1 <= t < burst[1]]
    outside = [r for t, r in t_rel if 0.5 <= t < burst[0] or t >= burst[1] + 0.3]
    if inside and outside:
        print(f"decoded rate outside the burst: {min(outside):.4f} .. {max(outside):.4f} deg/s;"
              f" during it: {min(inside):.4f} .. {max(inside):.4f} deg/s")
    ok = lst.ok() and lst.received == stats["sent"]
    print(f"sent {stats['sent']} frames, received {lst.received}: "
          f"{'OK' if ok else 'PROBLEM'}")
    return 0 if ok else 1
