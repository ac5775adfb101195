"""Replay every committed fuzz corpus (seeds and the reproducers of every finding, named
regress-*) through the fuzz targets built with gcc + ASan/UBSan and a plain main()
(host_tests/fuzz/replay_main.c, rule fuzz-replay-build in host_tests/fuzz/fuzz.mk), in both
real types: build/fuzz-replay/ (double) and build/fuzz-replay-float/ (-DGK_REAL_FLOAT), the
same corpus for both.

No clang or libFuzzer needed: the properties asserted by the targets (documented statuses,
finite outputs on OK, unchanged state on error, round trips) are checked on every input, so a
regression of a fixed finding fails here in the fast suite."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FUZZ = ROOT / "host_tests/fuzz"
TARGETS = sorted(p.stem.removeprefix("fuzz_") for p in FUZZ.glob("fuzz_*.c"))


@pytest.fixture(scope="module")
def replay_bins() -> Path:
    env = dict(os.environ)
    env.pop("MAKEFLAGS", None)  # run_tests.py may be called from make -j
    proc = subprocess.run(["make", "--no-print-directory", "-s", "fuzz-replay-build"], cwd=ROOT,
                          capture_output=True, text=True, timeout=600, env=env)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return ROOT / "build"


def test_every_target_has_a_corpus():
    assert TARGETS, "no fuzz targets found"
    for t in TARGETS:
        seeds = [p for p in (FUZZ / "corpus" / t).glob("*") if p.is_file()]
        assert seeds, f"fuzz target {t} has no seed corpus in host_tests/fuzz/corpus/{t}/"


@pytest.mark.parametrize("real", ["double", "float"])
@pytest.mark.parametrize("target", TARGETS)
def test_replay_corpus(replay_bins: Path, target: str, real: str):
    exe = replay_bins / ("fuzz-replay" if real == "double" else "fuzz-replay-float") / \
        f"fuzz_{target}"
    corpus = FUZZ / "corpus" / target
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1:abort_on_error=1",
               UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1")
    proc = subprocess.run([str(exe), str(corpus)], cwd=ROOT, capture_output=True, text=True,
                          timeout=300, env=env)
    n = len([p for p in corpus.iterdir() if p.is_file()])
    tail = "\n".join(proc.stderr.splitlines()[-25:])
    assert proc.returncode == 0, f"{target} ({real}): replay failed\n{tail}"
    assert f"replayed {n} inputs" in proc.stdout
    assert "runtime error" not in proc.stderr, tail


def test_replay_rejects_missing_input(replay_bins: Path, tmp_path: Path):
    """The replay harness must not pass silently when its input is missing."""
    proc = subprocess.run([str(replay_bins / "fuzz-replay/fuzz_frame"), str(tmp_path / "missing")],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
