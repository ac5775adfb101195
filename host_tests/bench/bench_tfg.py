"""Benchmark of the C TFG demodulator (run by `make bench`).

1. Host throughput, measured side by side in one run on the same input (2e6 samples, fs = 1 MHz,
   f0 = 10 kHz, order 4, D = 10): build/bench/bench_tfg (double) and build/float/bench/bench_tfg
   against the numpy/scipy reference demodulator gyrosim.tfg.reference_demod (numpy mixing +
   scipy.signal.sosfilt on both channels, then decimation). Best of several repetitions each.
2. Instructions per input sample of the float build under callgrind (gk_tfg_demod_process
   inclusive: mixing, NCO re-seeds with libm sincosf, boxcar, Butterworth), order 4, for
   D = 10, 16, 24, 50 (and D = 1 for contrast).
Prints the figures; asserts nothing about speed.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools"))
from gyrosim import tfg  # noqa: E402

FS, F0, ORDER, DECIM = 1e6, 10e3, 4, 10
N = 2_000_000
BIN = {"double": ROOT / "build/bench/bench_tfg", "float": ROOT / "build/float/bench/bench_tfg"}


def make_input(path: Path, n: int) -> np.ndarray:
    rng = np.random.default_rng(0)
    th = 2 * np.pi * np.mod(np.arange(n) * (F0 / FS), 1.0)
    x = 0.7 * np.cos(th) + 0.2 * np.sin(th) + 0.01 * rng.standard_normal(n)
    x.astype("<f8").tofile(path)
    return x


def run_c(real: str, path: Path, decim: int, reps: int = 7) -> dict:
    out = subprocess.run([str(BIN[real]), str(path), repr(FS), repr(F0), str(decim), str(ORDER),
                          str(reps)], capture_output=True, text=True, check=True, timeout=300)
    return dict(kv.split("=") for kv in out.stdout.split())


def time_reference(x: np.ndarray, reps: int = 3) -> float:
    best = float("inf")
    for _ in range(reps):
        t0 = time.perf_counter()
        tfg.reference_demod(x, FS, F0, 0.0, 100.0, ORDER, DECIM, 1.0)
        best = min(best, time.perf_counter() - t0)
    return best


def callgrind_ipc(path: Path, n: int, decim: int) -> float | None:
    if shutil.which("valgrind") is None:
        return None
    with tempfile.TemporaryDirectory() as td:
        out = subprocess.run(
            ["valgrind", "--tool=callgrind", f"--callgrind-out-file={td}/cg.out",
             "--toggle-collect=gk_tfg_demod_process", str(BIN["float"]), str(path), repr(FS),
             repr(F0), str(decim), str(ORDER), "1"],
            capture_output=True, text=True, timeout=600)
    m = re.search(r"Collected\s*:\s*([0-9]+)", out.stderr)
    return int(m.group(1)) / n if m else None


def main() -> int:
    for real, b in BIN.items():
        if not b.exists():
            print(f"bench_tfg: {b} not built (make bench builds it)", file=sys.stderr)
            return 1
    with tempfile.TemporaryDirectory() as td:
        path = Path(td) / "x.f64"
        x = make_input(path, N)
        t_ref = time_reference(x)
        c_d = run_c("double", path, DECIM)
        c_f = run_c("float", path, DECIM)
        sps_ref = N / t_ref
        sps_d = float(c_d["samples_per_s"])
        sps_f = float(c_f["samples_per_s"])
        print(f"tfg demod throughput, fs={FS:g} Hz, f0={F0:g} Hz, order {ORDER}, D={DECIM}, "
              f"{N} samples (best of several runs, same input):")
        print(f"  numpy mixing + scipy sosfilt (gyrosim.tfg.reference_demod): {sps_ref:12.4g} samples/s")
        print(f"  C double (build/bench/bench_tfg):                           {sps_d:12.4g} samples/s"
              f"   ratio {sps_d / sps_ref:6.1f}x")
        print(f"  C float  (build/float/bench/bench_tfg):                     {sps_f:12.4g} samples/s"
              f"   ratio {sps_f / sps_ref:6.1f}x   (target >= 10x)")
        # callgrind on a shorter record (instruction counts per sample do not depend on length)
        path2 = Path(td) / "y.f64"
        n2 = 500_000
        make_input(path2, n2)
        print("callgrind, float build, instructions per input sample (gk_tfg_demod_process "
              "inclusive, order 4; target <= 30 for D >= 10):")
        for d in (1, 10, 11, 12, 16, 20, 24):
            ipc = callgrind_ipc(path2, n2, d)
            if ipc is None:
                print("  valgrind not available")
                break
            print(f"  D = {d:3d}: {ipc:6.2f} instructions/sample")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
