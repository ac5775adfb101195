"""Commands of the CAN bridge: ``gyrosim stream`` (simulated gyro -> C library -> C frame codec
-> CAN bus), ``gyrosim listen`` (decode with the DBC, check CRC and counters, summary) and
``gyrosim demo`` (both in one process, live)."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import threading
import time

from .. import progress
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
    ap.add_argument("--log", default=None, metavar="FILE",
                    help="also write a log, format by extension (python-can): .log candump -L, "
                         ".asc, .blf, .csv, .trc, .mf4 (with asammdf)")
    ap.add_argument("--status-hz", type=float, default=10.0, help="status frame rate, Hz")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--stand-in", action="store_true",
                    help="use the Python stand-ins instead of the C modules")
    ap.add_argument("--quiet", action="store_true", help="no messages and no progress bar")
    progress.add_flag(ap)
    ap.add_argument("--profile", choices=("native", "j1939"), default="native",
                    help="native: gyrokit's 11-bit E2E frames; j1939: one SAE J1939 PGN 61482 "
                         "Angular Rate Information frame per output (29-bit ID, no address "
                         "claiming)")
    ap.add_argument("--j1939-priority", type=int, default=3, metavar="P",
                    help="J1939 priority 0..7 (default 3)")
    ap.add_argument("--j1939-sa", type=lambda v: int(v, 0), default=0x80, metavar="SA",
                    help="J1939 source address 0..253 (default 0x80)")
    ap.add_argument("--j1939-field", choices=("pitch", "roll", "yaw"), default="yaw",
                    help="ARI field the gyro's rate feeds (default yaw; the others are sent as "
                         "not available)")
    return ap


def make_j1939(a):
    """The C J1939 codec of a stream's --j1939-* options (UsageError when rejected)."""
    if not (0 <= a.j1939_priority <= 7 and 0 <= a.j1939_sa <= 253):
        raise bridge.UsageError("--j1939-priority must be in 0..7 and --j1939-sa in 0..253")
    lat = min(250, max(0, int(round(2000.0 / a.rate_hz))))  # one output period, 0.5 ms/bit
    return cf.J1939Codec("double", priority=a.j1939_priority, source_address=a.j1939_sa,
                         latency=lat, fields=(a.j1939_field,))


def check_stream_args(a) -> None:
    if not (a.rate_hz > 0 and a.rate_hz <= 20000):
        raise bridge.UsageError("--rate-hz must be in (0, 20000]")
    if not (a.duration > 0 and a.duration <= 3600):
        raise bridge.UsageError("--duration must be in (0, 3600] s")
    if not (a.status_hz >= 0.01 and a.status_hz <= a.rate_hz):
        raise bridge.UsageError(f"--status-hz must be in [0.01, rate-hz = {a.rate_hz:g}] Hz, "
                                f"not {a.status_hz:g}")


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
        jcodec = make_j1939(a) if a.profile == "j1939" else None
        sat = bridge.SaturationWatch()
        bus = bridge.open_bus(a.interface, a.channel)
        log = bridge.LogWriter(a.log, a.channel or "can0") if a.log else None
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
        if jcodec is not None:
            print(f"profile j1939: PGN 61482 ID 0x{jcodec.can_id:08X} (priority "
                  f"{a.j1939_priority}, source address 0x{a.j1939_sa:02X}), rate -> "
                  f"{a.j1939_field}; address claiming is not implemented", file=sys.stderr)
        if src.stand_in:
            print(f"note: {src.stand_in}", file=sys.stderr)
    try:
        ticks = sat.watch(src.ticks(codec, status, every))  # native flags
        if jcodec is not None:
            ticks = bridge.j1939_ticks(ticks, jcodec, sat)
        progress.configure(a)
        if not a.quiet:
            ticks = progress.bar(ticks, desc="stream", unit="tick",
                                 total=int(round(a.duration * src.rate_hz)))
        stats = bridge.send_ticks(bus, ticks, fast=a.fast, log=log)
    except KeyboardInterrupt:
        stats = None
    finally:
        if log is not None:
            log.close()
        bus.shutdown()
        sat.summary()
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
                    help="decode a recorded log, format by extension (python-can): .log "
                         "candump -L, .asc, .blf, .csv, .trc, .mf4 (with asammdf) "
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
    ap.add_argument("--rcvbuf", type=int, default=8 << 20, metavar="BYTES",
                    help="socketcan receive buffer (default 8 MiB); frames the kernel drops "
                         "from a full queue are reported as kernel drops")
    ap.add_argument("--ready-file", default=None, metavar="FILE",
                    help="create FILE once the bus is open (lets a script start the sender)")
    return ap


