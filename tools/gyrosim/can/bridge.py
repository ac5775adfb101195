"""Bus side of the bridge: open a python-can bus, send ticks (paced or fast), write
candump -L logs, and the listener that decodes with the DBC and checks CRC + counters."""

from __future__ import annotations

import math
import sys
import time
from typing import Iterable, TextIO

from . import e2e, load_dbc


class UsageError(Exception):
    """A user error: one-line message, exit code 2."""


def open_bus(interface: str | None, channel: str | None, **kw):
    """python-can bus; interface/channel None -> python-can's own config file / environment."""
    import can

    args = {}
    if interface:
        args["interface"] = interface
    if channel is not None:
        args["channel"] = channel
    args.update(kw)
    try:
        bus = can.Bus(**args)
    except (can.CanError, OSError, ValueError, ImportError, NotImplementedError) as e:
        where = args if args else "from python-can's configuration (none found?)"
        raise UsageError(f"cannot open CAN bus {where}: {e}; give --interface/--channel, "
                         "a python-can config file or CAN_INTERFACE/CAN_CHANNEL") from None
    enlarge_rcvbuf(bus)
    return bus


def enlarge_rcvbuf(bus, size: int = 8 << 20) -> bool:
    """Give a socketcan bus an 8 MiB receive buffer (SO_RCVBUFFORCE as root, else SO_RCVBUF
    up to rmem_max) so a slow Python reader does not lose frames in bursts."""
    import socket

    sock = getattr(bus, "socket", None)
    if not isinstance(sock, socket.socket):
        return False
    for opt in (getattr(socket, "SO_RCVBUFFORCE", 33), socket.SO_RCVBUF):
        try:
            sock.setsockopt(socket.SOL_SOCKET, opt, size)
            return True
        except OSError:
            continue
    return False


class CandumpLog:
    """candump -L format: '(sec.usec) channel ID#HEXDATA' (3 hex digits for 11-bit IDs,
    8 for 29-bit), one frame per line; read by canplayer and python-can's log reader."""

    def __init__(self, path: str, channel: str = "vcan0"):
        self.f = open(path, "w", encoding="ascii")
        self.channel = channel

    def write(self, ts: float, can_id: int, data: bytes, extended: bool = False) -> None:
        ident = f"{can_id:08X}" if extended else f"{can_id:03X}"
        self.f.write(f"({ts:.6f}) {self.channel} {ident}#{bytes(data).hex().upper()}\n")

    def close(self) -> None:
        self.f.close()


def send_ticks(bus, ticks: Iterable, fast: bool = False, log: CandumpLog | None = None,
               on_tick=None, max_frames: int | None = None) -> dict:
    """Send every frame of every tick. Paced: tick k goes out at start + tick.t (wall clock),
    sleeping when ahead; fast: back to back. Returns send statistics."""
    import can

    t_start = time.monotonic()
    wall0 = time.time()
    sent = 0
    late_max = 0.0
    errors = 0
    for tk in ticks:
        if not fast:
            due = t_start + tk.t
            now = time.monotonic()
            if due > now:
                time.sleep(due - now)
            else:
                late_max = max(late_max, now - due)
        for can_id, data in tk.frames:
            msg = can.Message(arbitration_id=can_id, data=data, is_extended_id=False,
                              timestamp=time.time())
            for attempt in range(50):
                try:
                    bus.send(msg, timeout=0.2)
                    break
                except can.CanError:
                    # socketcan: TX queue full (ENOBUFS); back off and retry
                    time.sleep(0.0005 * (attempt + 1))
            else:
                errors += 1
                continue
            sent += 1
            if log is not None:
                log.write(msg.timestamp if msg.timestamp else wall0 + tk.t, can_id, data)
        if on_tick is not None:
            on_tick(tk)
        if max_frames is not None and sent >= max_frames:
            break
    elapsed = time.monotonic() - t_start
    return {"sent": sent, "elapsed_s": elapsed, "send_errors": errors, "late_max_s": late_max}


