"""Reference-side tests of gyrosim.tfg: demodulator definition, capacitance inverse, exactness of
the plant solution, closed forms of the paper (corrected) against simulation and eigenvalues."""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys
import pathlib

import numpy as np
import pytest

from gyrosim import tfg

FS = 200e3
F0 = 10e3
TOOLS = pathlib.Path(__file__).resolve().parents[1]


# ------------------------------------------------------------------ demodulator definition

@pytest.mark.parametrize("phase,decim,scale", [(0.0, 1, 1.0), (0.7, 10, 2.5), (-2.0, 7, -1.0)])
def test_demod_recovers_A_and_B(phase, decim, scale):
    n = np.arange(int(0.08 * FS))
    th = tfg.reference_phase(n, FS, F0, phase)
    A, B = 1.3, -0.45
    rate, quad = tfg.reference_demod(A * np.cos(th) + B * np.sin(th), FS, F0, phase, decim=decim, scale=scale)
    assert rate.size == n.size // decim
    # After 60 ms the 100 Hz 4th-order filter has settled far below 1e-6 (its slowest pole decays
    # as exp(-2*pi*100*0.38*t), ~6e-7 at 60 ms); the 2*f0 image is attenuated by (100/20000)^4 ~ 6e-10.
    tail = demod_tail(rate, decim)
    assert np.max(np.abs(tail - scale * A)) < 1e-5 * abs(scale)
    assert np.max(np.abs(demod_tail(quad, decim) - scale * B)) < 1e-5 * abs(scale)


def demod_tail(y, decim, t0=0.06):
    t = tfg.demod_output_times(y.size * decim, FS, decim)
    return y[t >= t0]


def test_demod_output_times_and_indexing():
    # decim = 4: output k is the filter output at input index 4k+3.
    x = np.random.default_rng(1).normal(size=400)
    r1, q1 = tfg.reference_demod(x, FS, F0, 0.3, decim=1)
    r4, q4 = tfg.reference_demod(x, FS, F0, 0.3, decim=4)
    np.testing.assert_array_equal(r4, r1[3::4])
    np.testing.assert_array_equal(q4, q1[3::4])
    np.testing.assert_allclose(tfg.demod_output_times(400, FS, 4)[:2], [3 / FS, 7 / FS])


def test_demod_cutoff_is_3db():
    # A tone at f0 + 100 Hz demodulates to a 100 Hz beat whose amplitude is |H(100 Hz)| = 1/sqrt(2).
    n = np.arange(int(0.2 * FS))
    x = np.cos(2 * np.pi * (F0 + 100.0) * n / FS)
    rate, quad = tfg.reference_demod(x, FS, F0)
    tail = np.hypot(rate, quad)[n >= 0.1 * FS]
    assert abs(tail.mean() - 1 / math.sqrt(2)) < 1e-4   # 2*f0 image ripple < 1e-8, settled


def test_demod_external_reference_matches_internal():
    n = np.arange(4000)
    th = tfg.reference_phase(n, FS, F0, 0.4)
    x = np.random.default_rng(2).normal(size=n.size)
    ri, qi = tfg.reference_demod(x, FS, F0, 0.4, decim=5)
    re_, qe = tfg.reference_demod(x, FS, F0, 0.0, decim=5, reference=np.c_[np.cos(th), np.sin(th)])
    np.testing.assert_allclose(re_, ri, rtol=0, atol=1e-12)
    np.testing.assert_allclose(qe, qi, rtol=0, atol=1e-12)
    r1, q1 = tfg.reference_demod(x, FS, F0, decim=5, reference=np.cos(th))
    np.testing.assert_allclose(r1, ri, rtol=0, atol=1e-12)
    assert np.all(np.isnan(q1))