def _listen_finish(lst: bridge.Listener, a) -> int:
    lst.summary()
    if a.json:
        with open(a.json, "w", encoding="utf-8") as f:
            json.dump(lst.summary_dict(), f, indent=1, default=str)
    if a.strict and not lst.per_id:
        print(f"gyrosim listen: --strict: no gyrokit frame seen ({lst.received} frames, none "
              f"with a gyrokit ID, 8 bytes and a valid CRC)", file=sys.stderr)
        return 1
    if a.strict and not lst.ok():
        return 1
    return 0


def listen_main(argv: list[str]) -> int:
    """``gyrosim listen``: decode gyrokit frames with the DBC, check CRC and counters."""
    a = listen_parser().parse_args(argv)
    for name in ("duration", "idle_timeout", "interval", "count"):
        v = getattr(a, name)
        if v is not None and not (v > 0 and math.isfinite(v)):
            print(f"gyrosim listen: --{name.replace('_', '-')} must be finite and > 0, not {v}",
                  file=sys.stderr)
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
        except OSError:
            raise  # the dispatcher names the file and the system's reason
        except Exception as e:  # noqa: BLE001 - python-can's format readers raise their own
            # types (BLFParseError, struct.error, zlib.error, ...): an unreadable file
            print(f"gyrosim listen: cannot read {a.file}: {type(e).__name__}: {e}",
                  file=sys.stderr)
            return 2
        return _listen_finish(lst, a)
    try:
        bus = bridge.open_bus(a.interface, a.channel, rcvbuf=max(1, a.rcvbuf))
    except bridge.UsageError as e:
        print(f"gyrosim listen: {e}", file=sys.stderr)
        return 2
    lst.kernel_drops_note = (f"unknown: the {type(bus).__name__} interface exposes no "
                             "receive-queue drop counter")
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
        lst.kernel_drops = bridge.kernel_drops(bus)
        bus.shutdown()
    if lst.kernel_drops:
        print(f"gyrosim listen: the kernel dropped {lst.kernel_drops} frames (receive queue "
              "full: this listener was slower than the bus)", file=sys.stderr)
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


def rate_frame_id(db) -> int:
    """CAN ID of the frame that carries the TFG rate (signal TFG_Rate) in the DBC."""
    for m in db.messages:
        if any(sig.name == "TFG_Rate" for sig in m.signals):
            return m.frame_id
    raise ValueError("the DBC has no TFG_Rate signal")


class DemoMonitor:
    """Receiver side of the demo: every decoded TFG rate reading gets the simulated time its
    frame carries, and the wall-clock time it arrived.

    The source emits one rate frame per output sample, in order, at simulated times
    t_n = (n + 1) / rate_hz (n = 0, 1, ...): the n-th rate frame of the stream IS the reading
    at t_n. Frames the listener reports as lost (alive-counter gaps) advance n as well, so a
    lost frame does not shift the readings after it. ``clock`` is the wall clock (monotonic
    seconds), replaceable by a fake one in tests."""

    def __init__(self, listener: bridge.Listener, rate_hz: float, clock=time.monotonic):
        self.lst = listener
        self.rate_hz = float(rate_hz)
        self.clock = clock
        self.rate_id = rate_frame_id(listener.db)
        self.n = 0                   # index of the next rate frame of the stream
        self.readings: list[tuple[float, float, float, float]] = []  # (t_sim, rate, quad, wall)
        self.wall0: float | None = None  # wall time of simulated t = 0 (set by start())

    def start(self) -> None:
        self.wall0 = self.clock()

    def on_frame(self, can_id: int, data: bytes, extended: bool = False, ts=None) -> None:
        lost_before = self.lst.counters.lost
        verdict = self.lst.on_frame(can_id, data, extended, ts)
        if can_id != self.rate_id or extended or verdict in ("id", "dlc", "crc"):
            return
        if verdict in ("repeated", "reordered"):
            return  # not the next reading of the stream: the transport check fails anyway
        self.n += self.lst.counters.lost - lost_before  # frames missing before this one
        t_sim = (self.n + 1) / self.rate_hz
        self.n += 1
        self.readings.append((t_sim, self.lst.latest.get("TFG_Rate", math.nan),
                              self.lst.latest.get("TFG_Quad", math.nan), self.clock()))


