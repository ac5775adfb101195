"""Commands of the CAN bridge: ``gyrosim stream`` (simulated gyro -> C library -> C frame codec
-> CAN bus), ``gyrosim listen`` (decode with the DBC, check CRC and counters, summary) and
``gyrosim demo`` (both in one process, live)."""

from __future__ import annotations

import argparse
import json
import os
import sys
import threading
import time

from ..binding import GkError, LibraryNotBuilt
from . import bridge, c as cf, firmware


# ---------------------------------------------------------------------------------------------
# stream
# ---------------------------------------------------------------------------------------------

def stream_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="gyrosim stream", description=stream_main.__doc__)
    ap.add_argument("--model", required=True, choices=("tfg", "fm", "cvg"))
    ap.add_argument("--interface", default=None,
                    help="python-can interface (socketcan, virtual, ...); default: python-can "
                         "config file / CAN_INTERFACE environment")
    ap.add_argument("--channel", default=None, help="channel, e.g. vcan0")
    ap.add_argument("--rate-hz", type=float, default=1000.0, help="output (frame) rate, Hz")
    ap.add_argument("--duration", type=float, default=5.0, help="simulated seconds")
    ap.add_argument("--fast", action="store_true", help="do not pace in real time")
    ap.add_argument("--log", default=None, metavar="FILE.log", help="also write candump -L log")
    ap.add_argument("--status-hz", type=float, default=10.0, help="status frame rate, Hz")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--stand-in", action="store_true",
                    help="use the Python stand-ins instead of the C modules")
    ap.add_argument("--quiet", action="store_true")
    return ap


def check_stream_args(a) -> None:
    if not (a.rate_hz > 0 and a.rate_hz <= 20000):
        raise bridge.UsageError("--rate-hz must be in (0, 20000]")
    if not (a.duration > 0 and a.duration <= 3600):
        raise bridge.UsageError("--duration must be in (0, 3600] s")
    if not (a.status_hz > 0 and a.status_hz <= a.rate_hz):
        raise bridge.UsageError("--status-hz must be in (0, rate-hz]")


def stream_main(argv: list[str]) -> int:
    """``gyrosim stream``: simulated gyro -> C library -> C frame codec -> CAN bus."""
    a = stream_parser().parse_args(argv)
    try:
        check_stream_args(a)
        kw = {"force_stand_in": True} if a.stand_in and a.model != "cvg" else {}
        src = firmware.make_source(a.model, a.rate_hz, a.duration, seed=a.seed, **kw)
        codec = cf.FrameCodec("double")
        status = firmware.StatusAgg(a.model, codec)
        every = max(1, int(round(src.rate_hz / a.status_hz)))
        bus = bridge.open_bus(a.interface, a.channel)
        log = bridge.CandumpLog(a.log, a.channel or "can0") if a.log else None
    except bridge.UsageError as e:
        print(f"gyrosim stream: {e}", file=sys.stderr)
        return 2
    except (LibraryNotBuilt, GkError, ValueError, OSError) as e:
        print(f"gyrosim stream: {e}", file=sys.stderr)
        return 2
    if not a.quiet:
        print(f"streaming {a.model} at {src.rate_hz:g} Hz for {a.duration:g} s on "
              f"{a.interface or 'default'}:{a.channel or ''}"
              f"{' (fast)' if a.fast else ''}", file=sys.stderr)
        if src.stand_in:
            print(f"note: {src.stand_in}", file=sys.stderr)
    try:
        stats = bridge.send_ticks(bus, src.ticks(codec, status, every), fast=a.fast, log=log)
    except KeyboardInterrupt:
        stats = None
    finally:
        if log is not None:
            log.close()
        bus.shutdown()
    if stats is not None and not a.quiet:
        print(f"sent {stats['sent']} frames in {stats['elapsed_s']:.2f} s, send errors "
              f"{stats['send_errors']}, library errors {status.err}, warnings {status.warn}",
              file=sys.stderr)
    return 0 if stats is not None and stats["send_errors"] == 0 else 1


# ---------------------------------------------------------------------------------------------
# listen
# ---------------------------------------------------------------------------------------------

def listen_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="gyrosim listen", description=listen_main.__doc__)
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
    ap.add_argument("--period", action="append", default=[], metavar="ID=MS",
                    help="expected period of a frame ID (e.g. 0x110=1): deadline monitoring, "
                         "a missed deadline (1.5 periods without a new frame) is reported and "
                         "counts the lost frames by time (repeatable)")
    ap.add_argument("--ready-file", default=None, metavar="FILE",
                    help="create FILE once the bus is open (lets a script start the sender)")
    return ap


def _listen_finish(lst: bridge.Listener, a) -> int:
    lst.summary()
    if a.json:
        with open(a.json, "w", encoding="utf-8") as f:
            json.dump(lst.summary_dict(), f, indent=1, default=str)
    if a.strict and not lst.ok():
        return 1
    return 0


def listen_main(argv: list[str]) -> int:
    """``gyrosim listen``: decode gyrokit frames with the DBC, check CRC and counters."""
    a = listen_parser().parse_args(argv)
    for name in ("duration", "idle_timeout", "interval", "count"):
        v = getattr(a, name)
        if v is not None and not v > 0:
            print(f"gyrosim listen: --{name.replace('_', '-')} must be > 0", file=sys.stderr)
            return 2
    periods = {}
    for spec in a.period:
        try:
            cid, ms = spec.split("=", 1)
            cid, ms = int(cid, 0), float(ms)
        except ValueError:
            cid, ms = None, 0.0
        if cid not in cf.TYPE_OF_ID or not 0 < ms <= 1e6:
            print(f"gyrosim listen: --period {spec!r}: want ID=MS with a gyrokit frame ID",
                  file=sys.stderr)
            return 2
        periods[cid] = ms * 1e-3
    lst = bridge.Listener(periods=periods)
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
        return _listen_finish(lst, a)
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
    return _listen_finish(lst, a)


# ---------------------------------------------------------------------------------------------
# demo
# ---------------------------------------------------------------------------------------------

def pick_bus(pref: str):
    """(interface, channel) for the demo: socketcan vcan0 if it exists, else virtual."""
    if pref in ("auto", "socketcan") and os.path.exists("/sys/class/net/vcan0"):
        return "socketcan", "vcan0"
    if pref == "socketcan":
        raise bridge.UsageError("no vcan0 on this machine")
    return "virtual", "gyrokit-demo"


def demo_main(argv: list[str]) -> int:
    """``gyrosim demo``: a simulated tuning-fork gyro (100 deg/s input, sense-axis vibration
    burst from 2 s to 3 s) demodulated by the C library, framed by the C codec, sent over CAN
    (vcan0 when this machine has it, else a python-can virtual bus) and decoded by an
    in-process listener; prints the decoded rate live for 5 s, then the summary."""
    ap = argparse.ArgumentParser(prog="gyrosim demo", description=demo_main.__doc__)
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
    except (bridge.UsageError, LibraryNotBuilt, GkError, ValueError) as e:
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
