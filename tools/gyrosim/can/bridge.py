"""Bus side of the bridge: open a python-can bus, send ticks (paced or fast), write and read
logs with python-can's writers/readers (format by extension), and the listener that decodes with the DBC and checks CRC + counters."""

from __future__ import annotations

import math
import sys
import time
from typing import Iterable, TextIO

from . import e2e, load_dbc, load_j1939_dbc


class UsageError(Exception):
    """A user error: one-line message, exit code 2."""


def open_bus(interface: str | None, channel: str | None, rcvbuf: int = 8 << 20, **kw):
    """python-can bus; interface/channel None -> python-can's own config file / environment.
    A socketcan bus gets a receive buffer of ``rcvbuf`` bytes (see enlarge_rcvbuf)."""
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
    enlarge_rcvbuf(bus, rcvbuf)
    return bus


SO_MEMINFO = 55          # asm-generic/socket.h (Linux >= 4.12)
SK_MEMINFO_DROPS = 8     # linux/sock_diag.h: index of the socket's drop counter


def kernel_drops(bus) -> int | None:
    """Frames the kernel dropped from a socketcan bus's receive queue (queue full), read from
    python-can's own socket with getsockopt(SO_MEMINFO) (the counter SO_RXQ_OVFL reports;
    python-can's receive path accepts no second ancillary message, so SO_RXQ_OVFL cannot be
    enabled on its socket). None when the bus has no socket (virtual, ...) or the kernel does
    not answer."""
    import socket
    import struct

    sock = getattr(bus, "socket", None)
    if not isinstance(sock, socket.socket):
        return None
    try:
        raw = sock.getsockopt(socket.SOL_SOCKET, SO_MEMINFO, 4 * (SK_MEMINFO_DROPS + 1))
    except OSError:
        return None
    if len(raw) < 4 * (SK_MEMINFO_DROPS + 1):
        return None
    return int(struct.unpack_from(f"{SK_MEMINFO_DROPS + 1}I", raw)[SK_MEMINFO_DROPS])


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


# Log formats by file extension (python-can's writers and readers); .mf4 needs asammdf.
LOG_FORMATS = {".log": "candump -L (python-can CanutilsLogWriter/Reader)",
               ".asc": "Vector ASCII (ASCWriter/ASCReader)",
               ".blf": "Vector binary logging format (BLFWriter/BLFReader)",
               ".csv": "python-can CSV (CSVWriter/CSVReader)",
               ".trc": "PEAK trace (TRCWriter/TRCReader)",
               ".mf4": "ASAM MDF 4 (MF4Writer/MF4Reader; needs the asammdf package)"}


def _log_ext(path: str) -> str:
    import os

    ext = os.path.splitext(str(path))[1].lower()
    if ext not in LOG_FORMATS:
        raise UsageError(f"cannot read or write {path}: unknown log format "
                         f"{ext or '(no extension)'!r}; one of " + ", ".join(LOG_FORMATS))
    return ext


class LogWriter:
    """A CAN log written by python-can's writer for the file's extension (``can.Logger``):
    .log (candump -L lines, '(sec.usec) channel ID#HEX T'), .asc, .blf, .csv, .trc, and .mf4
    when asammdf is installed. Frames are logged as transmitted (direction T)."""

    def __init__(self, path: str, channel: str = "can0"):
        import can

        _log_ext(path)
        self.channel = channel
        try:
            self._w = can.Logger(str(path))
        except (NotImplementedError, ImportError) as e:
            raise UsageError(f"cannot write {path}: {e}") from None
        except (OSError, ValueError) as e:
            raise UsageError(f"cannot write {path}: {e}") from None

    def log(self, msg) -> None:
        self._w.on_message_received(msg)

    def write(self, ts: float, can_id: int, data: bytes, extended: bool = False) -> None:
        import can

        self.log(can.Message(timestamp=ts, arbitration_id=can_id, data=bytes(data),
                             is_extended_id=extended, is_rx=False, channel=self.channel))

    def close(self) -> None:
        self._w.stop()