def demo_verdict(readings, burst: tuple[float, float], duration: float, wall0: float | None,
                 wall_end: float | None = None, input_dps: float = 100.0,
                 steady_tol_dps: float = 1.0, settle_s: float = 0.5,
                 edge_s: tuple[float, float] = (0.1, 0.3)) -> dict:
    """The demo's criteria, on readings (t_sim, rate, quad, wall) classified by t_sim.

    outside the burst: t_sim in [settle_s, burst start) or [burst end + edge_s[1], duration]
      (the filter's start-up and the burst's decay excluded): every reading within
      steady_tol_dps of the input rate;
    during the burst: t_sim in [burst start + edge_s[0], burst end): the vibration must show,
      i.e. some reading deviates from the input rate by more than steady_tol_dps;
    both windows must hold readings. Slippage (informational): how far behind the wall clock
    each reading arrived, lag = wall - (wall0 + t_sim)."""
    b0, b1 = burst
    outside = [r for t, r, _, _ in readings
               if settle_s <= t < b0 or b1 + edge_s[1] <= t <= duration + 1e-9]
    during = [r for t, r, _, _ in readings if b0 + edge_s[0] <= t < b1]
    dev_out = max((abs(r - input_dps) for r in outside), default=math.nan)
    dev_in = max((abs(r - input_dps) for r in during), default=math.nan)
    res = {"outside": outside, "during": during, "dev_outside": dev_out, "dev_during": dev_in,
           "steady_ok": bool(outside) and dev_out <= steady_tol_dps,
           "burst_ok": bool(during) and dev_in > steady_tol_dps,
           "windows": ((settle_s, b0), (b1 + edge_s[1], duration), (b0 + edge_s[0], b1)),
           "lag_max": math.nan, "lag_end": math.nan, "wall_s": math.nan}
    if wall0 is not None and readings:
        lags = [w - (wall0 + t) for t, _, _, w in readings]
        res["lag_max"] = max(lags)
        res["lag_end"] = lags[-1]
        res["wall_s"] = (wall_end if wall_end is not None else readings[-1][3]) - wall0
    return res


def print_demo_verdict(v: dict, transport_ok: bool, sent: int, received: int, lst,
                       sender_late_s: float, duration: float, steady_tol_dps: float = 1.0,
                       out=None) -> bool:
    """Print the result lines; returns True (and prints OK last) only if every criterion holds."""
    out = out or sys.stdout
    (o0, o1), (o2, o3), (d0, d1) = v["windows"]

    def rng(xs):
        return f"{min(xs):.4f} .. {max(xs):.4f} deg/s" if xs else "no readings"

    def pf(ok):
        return "pass" if ok else "FAIL"

    c = lst.counters
    print("== demo result (readings classified by the simulated time their frame carries: the "
          "n-th rate frame is the reading at t = (n + 1) / frame rate)", file=out)
    print(f"decoded rate outside the burst: {rng(v['outside'])}; during it: {rng(v['during'])}",
          file=out)
    win = " and ".join(w for w in ((f"[{o0:g}, {o1:g})" if o0 < o1 else ""),
                                   (f"[{o2:g}, {o3:g}]" if o2 <= o3 else "")) if w)
    print(f"outside the burst  t in {win or 'nothing'} s: "
          f"{len(v['outside'])} readings, max |rate - 100| = {v['dev_outside']:.4f} deg/s "
          f"(limit {steady_tol_dps:g}): {pf(v['steady_ok'])}", file=out)
    print(f"during the burst   t in [{d0:g}, {d1:g}) s: {len(v['during'])} readings, "
          f"max |rate - 100| = {v['dev_during']:.4f} deg/s (must exceed {steady_tol_dps:g}: "
          f"the vibration shows): {pf(v['burst_ok'])}", file=out)
    print(f"transport          sent {sent} frames, received {received}, lost {c.lost}, "
          f"repeated {c.repeated}, out of order {c.reordered}, CRC errors {lst.crc_errors}: "
          f"{pf(transport_ok)}", file=out)
    lag = v["lag_max"]
    print(f"real time          {duration:g} s simulated, {v['wall_s']:.2f} s wall; sender up to "
          f"{sender_late_s:.3f} s late; readings decoded up to {lag:.3f} s behind the wall "
          f"clock ({v['lag_end']:.3f} s at the end)"
          + ("  [the stream fell behind real time: the machine is loaded; the classification "
             "uses simulated time and is not affected]" if lag > 0.25 else ""), file=out)
    ok = transport_ok and v["steady_ok"] and v["burst_ok"]
    failed = [n for n, k in (("steady rate outside the burst", v["steady_ok"]),
                             ("vibration visible during the burst", v["burst_ok"]),
                             ("transport", transport_ok)) if not k]
    print(f"sent {sent} frames, received {received}: "
          + ("OK" if ok else "PROBLEM (" + ", ".join(failed) + ")"), file=out)
    return ok


