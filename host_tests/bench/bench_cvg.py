"""CVG benchmark: callgrind instruction counts per B0 / B1 segment of the C propagator, the B1
cost over the regime map of the WCET contract (worst case and median per call, against B0 =
the median constant-rate segment over the same h grid), and the instructions a plain C RK4 on
eq. (1) needs to reach 1e-8 (relative to the exact piecewise-linear solution, rate samples h
apart) for h*omega = 0.1, 1, 10, 100, printed as ratios.

Figures, not a timed test. Per-segment counts are differences of two runs with different
segment counts (start-up cost cancels). Workloads: host_tests/bench/bench_cvg.c.
"""

from __future__ import annotations

import math
import os
import re
import shutil
import tempfile
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
EXE = ROOT / "build/bench/bench_cvg"
NSEG_RK = 16  # segments of the RK4 comparison profile


def instructions(args: list[str]) -> int:
    p = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null",
                        str(EXE), *args], capture_output=True, text=True, timeout=900)
    if p.returncode != 0:
        raise RuntimeError(f"bench_cvg {' '.join(args)} failed: {p.stderr[-500:]}")
    m = re.search(r"Collected\s*:\s*(\d+)", p.stderr)
    if not m:
        raise RuntimeError("no callgrind summary")
    return int(m.group(1))


K = -0.8
OM = 6.0 / math.sqrt(5.0)
WC = OM / math.sqrt(1.0 - K * K)


def regime_cells(hws=(1e-3, 1e-2, 0.1, 1.0, 10.0, 100.0, 1000.0),
                 acs=(1e-9, 1e-6, 1e-4, 1e-3, 1e-2, 3e-2, 0.1, 1.0, 10.0)):
    """The regime map of the WCET contract (tools/docs/cvg-c.md): mid rate 0.5, 0.99, 1, 2 Wc or a
    segment starting / ending at Wc; |c|/w^2 in acs (both signs); h*w in hws; growth <= e^650."""
    kap = 1.0 - K * K
    out = []
    for reg in ("below", "near", "across", "above", "start", "end"):
        for hw in hws:
            for ac in acs:
                for sg in (1.0, -1.0):
                    h, c = hw / OM, sg * ac * OM * OM
                    if reg in ("start", "end"):
                        w0 = WC if reg == "start" else WC - c * h
                    else:
                        w0 = {"below": 0.5, "near": 0.99, "across": 1.0, "above": 2.0}[reg] * WC \
                            - 0.5 * c * h
                    w1 = w0 + c * h
                    n = 400
                    grow = sum(math.sqrt(max(0.0, kap * (w0 + c * h * (k + 0.5) / n) ** 2 - OM * OM))
                               for k in range(n)) * h / n
                    if w0 != w1 and grow <= 650.0:
                        out.append((f"{reg} c/w^2={sg * ac:+.0e} h*w={hw:g}", hw, h, w0, w1))
    return out


def per_call(kind: str, cells: list[tuple[float, float, float]]) -> list[int]:
    """Instructions of each gk_cvg_step (b0) / gk_cvg_step_linear (b1) call, one per cell
    (callgrind collecting inside that function only, one dump per call)."""
    fn = "gk_cvg_step" if kind == "b0" else "gk_cvg_step_linear"
    lines = [f"{h!r} {w0!r} {w1!r}" for h, w0, w1 in [cells[0]] + list(cells)]  # warm-up first
    with tempfile.TemporaryDirectory() as d:
        env = dict(os.environ, LD_BIND_NOW="1")
        p = subprocess.run(["valgrind", "--tool=callgrind", "--collect-atstart=no",
                            f"--toggle-collect={fn}", f"--dump-after={fn}",
                            f"--callgrind-out-file={d}/cg", str(EXE), "cells", kind],
                           input="\n".join(lines) + "\n", capture_output=True, text=True,
                           timeout=900, env=env)
        if p.returncode != 0:
            raise RuntimeError(f"bench_cvg cells {kind} failed: {p.stderr[-500:]}")
        counts = []
        for k in range(1, len(lines) + 1):
            m = re.search(r"^totals:\s*(\d+)", Path(f"{d}/cg.{k}").read_text(), re.M)
            counts.append(int(m.group(1)))
    return counts[1:]


