"""python -m gyrosim stream: simulated gyro -> C library -> C frame codec -> CAN bus."""

from __future__ import annotations

import argparse
import sys

from .. import cbind_frame as cf
from ..binding import LibraryNotBuilt
from . import bridge, firmware


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="gyrosim stream", description=__doc__)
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


def check_args(a) -> None:
    if not (a.rate_hz > 0 and a.rate_hz <= 20000):
        raise bridge.UsageError("--rate-hz must be in (0, 20000]")
    if not (a.duration > 0 and a.duration <= 3600):
        raise bridge.UsageError("--duration must be in (0, 3600] s")
    if not (a.status_hz > 0 and a.status_hz <= a.rate_hz):
        raise bridge.UsageError("--status-hz must be in (0, rate-hz]")


def main(argv: list[str]) -> int:
    a = build_parser().parse_args(argv)
    try:
        check_args(a)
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
    except (LibraryNotBuilt, ValueError, OSError) as e:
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
