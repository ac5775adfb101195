"""Tests of the tapered-beam FM model (gyrosim.fm.beam) against independent checks.

Independent references used here (none of them calls the DQM code under test):
- exact derivatives of polynomials (DQM weights);
- the Euler-Bernoulli frequency equation of a cantilever with a tip point mass, itself
  checked against the 2x2 boundary determinant and the classical roots;
- a Rayleigh-Ritz solution with a monomial basis (weak form, Gauss quadrature) for tapered
  beams, written in this file;
- the unit-load (Maxwell-Mohr) tip compliance int (1-x)^2/I(x) dx;
- the lumped parallel-plate pull-in V = sqrt(8 k d^3 / (27 eps0 A));
- the spin theorem: an isotropic (square-section) beam rotating about its own axis has
  rotating-frame frequencies omega +- Omega when rotary inertia is neglected;
- the published numbers of the paper (Table 1, Table 2, Figure 5).
"""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import quad
from scipy.optimize import brentq

from gyrosim.fm import beam as fb

TOOLS = Path(__file__).resolve().parents[1]
ROOT = TOOLS.parent


# --------------------------------------------------------------------------------------------
# helpers: independent Rayleigh-Ritz model (weak form)
# --------------------------------------------------------------------------------------------
def ritz_frequencies(p: fb.BeamParams, direction: str, K: int = 14, ke: float = 0.0,
                     rotary: bool = True) -> np.ndarray:
    """Dimensionless frequencies from Rayleigh-Ritz with phi_k = x^2 P_k(2x - 1), k < K
    (P_k Legendre; x^2 enforces phi(0) = phi'(0) = 0 and keeps the Gram matrix well
    conditioned).

    Mass: int m phi_i phi_j + int J phi_i' phi_j' + Mr phi_i(1) phi_j(1);
    stiffness: int I phi_i'' phi_j'' - ke phi_i(1) phi_j(1) (tip spring softening).
    Profiles are re-typed here from the definitions of eq. (2)-(3) of the paper.
    """
    xg, wg = np.polynomial.legendre.leggauss(60)
    x = 0.5 * (xg + 1.0)
    w = 0.5 * wg
    t = 1.0 - p.alpha4 * x
    b = 1.0 - p.alpha5 * x
    m = t * b
    if direction == "drive":
        I = t * b ** 3
        J = p.b0 ** 2 / (12 * p.L ** 2) * t * b ** 3
    else:
        I = (p.a0 / p.b0) ** 2 * t ** 3 * b
        J = p.a0 ** 2 / (12 * p.L ** 2) * t ** 3 * b
    if not rotary:
        J = 0.0 * J
    phi, d1, d2, tip = [], [], [], []
    for k in range(K):
        Lk = np.polynomial.Legendre.basis(k, domain=[0.0, 1.0])
        L0, L1, L2 = Lk(x), Lk.deriv(1)(x), Lk.deriv(2)(x)
        phi.append(x * x * L0)
        d1.append(2 * x * L0 + x * x * L1)
        d2.append(2 * L0 + 4 * x * L1 + x * x * L2)
        tip.append(Lk(1.0))
    phi, d1, d2, tip = map(np.array, (phi, d1, d2, tip))
    T = np.outer(tip, tip)
    Mm = (phi * m * w) @ phi.T + (d1 * J * w) @ d1.T + p.Mr * T
    Kk = (d2 * I * w) @ d2.T - ke * T
    lam = scipy.linalg.eigh(Kk, Mm, eigvals_only=True)
    return np.sqrt(lam)


def det_bc(beta: float, mu: float) -> float:
    """2x2 determinant of W''(1) = 0, W'''(1) + mu beta^4 W(1) = 0 for
    W = A (cosh bx - cos bx) + B (sinh bx - sin bx), divided by beta^5 (derived by hand)."""
    c, s, ch, sh = math.cos(beta), math.sin(beta), math.cosh(beta), math.sinh(beta)
    # W''/b^2 : A (ch + c) + B (sh + s)
    # W'''/b^3 + mu b W : A (sh - s + mu b (ch - c)) + B (ch + c + mu b (sh - s))
    a11, a12 = ch + c, sh + s
    a21 = sh - s + mu * beta * (ch - c)
    a22 = ch + c + mu * beta * (sh - s)
    return a11 * a22 - a12 * a21


