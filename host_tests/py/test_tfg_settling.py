"""Settling of the C TFG demodulator (GK_W_NOT_SETTLED) against independent computations of the
designed step response.

The designed filter after the integrate-and-dump is an order-N digital Butterworth at fout = fs/D
with the droop-compensated corner: g = tan(pi fc/fout) * (2 b^2 - 1)^(-1/(2N)), b the boxcar
magnitude sin(pi fc D/fs)/(D sin(pi fc/fs)) (tools/docs/tfg-demod.md), i.e. scipy's bilinear
Butterworth with corner fc' = fout atan(g)/pi. A unit step at the mixer output from input sample
0 gives the boxcar output 1 at every output, so the output step response is that filter's unit
step response, computed here by scipy (sosfilt of ones) or, for the slow case, in closed form
with mpmath from scipy's poles. The settling count K is the index after the last output with
|y - 1| > tol; the C library must report the same K and flag exactly the first K outputs.
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
import scipy.signal

from gyrosim import binding
from gyrosim.tfg.c import CDemod

REALS = [r for r in ("double", "float") if binding.available(r)]
if not REALS:
    pytest.skip("library not built (run make)", allow_module_level=True)

ST = binding.status_codes("double")

# (fs, f0, cutoff, order, decim, tol)
CONFIGS = [
    (48000.0, 1000.0, 100.0, 4, 8, 1e-3),
    (1e6, 10e3, 100.0, 4, 10, 1e-3),
    (48000.0, 1000.0, 100.0, 1, 1, 1e-3),
    (48000.0, 1000.0, 50.0, 3, 2, 1e-4),
    (200e3, 10e3, 100.0, 2, 4, 1e-2),
    (200e3, 3.5e3, 2400.0, 4, 10, 1e-3),
    (50e3, 4e3, 100.0, 4, 2, 1e-3),
]


def designed_sos(fs, fc, order, decim):
    fout = fs / decim
    g = math.tan(math.pi * fc / fout)
    if decim > 1:
        b = math.sin(math.pi * fc * decim / fs) / (decim * math.sin(math.pi * fc / fs))
        g *= (2 * b * b - 1) ** (-1.0 / (2 * order))
    return scipy.signal.butter(order, math.atan(g) * fout / math.pi, fs=fout, output="sos"), fout


def settle_index(y, tol):
    bad = np.nonzero(np.abs(y - 1.0) > tol)[0]
    return int(bad[-1]) + 1 if bad.size else 0


@pytest.mark.parametrize("real", REALS)
@pytest.mark.parametrize("cfg", CONFIGS)
def test_settling_count_matches_scipy_step_response(real, cfg):
    fs, f0, fc, order, decim, tol = cfg
    # a step input: the alias rule is not under test (the 2.4 kHz case folds its DC band)
    d = CDemod(fs, f0, 0.0, fc, order, decim, 1.0, real, settle_tol=tol, alias_floor_db=0).ok()
    k = d.settling()
    sos, _ = designed_sos(fs, fc, order, decim)
    k_ref = settle_index(scipy.signal.sosfilt(sos, np.ones(3 * k + 100)), tol)
    # float: K is computed in float at init; a crossing may move by one output
    assert abs(k - k_ref) <= (1 if real == "float" else 0), (k, k_ref)


@pytest.mark.parametrize("real", REALS)
def test_settling_count_slow_filter_closed_form(real):
    """A settling time of 1.6e5 outputs (the library's grid-and-bisection branch): checked
    against the step response in closed form (40 digits) from scipy's z-plane poles, where a
    sosfilt run of that length itself drifts by a few 1e-8."""
    fs, f0, fc, order, tol = 1000.0, 100.0, 0.01, 2, 1e-3
    d = CDemod(fs, f0, 0.0, fc, order, 1, 1.0, real, settle_tol=tol).ok()
    k = d.settling()
    z, p, gain = scipy.signal.butter(order, fc, fs=fs, output="zpk")
    mpmath.mp.dps = 40
    pm = [mpmath.mpc(complex(v)) for v in p]
    zm = [mpmath.mpc(complex(v)) for v in z]

    def y(n):
        # y[n] = 1 + sum_i Res_{p_i} H(z) z^n / (z - 1)
        s = mpmath.mpf(1)
        for i, pi in enumerate(pm):
            num = gain * mpmath.fprod([pi - zj for zj in zm])
            den = (pi - 1) * mpmath.fprod([pi - pj for j, pj in enumerate(pm) if j != i])
            s += num / den * pi ** n
        return float(mpmath.re(s))

    # the last output outside tol is k - 1, and none after it (the envelope decays
    # monotonically from there: check the next period of the ringing)
    assert abs(y(k - 1) - 1) > tol * (1 - 1e-6) or real == "float"
    assert all(abs(y(n) - 1) <= tol * (1 + 1e-6) for n in range(k, k + 2000, 50))
    if real == "double":
        assert abs(y(k - 1) - 1) > tol


@pytest.mark.parametrize("real", REALS)
def test_flags_of_block_and_sample_calls(real):
    fs, f0, fc, order, decim = 48000.0, 1000.0, 100.0, 4, 8
    d = CDemod(fs, f0, 0.0, fc, order, decim, 1.0, real).ok()
    k = d.settling()
    n = (k + 40) * decim
    # unit step at the mixer output: external reference 1/2 on x = 1 (2 x r = 1 exactly)
    x, r = np.ones(n), np.full(n, 0.5)
    got = []
    for i in range(0, n, 333):
        st, rate, _, used, sf = d.process_out(x[i:i + 333], r[i:i + 333], r[i:i + 333])
        assert used == min(333, n - i)
        assert st == (ST["GK_W_NOT_SETTLED"] if sf > 0 else ST["GK_OK"])
        got += [j >= sf for j in range(rate.size)]
    assert got == [j >= k for j in range(len(got))]
    d.reset()
    flags = []
    for v in np.cos(2 * np.pi * f0 / fs * np.arange(n)):
        st, ready, _, _ = d.sample(float(v))
        if ready:
            flags.append(st)
        else:
            assert st == ST["GK_OK"]
    assert flags == [ST["GK_W_NOT_SETTLED"]] * k + [ST["GK_OK"]] * (len(flags) - k)