# Signals that are not physical values (kept out of the value-range table).
_ST_VALUES = ("ST_Source", "ST_LastStatus", "ST_ErrCount", "ST_WarnCount")


def _is_meta(name: str) -> bool:
    if name.startswith("ST_"):
        return name not in _ST_VALUES
    tail = name.split("_", 1)[1]
    return tail in ("Crc", "Counter", "Warn", "Err") or tail.startswith("Reserved") or \
        tail.endswith("Sat")


def load_ticks(frames_per_s: int, duration: float, seed: int = 1, per_tick: int = 8):
    """Synthetic load: frames of every type packed by the C codec (random in-range values),
    ``per_tick`` frames per tick, ticks spaced so that the frame rate is frames_per_s."""
    import random

    from . import c as cf
    from .firmware import Tick

    codec = cf.FrameCodec("double")
    rng = random.Random(seed)
    types = [t for t in cf.TYPES if t != "status"]
    n_ticks = int(round(frames_per_s * duration / per_tick))
    dt = per_tick / frames_per_s
    for k in range(n_ticks):
        frames = []
        for j in range(per_tick):
            if j == per_tick - 1 and k % 12 == 0:
                st, fr = codec.pack_status(1, 0, 0, k & 0xFFFF, 0)
            else:
                t = types[(k * per_tick + j) % len(types)]
                mn, mx, _ = cf.signal_range(t, 0)
                st, fr = codec.pack(t, rng.uniform(mn, mx) * 0.9, rng.uniform(-1, 1) * 0.5)
            frames.append((fr.id, fr.data))
        yield Tick(k * dt, frames, {})