# --------------------------------------------------------------------------------------------
# DQM weights
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("n", [6, 9, 12, 16])
def test_dqm_weights_differentiate_polynomials_exactly(n):
    x = fb.cgl_points(n)
    A = fb.dqm_weights(x, 4)
    assert x[0] == 0.0 and x[-1] == 1.0 and np.all(np.diff(x) > 0)
    for deg in range(n):
        f = x ** deg
        for r in range(1, 5):
            exact = (math.factorial(deg) / math.factorial(deg - r) * x ** (deg - r)
                     if deg >= r else np.zeros_like(x))
            # tolerance: the r-th derivative weights grow like n^(2r); the error is rounding
            # of sums of O(n^(2r)) terms, i.e. ~1e-16 * n^(2r) * scale
            scale = max(1.0, float(np.max(np.abs(exact))))
            assert np.max(np.abs(A[r] @ f - exact)) < 1e-13 * n ** (2 * r) * scale, (deg, r)


def test_cgl_rejects_tiny_grid():
    with pytest.raises(ValueError):
        fb.cgl_points(4)


# --------------------------------------------------------------------------------------------
# Euler-Bernoulli closed form with a tip mass
# --------------------------------------------------------------------------------------------
def test_frequency_equation_matches_boundary_determinant_and_classic_roots():
    # the closed form is the BC determinant up to a factor 2: check on a grid
    for mu in (0.0, 0.5, 1.0, 3.0):
        for beta in np.linspace(0.3, 8.0, 37):
            assert math.isclose(det_bc(beta, mu), 2.0 * fb.frequency_equation(beta, mu),
                                rel_tol=1e-9, abs_tol=1e-9 * math.cosh(beta) ** 2)
    # classical cantilever roots (mu = 0): 1.8751040687, 4.6940911330
    assert abs(fb.cantilever_tip_mass_beta(0.0, 1) - 1.8751040687) < 1e-9
    assert abs(fb.cantilever_tip_mass_beta(0.0, 2) - 4.6940911330) < 1e-9
    # tip mass equal to the beam mass: beta1 = 1.24792 (standard tables)
    assert abs(fb.cantilever_tip_mass_beta(1.0, 1) - 1.24792) < 1e-5


@pytest.mark.parametrize("mu", [0.0, 1.0])
def test_prismatic_dqm_first_two_frequencies_vs_closed_form(mu):
    p = fb.BeamParams(rotary_inertia=False, M=mu * fb.BeamParams().m0 * 400e-6)
    assert math.isclose(p.Mr, mu, abs_tol=1e-12)
    om, _, _ = fb.direction_modes(p, "drive", 16, nmodes=2)
    for k in (1, 2):
        beta = fb.cantilever_tip_mass_beta(mu, k)
        # 16 CGL points: mode 1 to ~1e-10, mode 2 to ~2e-8 (rounding of the 4th-derivative
        # weights, ~1e-16 * n^8, sets the floor); bounds 10x and 50x above that
        assert abs(om[k - 1] / beta ** 2 - 1.0) < (1e-9 if k == 1 else 1e-6), k


def test_eq17_first_frequency_in_physical_units():
    # eq. (17): tau = 42135 rad/s, Mr = 1, so omega1 = 1.24792^2 tau = 65617 rad/s (10443 Hz);
    # the rotary inertia (a0^2/(12 L^2) = 4.1e-6) lowers it by < 1e-5 relative
    p = fb.BeamParams()
    assert abs(p.Mr - 1.0) < 1e-12
    assert abs(p.tau - math.sqrt(1.6e11 * 2.8e-6 ** 4 / 12 / (2300 * 2.8e-6 ** 2 * 4e-4 ** 4))) < 1e-6
    om = fb.direction_modes(p, "drive", 16, nmodes=1)[0][0] * p.tau
    ref = fb.cantilever_tip_mass_beta(1.0) ** 2 * p.tau
    assert 0.0 < (ref - om) / ref < 1e-5