@pytest.mark.parametrize("kw", [dict(fs=0.0), dict(f0=100e3), dict(f0=-1.0), dict(order=0), dict(order=9),
                                dict(order=2.5), dict(decim=0), dict(cutoff_hz=0.0), dict(cutoff_hz=1e4, decim=10),
                                dict(fs=float("nan")), dict(phase_rad=float("inf"))])
def test_demod_rejects_bad_config(kw):
    args = dict(fs=FS, f0=F0)
    args.update(kw)
    with pytest.raises(ValueError):
        tfg.reference_demod(np.zeros(100), **args)


def test_demod_rejects_bad_samples():
    with pytest.raises(ValueError):
        tfg.reference_demod(np.array([0.0, np.nan]), FS, F0)
    with pytest.raises(ValueError):
        tfg.reference_demod(np.zeros(10), FS, F0, reference=np.zeros(9))


# ------------------------------------------------------------------ capacitance inverse

def test_linearize_round_trip():
    ea, d1, d2 = 5e-20, 1e-6, 2e-6
    v = np.r_[np.linspace(-0.9999 * d1, 0.9999 * d1, 20001), 0.0, 1e-15, -3e-12]
    dc = tfg.diff_capacitance(v, ea, d1, d2)
    vi = tfg.linearize_capacitance(dc, ea, d1, d2)
    # relative 1e-12 of d1 (Newton converges quadratically; the forward map itself rounds at ~1e-16
    # relative, amplified near +-d1 by the inverse slope, which stays < 1e4 for |v| < 0.9999 d1).
    assert np.max(np.abs(vi - v)) < 1e-12 * d1
    assert vi[-2] == pytest.approx(1e-15, rel=1e-9)


def test_linearize_matches_series_and_rejects_bad_args():
    ea, d1, d2 = 5e-20, 1e-6, 2e-6
    v = 1e-9
    dc = tfg.diff_capacitance(v, ea, d1, d2)
    lin = 4 * ea * (1 / d1 ** 2 - 1 / d2 ** 2)
    # cubic coefficient of (A1) relative to the linear one is 1/d1^2 + 1/d2^2 (erratum of eq. 10/12)
    assert dc / lin == pytest.approx(v + v ** 3 * (1 / d1 ** 2 + 1 / d2 ** 2), rel=1e-11)
    for bad in [dict(d1=2e-6, d2=1e-6), dict(d1=0.0, d2=1e-6), dict(eps_as=-1.0)]:
        a = dict(eps_as=ea, d1=d1, d2=d2)
        a.update(bad)
        with pytest.raises(ValueError):
            tfg.linearize_capacitance(1e-15, **a)
    with pytest.raises(ValueError):
        tfg.linearize_capacitance(np.inf, ea, d1, d2)


# ------------------------------------------------------------------ plant exactness

def test_exact_solution_vs_foh_step_halving():
    """The exact superposition solution and an independent first-order-hold discretisation:
    with continuous forcing the FOH error falls by 4 per halving of the step (second order)
    towards the exact solution and is < 4e-5 of the amplitude at 160 internal steps per 10 kHz
    period. With forcing that jumps (vibration switched on/off mid-record) FOH is only first order
    (the linear interpolation across the jump), still converging to the exact solution."""
    p = tfg.TFGParams("CC", ak_s=1.05, am_d=0.97)
    cont = [tfg.Vibration("sense", 5 * tfg.G0, 7.2e3, 0.3), tfg.Vibration("drive", 3 * tfg.G0, 10e3, 0.0)]
    jump = [tfg.Vibration("sense", 5 * tfg.G0, 7.2e3, 0.3, 0.002, 0.006)]
    for vibs, lo, hi, tol in ((cont, 3.8, 4.2, 4e-5), (jump, 1.8, 2.3, 3e-4)):
        ex = tfg.simulate(p, vibs, fs=FS, duration=0.01, start="rest")
        errs = []
        for ov in (4, 8, 16):
            _, q = tfg.simulate_foh(p, vibs, fs=FS, duration=0.01, oversample=ov)
            errs.append(np.max(np.abs(q - ex.q) / np.max(np.abs(ex.q), axis=1, keepdims=True)))
        assert errs[2] < tol
        assert lo < errs[0] / errs[1] < hi and lo < errs[1] / errs[2] < hi


