#!/usr/bin/env python3
"""Run every host check of gyrokit and print one closing line ``N passed, M failed``.

Called by ``make test`` (after the Makefile has built both real types and the sanitizer
build) and by ``make test-long`` (with ``--long``: the slow pytest tests). Counts:
- every Unity test case of every C test binary, double, float and ASan/UBSan builds;
  a binary that crashes or prints no Unity summary counts as one failure;
- the symbol check on the library objects, and its negative control (an object that calls
  malloc must be rejected);
- cppcheck on lib/ (both real types);
- every pytest test (fast suite, or the slow one with --long).
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SUMMARY = re.compile(r"^(\d+) Tests (\d+) Failures (\d+) Ignored\s*$", re.M)


class Tally:
    def __init__(self) -> None:
        self.passed = 0
        self.failed = 0
        self.skipped = 0
        self.failures: list[str] = []

    def ok(self, n: int = 1) -> None:
        self.passed += n

    def bad(self, what: str, n: int = 1) -> None:
        self.failed += n
        self.failures.append(what)


def run_c_suites(t: Tally, build: str, timeout: float) -> None:
    tests = sorted((ROOT / build / "tests").glob("test_*"))
    tests = [p for p in tests if p.is_file() and not p.suffix]
    if not tests:
        t.bad(f"{build}: no C test binaries found")
        return
    for exe in tests:
        label = f"{build}/tests/{exe.name}"
        print(f"== {label}", flush=True)
        try:
            proc = subprocess.run([str(exe)], cwd=ROOT, capture_output=True, text=True,
                                  timeout=timeout)
        except subprocess.TimeoutExpired:
            t.bad(f"{label}: timed out after {timeout:.0f} s")
            print(f"{label}: TIMEOUT")
            continue
        out = proc.stdout + proc.stderr
        lines = out.splitlines()
        # Show failures in full, passes only as the summary block.
        for line in lines:
            if ":FAIL" in line or ":IGNORE" in line or "ERROR" in line or "runtime error" in line:
                print(line)
        m = None
        for m in SUMMARY.finditer(out):
            pass
        if m is None:
            tail = "\n".join(lines[-15:])
            print(tail)
            t.bad(f"{label}: no Unity summary (exit {proc.returncode})")
            continue
        n, f, ign = (int(g) for g in m.groups())
        print(f"-----------------------\n{n} Tests {f} Failures {ign} Ignored\n"
              f"{'OK' if f == 0 and proc.returncode == 0 else 'FAIL'}")
        t.ok(n - f - ign)
        t.skipped += ign
        if f:
            t.bad(f"{label}: {f} failures", f)
        elif proc.returncode != 0:
            t.bad(f"{label}: exit status {proc.returncode} with 0 failures reported")


def run_symcheck(t: Tally) -> None:
    print("== symbol check", flush=True)
    objs = sorted(str(p) for p in (ROOT / "build/obj/lib").glob("*.o"))
    proc = subprocess.run(["sh", "host_tests/symcheck.sh", "nm", *objs], cwd=ROOT,
                          capture_output=True, text=True)
    print(proc.stdout.strip())
    (t.ok() if proc.returncode == 0 else t.bad("symcheck on lib objects"))
    # Negative control: the check must reject an object that calls malloc and printf.
    with tempfile.TemporaryDirectory() as tmp:
        obj = Path(tmp) / "symcheck_bad.o"
        cc = subprocess.run(["cc", "-c", "host_tests/symcheck_bad.c", "-o", str(obj)], cwd=ROOT,
                            capture_output=True, text=True)
        if cc.returncode != 0:
            t.bad("symcheck negative control did not compile: " + cc.stderr.strip())
            return
        proc = subprocess.run(["sh", "host_tests/symcheck.sh", "nm", str(obj)], cwd=ROOT,
                              capture_output=True, text=True)
        print("negative control: " + proc.stdout.strip())
        if proc.returncode == 1 and "malloc" in proc.stdout:
            t.ok()
        else:
            t.bad("symcheck accepted an object that calls malloc")


def run_cppcheck(t: Tally) -> None:
    print("== cppcheck lib/", flush=True)
    if shutil.which("cppcheck") is None:
        print("cppcheck not installed: skipped (CI installs it)")
        t.skipped += 1
        return
    proc = subprocess.run(["make", "--no-print-directory", "-s", "cppcheck"], cwd=ROOT,
                          capture_output=True, text=True)
    out = (proc.stdout + proc.stderr).strip()
    if out:
        print(out)
    (t.ok() if proc.returncode == 0 else t.bad("cppcheck found problems in lib/"))


def run_pytest(t: Tally, long: bool) -> None:
    print("== pytest", flush=True)
    junit = ROOT / "build" / ("pytest-long.xml" if long else "pytest.xml")
    junit.parent.mkdir(parents=True, exist_ok=True)
    marker = "slow" if long else "not slow"
    cmd = [sys.executable, "-m", "pytest", "-q", "-m", marker, "--import-mode=importlib",
           "-p", "no:cacheprovider", f"--junitxml={junit}", "host_tests/py", "tools/tests"]
    proc = subprocess.run(cmd, cwd=ROOT)
    if proc.returncode == 5:
        print("pytest: no tests selected")
        return
    if not junit.exists():
        t.bad(f"pytest did not run (exit {proc.returncode})")
        return
    root = ET.parse(junit).getroot()
    suites = [root] if root.tag == "testsuite" else list(root)
    total = sum(int(s.get("tests", 0)) for s in suites)
    fails = sum(int(s.get("failures", 0)) + int(s.get("errors", 0)) for s in suites)
    skips = sum(int(s.get("skipped", 0)) for s in suites)
    t.ok(total - fails - skips)
    t.skipped += skips
    if fails:
        t.bad(f"pytest: {fails} failed", fails)
    elif proc.returncode != 0:
        t.bad(f"pytest exit status {proc.returncode}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--long", action="store_true", help="run the slow tests instead")
    ap.add_argument("--timeout", type=float, default=600.0, help="per C test binary, seconds")
    args = ap.parse_args()
    t = Tally()
    builds = ["build", "build/float"] + ([] if args.long else ["build/asan"])
    for b in builds:
        run_c_suites(t, b, args.timeout)
    if not args.long:
        run_symcheck(t)
        run_cppcheck(t)
    run_pytest(t, args.long)
    print()
    for f in t.failures:
        print(f"FAILED: {f}")
    skipped = f", {t.skipped} skipped" if t.skipped else ""
    print(f"{t.passed} passed, {t.failed} failed{skipped}")
    return 1 if t.failed else 0


if __name__ == "__main__":
    sys.exit(main())
