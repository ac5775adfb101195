#!/usr/bin/env python3
"""Run libFuzzer binaries one after another and print their figures.

For each binary fuzz_<name> (double) or fuzz_<name>_float (the same source built with
-DGK_REAL_FLOAT): copies the seed corpus host_tests/fuzz/corpus/<name>/ (shared by both real
types) to build/fuzz/corpus/<binary name>/, runs ``-runs=N -max_total_time=S``, and prints
executions, seconds, edge coverage and corpus size from libFuzzer's own report. A binary that
stopped on the time cap before its run count is marked "ok (time cap)": it passed, but did not
replay the whole fixed run. Exit status 1 if any target crashed, leaked or hung.
Closing line: ``N passed, M failed`` (one per binary).
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1_000_000)
    ap.add_argument("--seconds", type=int, default=60)
    ap.add_argument("--seed", type=int, default=1,
                    help="libFuzzer -seed; with a fixed seed and a fixed run count a run is "
                         "reproducible (0 = random)")
    ap.add_argument("--runs-map", default="",
                    help="per-target run counts overriding --runs, e.g. cli_cvg=25000,tfg=30000")
    ap.add_argument("bins", nargs="+")
    a = ap.parse_args()
    passed = failed = 0
    runs_for = {}
    for item in filter(None, a.runs_map.split(",")):
        k, _, v = item.partition("=")
        runs_for[k.strip()] = int(float(v))
    print(f"{'target':<20} {'real':<6} {'execs':>10} {'seconds':>8} {'execs/s':>9} {'cov':>6} {'ft':>6} {'corpus':>7}  result")
    for b in a.bins:
        exe = Path(b)
        name = exe.name.removeprefix("fuzz_")
        base, real = (name.removesuffix("_float"), "float") if name.endswith("_float") \
            else (name, "double")
        seeds = ROOT / "host_tests/fuzz/corpus" / base
        work = ROOT / "build/fuzz/corpus" / name
        # a fresh working corpus every run: with the fixed seed and run count, this run is
        # exactly the one CI makes from a clean clone
        shutil.rmtree(work, ignore_errors=True)
        work.mkdir(parents=True, exist_ok=True)
        if seeds.is_dir():
            for s in seeds.iterdir():
                if s.is_file():
                    shutil.copy(s, work / s.name)
        art = ROOT / "build/fuzz/artifacts" / name
        art.mkdir(parents=True, exist_ok=True)
        runs = runs_for.get(name, a.runs)
        cmd = [str(exe.resolve()), f"-runs={runs}", f"-max_total_time={a.seconds}",
               f"-seed={a.seed}",
               "-timeout=10", "-rss_limit_mb=2048", "-print_final_stats=1",
               f"-artifact_prefix={art}/", str(work)]
        proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True,
                              timeout=a.seconds + 120)
        err = proc.stderr
        execs = re.search(r"stat::number_of_executed_units:\s*(\d+)", err)
        secs = re.search(r"Done (\d+) runs in (\d+) second", err)
        cov = re.findall(r"cov: (\d+) ft: (\d+) corp: (\d+)", err)
        n_exec = int(execs.group(1)) if execs else 0
        n_sec = int(secs.group(2)) if secs else a.seconds
        c, ft, corp = cov[-1] if cov else ("?", "?", "?")
        ok = proc.returncode == 0
        rate = n_exec / max(n_sec, 1)
        verdict = "FAILED" if not ok else ("ok" if n_exec >= runs else "ok (time cap)")
        print(f"{base:<20} {real:<6} {n_exec:>10} {n_sec:>8} {rate:>9.0f} {c:>6} {ft:>6} "
              f"{corp:>7}  {verdict}", flush=True)
        if ok:
            passed += 1
        else:
            failed += 1
            tail = "\n".join(err.splitlines()[-30:])
            print(tail)
    print(f"{passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