def test_steady_start_is_periodic_steady_state():
    p = tfg.TFGParams("UC", ak_d=1.05)
    r = tfg.simulate(p, [tfg.Vibration("sense", tfg.G0, 10e3)], fs=FS, duration=0.002, start="steady")
    per = int(FS / F0)
    # 20 samples per period: the state repeats every period to rounding
    np.testing.assert_allclose(r.q[:, per:], r.q[:, :-per], rtol=0, atol=1e-12 * np.max(np.abs(r.q)))


def test_ideal_reads_input_rate_with_closed_form_scale():
    for ty in tfg.TFG_TYPES:
        p = tfg.TFGParams(ty)
        r = tfg.read_rate(p, (), tfg.analytic_calibration(p))
        # 14 ppm residual: cubic capacitance term of the 3.5 nm sense motion + Coriolis back-action
        assert r.mean == pytest.approx(100.0, rel=1e-4)
        assert abs(r.quad_mean) < 1e-3


# ------------------------------------------------------------------ modal frequencies

@pytest.mark.parametrize("ak,am,b", [(1.05, 1, 0.5), (0.95, 1, 0.2), (1, 1.05, 0.5), (1, 0.9, 1.4), (1.1, 1.0, 0.8)])
def test_modal_frequencies_vs_eigenvalues(ak, am, b):
    p = tfg.TFGParams("CC", ak_d=ak, am_d=am, b_d=b)
    M, _, K = p.axis_matrices("drive")
    ev = np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real))
    k, m = p.k_nominal("drive"), p.m_d
    cf = tfg.omega_stiffness(ak, b, k, m) if am == 1 else tfg.omega_mass(am, b, k, m)
    np.testing.assert_allclose(cf, ev, rtol=1e-12)
    np.testing.assert_allclose(tfg.omega_coupled(k, ak * k, b * k, m, am * m), ev, rtol=1e-12)
    # mode factors = eigenvector ratios v_R/v_L
    w, V = np.linalg.eig(np.linalg.solve(M, K))
    order = np.argsort(w)
    ratios = V[1, order] / V[0, order]
    I = tfg.mode_factors_stiffness(ak, b) if am == 1 else tfg.mode_factors_mass(am, b)
    np.testing.assert_allclose(I, ratios, rtol=1e-10)
    assert I[0] * I[1] == pytest.approx(-1.0 if am == 1 else -1.0 / am, rel=1e-12)


def test_uncoupled_frequencies_and_table5_ideal_row():
    p = tfg.TFGParams("UU", ak_s=1.05)
    M, _, K = p.axis_matrices("sense")
    wl, wr = tfg.omega_uncoupled(K[0, 0], K[1, 1], M[0, 0], M[1, 1])
    assert wl / (2 * math.pi) == pytest.approx(F0, rel=1e-12)
    assert wr / wl == pytest.approx(math.sqrt(1.05), rel=1e-12)
    # Table 5, SIR = 1: in-phase sense frequency 10 kHz/sqrt(1+2b) (printed to 0.1 Hz)
    for b, paper in zip((0.2, 0.5, 0.8, 1.1, 1.4), (8451.5, 7071.1, 6201.7, 5590.2, 5129.9)):
        q = tfg.TFGParams("CC", b_s=b)
        w1 = tfg.omega_stiffness(1.0, b, q.k_nominal("sense"), q.m_s)[0] / (2 * math.pi)
        assert abs(w1 - paper) < 0.06


