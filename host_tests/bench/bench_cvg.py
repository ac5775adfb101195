"""CVG benchmark: callgrind instruction counts per B0 / B1 segment of the C propagator, and the
instructions a plain C RK4 on eq. (1) needs to reach 1e-8 (relative to the exact piecewise-
linear solution, rate samples h apart) for h*omega = 0.1, 1, 10, 100, printed as ratios.

Figures, not a timed test. Per-segment counts are differences of two runs with different
segment counts (start-up cost cancels). Workloads: host_tests/bench/bench_cvg.c.
"""

from __future__ import annotations

import re
import shutil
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
