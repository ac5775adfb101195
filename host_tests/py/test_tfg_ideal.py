"""End-to-end: an ideal TFG of each coupling type, simulated by the reference plant
(gyrosim.tfg), read through the C demodulator (gk_tfg_demod via gyrosim.tfg.c) with the closed-form
scale factor of the ideal design, reads the 100 deg/s input rate within 0.1 %.

The expected value is the input rate itself and the scale factor comes from the closed form
(gyrosim.tfg.ideal_sensitivity), not from a simulation or from the C code.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from gyrosim import binding, tfg
from gyrosim.tfg import c as tfg_c

FS = 200e3
DURATION = 0.06       # 4th-order 100 Hz Butterworth: settled to < 1e-6 after 40 ms
WINDOW = 0.02
DECIM = 4         # no mixing product folds into the passband at D = 4 (alias figure 300 dB)


def _sense(p: tfg.TFGParams) -> np.ndarray:
    return tfg.simulate(p, (), fs=FS, duration=DURATION, start="steady").C_o


@pytest.mark.parametrize("real", binding.REALS)
@pytest.mark.parametrize("tfg_type", tfg.TFG_TYPES)
def test_ideal_tfg_reads_input_rate_through_c_demod(tfg_type, real):
    p = tfg.TFGParams(tfg_type, rate_dps=100.0)
    cal = tfg.analytic_calibration(p, FS)
    x = _sense(p)
    rate, quad = tfg_c.c_demod(x, FS, p.f0, cal.phase_rad, 100.0, 4, DECIM, cal.scale, real=real)
    t = tfg.demod_output_times(x.size, FS, DECIM)
    assert rate.size == t.size
    tail = rate[t >= DURATION - WINDOW]
    # 0.1 % is the requirement; the plant's own deviation from the closed form is 14 ppm (cubic
    # capacitance term of the 3.5 nm sense motion, Coriolis back-action), the float build adds
    # ~1e-6 relative rounding in the mixer/filter.
    assert np.all(np.abs(tail - 100.0) < 0.1), (tail.min(), tail.max())
    assert abs(np.mean(quad[t >= DURATION - WINDOW])) < 0.1


@pytest.mark.parametrize("real", binding.REALS)
def test_c_demod_follows_rate_sign_and_zero(real):
    """The same chain reads -100 deg/s and 0 deg/s (the test can fail on a sign or offset error)."""
    for rate_in in (-100.0, 0.0):
        p = tfg.TFGParams("CC", rate_dps=rate_in)
        cal = tfg.analytic_calibration(dataclass_with_rate(p, 100.0), FS)
        x = _sense(p)
        rate, _ = tfg_c.c_demod(x, FS, p.f0, cal.phase_rad, 100.0, 4, DECIM, cal.scale, real=real)
        t = tfg.demod_output_times(x.size, FS, DECIM)
        tail = rate[t >= DURATION - WINDOW]
        assert np.all(np.abs(tail - rate_in) < 0.1), (rate_in, tail.min(), tail.max())


def dataclass_with_rate(p, r):
    import dataclasses
    return dataclasses.replace(p, rate_dps=r)


def test_c_linearisation_removes_cc_inphase_resonance_error():
    """CC at its sense in-phase resonance (3 g): the cubic capacitance term gives ~80 deg/s of
    error through the C demodulator; inverting eqs. A1-A2 per gyro with gk_tfg_cap_linearize
    before differencing removes it (double build)."""
    p = tfg.TFGParams("CC")
    w1 = tfg.omega_stiffness(1.0, p.b_s, p.k_nominal("sense"), p.m_s)[0]
    vib = (tfg.Vibration("sense", 3 * tfg.G0, w1 / (2 * math.pi), 0.0),)
    res = tfg.simulate(p, vib, fs=FS, duration=DURATION, start="steady")
    cal = tfg.analytic_calibration(p, FS)
    t = tfg.demod_output_times(res.t.size, FS, DECIM)
    w = t >= DURATION - WINDOW
    plain, _ = tfg_c.c_demod(res.C_o, FS, p.f0, cal.phase_rad, 100.0, 4, DECIM, cal.scale)
    lin_x = tfg_c.c_cap_linearize(res.dC_L, res.dC_R, p.eps_as, p.d1, p.d2)
    lin, _ = tfg_c.c_demod(lin_x, FS, p.f0, cal.phase_rad, 100.0, 4, DECIM, cal.scale)
    # closed form of the error (all orders of eq. A1): eta ~ 0.81 at V = 0.53 um
    V = 3 * tfg.G0 * p.m_s / (p.c_s * w1)
    eta = tfg.eta_exact(V, p.d1, p.d2)
    assert np.mean(plain[w]) - 100.0 == pytest.approx(100.0 * eta, rel=0.01)
    assert abs(np.mean(lin[w]) - 100.0) < 0.01