def test_table5_imbalanced_rows_are_first_order_approximation():
    """Erratum: the imbalanced rows of Table 5 equal sqrt((1+SIR)/2) x the SIR = 1 row (mean
    stiffness, coupling ignored), not eq. (15): e.g. CR 0.2, SIR 1.05: 8556.5 printed,
    8556.6 first-order, 8550.0 from eq. (15) / eigenvalues."""
    b, sir = 0.2, 1.05
    q = tfg.TFGParams("CC", b_s=b)
    f_ideal = tfg.omega_stiffness(1.0, b, q.k_nominal("sense"), q.m_s)[0] / (2 * math.pi)
    f_exact = tfg.omega_stiffness(sir, b, q.k_nominal("sense"), q.m_s)[0] / (2 * math.pi)
    assert f_ideal * math.sqrt((1 + sir) / 2) == pytest.approx(8556.5, abs=0.2)
    assert f_exact == pytest.approx(8550.04, abs=0.01)


# ------------------------------------------------------------------ error ratios vs simulation

FSC = 400e3


def diff_phasor(p, vibs, f, axis):
    n = int(round(200 / f * FSC))
    r = tfg.simulate(p, vibs, fs=FSC, duration=n / FSC, start="steady")
    i = 0 if axis == "drive" else 2
    return tfg.fourier_phasor(r.q[i] - r.q[i + 1], FSC, f)


@pytest.mark.parametrize("ak,b", [(1.05, 0.5), (1.05, 0.2), (0.95, 1.4)])
def test_eq16_eq17_coupled_stiffness_vs_sim(ak, b):
    """Eqs. (16)/(17) assume operation at the imbalanced anti-phase resonance w2: drive the
    coupled drive axis there and compare the displacement-difference phasor with the ideal
    difference 2 v_F02 = -2 F_d/(c w2) (cos phase)."""
    p = tfg.TFGParams("CU", ak_d=ak, b_d=b, rate_dps=0.0)
    w2 = tfg.omega_stiffness(ak, b, p.k_nominal("drive"), p.m_d)[1]
    q = dataclasses.replace(p, f_drive=w2 / (2 * math.pi))
    vi = -2 * p.F_d / (p.c_d * w2)
    P0 = diff_phasor(q, (), w2 / (2 * math.pi), "drive")
    rho0 = (P0 / vi - 1).real
    # eq. 16 neglects mode 1: its share is ~1% of rho0 here
    assert rho0 == pytest.approx(tfg.rho_k_coupled_novib(ak, b), rel=0.01)
    a0 = 10 * tfg.G0
    Pv = diff_phasor(q, [tfg.Vibration("drive", a0, w2 / (2 * math.pi))], w2 / (2 * math.pi), "drive")
    alpha = p.m_d * a0 / p.F_d
    rhov = ((Pv - P0) / vi).real
    assert rhov == pytest.approx(tfg.rho_k_coupled_vib(ak, b, alpha, exact=True), rel=0.005)
    # the paper's approximation 1 + 1/I_k2 is within 6 %
    assert rhov == pytest.approx(tfg.rho_k_coupled_vib(ak, b, alpha), rel=0.06)


@pytest.mark.parametrize("ak,phi", [(1.05, 0.0), (1.05, 1.0), (0.95, 0.0), (1.02, 2.5)])
def test_eq18_uncoupled_stiffness_vs_reading(ak, phi):
    """Eq. (18) (corrected phase, quadrature part kept) against the full plant + demodulator:
    UU with drive stiffness imbalance and a drive-axis vibration at 10 kHz."""
    p = tfg.TFGParams("UU")
    cal = tfg.calibrate(p)
    a0 = 5 * tfg.G0
    q = dataclasses.replace(p, ak_d=ak)
    r0 = tfg.read_rate(q, (), cal)
    rv = tfg.read_rate(q, (tfg.Vibration("drive", a0, F0, phi),), cal)
    xi1 = p.c_d / (2 * p.m_d * p.w0)
    alpha = p.m_d * a0 / p.F_d
    # tolerance 0.05 deg/s: Coriolis back-action, the sense cubic term and the 5e-6 fraction of
    # the 2 f0 ripple left by the filter
    assert r0.mean == pytest.approx(100 * (1 + tfg.rho_k_uncoupled(ak, xi1)), abs=0.05)
    assert rv.mean == pytest.approx(100 * (1 + tfg.rho_k_uncoupled(ak, xi1, alpha, phi)), abs=0.05)
    if phi == 0.0 and ak > 1:
        # the printed phase (extra sqrt(a_k)) is measurably off: 0.1..0.2 deg/s here
        paper = 100 * (1 + tfg.rho_k_uncoupled(ak, xi1, alpha, phi, paper=True))
        assert abs(paper - rv.mean) > 0.1