# --------------------------------------------------------------------------------------------
# Tapered beams: DQM vs independent Ritz, convergence
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("a4,a5", [(0.5, 0.0), (0.0, 0.5), (0.5, 0.5), (-0.3, 0.2)])
@pytest.mark.parametrize("direction", ["drive", "sense"])
def test_tapered_dqm_vs_ritz(a4, a5, direction):
    p = fb.BeamParams(alpha4=a4, alpha5=a5)
    om = fb.direction_modes(p, direction, 20, nmodes=2)[0]
    rz = ritz_frequencies(p, direction)
    # Ritz with 14 functions is an upper bound converged to ~1e-12 on modes 1 and 2
    assert abs(om[0] / rz[0] - 1.0) < 1e-7
    assert abs(om[1] / rz[1] - 1.0) < 1e-5


def test_dqm_convergence_in_grid_points():
    p = fb.BeamParams(alpha4=0.5, alpha5=0.5)
    ref = ritz_frequencies(p, "drive")[0]
    err = [abs(fb.direction_modes(p, "drive", n, nmodes=1)[0][0] / ref - 1.0)
           for n in (8, 10, 12, 14, 18)]
    # geometric convergence (measured 4.6e-2, 6.8e-3, 7.3e-4, 6.3e-5, 3.0e-7): each step of
    # two points gains about a decade; the paper's n = 12 is only good to ~1e-3
    assert all(e2 < 0.2 * e1 for e1, e2 in zip(err, err[1:])), err
    assert err[0] > 1e-2 and err[-1] < 1e-6, err


def test_rom_from_exact_shape_reproduces_dqm_frequency():
    p = fb.BeamParams(alpha4=0.3, alpha5=0.1)
    for form in ("weak", "paper"):
        r = fb.rom_coefficients(p, n=18, form=form)
        for d, om in (("drive", r.omega1), ("sense", r.omega2)):
            ref = r.extra[d]["omega_dqm"]
            # weak form: Rayleigh quotient of the DQM shape (error ~ shape error squared);
            # strong form: first order in the shape error (phi''' at the tip), hence looser
            tol = 1e-9 if form == "weak" else 1e-5
            assert abs(om / ref - 1.0) < tol, (form, d)


# --------------------------------------------------------------------------------------------
# Statics and pull-in
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("a4,a5", [(0.0, 0.0), (0.5, 0.0), (-0.2, 0.4)])
def test_tip_compliance_vs_unit_load_method(a4, a5):
    p = fb.BeamParams(alpha4=a4, alpha5=a5)
    for d in ("drive", "sense"):
        if d == "drive":
            I = lambda x: (1 - a4 * x) * (1 - a5 * x) ** 3  # noqa: E731
        else:
            I = lambda x: (1 - a4 * x) ** 3 * (1 - a5 * x)  # noqa: E731
        ref = quad(lambda x: (1 - x) ** 2 / I(x), 0, 1, epsabs=1e-14, epsrel=1e-13)[0]
        # geometric convergence (alpha4 = 0.5, drive): 2.5e-5 at n = 12, 6e-8 at 16, 2e-10
        # at 20; the sense direction (I ~ (1-0.5x)^3) is 6e-4 at n = 12
        assert abs(fb.tip_compliance(p, d, 20) / ref - 1.0) < 1e-8
        assert abs(fb.tip_compliance(p, d, 12) / ref - 1.0) < 1e-3