def regime_map_costs() -> None:
    cells = regime_cells()
    b1 = per_call("b1", [(h, w0, w1) for _, _, h, w0, w1 in cells])
    hgrid = (0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0)
    b0 = per_call("b0", [(hw / OM, f * WC, f * WC) for hw in hgrid
                         for f in (0.1, 0.5, 0.9, 0.99, 1.01, 1.5)])
    B0 = statistics.median(b0)
    k = max(range(len(b1)), key=lambda i: b1[i])
    med = statistics.median(n for n, c in zip(b1, cells) if 0.1 <= c[1] <= 100.0)
    print(f"B1 over the regime map ({len(cells)} cells: mid rate 0.5/0.99/1/2 Wc or starting/"
          "ending at Wc, |c|/w^2 1e-9..10, h*w 1e-3..1000), one call each; B0 = median "
          f"gk_cvg_step over h*w {hgrid[0]}..{hgrid[-1]}")
    print(f"cvg B1 worst case: {b1[k]} instructions (B0 {B0:.0f}), ratio {b1[k] / B0:.1f}, "
          f"at {cells[k][0]} (w {cells[k][3]:.4g} -> {cells[k][4]:.4g})")
    print(f"cvg B1 median over h*w 0.1..100: {med:.0f} instructions (B0 {B0:.0f}), ratio "
          f"{med / B0:.2f} (targets: worst <= 6, median <= 3)")
    order = sorted(range(len(b1)), key=lambda i: -b1[i])[:5]
    for i in order:
        print(f"  {b1[i]:8d} {b1[i] / B0:6.1f}x  {cells[i][0]}")


PEER = ROOT / "build/bench/cvg_gsl_peer"


def build_gsl_peer() -> str | None:
    """Compiles host_tests/bench/cvg_gsl_peer.c against GSL; returns a skip note on failure."""
    if shutil.which("gcc") is None:
        return "gcc not found"
    lib = ROOT / "build/lib/libgyrokit.a"
    p = subprocess.run(["gcc", "-O2", "-std=c99", f"-I{ROOT / 'include'}",
                        str(ROOT / "host_tests/bench/cvg_gsl_peer.c"), str(lib), "-lgsl",
                        "-lgslcblas", "-lm", "-o", str(PEER)], capture_output=True, text=True)
    return None if p.returncode == 0 else "GSL (libgsl-dev) not available: " + p.stderr[-200:]


def callgrind_second_call(args: list[str], fn: str) -> int:
    """Instructions of the second call of fn (the first is a warm-up) in PEER args."""
    with tempfile.TemporaryDirectory() as d:
        env = dict(os.environ, LD_BIND_NOW="1")
        p = subprocess.run(["valgrind", "--tool=callgrind", "--collect-atstart=no",
                            f"--toggle-collect={fn}", f"--dump-after={fn}",
                            f"--callgrind-out-file={d}/cg", str(PEER), *args],
                           capture_output=True, text=True, timeout=900, env=env)
        if p.returncode != 0:
            raise RuntimeError(f"cvg_gsl_peer failed: {p.stderr[-300:]}")
        m = re.search(r"^totals:\s*(\d+)", Path(f"{d}/cg.2").read_text(), re.M)
        return int(m.group(1))


def gsl_peer() -> None:
    """GNU Scientific Library odeiv2 (rk8pd, rkf45) on the same segments of eq. (1), at the
    loosest tolerance (eps_abs = eps_rel, steps of 10^(1/4)) whose error against the exact
    propagator (itself within 2e-13 of the 40-digit oracle) is <= 1e-8, driver reset included."""
    note = build_gsl_peer()
    if note:
        print(f"GSL peer: skipped ({note.strip()})")
        return
    print("GSL odeiv2 peer on eq. (1) (K = -0.8, w = 1, x0 = (1,0,0,0)), one segment, error "
          "<= 1e-8 relative; instructions per segment (callgrind), driver reset included")
    print(f"{'ramp W/w':>12} {'h*w':>6} {'stepper':>8} {'tol':>9} {'GSL instr':>11} "
          f"{'B1 instr':>9} {'ratio':>8} {'target':>7}")
    targets = {1.0: 5, 10.0: 30, 100.0: 300}
    for w0, w1 in ((0.1, 0.3), (0.1, 0.12)):
        for hw in (1.0, 10.0, 100.0):
            for stepper in ("rk8pd", "rkf45"):
                tol = None
                for k in range(0, 57):
                    t = 10.0 ** (-k / 4.0)
                    p = subprocess.run([str(PEER), "err", stepper, repr(hw), repr(w0), repr(w1),
                                        repr(t)], capture_output=True, text=True, timeout=600)
                    if p.returncode == 0 and float(p.stdout) <= 1e-8:
                        tol = t
                        break
                if tol is None:
                    print(f"{w0:5g}->{w1:<5g} {hw:6g} {stepper:>8}  does not reach 1e-8")
                    continue
                args = ["run", stepper, repr(hw), repr(w0), repr(w1), repr(tol)]
                ng = callgrind_second_call(args, "gsl_segment")
                nb = callgrind_second_call(args, "gk_cvg_step_linear")
                tg = f">= {targets[hw]}" if stepper == "rk8pd" else ""
                print(f"{w0:5g}->{w1:<5g} {hw:6g} {stepper:>8} {tol:9.2e} {ng:11d} {nb:9d} "
                      f"{ng / nb:8.1f} {tg:>7}")