@pytest.mark.parametrize("am,coriolis", [(1.05, False), (0.95, False), (1.05, True), (0.95, True)])
def test_eq20_eq21_coupled_mass_vs_sim(am, coriolis):
    """Eqs. (20)/(21) hold against the paper's own reference v_i = 2 v_F02 (modal damping ratio
    xi2 of (A36)); against a balanced pair at the same w2 the factor (1 + a_m I^2) becomes (1 + I^2)."""
    b = 0.5
    axis = "sense" if coriolis else "drive"
    p = tfg.TFGParams("CC", rate_dps=0.0, **({"am_s": am} if coriolis else {"am_d": am}))
    m = p.m_s if coriolis else p.m_d
    c = p.c_s if coriolis else p.c_d
    w2 = tfg.omega_mass(am, b, p.k_nominal(axis), m)[1]
    f2 = w2 / (2 * math.pi)
    if coriolis:
        # Coriolis-like forces F_L = +F, F_R = -a_m F on the sense axis at w2: the steady-state
        # phasor of the same state-space model that simulate() integrates
        F = 1e-10
        ss = tfg.StateSpace(p)
        U = np.array([0, 0, F, -am * F]) * (-1j)
        Z = ss.phasor(w2, U)
        P = Z[2] - Z[3]
    else:
        F = p.F_d
        q = dataclasses.replace(p, f_drive=f2)
        P = diff_phasor(q, (), f2, "drive")
    I2 = tfg.mode_factors_mass(am, b)[1]
    xi2 = (1 + I2 ** 2) * c / (2 * (1 + am * I2 ** 2) * m * w2)
    vi_paper = -F / (m * w2 ** 2 * xi2)          # 2 v_F02 of (A43)/(A44), cos phase
    rho = (P / vi_paper - 1).real
    cf = tfg.rho_m_coupled_coriolis(am, b) if coriolis else tfg.rho_m_coupled_drive(am, b)
    assert rho == pytest.approx(cf, abs=5e-4)     # mode-1 share neglected by the closed form


@pytest.mark.parametrize("field,alpha_axis", [("am_d", "drive"), ("am_s", "sense")])
def test_eq23_eq24_uncoupled_mass_vs_reading(field, alpha_axis):
    p = tfg.TFGParams("UU")
    cal = tfg.calibrate(p)
    xi1 = (p.c_d / (2 * p.m_d * p.w0)) if alpha_axis == "drive" else (p.c_s / (2 * p.m_s * p.w0))
    for am in (1.05, 0.95):
        q = dataclasses.replace(p, **{field: am})
        r0 = tfg.read_rate(q, (), cal)
        cf = tfg.rho_m_uncoupled(am, xi1, coriolis=(alpha_axis == "sense"))
        assert r0.mean == pytest.approx(100 * (1 + cf), abs=0.05)