def test_pull_in_parallel_plate_8_27_limit():
    # no fringing: the point-loaded prismatic beam is a linear spring k = 3 E I / L^3, so
    # V_PI = sqrt(8 k d^3 / (27 eps0 A)) and the tip sits at d/3
    p = fb.BeamParams(beta_F=0.0)
    k = 3 * p.E * p.I01 / p.L ** 3
    ref = math.sqrt(8 * k * p.d_v ** 3 / (27 * p.eps0 * p.A_v))
    V, u = fb.pull_in_voltage(p, "sense", 12)
    assert abs(V / ref - 1.0) < 1e-6          # bisection tolerance 1e-7 relative
    assert abs(u - 1.0 / 3.0) < 2e-3          # last safe state lies just below the fold
    Vl, ul = fb.pull_in_lumped(fb.tip_compliance(p, "sense"), p.alpha_e("sense"), 0.0)
    assert abs(Vl / ref - 1.0) < 1e-9 and ul == pytest.approx(1.0 / 3.0, abs=1e-15)


def test_pull_in_with_fringing_newton_vs_bruteforce():
    p = fb.BeamParams(alpha4=0.3)
    for d in ("drive", "sense"):
        C = fb.tip_compliance(p, d)
        a, c = p.alpha_e(d), p.fringe(d)
        u = np.linspace(1e-6, 0.999, 200001)
        V2 = u / (C * a * (1 / (1 - u) ** 2 + c / (1 - u)))
        Vb = math.sqrt(V2.max())
        Vl, ul = fb.pull_in_lumped(C, a, c)
        Vn, un = fb.pull_in_voltage(p, d, 12)
        assert abs(Vl / Vb - 1) < 1e-9          # grid step 5e-6 -> V error ~1e-11
        assert abs(Vn / Vl - 1) < 1e-6
        assert u[V2.argmax()] == pytest.approx(ul, abs=1e-5)
        assert ul > 1.0 / 3.0                    # fringing moves the fold beyond d/3


def test_static_newton_solution_satisfies_lumped_equilibrium():
    p = fb.BeamParams(alpha4=0.2, alpha5=0.1, A_v=3.92e-10)
    V = 4.0
    u, ok, it = fb.static_deflection(p, "sense", V, 14)
    assert ok and it < 20
    C = fb.tip_compliance(p, "sense", 14)
    F = fb.force(u[-1], p.alpha_e("sense"), V, p.fringe("sense"))
    assert abs(u[-1] - C * F) < 1e-10
    assert u[0] == pytest.approx(0.0, abs=1e-14)


def test_beyond_pull_in_is_reported():
    p = fb.BeamParams()
    V, _ = fb.pull_in_voltage(p, "drive", 12)
    u, ok, _ = fb.static_deflection(p, "drive", 1.01 * V, 12)
    assert not ok
    with pytest.raises(ValueError):
        fb.direction_modes(p, "drive", 12, V=1.01 * V)


def test_electrostatic_softening_vs_ritz():
    p = fb.BeamParams(alpha4=0.2, alpha5=0.2, A_w=3.92e-10, A_v=3.92e-10)
    V = 3.5
    om, _, us = fb.direction_modes(p, "sense", 18, V=V, nmodes=1)
    # independent static tip deflection: u = C F(u), smallest root
    C = quad(lambda x: (1 - x) ** 2 / ((1 - 0.2 * x) ** 3 * (1 - 0.2 * x)), 0, 1,
             epsabs=1e-14)[0]
    a, c = p.alpha_e("sense"), p.fringe("sense")
    g = lambda u: u - C * a * V * V * (1 / (1 - u) ** 2 + c / (1 - u))  # noqa: E731
    u0 = brentq(g, 0.0, 0.3, xtol=1e-15)
    assert abs(us[-1] - u0) < 1e-10
    ke = a * V * V * (2 / (1 - u0) ** 3 + c / (1 - u0) ** 2)
    ref = ritz_frequencies(p, "sense", ke=ke)[0]
    assert abs(om[0] / ref - 1) < 1e-7
    assert om[0] < ritz_frequencies(p, "sense")[0]


# --------------------------------------------------------------------------------------------
# Rotation: spin theorem, ROM vs DQM, kappa
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("al", [0.0, 0.3, -0.2])
def test_isotropic_beam_splits_by_exactly_two_omega(al):
    p = fb.BeamParams(alpha4=al, alpha5=al, rotary_inertia=False)
    w0 = fb.direction_modes(p, "drive", 14, nmodes=1)[0][0]
    for Om in (0.01, 0.3, 0.9 * w0):
        f = fb.coupled_frequencies(p, Om, 14)
        assert abs(f[0] - (w0 - Om)) < 1e-8 * w0 and abs(f[1] - (w0 + Om)) < 1e-8 * w0