def per_unit(mode: str, hw: float, extra: list[str] | None = None, n1: int = 20,
             n2: int = 220) -> float:
    extra = extra or []
    a = instructions([mode, repr(hw), str(n1), *extra])
    b = instructions([mode, repr(hw), str(n2), *extra])
    return (b - a) / (n2 - n1)


def rk4_error(hw: float, nstep: int) -> float:
    p = subprocess.run([str(EXE), "err", repr(hw), str(NSEG_RK), str(nstep)], capture_output=True,
                       text=True, timeout=600)
    return float(p.stdout.strip()) if p.returncode == 0 else float("inf")


def rk4_steps_needed(hw: float, tol: float = 1e-8) -> int:
    lo, hi = 1, 1
    while not rk4_error(hw, hi) <= tol:
        lo, hi = hi, hi * 2
        if hi > 1 << 22:
            raise RuntimeError("RK4 does not reach the tolerance")
    while hi - lo > max(1, lo // 50):  # 2 % resolution
        mid = (lo + hi) // 2
        if rk4_error(hw, mid) <= tol:
            hi = mid
        else:
            lo = mid
    return hi


def main() -> int:
    if not EXE.exists():
        print(f"{EXE} not built (make bench builds it)")
        return 1
    if shutil.which("valgrind") is None:
        print("valgrind not installed: no instruction counts")
        return 0
    typical = [0.1, 0.3, 0.6, 1.0]
    b0 = {hw: per_unit("b0", hw) for hw in typical + [10.0, 100.0]}
    b1 = {hw: per_unit("b1", hw) for hw in typical + [10.0, 100.0]}
    med0 = statistics.median(b0[h] for h in typical)
    med1 = statistics.median(b1[h] for h in typical)
    print("CVG propagator, instructions per segment (callgrind, x86-64 -O2, double build)")
    print(f"{'h*omega':>8} {'B0':>10} {'B1':>10} {'B1/B0':>7}")
    for hw in typical + [10.0, 100.0]:
        print(f"{hw:8g} {b0[hw]:10.0f} {b1[hw]:10.0f} {b1[hw] / b0[hw]:7.2f}")
    print(f"median over h*omega in {typical}: B0 {med0:.0f}, B1 {med1:.0f}, "
          f"B1/B0 = {med1 / med0:.2f} (target <= 3)")
    print()
    regime_map_costs()
    print()
    gsl_peer()
    print()
    print(f"RK4 on eq. (1) to 1e-8 relative (max over the {NSEG_RK} knots of a piecewise-linear "
          "rate W_j = 1 + 0.5 sin(0.3 j), x0 = (1,0,0,0)) vs one B1 segment")
    print(f"{'h*omega':>8} {'RK4 steps/seg':>14} {'RK4 instr/seg':>14} {'B1 instr/seg':>13} "
          f"{'ratio':>8} {'target':>7}")
    for hw, target in ((0.1, None), (1.0, None), (10.0, 20), (100.0, 200)):
        n = rk4_steps_needed(hw)
        # instructions per segment of RK4 with n steps: difference of two segment counts
        rk = per_unit("rk4", hw, [str(n)], n1=2, n2=6)
        ratio = rk / b1[hw]
        t = f">= {target}" if target else ""
        print(f"{hw:8g} {n:14d} {rk:14.0f} {b1[hw]:13.0f} {ratio:8.1f} {t:>7}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