def test_eq25_damping_vs_reading():
    p = tfg.TFGParams("UU")
    cal = tfg.calibrate(p)
    a0 = 5 * tfg.G0
    for ac in (1.05, 0.9):
        q = dataclasses.replace(p, ac_d=ac)
        r0 = tfg.read_rate(q, (), cal)
        rv = tfg.read_rate(q, (tfg.Vibration("drive", a0, F0, 0.0),), cal)
        alpha = p.m_d * a0 / p.F_d
        assert r0.mean == pytest.approx(100 * (1 + tfg.rho_c_uncoupled(ac)), abs=0.05)
        assert rv.mean == pytest.approx(100 * (1 + tfg.rho_c_uncoupled(ac, alpha)), abs=0.05)


def test_eq12_corrected_vs_sim_and_linearisation_removes_it():
    """Ideal UU under 2 g sense vibration at f0: the linear terms cancel, the cubic term gives
    eta = 3/2 V^2 (1/d1^2 + 1/d2^2)(1 + cos(2 psi)/2) with psi = pi (vibration displacement in
    anti-phase with the left Coriolis displacement); per-gyro inversion removes it."""
    p = tfg.TFGParams("UU")
    cal = tfg.calibrate(p)
    a0 = 2 * tfg.G0
    vib = (tfg.Vibration("sense", a0, F0, 0.0),)
    V = a0 * p.m_s / (p.c_s * p.w0)   # resonant amplitude of each sense mass
    r = tfg.read_rate(p, vib, cal)
    meas = (r.mean - 100) / 100
    # all-orders form: 0.2 % (the 3.5 nm Coriolis motion is not infinitesimal, 2 f0 ripple)
    assert meas == pytest.approx(tfg.eta_exact(V, p.d1, p.d2, same_freq=True, rel_phase=math.pi), rel=2e-3)
    # the corrected V^2 form is its leading term (V/d1 = 0.25 here: V^4 terms make 9 %)
    assert meas == pytest.approx(tfg.eta_corrected(V, p.d1, p.d2, same_freq=True, rel_phase=math.pi), rel=0.12)
    # the printed eq. (12) is 3/5 x (sum vs difference of 1/d^2) x 2/3 (B3 missed at w0) of it
    assert meas / tfg.eta_paper(V, p.d1, p.d2) > 2.5
    rl = tfg.read_rate(p, vib, tfg.calibrate(p, linearize=True), linearize=True)
    assert abs(rl.mean - 100) < 1e-3


def test_eta_small_amplitude_limit():
    for V in (1e-9, 1e-8):
        for sf, ph in ((False, 0.0), (True, 0.0), (True, math.pi / 2), (True, 1.0)):
            assert tfg.eta_exact(V, 1e-6, 2e-6, sf, ph) == pytest.approx(
                tfg.eta_corrected(V, 1e-6, 2e-6, sf, ph), rel=3 * (V / 1e-6) ** 2 + 1e-9)


def test_cc_inphase_resonance_nonlinear_error():
    """CC, ideal, 1 g sense vibration at the in-phase resonance (7.07 kHz for b = 0.5): only the
    cubic term reaches the rate channel: eta = 3/2 V^2 (1/d1^2 + 1/d2^2), V from the in-phase mode."""
    p = tfg.TFGParams("CC")
    cal = tfg.calibrate(p)
    M, C, K = p.axis_matrices("sense")
    w1 = tfg.omega_stiffness(1.0, p.b_s, p.k_nominal("sense"), p.m_s)[0]
    a0 = tfg.G0
    V = a0 * p.m_s / (p.c_s * w1)
    vib = (tfg.Vibration("sense", a0, w1 / (2 * math.pi), 0.0),)
    r = tfg.read_rate(p, vib, cal, duration=0.08, window=0.04)
    meas = (r.mean - 100) / 100
    assert meas == pytest.approx(tfg.eta_exact(V, p.d1, p.d2), rel=2e-3)
    assert meas == pytest.approx(tfg.eta_corrected(V, p.d1, p.d2), rel=0.06)   # V^4 terms: 4 %
    rl = tfg.read_rate(p, vib, tfg.calibrate(p, linearize=True), duration=0.08, window=0.04, linearize=True)
    assert abs(rl.mean - 100) < 1e-3