def test_symmetric_kappa_tends_to_one():
    for al in (0.0, 0.3, 0.5, -0.3):
        pj = fb.BeamParams(alpha4=al, alpha5=al)
        p0 = pj.replace(rotary_inertia=False)
        for form in ("weak", "paper"):
            r0 = fb.rom_coefficients(p0, form=form, n=16)
            assert abs(r0.kappa - 1.0) < 1e-10 and abs(r0.kappa_sym - 1.0) < 1e-10
            rj = fb.rom_coefficients(pj, form=form, n=16)
            # rotary inertia (relative size a0^2/(12 L^2) ~ 4e-6) moves it by < 2e-5: the
            # paper's 0.99999 for the symmetric pairs
            assert abs(rj.kappa - 1.0) < 2e-5


@pytest.mark.parametrize("a4,a5", [(0.5, 0.0), (0.4, 0.2)])
def test_rom_eq43_follows_coupled_dqm(a4, a5):
    p = fb.BeamParams(alpha4=a4, alpha5=a5)
    r = fb.rom_coefficients(p, form="weak", n=16)
    q = fb.DQM(p, 16)
    for Om in (0.02, 0.2, 0.6):
        dq = fb.coupled_frequencies(p, Om, 16, dqm=q)
        lo, hi = fb.rom_frequencies(r, Om)
        # single-mode projection: the neglected higher modes couple at O(Om^2/omega_2^2)
        assert abs(lo / dq[0] - 1) < 2e-3 and abs(hi / dq[1] - 1) < 2e-3, Om


# --------------------------------------------------------------------------------------------
# Paper reproduction
# --------------------------------------------------------------------------------------------
def test_table1_dqm_column_within_point_one_percent():
    from gyrosim.fm.paper import TABLE1
    p0 = fb.BeamParams()
    hz = p0.tau / (2 * math.pi)
    for (a4, a5, d), (paper, _) in TABLE1.items():
        om = fb.direction_modes(p0.replace(alpha4=a4, alpha5=a5), d, 16, nmodes=1)[0][0]
        # the paper's "rad/s" column equals our frequencies in Hz to < 0.06 %
        assert abs(om * hz / paper - 1) < 6e-4, (a4, a5, d)
        # and is off by a factor 2 pi in rad/s
        assert abs(om * p0.tau / paper - 2 * math.pi) < 0.01


def test_table1_low_degree_fits_reproduce_paper_trend():
    from gyrosim.fm.paper import TABLE1
    p0 = fb.BeamParams()
    hz = p0.tau / (2 * math.pi)
    for (a4, a5, d), (_, fits) in TABLE1.items():
        p = p0.replace(alpha4=a4, alpha5=a5)
        for deg in (6, 8):
            r = fb.rom_coefficients(p, degree=deg, form="paper", n_fit=20)
            ours = (r.omega1 if d == "drive" else r.omega2) * hz
            # strong-form ROM with coarse fits: within 0.3 % of the paper's entries
            assert abs(ours / fits[deg] - 1) < 3e-3, (a4, a5, d, deg)


def test_figure5_pull_in_voltages():
    from gyrosim.fm.paper import FIG5_PARAMS, PULLIN_DRIVE, PULLIN_SENSE
    p = fb.BeamParams(**FIG5_PARAMS)
    for table, d in ((PULLIN_DRIVE, "drive"), (PULLIN_SENSE, "sense")):
        for a4, v in table.items():
            C = fb.tip_compliance(p.replace(alpha4=a4), d)
            V, _ = fb.pull_in_lumped(C, p.alpha_e(d), p.fringe(d))
            # the paper prints 2 decimals (truncated); 0.02 V covers it
            assert abs(V - v) < 0.02, (d, a4, V, v)


