"""`gyrosim demo` classifies readings by the simulated time their frame carries, reports how
far the stream fell behind the wall clock, and says OK only when its criteria hold.

The receiver side (DemoMonitor) is driven with frames packed by the C codec and a fake wall
clock whose arrival times have nothing to do with the simulated times (a consumer that stalls,
then catches up in a burst); the end-to-end run uses a deliberately slow consumer."""

import io
import re
import subprocess
import sys

import pytest

pytest.importorskip("can")

from gyrosim.can import bridge, c as cf  # noqa: E402
from gyrosim.can.cli import DemoMonitor, demo_verdict, print_demo_verdict  # noqa: E402

RATE_HZ = 1000.0
DURATION = 5.0
BURST = (2.0, 3.0)


class FakeClock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def true_rate(t):
    """What the device reads at simulated time t: 100 deg/s, +-15 deg/s swing in the burst."""
    if BURST[0] <= t < BURST[1]:
        return 115.0 if int(t * 50) % 2 else 85.0
    return 100.0


def stream(drop=()):
    """(t_sim, can_id, data) of the rate frames of DURATION s at RATE_HZ, C-packed."""
    codec = cf.FrameCodec("double")
    n = int(DURATION * RATE_HZ)
    for k in range(n):
        t = (k + 1) / RATE_HZ
        st, fr = codec.pack("tfg_rate", true_rate(t), -2.5, 0)
        assert st == 0
        if k not in drop:
            yield t, fr.id, bytes(fr.data)


def stalled_arrivals(frames, clock, mon):
    """Consumer stalled for the first 2.55 s of wall time, then processes everything at 4x
    real time: by wall clock, the burst's readings arrive long after 2..3 s."""
    wall0 = clock.now
    mon.start()
    for t, cid, data in frames:
        clock.now = max(wall0 + 2.55, clock.now) + (0.25 / RATE_HZ)
        if t > 4.0:  # caught up: from here on the frames arrive in real time
            clock.now = max(clock.now, wall0 + t)
        mon.on_frame(cid, data)
    return wall0


def test_classification_uses_simulated_time_not_arrival():
    clock = FakeClock()
    mon = DemoMonitor(bridge.Listener(), RATE_HZ, clock=clock)
    wall0 = stalled_arrivals(stream(), clock, mon)
    assert len(mon.readings) == 5000
    v = demo_verdict(mon.readings, BURST, DURATION, mon.wall0)
    assert v["steady_ok"] and v["burst_ok"]
    assert max(v["outside"]) == pytest.approx(100.0, abs=1e-4)
    assert min(v["outside"]) == pytest.approx(100.0, abs=1e-4)
    assert max(v["during"]) == pytest.approx(115.0, abs=1e-4)
    assert min(v["during"]) == pytest.approx(85.0, abs=1e-4)
    # slippage: the first reading (t = 1 ms) arrived 2.55 s late
    assert v["lag_max"] == pytest.approx(2.55 - 0.001 + 0.25e-3, abs=1e-6)
    # the same readings sorted by arrival time would have put steady readings into the burst
    # window and burst readings outside it (what the wall-clock classification printed)
    by_wall = [(w - wall0, r, q, w) for _, r, q, w in mon.readings]
    wrong = demo_verdict(by_wall, BURST, DURATION, None)
    assert not (wrong["steady_ok"] and wrong["burst_ok"])


def test_lost_frame_does_not_shift_later_readings():
    clock = FakeClock()
    mon = DemoMonitor(bridge.Listener(), RATE_HZ, clock=clock)
    mon.start()
    for t, cid, data in stream(drop={1999, 2000}):  # the two frames at 2.000 and 2.001 s
        mon.on_frame(cid, data)
    assert mon.lst.counters.lost == 2
    times = [t for t, *_ in mon.readings]
    assert 2.0 not in times and 2.001 not in times
    # every reading sits at its own simulated time (the burst starts exactly at 2.0 s)
    for t, r, _, _ in mon.readings:
        assert r == pytest.approx(true_rate(t), abs=1e-4), t


def test_problem_printed_and_false_when_a_criterion_fails():
    clock = FakeClock()
    lst = bridge.Listener()
    mon = DemoMonitor(lst, RATE_HZ, clock=clock)
    mon.start()
    codec = cf.FrameCodec("double")
    for k in range(5000):  # no vibration in the burst: the criterion must fail
        st, fr = codec.pack("tfg_rate", 100.0, -2.5, 0)
        clock.now += 1e-3
        mon.on_frame(fr.id, bytes(fr.data))
    v = demo_verdict(mon.readings, BURST, DURATION, mon.wall0)
    assert v["steady_ok"] and not v["burst_ok"]
    out = io.StringIO()
    assert not print_demo_verdict(v, True, 5000, 5000, lst, 0.0, DURATION, out=out)
    last = out.getvalue().splitlines()[-1]
    assert "PROBLEM" in last and "vibration visible" in last and "OK" not in last


def test_demo_with_slow_consumer_is_ok_and_reports_slippage():
    """A consumer that takes 2 ms per frame (half the frame rate) falls about a second behind;
    the result is still right and the slippage is reported."""
    r = subprocess.run([sys.executable, "-m", "gyrosim", "demo", "--bus", "virtual",
                        "--duration", "1", "--interval", "0.5", "--consumer-delay", "0.002"],
                       capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.splitlines()[-1].endswith(": OK")
    m = re.search(r"readings decoded up to ([\d.]+) s behind the wall clock", r.stdout)
    assert m and float(m.group(1)) > 0.5, r.stdout
    assert "fell behind real time" in r.stdout
    m = re.search(r"outside the burst: ([-\d.]+) \.\. ([-\d.]+) deg/s; during it: ([-\d.]+) \.\. "
                  r"([-\d.]+) deg/s", r.stdout)
    lo_o, hi_o, lo_i, hi_i = map(float, m.groups())
    assert hi_o - lo_o < 0.01 and hi_i - lo_i > 10.0