class Listener:
    """Decodes gyrokit frames: DBC decode (cantools), CRC in Python, counter per ID.

    ``decode`` False checks CRC/counter only (fast path for load runs)."""

    def __init__(self, decode: bool = True, max_delta: int = 7,
                 periods: dict[int, float] | None = None):
        self.db = load_dbc()
        self.ids = {m.frame_id: m for m in self.db.messages}
        self.status_id = self.db.get_message_by_name("GK_STATUS").frame_id
        self.decode = decode
        # E2E profile 2 checks and deadline monitoring (periods: CAN ID -> expected period, s)
        self.counters = e2e.ReceiverModel(max_delta=max_delta, periods=dict(periods or {}))
        self.received = 0
        self.crc_errors = 0
        self.dlc_errors = 0
        self.unknown_id = 0
        self.per_id: dict[int, int] = {}
        self.ranges: dict[str, list] = {}
        self.latest: dict[str, float] = {}
        self.sat = 0
        self.warn = 0
        self.err = 0
        self.t_first = None
        self.t_last = None

    def on_frame(self, can_id: int, data: bytes, extended: bool = False,
                 ts: float | None = None) -> str:
        self.received += 1
        now = ts if ts is not None else time.time()
        if self.t_first is None:
            self.t_first = now
        self.t_last = now
        m = self.ids.get(can_id)
        if m is None or extended:
            self.unknown_id += 1
            return "id"
        if len(data) != 8:
            self.dlc_errors += 1
            return "dlc"
        if e2e.frame_crc(can_id, data) != data[0]:
            self.crc_errors += 1
            return "crc"
        self.per_id[can_id] = self.per_id.get(can_id, 0) + 1
        if self.counters.periods:
            self.counters.tick(now)
        verdict = self.counters.check(can_id, data[1] & 0x0F,
                                      now if self.counters.periods else None)
        flags = data[1] >> 4
        if can_id != self.status_id:
            self.sat += bool(flags & 3)
            self.warn += bool(flags & 4)
            self.err += bool(flags & 8)
        if self.decode:
            dec = m.decode(bytes(data), decode_choices=False)
            for k, v in dec.items():
                if _is_meta(k):
                    continue
                self.latest[k] = v
                r = self.ranges.get(k)
                if r is None:
                    self.ranges[k] = [v, v]
                else:
                    if v < r[0]:
                        r[0] = v
                    if v > r[1]:
                        r[1] = v
        return verdict

    def on_message_received(self, msg) -> None:  # python-can Listener protocol
        if msg.is_error_frame or msg.is_remote_frame:
            return
        self.on_frame(msg.arbitration_id, bytes(msg.data), msg.is_extended_id, msg.timestamp)

    # python-can calls these on a Listener
    def on_error(self, exc):  # pragma: no cover - only on bus errors
        print(f"listener error: {exc}", file=sys.stderr)

    def stop(self):
        pass

    def live_line(self, keys: Iterable[str] | None = None) -> str:
        keys = list(keys) if keys is not None else [k for k in self.latest
                                                   if not k.startswith("ST_")][:4]
        vals = "  ".join(f"{k}={self.latest[k]:+.4f}" for k in keys if k in self.latest)
        c = self.counters
        return (f"{vals}  | frames {self.received} lost {c.lost} rep {c.repeated} "
                f"ooo {c.reordered} late {c.deadlines_missed} crc {self.crc_errors}")

    def summary_dict(self) -> dict:
        c = self.counters
        dur = (self.t_last - self.t_first) if self.received > 1 else 0.0
        return {"received": self.received, "lost": c.lost, "repeated": c.repeated,
                "out_of_order": c.reordered, "deadlines_missed": c.deadlines_missed,
                "crc_errors": self.crc_errors,
                "dlc_errors": self.dlc_errors, "unknown_id": self.unknown_id,
                "saturated_frames": self.sat, "warn_frames": self.warn, "err_frames": self.err,
                "per_id": dict(sorted(self.per_id.items())), "span_s": dur,
                "ranges": {k: tuple(v) for k, v in sorted(self.ranges.items())}}

    def summary(self, out: TextIO = sys.stdout) -> None:
        s = self.summary_dict()
        rate = s["received"] / s["span_s"] if s["span_s"] > 0 else float("nan")
        print("== summary", file=out)
        print(f"frames received   {s['received']}  ({rate:.0f} frames/s over {s['span_s']:.2f} s)",
              file=out)
        per = ", ".join(f"0x{k:03X}:{v}" for k, v in s["per_id"].items())
        print(f"per ID            {per}", file=out)
        for key, label in (("lost", "lost"), ("repeated", "repeated"),
                           ("out_of_order", "out of order"),
                           ("deadlines_missed", "deadlines missed"), ("crc_errors", "CRC errors"),
                           ("dlc_errors", "DLC errors"), ("unknown_id", "unknown IDs"),
                           ("saturated_frames", "saturated frames"),
                           ("warn_frames", "warning frames"), ("err_frames", "error frames")):
            print(f"{label:<18}{s[key]}", file=out)
        if s["ranges"]:
            print("decoded value ranges:", file=out)
            for k, (lo, hi) in s["ranges"].items():
                sig = None
                for m in self.db.messages:
                    if k in [x.name for x in m.signals]:
                        sig = m.get_signal_by_name(k)
                unit = (sig.unit or "") if sig is not None else ""
                print(f"  {k:<16} {lo:>14.6f} .. {hi:<14.6f} {unit}", file=out)

    def ok(self) -> bool:
        c = self.counters
        return (self.received > 0 and c.lost == 0 and c.repeated == 0 and c.reordered == 0
                and c.deadlines_missed == 0 and self.crc_errors == 0 and self.dlc_errors == 0)


def read_log(path: str):
    """Frames of a candump -L log via python-can's reader: (ts, id, data, extended)."""
    import can

    try:
        reader = can.LogReader(path)
    except (OSError, ValueError) as e:
        raise UsageError(f"cannot read {path}: {e}") from None
    for msg in reader:
        if msg.is_error_frame or msg.is_remote_frame:
            continue
        yield msg.timestamp, msg.arbitration_id, bytes(msg.data), msg.is_extended_id


def finite(x: float) -> bool:
    return math.isfinite(x)
