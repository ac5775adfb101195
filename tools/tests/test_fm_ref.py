"""Reference-model tests of gyrosim.fm (no C library involved)."""

import math

import mpmath
import numpy as np
import pytest

from gyrosim.fm import FMModel, measure_frequency, measure_frequency_fft

MATCHED = FMModel(65650.0, 65650.0, 1.99998, -0.99, 1.99998, -0.99)
MISMATCHED = FMModel(65650.0, 63700.0, 1.99, -0.98, 1.97, -1.01)


@pytest.mark.parametrize("m", [MATCHED, MISMATCHED])
def test_eq43_matches_numerical_eigenvalues(m):
    wc = m.critical_rate()
    for W in wc * np.array([1e-3, 0.01, 0.1, 0.3, 0.6, 0.9, 0.99]):
        lo, hi = m.freqs_mp(W)
        e = m.eig_freqs(W)
        # numpy eig of a 4x4 well-conditioned matrix: a few ulps of the largest eigenvalue
        assert e[0] == pytest.approx(float(lo), rel=1e-13, abs=1e-11 * float(hi))
        assert e[1] == pytest.approx(float(hi), rel=1e-13)


def test_printed_eq43_cancels_for_small_rates():
    # the textbook form loses the split for small W: relative error >> eps (why the C code
    # rewrites it); at W = 1e-3 rad/s the split is 2e-3 rad/s on 6.6e4 rad/s frequencies
    W = 1e-3
    lo, hi = MATCHED.freqs_eq43(W)
    s_naive = (hi - lo).real
    s_ref = float(MATCHED.split_mp(W))
    assert abs(s_naive / s_ref - 1) > 1e-6
    assert s_ref == pytest.approx(MATCHED.c1 * W, rel=1e-14)


def test_matched_split_is_2_kappa_rate():
    for W in [1e-6, 1.0, 1e3, 3e4, 6e4]:
        with mpmath.workdps(60):
            s = MATCHED.split_mp(W)
            # 60 digits minus the ~21 lost to the cancellation in eq. (43) at W = 1e-6
            assert abs(s / (mpmath.mpf(MATCHED.c1) * W) - 1) < 1e-30
    assert MATCHED.kappa() == pytest.approx(0.99999)


def test_beyond_critical_split_saturates():
    # matched: beyond Wc, split = sqrt(4 w0^2 + (4 c2 + c1^2) W^2) (Fig. 9b: nearly constant)
    m = MATCHED
    for W in m.critical_rate() * np.array([1.05, 1.5, 2.0]):
        e = m.eig_freqs(W)
        expect = math.sqrt(4 * m.omega1 ** 2 + (4 * m.c2 + m.c1 ** 2) * W ** 2)
        assert e[1] - e[0] == pytest.approx(expect, rel=1e-10)


@pytest.mark.parametrize("m", [MATCHED, MISMATCHED])
def test_imm_linear_frequency_and_mode_labels(m):
    W = 5000.0
    lo, hi = m.freqs_mp(W)
    # eq. (60) with eq. (56) ("mode 1") is the UPPER frequency, eq. (57) the lower one
    assert m.imm(W, 1)["omega_n"] == pytest.approx(float(hi), rel=1e-13)
    assert m.imm(W, 2)["omega_n"] == pytest.approx(float(lo), rel=1e-13)


def test_imm_b3_b5_simplify():
    # derived: b3 = c21 b1 / k1, b5 = c31 b1 / k1, hence e2 = c21 wn^2/k1, e3 = c31 wn^2/k1
    m = FMModel(65650.0, 63700.0, 1.99, -0.98, 1.97, -1.01, c21=-3e8, c31=-7e8)
    for mode in (1, 2):
        c = m.imm(5000.0, mode)
        assert c["b3"] == pytest.approx(m.c21 * c["b1"] / c["k1"], rel=1e-12)
        assert c["b5"] == pytest.approx(m.c31 * c["b1"] / c["k1"], rel=1e-12)
        assert c["e3"] == pytest.approx(m.c31 * c["omega_n"] ** 2 / c["k1"], rel=1e-12)


def test_eq77_equals_eq76_as_printed():
    m = FMModel(65650.0, 63700.0, 1.99, -0.98, 1.97, -1.01, c21=-3e8, c31=-7e8)
    for W, G in [(3000.0, 0.3), (20000.0, 0.5)]:
        p = m.freqs_nl(W, G, "paper")
        e = m.freqs_eq77(W, G)
        assert e[0] == pytest.approx(p[0], rel=1e-11)
        assert e[1] == pytest.approx(p[1], rel=1e-11)


