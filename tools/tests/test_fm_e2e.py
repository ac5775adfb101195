"""The FM channel end to end and the coupled-pair backbone against the time simulation.

Expected values come from the reference model (gyrosim.fm.model: eq. 43 in mpmath, the
backbone by complex linear algebra) or from the simulation of eqs. (46)-(47), never from the
C code under test."""

import math

import numpy as np
import pytest

from gyrosim import binding
from gyrosim.fm import e2e
from gyrosim.fm.model import (FMModel, backbone_check, freqs_nl_pair, nl_pair_coefficients,
                              scaled_model)

DEG = math.pi / 180.0


def test_backbone_single_dof_limit_and_conservative():
    # nearly uncoupled pair: each mode is one coordinate with the textbook backbone
    m = FMModel(1.0, 1.7, 1e-4, 0.0, 1e-4, 0.0, c21=0.3, c31=-0.05, c22=-0.2, c32=0.04)
    a, im = nl_pair_coefficients(m, 1e-3)
    assert a[0, 0] == pytest.approx((9 * -0.05 - 10 * 0.09) / 24, rel=1e-6)
    k2 = 1.7 ** 2
    assert a[1, 1] == pytest.approx((9 * 0.04 * k2 - 10 * 0.04) / (24 * k2 ** 1.5), rel=1e-6)
    assert abs(a[0, 1]) < 1e-6 and abs(a[1, 0]) < 1e-6
    assert np.all(np.abs(im) < 1e-12)


def test_backbone_matched_cubic_cross_is_twice_self():
    # circular modes of a matched pair, cubic terms only: isotropic-Duffing structure
    m = FMModel(1.0, 1.0, 2.0, -0.99, 2.0, -0.99, c31=-0.05, c32=-0.05)
    a, _ = nl_pair_coefficients(m, 0.05)
    assert a[0, 1] == pytest.approx(2 * a[0, 0], rel=1e-9)
    assert a[1, 0] == pytest.approx(2 * a[1, 1], rel=1e-9)


def test_backbone_matches_simulation_matched_all_coefficients():
    # both modes excited, every coefficient on (normalised device), within 2 %
    m = FMModel(1.0, 1.0, 2.0, -0.99, 2.0, -0.99, c21=0.2, c22=-0.15, c31=-0.05, c32=0.03)
    r = backbone_check(m, 5000 / 65650, 0.15, 0.1, periods=300)
    assert r["ratio_lo"] == pytest.approx(1.0, abs=0.02)
    assert r["ratio_hi"] == pytest.approx(1.0, abs=0.02)


@pytest.mark.slow
@pytest.mark.parametrize("wr,rl,rh", [(1e-3, 0.3, 0.2), (0.05, 1.0, 0.7), (0.3, 1.0, 0.7)])
def test_backbone_matches_simulation_beam(wr, rl, rh):
    # the tapered-beam ROM over the stated range (rho <= 1, W >= 1e-3 omega1): within 2 %
    from gyrosim.fm import beam
    m, _ = scaled_model(beam.estimator_config(beam.BeamParams(), V_w=1.0, V_v=1.0))
    r = backbone_check(m, wr, rl, rh, periods=600)
    assert r["ratio_lo"] == pytest.approx(1.0, abs=0.02)
    assert r["ratio_hi"] == pytest.approx(1.0, abs=0.02)


def _predicted_bias(cfg, W, rl, rh):
    """Rate error of the uncorrected split (rad/s) from the reference backbone."""
    m = FMModel.from_dict({k: v for k, v in cfg.items() if k != "meta"})
    wl, wh = (float(v) for v in m.freqs_mp(W))
    pl, ph = freqs_nl_pair(m, W, rl, rh)
    h = 1e-6 * W
    sens = (float(m.split_mp(W + h)) - float(m.split_mp(W - h))) / (2 * h)
    return ((ph - pl) - (wh - wl)) / sens