# ------------------------------------------------------------------ CLI

def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "gyrosim", *args], cwd=TOOLS, capture_output=True,
                          text=True, timeout=120)


def test_cli_table3_and_5():
    r = run_cli("tfg-table", "3")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.strip().splitlines()
    assert lines[0] == "type,cell,paper,ours,diff" and len(lines) == 25
    row = dict((l.split(",")[0] + l.split(",")[1], l.split(",")) for l in lines[1:])
    assert abs(float(row["UUDSIM"][3]) - 57.13) < 1.0    # the reproducible UU row
    r5 = run_cli("tfg-table", "5")
    assert r5.returncode == 0 and len(r5.stdout.strip().splitlines()) == 16


def test_cli_bad_table_is_usage_error():
    r = run_cli("tfg-table", "7")
    assert r.returncode == 2 and "Traceback" not in r.stderr and "table" in r.stderr


@pytest.mark.slow
def test_cli_table4_runs():
    r = run_cli("tfg-table", "4")
    assert r.returncode == 0 and len(r.stdout.strip().splitlines()) == 25


@pytest.mark.slow
def test_cli_plots_write_pngs(tmp_path):
    r = run_cli("tfg-plots", "--outdir", str(tmp_path), "--points", "5")
    assert r.returncode == 0, r.stderr
    for name in ("tfg_fig5_traces.png", "tfg_fig6_drive_sweeps.png", "tfg_fig7_sweeps.png"):
        data = (tmp_path / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10000


def test_pickoff_reference_mode():
    """Drive-pickoff reference: the ideal design reads 100 deg/s; an uncoupled drive imbalance
    (left pickoff unaffected) reads as with the NCO; an unknown reference name is rejected."""
    p = tfg.TFGParams("CU")
    cal = tfg.calibrate(p, reference="pickoff")
    assert tfg.read_rate(p, (), cal).mean == pytest.approx(100.0, abs=1e-3)
    q = tfg.TFGParams("UU", ak_d=1.05)
    a = tfg.read_rate(q, (), tfg.calibrate(tfg.TFGParams("UU"), reference="pickoff")).mean
    b = tfg.read_rate(q, (), tfg.calibrate(tfg.TFGParams("UU"))).mean
    assert a == pytest.approx(b, abs=1e-3)
    with pytest.raises(ValueError):
        tfg.calibrate(p, reference="drive")


@pytest.mark.parametrize("kw", [dict(tfg_type="XX"), dict(m_s=0.0), dict(ak_d=-1.0), dict(d2=0.5e-6),
                                dict(rate_dps=float("nan")), dict(stiffness="soft"), dict(f_drive=0.0)])
def test_params_validation(kw):
    with pytest.raises(ValueError):
        tfg.TFGParams(**kw)
    with pytest.raises(ValueError):
        tfg.Vibration("roll", 1.0, 1e3)


def test_paper_tables_are_data_and_match_the_model_defaults():
    """Table 2 (gyrosim.tfg.paper.TABLE2) is what TFGParams defaults to; Tables 3-5 have one
    printed value per type and cell."""
    from gyrosim.tfg import paper

    p = tfg.TFGParams()
    for name in ("f0", "m_d", "m_s", "c_d", "c_s", "F_d", "d1", "d2", "C0"):
        assert getattr(p, name) == paper.TABLE2[name], name
    assert (p.k_d_table, p.k_s_table) == (paper.TABLE2["k_d"], paper.TABLE2["k_s"])
    for table in (paper.PAPER_T3, paper.PAPER_T4):
        assert set(table) == set(tfg.TFG_TYPES)
        assert all(len(row) == len(paper.CELLS) for row in table.values())
    assert all(len(row) == len(paper.T5_CR) for row in paper.PAPER_T5.values())
    assert set(paper.CELL_FIELD) == set(paper.CELLS)