@pytest.mark.parametrize("which", ["lo", "hi"])
def test_linear_time_simulation_matches_eq43(which):
    m = MISMATCHED
    W = 20000.0
    t, y = m.simulate(W, m.mode_initial_state(W, which, 1e-3), periods=80, points_per_period=32)
    lo, hi = m.freqs_mp(W)
    ref = float(lo if which == "lo" else hi)
    # zero-crossing fit over 80 periods of an rtol 1e-11 integration: < 1e-8
    assert measure_frequency(t, y[0]) == pytest.approx(ref, rel=1e-8)
    assert measure_frequency(t, y[2]) == pytest.approx(ref, rel=1e-8)
    # FFT peak with parabolic interpolation (Hann): bias ~1e-4 at 80 periods
    assert measure_frequency_fft(t, y[0]) == pytest.approx(ref, rel=5e-4)
    # handedness: the upper mode turns p -> q (ccw) for W > 0, the lower one cw
    L = float(np.mean(y[0] * y[3] - y[2] * y[1]))
    assert (L > 0) == (which == "hi")


def test_multiple_scales_coefficient_against_simulation():
    # Nearly uncoupled device (tiny c1 c3, large mismatch): the decoupled eq. (59) is then an
    # exact description of p, and the simulated backbone decides between the printed
    # -2 e2^2 (eq. 76) and the corrected -10/9 e2^2.
    m = FMModel(1.0, 1.7, 1e-3, 0.0, 1e-3, 0.0, c21=0.3, c31=0.0)
    W, G = 1.0, 0.1
    c = m.imm(W, 2)
    assert c["omega_n"] == pytest.approx(1.0, rel=1e-6)
    t, y = m.simulate(W, [G, 0.0, 0.0, c["b1"] * G], periods=200, points_per_period=48)
    f = measure_frequency(t, y[0])
    Gm = 0.5 * (y[0].max() - y[0].min())
    lin = float(m.freqs_mp(W)[0])
    sim_shift = f / lin - 1
    corr = m.freqs_nl(W, Gm, "corrected")[0] / lin - 1
    paper = m.freqs_nl(W, Gm, "paper")[0] / lin - 1
    # corrected within 3 % (O(Gamma^4) terms, amplitude definition); paper off by > 50 %
    assert sim_shift == pytest.approx(corr, rel=0.03)
    assert abs(paper / sim_shift - 1) > 0.5


@pytest.mark.slow
def test_matched_nonlinear_simulation_vs_eq76():
    # Documented limitation of the paper's IMM (p as the only master coordinate): for the
    # circular modes of a matched device the simulated shift is about half of eq. (76)
    m0 = dict(omega1=65650.0, omega2=65650.0, c1=2.0, c2=-0.99, c3=2.0, c4=-0.99)
    W = 5000.0
    k1 = 65650.0 ** 2 - 0.99 * W * W
    m = FMModel(**m0, c31=-0.05 * k1)
    for which, idx in (("lo", 0), ("hi", 1)):
        c = m.imm(W, 2 if which == "lo" else 1)
        G = 0.2
        t, y = m.simulate(W, [G, 0, 0, c["b1"] * G + c["b5"] * G ** 3], periods=150,
                          points_per_period=48)
        f = measure_frequency(t, y[0])
        Gm = 0.5 * (y[0].max() - y[0].min())
        lin = float(m.freqs_mp(W)[idx])
        ratio = (f / lin - 1) / (m.freqs_nl(W, Gm)[idx] / lin - 1)
        assert 0.35 < ratio < 0.65


def test_fm_plots_cli_registered_and_usage_error():
    import subprocess
    import sys
    p = subprocess.run([sys.executable, "-m", "gyrosim", "fm-plots", "--bogus"],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and "Traceback" not in p.stderr
    p = subprocess.run([sys.executable, "-m", "gyrosim", "fm-plots", "--help"],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and "--report" in p.stdout


@pytest.mark.slow
def test_cubic_pair_backbone_matches_simulation():
    # the coupled-pair perturbation result (not in the paper) reproduces the simulated shifts
    # that eq. (76) overestimates by ~2x, including a sense-side cubic term
    W = 5000.0
    k1 = 65650.0 ** 2 - 0.99 * W * W
    for extra in (dict(c31=-0.05 * k1), dict(c32=-0.05 * k1)):
        m = FMModel(65650.0, 65650.0, 2.0, -0.99, 2.0, -0.99, **extra)
        for which, idx in (("lo", 0), ("hi", 1)):
            c = m.imm(W, 2 if which == "lo" else 1)
            t, y = m.simulate(W, [0.2, 0, 0, c["b1"] * 0.2], periods=150, points_per_period=48)
            f = measure_frequency(t, y[0])
            Gm = 0.5 * (y[0].max() - y[0].min())
            lin = float(m.freqs_mp(W)[idx])
            pred = m.freqs_nl_cubic_pair(W, Gm)[idx] / lin - 1
            # first order in Gamma^2 ~ 4e-4: the O(Gamma^4) remainder is ~1e-7, plus the
            # amplitude read from the peak-to-peak value: 3 % of the shift
            assert (f / lin - 1) == pytest.approx(pred, rel=0.03)