def test_eq17_area_gives_ten_times_the_paper_pull_in():
    p = fb.BeamParams()
    V, _ = fb.pull_in_voltage(p, "sense", 12)
    assert abs(V / 4.95 - 10.0) < 0.01


# --------------------------------------------------------------------------------------------
# Config export and CLI
# --------------------------------------------------------------------------------------------
def _header_fields() -> list[str] | None:
    h = ROOT / "include" / "gyrokit" / "fm.h"
    if not h.exists():
        return None
    text = h.read_text()
    m = re.search(r"typedef struct gk_fm_config \{(.*?)\} gk_fm_config;", text, re.S)
    return re.findall(r"gk_real\s+(\w+);", m.group(1)) if m else None


def test_config_keys_match_estimator_header():
    cfg = fb.estimator_config(fb.BeamParams(alpha4=0.2, alpha5=0.2), 1.0, 1.0)
    keys = ["omega1", "omega2", "c1", "c2", "c3", "c4", "c21", "c31", "c22", "c32"]
    fields = _header_fields()
    if fields is not None:
        assert set(keys) <= set(fields)
    for k in keys:
        assert math.isfinite(cfg[k])
    assert cfg["c1"] > 0 and cfg["c3"] > 0 and cfg["omega1"] > 0
    # softening electrostatic nonlinearity: negative quadratic and cubic coefficients
    assert cfg["c21"] < 0 and cfg["c31"] < 0
    # consistency: c21 in 1/s^2 equals -alpha V^2 F2 phi(1)^3 / s1 * tau^2 (phi(1) = 1)
    assert cfg["omega1"] == pytest.approx(cfg["meta"]["tau_rad_s"] *
                                          fb.rom_coefficients(fb.BeamParams(alpha4=0.2, alpha5=0.2),
                                                              1.0, 1.0, n=16).omega1, rel=1e-12)


def _run(*args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(TOOLS))
    return subprocess.run([sys.executable, "-m", "gyrosim", *args], capture_output=True,
                          text=True, env=env, timeout=120)


def test_cli_table_and_config(tmp_path):
    r = _run("fm-table", "pullin", "--no-progress")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.strip().splitlines()
    assert lines[0] == "case,paper,ours,diff"
    rows = [ln.split(",") for ln in lines[1:]]
    assert all(len(x) == 4 for x in rows)
    assert any(x[0] == "a4=0 a5=0 sense" for x in rows)
    out = tmp_path / "c.json"
    r = _run("fm-config", "--alpha4", "0.1", "--alpha5", "0.1", "--json", str(out))
    assert r.returncode == 0, r.stderr
    cfg = json.loads(out.read_text())
    r = _run("fm-config", "--alpha4", "0.1", "--alpha5", "0.1", "--cli-args")
    assert r.returncode == 0
    toks = r.stdout.split()
    args = dict(zip(toks[::2], toks[1::2]))
    assert float(args["--omega1"]) == cfg["omega1"]   # %.17g round-trips exactly
    for bad in (["--alpha4", "1.2"], ["--alpha5", "inf"], ["--vdc1", "80"], ["--n", "2"], ["--n", "31"]):
        r = _run("fm-config", *bad)
        assert r.returncode == 2 and "Traceback" not in r.stderr, bad


@pytest.mark.slow
def test_cli_tables_1_and_2_run():
    for which in ("1", "2"):
        r = _run("fm-table", which, "--no-progress")
        assert r.returncode == 0, r.stderr
        assert r.stdout.startswith("case,paper,ours,diff\n")


@pytest.mark.slow
def test_rom_vs_dqm_sweep_symmetric_and_asymmetric():
    for a4, a5 in ((0.0, 0.0), (0.5, 0.5), (0.5, 0.1)):
        p = fb.BeamParams(alpha4=a4, alpha5=a5)
        r = fb.rom_coefficients(p, form="weak", n=18)
        q = fb.DQM(p, 18)
        for Om in np.linspace(0.0, 0.95 * min(r.omega1, r.omega2), 25):
            dq = fb.coupled_frequencies(p, Om, 18, dqm=q)
            lo, hi = fb.rom_frequencies(r, Om)
            assert abs(hi / dq[1] - 1) < 3e-3
            assert abs(lo - dq[0]) < 3e-3 * r.omega1