@pytest.mark.skipif(not binding.available("double"), reason="C library not built")
def test_end_to_end_rate_error_with_and_without_correction():
    cfg = e2e.tuned_beam_config()
    rl, rh = 0.02, 0.01
    rates = [100.0 * DEG, 0.1 * cfg["omega1"]]
    rows, info = e2e.run(rates, rl, rh, periods=400, cfg=cfg)
    for r in rows:
        assert r.locked and r.st_corr == 0 and r.st_uncorr == 0
        assert r.rho_lo == pytest.approx(rl, rel=2e-3) and r.rho_hi == pytest.approx(rh, rel=2e-3)
        bias = _predicted_bias(cfg, r.rate, rl, rh)
        assert abs(bias) > 2e-4  # the amplitude mismatch biases the split: -0.024 deg/s
        if r.rate > 1000:
            # split 6.6 krad/s: many beat periods in the window, the tracker resolves it
            assert (r.rate_uncorr - r.rate) == pytest.approx(bias, rel=0.02)
            assert abs(r.rate_corr - r.rate) < 1e-3 * abs(bias)
        else:
            # 100 deg/s: beat period 1.8 s >> the 26 ms window; the window-dependent part of
            # the 1:1 terms (fm.md section 5b) stays, bounded at 0.6 of the bias
            assert (r.rate_uncorr - r.rate) == pytest.approx(bias, abs=0.6 * abs(bias))
            assert abs(r.rate_corr - r.rate) < 0.6 * abs(bias)


@pytest.mark.skipif(not binding.available("double"), reason="C library not built")
def test_can_fm_source_lock_field_and_not_settled():
    from gyrosim.can import c as cf, firmware
    src = firmware.make_source("fm", 1000.0, 0.3)
    codec = cf.FrameCodec("double")
    st = firmware.StatusAgg("fm", codec)
    ticks = list(src.ticks(codec, st, 10))
    rx = cf.FrameCodec("double")
    locks, flags, conds, rates, ts = [], [], [], [], []
    for t in ticks:
        for can_id, data in t.frames:
            d = rx.unpack(can_id, bytes(data))
            if can_id == 0x121:
                locks.append(d[1]["ext"])
                flags.append(d[1]["flags"])
                rates.append(d[1]["a"])
                ts.append(t.t)
            elif can_id == 0x1F0:
                conds.append(d[1]["cond"])
    locks, flags, rates, ts = map(np.array, (locks, flags, rates, ts))
    assert locks[0] == 0 and locks[-1] == 1 and set(np.unique(locks)) <= {0, 1}
    first = int(np.argmax(locks == 1))
    # lock indicator from pi/2 to 0.5 rad with zero phase error: ln(pi)/(zeta wn), wn = 2 pi bw
    # for zeta = 1/sqrt(2) (fm_track.h); frames every 1 ms
    t_lock = math.log(math.pi) / (2 * math.pi * 100.0 / math.sqrt(2.0))
    assert t_lock < ts[first] <= t_lock + 2e-3
    assert np.all(flags[:first] & cf.FLAG_WARN) and not np.any(flags[first:] & cf.FLAG_WARN)
    ns = int(cf.cond_of(binding.status_codes("double")["GK_W_NOT_SETTLED"]))
    assert conds[0] & ns and not (conds[-1] & ns)
    true = 100 + 50 * np.sin(np.pi * ts)
    # the loop follows the 0.5 Hz rate modulation with its designed lag (~2 ms at 100 Hz)
    assert np.max(np.abs(rates - true)) < 0.6


def test_fm_e2e_cli_usage_and_short_run(tmp_path):
    import subprocess
    import sys
    p = subprocess.run([sys.executable, "-m", "gyrosim", "fm-e2e", "--bogus"],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and "Traceback" not in p.stderr
    p = subprocess.run([sys.executable, "-m", "gyrosim", "fm-e2e", "--quick", "--periods", "300",
                        "--plot", str(tmp_path / "e2e.png")],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    rows = [ln for ln in p.stdout.splitlines() if ln.startswith("| ") and "input rate" not in ln]
    assert len(rows) == 3 and all("| ok |" in ln for ln in rows)
    assert (tmp_path / "e2e.png").stat().st_size > 1000