def send_ticks(bus, ticks: Iterable, fast: bool = False, log: LogWriter | None = None,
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
        for fr in tk.frames:
            can_id, data = fr[0], fr[1]
            ext = bool(fr[2]) if len(fr) > 2 else False
            msg = can.Message(arbitration_id=can_id, data=data, is_extended_id=ext,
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
                log.write(msg.timestamp if msg.timestamp else wall0 + tk.t, can_id, data, ext)

        if on_tick is not None:
            on_tick(tk)
        if max_frames is not None and sent >= max_frames:
            break
    elapsed = time.monotonic() - t_start
    return {"sent": sent, "elapsed_s": elapsed, "send_errors": errors, "late_max_s": late_max}


def j1939_ticks(ticks: Iterable, codec, sat: "SaturationWatch | None" = None) -> Iterable:
    """The J1939 profile of a stream: each tick's rate (``tick.info["rate"]``, deg/s, the
    value the native rate frame carries) packed by the C J1939 codec into one PGN 61482
    frame (input 0; the codec's configuration says which field it feeds). The figure of
    merit follows the native frame's flags: ERR -> error, WARN or a saturated signal ->
    degraded, else functional. Ticks without a rate (none in the shipped sources) are
    skipped."""
    from . import c as cf
    from .firmware import Tick

    status_id = cf.IDS["status"]
    for tk in ticks:
        rate = tk.values.get("rate") if isinstance(tk.values, dict) else None
        if rate is None:
            continue
        flags = 0
        for fr in tk.frames:
            if fr[0] != status_id and len(fr[1]) == 8:
                flags |= fr[1][1] >> 4
        fom = 2 if flags & 8 else (1 if flags & 7 else 0)
        st, fr = codec.pack([float(rate)], [fom])
        if fr is None:
            continue
        if sat is not None and st == codec.lib.GK_W_SATURATED:
            sat.note(codec.field_signal, "J1939 PGN 61482, range -250 .. 251.992 deg/s",
                     tk.t)
        yield Tick(tk.t, [(fr.id, fr.data, True)], tk.values)


class SaturationWatch:
    """Warns (once per signal, on ``out``) when a stream saturates a frame signal, and counts
    the saturated frames per signal. Native frames: the codec's SAT_A / SAT_B flag bits
    (signal names from the DBC's ``...Sat`` flag signals); J1939 frames: reported by
    :func:`j1939_ticks` (the C codec returned GK_W_SATURATED)."""

    def __init__(self, out: TextIO | None = None):
        from . import c as cf

        self.out = out if out is not None else sys.stderr
        self.counts: dict[str, int] = {}
        self._sig: dict[tuple[int, int], tuple[str, str]] = {}
        db = load_dbc()
        for t, cid in cf.IDS.items():
            if t == "status":
                continue
            m = db.get_message_by_frame_id(cid)
            flag = {sg.start: sg.name for sg in m.signals}
            for bit, idx in ((12, 0), (13, 1)):
                # the DBC names the flag after the signal, e.g. TFG_RateSat -> TFG_Rate
                name = flag.get(bit, f"0x{cid:03X}/{'AB'[idx]}").removesuffix("Sat")
                sig = next((sg for sg in m.signals if sg.name == name), None)
                lo, hi, _ = cf.signal_range(t, idx)
                unit = (sig.unit or "") if sig is not None else ""
                self._sig[(cid, idx)] = (name, f"{lo:.10g} .. {hi:.10g} {unit}".strip())

    def note(self, name: str, where: str, t: float) -> None:
        n = self.counts.get(name, 0)
        if n == 0:
            print(f"warning: the stream saturates {name} ({where}) at t = {t:.4f} s; the "
                  "frame carries the clamped value with its saturation flag", file=self.out)
        self.counts[name] = n + 1

    def frames(self, t: float, frames) -> None:
        for fr in frames:
            if len(fr) > 2 and fr[2]:
                continue  # J1939: noted by j1939_ticks
            cid, data = fr[0], fr[1]
            if len(data) != 8:
                continue
            fl = data[1] >> 4
            for idx in (0, 1):
                if fl & (1 << idx) and (cid, idx) in self._sig:
                    name, rng = self._sig[(cid, idx)]
                    self.note(name, f"frame 0x{cid:03X}, range {rng}", t)

    def watch(self, ticks: Iterable) -> Iterable:
        for tk in ticks:
            self.frames(tk.t, tk.frames)
            yield tk

    def summary(self) -> None:
        if self.counts:
            parts = ", ".join(f"{k} in {v} frames" for k, v in sorted(self.counts.items()))
            print(f"warning: saturated signals: {parts}", file=self.out)


# Signals that are not physical values (kept out of the value-range table).
_ST_VALUES = ("ST_Source", "ST_LastStatus", "ST_ErrCount", "ST_WarnCount")


def _is_meta(name: str) -> bool:
    if name.startswith("ST_"):
        return name not in _ST_VALUES
    if name.startswith("ARI_"):
        return not name.endswith("Rate")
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
        # J1939 profile: PGN -> message of gyrokit_j1939.dbc (any priority / source address)
        self.j1939 = {}
        for m in load_j1939_dbc().messages:
            self.j1939[(m.frame_id >> 8) & 0x3FFFF] = m
        self.j1939_frames = 0
        self.j1939_na = 0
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
        self.kernel_drops: int | None = None  # set by the bus reader (socketcan), else None
        self.kernel_drops_note = "not applicable (log file)"

    def on_frame(self, can_id: int, data: bytes, extended: bool = False,
                 ts: float | None = None) -> str:
        self.received += 1
        now = ts if ts is not None else time.time()
        if self.t_first is None:
            self.t_first = now
        self.t_last = now
        if extended:
            return self._on_j1939(can_id, data)
        m = self.ids.get(can_id)
        if m is None:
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

    def _on_j1939(self, can_id: int, data: bytes) -> str:
        """A 29-bit frame: PGN 61482 decoded with the J1939 DBC (no counter or CRC in this
        group); fields sent as not available (raw above 0xFAFF) are counted, not decoded."""
        m = self.j1939.get((can_id >> 8) & 0x3FFFF)
        if m is None or can_id >> 29:
            self.unknown_id += 1
            return "id"
        if len(data) != 8:
            self.dlc_errors += 1
            return "dlc"
        self.j1939_frames += 1
        self.per_id[can_id] = self.per_id.get(can_id, 0) + 1
        fom = data[6]
        self.warn += any(((fom >> (2 * i)) & 3) == 1 for i in range(3))
        self.err += any(((fom >> (2 * i)) & 3) == 2 for i in range(3))
        if self.decode:
            dec = m.decode(bytes(data), decode_choices=False)
            for i, name in enumerate(("ARI_PitchRate", "ARI_RollRate", "ARI_YawRate")):
                if data[2 * i] | (data[2 * i + 1] << 8) > 0xFAFF:
                    self.j1939_na += 1
                    continue
                self._note_value(name, dec[name])
        return "ok"

    def _note_value(self, k: str, v: float) -> None:
        self.latest[k] = v
        r = self.ranges.get(k)
        if r is None:
            self.ranges[k] = [v, v]
        else:
            if v < r[0]:
                r[0] = v
            if v > r[1]:
                r[1] = v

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
                "j1939_frames": self.j1939_frames, "j1939_not_available": self.j1939_na,
                "kernel_drops": self.kernel_drops,
                "per_id": dict(sorted(self.per_id.items())), "span_s": dur,
                "ranges": {k: tuple(v) for k, v in sorted(self.ranges.items())}}

    def summary(self, out: TextIO | None = None) -> None:
        out = out if out is not None else sys.stdout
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
                           ("warn_frames", "warning frames"), ("err_frames", "error frames"),
                           ("j1939_frames", "J1939 ARI frames")):
            print(f"{label:<18}{s[key]}", file=out)
        kd = s["kernel_drops"]
        print(f"{'kernel drops':<18}{kd if kd is not None else self.kernel_drops_note}", file=out)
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
                and c.deadlines_missed == 0 and self.crc_errors == 0 and self.dlc_errors == 0
                and not self.kernel_drops)


def read_log(path: str):
    """Frames of a log via python-can's reader for the file's extension (see LOG_FORMATS):
    (ts, id, data, extended). An unreadable or malformed file raises UsageError."""
    import can

    _log_ext(path)
    try:
        reader = can.LogReader(str(path))
    except (NotImplementedError, ImportError) as e:
        raise UsageError(f"cannot read {path}: {e}") from None
    except Exception as e:  # noqa: BLE001 - python-can's readers raise many kinds
        raise UsageError(f"cannot read {path}: {e}") from None
    try:
        for msg in reader:
            if msg.is_error_frame or msg.is_remote_frame:
                continue
            yield msg.timestamp, msg.arbitration_id, bytes(msg.data), msg.is_extended_id
    except UsageError:
        raise
    except Exception as e:  # noqa: BLE001 - e.g. a truncated .blf, a bad line in .log
        raise UsageError(f"{path}: unreadable log ({type(e).__name__}: {e})") from None
    finally:
        stop = getattr(reader, "stop", None)
        if stop is not None:
            stop()


def finite(x: float) -> bool:
    return math.isfinite(x)
