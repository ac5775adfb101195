"""End to end: beam geometry -> fm-config --cli-args -> `gyrokit fm --rate` -> frequencies,
compared with the coupled DQM eigen-analysis of the beam (no ROM in the reference path)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from gkpaths import CLI, ROOT
from gyrosim.fm import beam as fb


def _config_args(a4: float, a5: float) -> list[str]:
    p = subprocess.run([sys.executable, "-m", "gyrosim", "fm-config", "--alpha4", str(a4),
                        "--alpha5", str(a5), "--cli-args"], capture_output=True, text=True,
                       cwd=ROOT / "tools", timeout=120)
    assert p.returncode == 0, p.stderr
    return p.stdout.split()


@pytest.mark.parametrize("real", ["double", "float"])
@pytest.mark.parametrize("a4,a5", [(0.0, 0.0), (0.5, 0.1)])
def test_gyrokit_fm_with_beam_config_matches_dqm(real, a4, a5):
    exe = CLI[real]
    if not exe.exists():
        pytest.skip(f"{exe} not built")
    args = _config_args(a4, a5)
    p = fb.BeamParams(alpha4=a4, alpha5=a5)
    q = fb.DQM(p, 18)
    for rate in (10.0, 1000.0, 20000.0):
        r = subprocess.run([str(exe), "fm", *args, "--rate", repr(rate)], capture_output=True,
                           text=True, timeout=30)
        assert r.returncode == 0, r.stderr
        lo, hi = (float(v) for v in r.stdout.strip().split(","))
        ref = fb.coupled_frequencies(p, rate / p.tau, 18, dqm=q) * p.tau
        # single-mode ROM vs full DQM (higher modes neglected): measured 7e-8 relative at
        # 1000 rad/s and 1.5e-6 at 20000 rad/s (a4=0.5, a5=0.1); the float build adds
        # ~1e-7 (24-bit mantissa); 2e-5 leaves a decade of margin
        tol = 2e-5
        assert abs(lo / ref[0] - 1) < tol and abs(hi / ref[1] - 1) < tol, (rate, lo, hi, ref)
