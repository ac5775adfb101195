"""The CVG stream source and its frame-rate limit (the pattern angle is known modulo 90 deg).

Below the limit a +100 deg/s input decoded as -12.5 deg/s (0.5 Hz) with no warning; the
source refuses such a frame rate, and above it the decoded rate is the input. Expected values
from the precession law d(theta)/dt = (K/2) W of the ring (K = -0.8), not from the source."""

from __future__ import annotations

import math
import subprocess
import sys

import pytest

from gkpaths import ROOT
from gyrosim.can import c as cf
from gyrosim.can import firmware

K = -0.8
INPUT_DPS = 100.0


def decoded_rate(rate_hz: float, duration: float) -> float:
    src = firmware.make_source("cvg", rate_hz, duration)
    codec = cf.FrameCodec("double")
    st = firmware.StatusAgg("cvg", codec)
    ticks = list(src.ticks(codec, st, 1))
    assert st.err == 0
    return ticks[-1].values["rate"]


def test_limit_is_the_precession_nyquist_bound_with_guard():
    # the pattern turns by |K|/2 * 100 = 40 deg/s; 45 deg per frame is the ambiguity
    nyquist = 0.5 * abs(K) * INPUT_DPS / 45.0
    assert math.isclose(nyquist, 0.8888888888888888)
    assert math.isclose(firmware.CvgSource.min_rate_hz(INPUT_DPS, K), nyquist / 0.9)


@pytest.mark.parametrize("rate_hz", [0.5, 0.8, 0.88, 0.98])
def test_aliasing_frame_rates_are_refused(rate_hz):
    with pytest.raises(ValueError, match="aliasing"):
        firmware.make_source("cvg", rate_hz, 10.0)


@pytest.mark.parametrize("rate_hz", [1.0, 1.2, 50.0])
def test_frame_rates_above_the_limit_decode_the_input(rate_hz):
    assert abs(decoded_rate(rate_hz, 6.0) - INPUT_DPS) < 1e-2


def test_full_scale_raises_the_limit():
    with pytest.raises(ValueError, match="aliasing"):
        firmware.CvgSource(rate_hz=1.2, duration=2.0, full_scale_dps=200.0)
    assert firmware.CvgSource(rate_hz=2.0, duration=2.0, full_scale_dps=200.0).rate_hz == 2.0
    with pytest.raises(ValueError):
        firmware.CvgSource(rate_hz=10.0, full_scale_dps=50.0)   # below the input it streams
    with pytest.raises(ValueError):
        firmware.CvgSource(rate_hz=10.0, full_scale_dps=float("nan"))


def test_stream_cli_refuses_with_usage_status():
    proc = subprocess.run([sys.executable, "-m", "gyrosim", "stream", "--model", "cvg",
                           "--rate-hz", "0.5", "--status-hz", "0.5", "--fast",
                           "--interface", "virtual", "--duration", "4"],
                          capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert proc.returncode == 2
    assert "0.9877 Hz" in proc.stderr and "aliasing" in proc.stderr
