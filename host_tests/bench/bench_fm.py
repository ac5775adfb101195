"""Instructions per call of the FM estimator (callgrind) and wall-clock ns (bench_fm).

Run by `make bench` with the venv python. Prints figures only (no assertions)."""

import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FUNCS = ["gk_fm_rate_from_freqs", "gk_fm_rate_from_split", "gk_fm_forward",
         "gk_fm_rate_from_freqs_nl"]


def instructions(binary: Path, func: str, n: int) -> float:
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "cg.out"
        subprocess.run(["valgrind", "--tool=callgrind", f"--toggle-collect={func}",
                        f"--callgrind-out-file={out}", str(binary), "--count", str(n)],
                       check=True, capture_output=True, timeout=600)
        text = out.read_text()
        m = re.search(r"^(?:summary|totals):\s+(\d+)", text, re.M)
        return int(m.group(1)) / n


def main() -> int:
    for real, sub in (("double", "build/bench/bench_fm"), ("float", "build/float/bench/bench_fm")):
        b = ROOT / sub
        if not b.exists():
            print(f"{b} missing (make benches GK_REAL={real})")
            continue
        print(subprocess.run([str(b)], capture_output=True, text=True, timeout=600).stdout, end="")
        if shutil.which("valgrind") is None:
            print("  valgrind not found: no instruction counts")
            continue
        n = 20000
        print(f"FM estimator, {real} build, instructions per call (callgrind, {n} calls)")
        for f in FUNCS:
            print(f"  {f:<26s} {instructions(b, f, n):8.1f} instr")
    return 0


if __name__ == "__main__":
    sys.exit(main())
