"""python -m gyrosim listen: decode gyrokit frames with the DBC, check CRC and counters."""

from __future__ import annotations

import argparse
import json
import sys
import time

from . import bridge


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="gyrosim listen", description=__doc__)
    ap.add_argument("--interface", default=None, help="python-can interface (default: config)")
    ap.add_argument("--channel", default=None)
    ap.add_argument("--file", default=None, metavar="LOG",
                    help="decode a recorded log (candump -L .log, or any python-can format) "
                         "instead of a bus")
    ap.add_argument("--duration", type=float, default=None, help="stop after S seconds")
    ap.add_argument("--idle-timeout", type=float, default=None,
                    help="stop when no frame arrived for S seconds (after the first one)")
    ap.add_argument("--count", type=int, default=None, help="stop after N frames")
    ap.add_argument("--interval", type=float, default=0.5, help="live table period, s")
    ap.add_argument("--quiet", action="store_true", help="no live table")
    ap.add_argument("--strict", action="store_true",
                    help="exit 1 if anything was lost, repeated, reordered, or failed a check")
    ap.add_argument("--json", default=None, metavar="FILE", help="write the summary as JSON")
    ap.add_argument("--ready-file", default=None, metavar="FILE",
                    help="create FILE once the bus is open (lets a script start the sender)")
    return ap


def finish(lst: bridge.Listener, a) -> int:
    lst.summary()
    if a.json:
        with open(a.json, "w", encoding="utf-8") as f:
            json.dump(lst.summary_dict(), f, indent=1, default=str)
    if a.strict and not lst.ok():
        return 1
    return 0


def main(argv: list[str]) -> int:
    a = build_parser().parse_args(argv)
    for name in ("duration", "idle_timeout", "interval", "count"):
        v = getattr(a, name)
        if v is not None and not v > 0:
            print(f"gyrosim listen: --{name.replace('_', '-')} must be > 0", file=sys.stderr)
            return 2
    lst = bridge.Listener()
    if a.file:
        try:
            for ts, cid, data, ext in bridge.read_log(a.file):
                lst.on_frame(cid, data, ext, ts)
        except bridge.UsageError as e:
            print(f"gyrosim listen: {e}", file=sys.stderr)
            return 2
        except (ValueError, IndexError) as e:
            print(f"gyrosim listen: {a.file}: unreadable log line ({e})", file=sys.stderr)
            return 2
        return finish(lst, a)
    try:
        bus = bridge.open_bus(a.interface, a.channel)
    except bridge.UsageError as e:
        print(f"gyrosim listen: {e}", file=sys.stderr)
        return 2
    if a.ready_file:
        with open(a.ready_file, "w", encoding="ascii") as f:
            f.write("ready\n")
    t0 = time.monotonic()
    last_rx = None
    next_print = t0 + a.interval
    try:
        while True:
            msg = bus.recv(timeout=0.05)
            now = time.monotonic()
            if msg is not None and not (msg.is_error_frame or msg.is_remote_frame):
                lst.on_frame(msg.arbitration_id, bytes(msg.data), msg.is_extended_id,
                             msg.timestamp)
                last_rx = now
            if not a.quiet and now >= next_print:
                print(f"[{now - t0:6.2f} s] {lst.live_line()}", flush=True)
                next_print = now + a.interval
            if a.duration is not None and now - t0 >= a.duration:
                break
            if a.count is not None and lst.received >= a.count:
                break
            if a.idle_timeout is not None and last_rx is not None and now - last_rx > a.idle_timeout:
                break
    except KeyboardInterrupt:
        pass
    finally:
        bus.shutdown()
    return finish(lst, a)
