"""Long robustness runs (make test-long): the CVG propagator over 1e6 random segments in both
real types (host_tests/test_robust_cvg.c with N = 1e6; the fast suite runs 1e4). Asserts the
C test passes and prints its summary (finite-solution / overflowing / in-between counts and
the statuses returned)."""

from __future__ import annotations

import re
import subprocess

import pytest

from gkpaths import ROOT

SUMMARY = re.compile(r"random segments: .*")


@pytest.mark.slow
@pytest.mark.parametrize("build", ["build", "build/float"])
def test_cvg_one_million_random_segments(build):
    exe = ROOT / build / "tests/test_robust_cvg"
    if not exe.exists():
        pytest.fail(f"{exe} not built (make test-long builds it)")
    proc = subprocess.run([str(exe), "1000000"], cwd=ROOT, capture_output=True, text=True,
                          timeout=1200)
    out = proc.stdout + proc.stderr
    m = SUMMARY.search(out)
    print(build, m.group(0) if m else "(no summary)")
    assert proc.returncode == 0, out[-3000:]
    assert "1000000 random segments" in out
    assert re.search(r"^\d+ Tests 0 Failures", out, re.M), out[-3000:]