def test_weak_form_tracks_dqm_split_better_than_strong_form():
    # the frequency split of the asymmetric beam a4 = 0.5, a5 = 0 at Omega = 0.6 omega2:
    # measured relative errors vs coupled DQM: weak 7.9e-6, paper's strong form -9.5e-4
    # (its modal mass and Coriolis term miss the tip mass)
    p = fb.BeamParams(alpha4=0.5, alpha5=0.0)
    rw = fb.rom_coefficients(p, form="weak", n=18)
    rp = fb.rom_coefficients(p, form="paper", n=18)
    Om = 0.6 * rw.omega2
    dq = fb.coupled_frequencies(p, Om, 18)
    split = dq[1] - dq[0]
    ew = np.subtract(*fb.rom_frequencies(rw, Om)[::-1]) / split - 1
    ep = np.subtract(*fb.rom_frequencies(rp, Om)[::-1]) / split - 1
    assert abs(ew) < 5e-5
    assert abs(ep) > 10 * abs(ew)


def test_table2_asymmetric_entries_match_half_split_slope():
    from gyrosim.fm.paper import TABLE2, TABLE2_RATE
    for (a4, a5), k in TABLE2.items():
        p = fb.BeamParams(alpha4=a4, alpha5=a5)
        r = fb.rom_coefficients(p, form="weak", n=16)
        s = fb.half_split_slope(r, TABLE2_RATE / p.tau)
        # measured max deviation 1.7e-4 (a fitted rate, see the docs); 3e-4 bound
        assert abs(s - k) < 3e-4, (a4, a5, s, k)
        # and the slope never exceeds the asymptotic gain sqrt(c1 c3)/2
        assert s <= r.kappa_sym + 1e-9


def test_rate_squared_coefficients_vs_dqm_thick_beam():
    # a short, thick beam (L = 40 um: rotary inertia b0^2/(12 L^2) = 4e-4) makes the J terms
    # of c2, c4 visible; without Coriolis coupling, omega(Om)^2 = omega1^2 + c2 Om^2 exactly
    # for the single-mode projection of the exact shape. Measured: weak 4e-9, paper form 9e-5
    p = fb.BeamParams(L=40e-6, M=7.2128e-13, alpha4=0.3, alpha5=0.1)
    r = fb.rom_coefficients(p, form="weak", n=18)
    for Om in (0.3, 0.6):
        w = fb.direction_modes(p, "drive", 18, Om=Om, nmodes=1)[0][0]
        v = fb.direction_modes(p, "sense", 18, Om=Om, nmodes=1)[0][0]
        assert abs((r.omega1 ** 2 + r.c2 * Om ** 2) / w ** 2 - 1) < 1e-7
        assert abs((r.omega2 ** 2 + r.c4 * Om ** 2) / v ** 2 - 1) < 1e-7


def test_force_taylor_coefficients_vs_finite_differences():
    # Appendix B coefficients against central differences of the force itself
    a, V, c, u = 1.7e-2, 3.0, 0.108, 0.21
    F = lambda x: fb.force(x, a, V, c, 0)  # noqa: E731
    h = 1e-3
    d1 = (F(u + h) - F(u - h)) / (2 * h)
    d2 = (F(u + h) - 2 * F(u) + F(u - h)) / h ** 2
    d3 = (F(u + 2 * h) - 2 * F(u + h) + 2 * F(u - h) - F(u - 2 * h)) / (2 * h ** 3)
    # truncation errors O(h^2) ~ 1e-6 relative for these smooth functions
    assert fb.force(u, a, V, c, 1) == pytest.approx(d1, rel=1e-5)
    assert fb.force(u, a, V, c, 2) == pytest.approx(d2 / 2, rel=1e-5)
    assert fb.force(u, a, V, c, 3) == pytest.approx(d3 / 6, rel=1e-4)
