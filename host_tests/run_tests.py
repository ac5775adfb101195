#!/usr/bin/env python3
"""Run one stage of the host checks and count it; add the stages up.

The Makefile expresses `make test` as stages (make targets) and passes every program, path and
flag; this script only runs what it is given and counts (no make, no tool or path of its own):

  run_tests.py unity   --out R.json BIN...            Unity test binaries: every test case counts;
                                                      a crash, a non-zero exit with no failures
                                                      or a missing summary counts one failure
  run_tests.py check   --out R.json [--skip-unless PROG]
                       --name NAME [--expect-fail] [--expect-output TEXT]... -- CMD... [--name ...]
                                                      commands, one count each: pass on exit 0,
                                                      or, with --expect-fail (negative control),
                                                      on a non-zero exit whose output contains
                                                      every TEXT
  run_tests.py pytest  --out R.json --junit X.xml -- CMD...
                                                      a pytest command (run with --junitxml=X);
                                                      every test counts
  run_tests.py summary R.json...                      prints the failures and the closing line
                                                      `N passed, M failed`; exit 1 on any failure
                                                      or a missing stage

A stage writes its counts to R.json and exits 0 (its failures are counted, not fatal), so make
goes on to the other stages and the summary.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

SUMMARY = re.compile(r"^(\d+) Tests (\d+) Failures (\d+) Ignored\s*$", re.M)


class Tally:
    def __init__(self, stage: str) -> None:
        self.stage = stage
        self.passed = 0
        self.failed = 0
        self.skipped = 0
        self.failures: list[str] = []

    def ok(self, n: int = 1) -> None:
        self.passed += n

    def bad(self, what: str, n: int = 1) -> None:
        self.failed += n
        self.failures.append(what)

    def write(self, out: Path) -> int:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps({"stage": self.stage, "passed": self.passed,
                                   "failed": self.failed, "skipped": self.skipped,
                                   "failures": self.failures}, indent=1) + "\n")
        print(f"-- {self.stage}: {self.passed} passed, {self.failed} failed"
              + (f", {self.skipped} skipped" if self.skipped else ""), flush=True)
        return 0


def cmd_unity(args: argparse.Namespace) -> int:
    t = Tally(args.out.stem)
    if not args.binaries:
        t.bad(f"{t.stage}: no C test binaries given")
    for exe in args.binaries:
        print(f"== {exe}", flush=True)
        try:
            proc = subprocess.run([exe], capture_output=True, text=True, timeout=args.timeout)
        except subprocess.TimeoutExpired:
            t.bad(f"{exe}: timed out after {args.timeout:.0f} s")
            print(f"{exe}: TIMEOUT")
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
            print("\n".join(lines[-15:]))
            t.bad(f"{exe}: no Unity summary (exit {proc.returncode})")
            continue
        n, f, ign = (int(g) for g in m.groups())
        print(f"-----------------------\n{n} Tests {f} Failures {ign} Ignored\n"
              f"{'OK' if f == 0 and proc.returncode == 0 else 'FAIL'}")
        t.ok(n - f - ign)
        t.skipped += ign
        if f:
            t.bad(f"{exe}: {f} failures", f)
        elif proc.returncode != 0:
            t.bad(f"{exe}: exit status {proc.returncode} with 0 failures reported")
    return t.write(args.out)


def split_checks(rest: list[str]) -> list[dict]:
    """[--name N [--expect-fail] [--expect-output T]... -- CMD...]... -> list of checks."""
    checks, i = [], 0
    while i < len(rest):
        if rest[i] != "--name" or i + 1 >= len(rest):
            raise SystemExit(f"run_tests.py check: expected --name at {rest[i:i + 3]}")
        c = {"name": rest[i + 1], "expect_fail": False, "expect_output": [], "cmd": []}
        i += 2
        while i < len(rest) and rest[i] != "--":
            if rest[i] == "--expect-fail":
                c["expect_fail"] = True
                i += 1
            elif rest[i] == "--expect-output" and i + 1 < len(rest):
                c["expect_output"].append(rest[i + 1])
                i += 2
            else:
                raise SystemExit(f"run_tests.py check: unknown option {rest[i]}")
        i += 1  # the "--"
        while i < len(rest) and rest[i] != "--name":
            c["cmd"].append(rest[i])
            i += 1
        if not c["cmd"]:
            raise SystemExit(f"run_tests.py check: no command for {c['name']}")
        checks.append(c)
    return checks


def cmd_check(args: argparse.Namespace, rest: list[str]) -> int:
    t = Tally(args.out.stem)
    checks = split_checks(rest)
    if args.skip_unless and shutil.which(args.skip_unless) is None:
        print(f"== {t.stage}: {args.skip_unless} not installed: {len(checks)} checks skipped "
              "(CI installs it)")
        t.skipped += len(checks)
        return t.write(args.out)
    for c in checks:
        print(f"== {c['name']}", flush=True)
        proc = subprocess.run(c["cmd"], capture_output=True, text=True)
        out = (proc.stdout + proc.stderr).strip()
        if out:
            print(out)
        if c["expect_fail"]:
            missing = [w for w in c["expect_output"] if w not in out]
            if proc.returncode != 0 and not missing:
                t.ok()
            elif proc.returncode == 0:
                t.bad(f"{c['name']}: the check accepted its negative control")
            else:
                t.bad(f"{c['name']}: the check failed without naming {', '.join(missing)}")
        else:
            (t.ok() if proc.returncode == 0
             else t.bad(f"{c['name']}: exit status {proc.returncode}"))
    return t.write(args.out)


def cmd_pytest(args: argparse.Namespace, rest: list[str]) -> int:
    t = Tally(args.out.stem)
    junit = args.junit
    junit.parent.mkdir(parents=True, exist_ok=True)
    junit.unlink(missing_ok=True)
    print("== pytest", flush=True)
    proc = subprocess.run(rest + [f"--junitxml={junit}"])
    if proc.returncode == 5:
        print("pytest: no tests selected")
        return t.write(args.out)
    if not junit.exists():
        t.bad(f"pytest did not run (exit {proc.returncode})")
        return t.write(args.out)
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
    return t.write(args.out)


def cmd_summary(args: argparse.Namespace) -> int:
    passed = failed = skipped = 0
    failures: list[str] = []
    print()
    for r in args.results:
        if not r.exists():
            failed += 1
            failures.append(f"stage result {r} missing (the stage did not run)")
            continue
        d = json.loads(r.read_text())
        passed += d["passed"]
        failed += d["failed"]
        skipped += d["skipped"]
        failures += d["failures"]
        print(f"  {d['stage']:<10} {d['passed']:6d} passed {d['failed']:4d} failed"
              + (f" {d['skipped']:4d} skipped" if d["skipped"] else ""))
    print()
    for f in failures:
        print(f"FAILED: {f}")
    print(f"{passed} passed, {failed} failed" + (f", {skipped} skipped" if skipped else ""))
    return 1 if failed else 0


def main(argv: list[str]) -> int:
    rest: list[str] = []
    if "--" in argv:
        i = argv.index("--")
        if argv[0] == "pytest":
            argv, rest = argv[:i], argv[i + 1:]
        elif argv[0] == "check":
            j = argv.index("--name") if "--name" in argv else i
            argv, rest = argv[:j], argv[j:]
    elif argv[:1] == ["check"] and "--name" in argv:
        j = argv.index("--name")
        argv, rest = argv[:j], argv[j:]
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    u = sub.add_parser("unity")
    u.add_argument("--out", type=Path, required=True)
    u.add_argument("--timeout", type=float, default=600.0, help="per C test binary, seconds")
    u.add_argument("binaries", nargs="*")
    c = sub.add_parser("check")
    c.add_argument("--out", type=Path, required=True)
    c.add_argument("--skip-unless", default="", help="skip every check when PROG is absent")
    p = sub.add_parser("pytest")
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--junit", type=Path, required=True)
    s = sub.add_parser("summary")
    s.add_argument("results", nargs="+", type=Path)
    args = ap.parse_args(argv)
    if args.cmd == "unity":
        return cmd_unity(args)
    if args.cmd == "check":
        return cmd_check(args, rest)
    if args.cmd == "pytest":
        if not rest:
            ap.error("pytest: give the command after --")
        return cmd_pytest(args, rest)
    return cmd_summary(args)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