def demo_main(argv: list[str]) -> int:
    """``gyrosim demo``: a simulated tuning-fork gyro (100 deg/s input, sense-axis vibration
    burst from 2 s to 3 s) demodulated by the C library, framed by the C codec, sent over CAN
    (vcan0 when this machine has it, else a python-can virtual bus) and decoded by an
    in-process listener; prints the decoded rate live for 5 s, then the result: readings
    inside and outside the burst (by the simulated time each frame carries), transport
    checks, real-time slippage, and OK (exit 0) only when every criterion holds (else exit 1)."""
    ap = argparse.ArgumentParser(prog="gyrosim demo", description=demo_main.__doc__)
    ap.add_argument("--bus", choices=("auto", "socketcan", "virtual"), default="auto")
    ap.add_argument("--duration", type=float, default=5.0, help="simulated seconds, 1..600")
    ap.add_argument("--interval", type=float, default=0.25, help="live print period, s")
    ap.add_argument("--log", default=None, metavar="FILE.log")
    ap.add_argument("--consumer-delay", type=float, default=0.0, metavar="S",
                    help="testing aid: the listener sleeps S seconds per frame (a slow or "
                         "loaded consumer)")
    a = ap.parse_args(argv)
    if not 1.0 <= a.duration <= 600:
        print("gyrosim demo: --duration must be in [1, 600] s", file=sys.stderr)
        return 2
    if not 0.01 <= a.interval <= 60:
        print("gyrosim demo: --interval must be in [0.01, 60] s", file=sys.stderr)
        return 2
    if not 0.0 <= a.consumer_delay <= 0.1:
        print("gyrosim demo: --consumer-delay must be in [0, 0.1] s", file=sys.stderr)
        return 2
    try:
        iface, chan = pick_bus(a.bus)
        burst = (0.4 * a.duration, 0.6 * a.duration)
        src = firmware.TfgSource(rate_hz=1000.0, duration=a.duration, burst=burst)
        codec = cf.FrameCodec("double")
        status = firmware.StatusAgg("tfg", codec)
        log = bridge.LogWriter(a.log, chan) if a.log else None  # UsageError: named, exit 2
        try:
            tx = bridge.open_bus(iface, chan)
            rx = bridge.open_bus(iface, chan)
        except Exception:
            if log is not None:
                log.close()
            raise
    except (bridge.UsageError, LibraryNotBuilt, GkError, ValueError) as e:
        print(f"gyrosim demo: {e}", file=sys.stderr)
        return 2
    import can

    lst = bridge.Listener()
    mon = DemoMonitor(lst, src.rate_hz)
    lock = threading.Lock()

    def on_msg(msg):
        if msg.is_error_frame or msg.is_remote_frame:
            return
        if a.consumer_delay:
            time.sleep(a.consumer_delay)
        with lock:
            mon.on_frame(msg.arbitration_id, bytes(msg.data), msg.is_extended_id, msg.timestamp)

    notifier = can.Notifier(rx, [on_msg], timeout=0.05)
    print(f"gyrokit demo: TFG, 100 deg/s input, sense vibration 0.2 g at 10004 Hz from "
          f"{burst[0]:g} s to {burst[1]:g} s; C demodulator -> C frame codec -> "
          f"{iface}:{chan} -> listener (DBC decode, CRC, counters)")
    if src.stand_in:
        print(f"note: {src.stand_in}")
    state = {"next": 0.0}

    def on_tick(tk):
        now = time.monotonic()
        if now >= state["next"]:
            state["next"] = now + a.interval
            with lock:
                last = mon.readings[-1] if mon.readings else None
                n = lst.received
            if last is None:
                return
            t_r, r, q, _ = last
            vib = "  <- vibration" if burst[0] <= t_r < burst[1] else ""
            behind = tk.t - t_r
            print(f"t={t_r:5.2f} s  rate {r:+9.4f} deg/s  quad {q:+8.4f} deg/s  frames {n}"
                  + (f"  (decoder {behind:.2f} s behind the sender)" if behind > 0.1 else "")
                  + vib, flush=True)

    every = max(1, int(round(src.rate_hz / 10.0)))
    try:
        with lock:
            mon.start()
        stats = bridge.send_ticks(tx, src.ticks(codec, status, every), log=log, on_tick=on_tick)
        # drain: wait while frames keep arriving (a slow consumer may lag far behind), stop
        # when everything arrived or nothing arrived for 2 s
        last_n, last_change = -1, time.monotonic()
        while True:
            with lock:
                n = lst.received
            if n >= stats["sent"]:
                break
            if n != last_n:
                last_n, last_change = n, time.monotonic()
            elif time.monotonic() - last_change > 2.0:
                break
            time.sleep(0.02)
        wall_end = time.monotonic()
    finally:
        notifier.stop()
        tx.shutdown()
        rx.shutdown()
        if log is not None:
            log.close()
    lst.summary()
    with lock:
        v = demo_verdict(list(mon.readings), burst, a.duration, mon.wall0, wall_end)
    transport_ok = lst.ok() and lst.received == stats["sent"] and stats["send_errors"] == 0
    ok = print_demo_verdict(v, transport_ok, stats["sent"], lst.received, lst,
                            stats.get("late_max_s", 0.0), a.duration)
    return 0 if ok else 1
