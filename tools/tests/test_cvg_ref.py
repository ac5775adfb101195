"""Reference model of the ring CVG (gyrosim.cvg.model) against independent oracles.

Oracles: closed forms, scipy DOP853 on eq. (1) itself (rtol 1e-13), mpmath Taylor recurrence at
40 digits, mpmath.odefun and mpmath's parabolic cylinder functions.
"""

import math

import numpy as np
import pytest

from gyrosim import cvg
from gyrosim.cvg import paper

K = cvg.DEFAULT_K
OM = cvg.DEFAULT_OMEGA
WC = cvg.critical_rate(K, OM)   # 4.472...: q = 0


def test_critical_rate_and_q():
    assert WC == pytest.approx(OM / 0.6, rel=1e-15)
    assert cvg.q_of(WC, K, OM) == pytest.approx(0.0, abs=1e-14)
    # eq. (14): 36/5 (1 - W^2/20) for the paper's K, omega
    for w in (0.0, 1.0, 3.0):
        assert cvg.q_of(w, K, OM) == pytest.approx(36 / 5 * (1 - w * w / 20), rel=1e-14)


@pytest.mark.parametrize("W", [0.0, 1.3, -2.0, WC, 6.0])
def test_taylor_matches_closed_form_for_constant_rate(W):
    # Taylor sub-stepping (forced: W0 == W1 goes to the closed form in seg_matrix)
    h = 3.7
    M = cvg.seg_taylor(K, OM, W, W, h)
    Mc = cvg.seg_const(cvg.q_of(W, K, OM), h)
    # both ~1e-16 accurate; 2e-14 allows the sub-step accumulation of rounding (<= 30 steps)
    assert cvg.scaled_error(M, Mc, OM) < 2e-14


def test_constant_rate_solution_against_eq1_dop853():
    """Closed-form B0 solution (x = A(gamma) y) against DOP853 on eq. (1) with constant W."""
    W = 1.7
    t = np.linspace(0.0, 8.0, 81)
    x0, v0 = [0.3, -0.8], [0.5, 0.2]
    tr = cvg.propagate([0.0, 8.0], [W, W], x0, v0, K, OM, model="step", t_eval=t)
    _, s = cvg.solve_eq1(lambda _t: W, lambda _t: 0.0, 0.0, 8.0, x0 + v0, K, OM, t_eval=t)
    size = np.abs(s).max()
    # DOP853 at rtol 1e-13 over ~6 periods: ~1e-11 global error; 1e-10 leaves a margin
    assert np.abs(tr.x - s[:2]).max() < 1e-10 * size
    assert np.abs(tr.v - s[2:]).max() < 1e-10 * size


def test_matrix_form_sign_of_J_is_opposite_to_component_form():
    """Eq. (3) with J of eq. (4) is NOT eq. (1): its solution differs at O(1)."""
    W = 1.2
    t = np.linspace(0.0, 5.0, 11)

    def rhs_matrix_form(_t, s):
        x, v = s[:2], s[2:]
        a = -(OM * OM - W * W) * x - 2 * K * W * (cvg.J @ v)
        return np.concatenate([v, a])

    from scipy.integrate import solve_ivp

    s0 = [1.0, 0.0, 0.0, 0.0]
    m = solve_ivp(rhs_matrix_form, (0, 5), s0, method="DOP853", t_eval=t, rtol=1e-12,
                  atol=1e-14).y
    _, c = cvg.solve_eq1(lambda _t: W, lambda _t: 0.0, 0.0, 5.0, s0, K, OM, t_eval=t)
    tr = cvg.propagate([0.0, 5.0], [W, W], [1, 0], [0, 0], K, OM, model="step", t_eval=t)
    assert np.abs(tr.x - c[:2]).max() < 1e-10
    assert np.abs(tr.x - m[:2]).max() > 0.1           # the other sign is another model
    # eq. (3) with -J (= J^T) is eq. (1)
    m2 = solve_ivp(lambda _t, s: np.concatenate([s[2:], -(OM * OM - W * W) * s[:2]
                                                 + 2 * K * W * (cvg.J @ s[2:])]),
                   (0, 5), s0, method="DOP853", t_eval=t, rtol=1e-12, atol=1e-14).y
    assert np.abs(m2 - c).max() < 1e-9


def test_initial_conditions_derived_not_eq13():
    """y'(t0) = x'(t0) - K W J x(t0); the printed eq. (13) (y_i' = x_i' - K W x_i) is wrong."""
    W = 2.0
    x0, v0 = np.array([1.0, 0.4]), np.array([-0.3, 0.7])
    y, yp = cvg.x_to_y(x0, v0, W, K)
    assert np.allclose(yp, [v0[0] + K * W * x0[1], v0[1] - K * W * x0[0]], rtol=0, atol=1e-15)
    xb, vb = cvg.y_to_x(y, yp, W, K)
    assert np.allclose(xb, x0, atol=1e-15) and np.allclose(vb, v0, atol=1e-15)
    # solution built from the derived y' reproduces eq. (1); from the printed one it does not
    t = np.linspace(0, 4, 9)
    _, s = cvg.solve_eq1(lambda _t: W, lambda _t: 0.0, 0.0, 4.0, list(x0) + list(v0), K, OM,
                         t_eval=t)
    good = []
    bad = []
    yp_printed = v0 - K * W * x0
    for tt in t:
        M = cvg.seg_const(cvg.q_of(W, K, OM), tt) if tt > 0 else np.eye(2)
        g = 0.5 * K * W * tt
        for ypi, store in ((yp, good), (yp_printed, bad)):
            Y = M @ np.array([y, ypi])
            store.append(cvg.rot(g) @ Y[0])
    assert np.abs(np.array(good).T - s[:2]).max() < 1e-10
    assert np.abs(np.array(bad).T - s[:2]).max() > 0.1


def test_bryan_precession_of_pattern_angle():
    """Constant W, y2 = 0: x stays along angle 2*gamma, gamma = (K/2) W t (= -0.4 W t)."""
    W = 0.9
    x0 = np.array([1.0, 0.0])
    v0 = K * W * (cvg.J @ x0)          # makes y'(0) = 0 (pure standing wave, no quadrature)
    t = np.linspace(0.0, 30.0, 3001)
    tr = cvg.propagate([0.0, 30.0], [W, W], x0, v0, K, OM, model="step", t_eval=t)
    amp = np.hypot(tr.x[0], tr.x[1])
    ok = amp > 0.2
    ang = 0.5 * np.arctan2(tr.x[1], tr.x[0])        # pattern angle mod pi/2
    expect = 0.5 * K * W * t
    d = (ang - expect + math.pi / 4) % (math.pi / 2) - math.pi / 4
    assert np.abs(d[ok]).max() < 1e-12
    assert np.allclose(tr.gamma, expect, rtol=1e-14, atol=1e-14)
    # against eq. (1) integrated directly
    _, s = cvg.solve_eq1(lambda _t: W, lambda _t: 0.0, 0.0, 30.0, list(x0) + list(v0), K, OM,
                         t_eval=t[::100])
    ang2 = 0.5 * np.arctan2(s[1], s[0])
    d2 = (ang2 - expect[::100] + math.pi / 4) % (math.pi / 2) - math.pi / 4
    ok2 = np.hypot(s[0], s[1]) > 0.2
    assert np.abs(d2[ok2]).max() < 1e-9


# regime cases (W0, W1, h): below, near, across and above the critical rate, c > 0, c < 0,
# tiny and large |c|, short and long segments
CASES = [
    (0.0, 0.39, 1.0), (0.86, 0.92, 1.0), (1.0, 1.0 + 1e-12, 1.0), (2.0, 1.0, 0.01),
    (3.0, 4.4, 2.0), (4.3, 4.6, 1.0), (WC, WC + 1e-9, 5.0), (4.0, 6.0, 1.0), (6.0, 2.0, 2.0),
    (8.0, 9.0, 0.3), (-3.0, 3.0, 4.0), (0.5, 50.0, 0.5), (1.0, 1.1, 37.0),
]


@pytest.mark.parametrize("W0,W1,h", CASES)
def test_taylor_against_mpmath(W0, W1, h):
    M = cvg.seg_matrix(K, OM, W0, W1, h, method="taylor")
    Mm = cvg.seg_matrix(K, OM, W0, W1, h, method="mp")
    # double Taylor on <= ~100 sub-steps: rounding ~ 1e-15 relative to the solution size
    assert cvg.scaled_error(M, Mm, OM) < 1e-13
    # Wronskian: det M = 1 (no first-derivative term in eq. (11))
    assert np.linalg.det(Mm) == pytest.approx(1.0, abs=1e-12 * np.abs(Mm).max() ** 2)


@pytest.mark.parametrize("W0,W1,h", [(0.0, 0.39, 1.0), (2.0, 3.0, 0.5), (6.0, 2.0, 2.0)])
def test_mpmath_oracles_agree(W0, W1, h):
    Mm = cvg.seg_mp(K, OM, W0, W1, h)
    Mp = cvg.seg_pcf(K, OM, W0, W1, h)
    assert cvg.scaled_error(Mp, Mm, OM) < 1e-14
    if h <= 1.0:   # odefun is slow on long segments
        Mo = cvg.seg_odefun(K, OM, W0, W1, h)
        assert cvg.scaled_error(Mo, Mm, OM) < 1e-14


def test_power_series_holds_near_z0_and_fails_far():
    # segment starting at rest: z in [0, 0.69], mu = -15.3: series exact to rounding
    M = cvg.seg_series(K, OM, 0.0, 1 - math.exp(-0.5), 1.0)
    Mm = cvg.seg_mp(K, OM, 0.0, 1 - math.exp(-0.5), 1.0)
    assert cvg.scaled_error(M, Mm, OM) < 1e-13
    # last segment of the paper's N = 5 grid (z0 = 4.1, mu = -112): 40 terms do not converge
    w0, w1 = 1 - math.exp(-2.0), 1 - math.exp(-2.5)
    e = cvg.scaled_error(cvg.seg_series(K, OM, w0, w1, 1.0), cvg.seg_mp(K, OM, w0, w1, 1.0), OM)
    assert e > 1.0


@pytest.mark.parametrize("W0,c", [(0.0, 0.01), (1.0, 1e-3), (2.5, -1e-6), (1.0, 1e-12),
                                  (3.0, 0.05)])
def test_darwin_in_oscillatory_region(W0, c):
    h = 1.0
    Mm = cvg.seg_mp(K, OM, W0, W0 + c * h, h)
    errs = [cvg.scaled_error(cvg.seg_darwin(K, OM, W0, W0 + c * h, h, nterms=n), Mm, OM)
            for n in range(7)]
    # WKB parameter kappa|c|w/(4 q^1.5) <= 0.003 here: 6 terms leave <= 2e-12 (measured
    # 1.8e-12 for W0 = 3, c = 0.05); 1e-11 is the bound
    assert errs[6] < 1e-11
    # every derived coefficient pair improves the expansion until rounding is reached
    for a, b in zip(errs[:-1], errs[1:]):
        assert b < a or b < 1e-14
    M = cvg.seg_darwin(K, OM, W0, W0 + c * h, h, nterms=6)
    assert np.linalg.det(M) == pytest.approx(1.0, abs=1e-11)


@pytest.mark.parametrize("W0,c,h", [(6.0, 0.01, 1.0), (6.0, -0.01, 1.0), (9.0, 0.1, 1.0),
                                    (-7.0, 0.05, 2.0), (5.0, 0.001, 3.0), (20.0, 1.0, 0.5)])
def test_darwin_above_critical_rate(W0, c, h):
    """Exponential-region continuation of the Darwin series (signs (-1)^floor(n/2))."""
    Mm = cvg.seg_mp(K, OM, W0, W0 + c * h, h)
    errs = [cvg.scaled_error(cvg.seg_darwin_exp(K, OM, W0, W0 + c * h, h, nterms=n), Mm, OM)
            for n in range(7)]
    # measured 5e-15 worst with 6 terms on these cells; 1e-13 is the bound
    assert errs[6] < 1e-13
    for a, b in zip(errs[:4], errs[1:5]):      # each of the first terms helps by >= 10x
        assert b < 0.1 * a
    with pytest.raises(ValueError):
        cvg.seg_darwin_exp(K, OM, 1.0, 2.0, 1.0)


def test_darwin_refuses_exponential_region():
    with pytest.raises(ValueError):
        cvg.seg_darwin(K, OM, 4.0, 5.0, 1.0)


@pytest.mark.parametrize("model", ["step", "step-mid", "linear"])
def test_carried_y_equals_eq1_with_impulses(model):
    """propagate (y, y', gamma carried) == DOP853 on eq. (1) segment by segment with the rate
    step impulses; non-uniform knots."""
    tk = np.array([0.0, 0.4, 1.5, 1.7, 3.0, 4.2])
    Wk = np.array([0.0, 2.0, -1.0, 3.5, 5.0, 1.0])
    t = np.linspace(0, 4.2, 43)
    x0, v0 = [1.0, 0.2], [0.0, -0.5]
    tr = cvg.propagate(tk, Wk, x0, v0, K, OM, model=model, t_eval=t)
    _, s = cvg.solve_eq1_piecewise(tk, Wk, x0 + v0, K, OM, model=model, t_eval=t)
    size = np.abs(s).max()
    assert np.abs(tr.x - s[:2]).max() < 1e-10 * size
    assert np.abs(tr.v - s[2:]).max() < 1e-10 * size


def test_restarting_in_x_drops_the_impulse():
    """Restart in x-coordinates at every knot (x' continuous) is not the B0 solution."""
    tk = np.linspace(0, 5, 6)
    Wk = cvg.paper_rate(tk)
    tr = cvg.propagate(tk, Wk, [1, 0], [0, 0], K, OM, model="step")
    _, xr = cvg.propagate_restart(tk, Wk, [1, 0], [0, 0], K, OM, model="step")
    assert np.abs(tr.x - xr).max() > 0.05


def _eps(model, N, t, ref, ic="model"):
    tk = np.linspace(0, 5, N + 1)
    tr = cvg.propagate(tk, cvg.paper_rate(tk), [1, 0], [0, 0], K, OM, model=model, t_eval=t,
                       ic=ic)
    return cvg.l2_rel(tr.x[0], ref[0], t)


def test_convergence_orders_paper_experiment():
    t = np.linspace(0, 5, 1001)
    ref = cvg.paper_reference(t)
    Ns = [10, 20, 40]
    e0 = [_eps("step", n, t, ref) for n in Ns]
    e1 = [_eps("linear", n, t, ref) for n in Ns]
    o0 = -np.polyfit(np.log(Ns), np.log(e0), 1)[0]
    o1 = -np.polyfit(np.log(Ns), np.log(e1), 1)[0]
    assert 0.9 < o0 < 1.1, e0
    assert 1.9 < o1 < 2.1, e1
    # paper's N = 5 stepwise figure 0.316 (ours 0.319 on a dense grid)
    assert _eps("step", 5, t, ref) == pytest.approx(0.319, abs=0.003)


def test_reference_solution_two_routes():
    """The smooth-rate reference: eq. (1) by DOP853 == eq. (11) by DOP853 rotated by gamma."""
    from scipy.integrate import solve_ivp

    t = np.linspace(0, 5, 501)
    ref = cvg.paper_reference(t)

    def f(tt, u):
        q = cvg.q_of(1 - math.exp(-0.5 * tt), K, OM)
        return [u[2], u[3], -q * u[0], -q * u[1]]

    s = solve_ivp(f, (0, 5), [1, 0, 0, 0], method="DOP853", t_eval=t, rtol=1e-13, atol=1e-15).y
    g = 0.5 * K * cvg.paper_rate_integral(t)
    x1 = np.cos(2 * g) * s[0] - np.sin(2 * g) * s[1]
    assert np.abs(x1 - ref[0]).max() < 1e-11


@pytest.mark.slow
def test_convergence_orders_dense():
    t = np.linspace(0, 5, 5001)
    ref = cvg.paper_reference(t)
    Ns = [5, 10, 20, 50, 100]
    e1 = [_eps("linear", n, t, ref) for n in Ns]
    o1 = -np.polyfit(np.log(Ns), np.log(e1), 1)[0]
    assert 1.95 < o1 < 2.05
    em = [_eps("step-mid", n, t, ref, ic="true") for n in Ns]
    assert 1.9 < -np.polyfit(np.log(Ns), np.log(em), 1)[0] < 2.1


def _cli(*args):
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "gyrosim", *args], capture_output=True,
                          text=True, timeout=300)


def test_cvg_table_cli():
    p = _cli("cvg-table", "--N", "5,10", "--points", "1001")
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    assert lines[1] == "N,h,step,step-mid,linear"
    row5 = lines[2].split(",")
    assert row5[0] == "5"
    assert float(row5[2]) == pytest.approx(0.3194, abs=2e-3)     # paper: 0.316
    assert float(row5[4]) == pytest.approx(0.0249, abs=5e-4)     # paper: 0.013 (see cvg.md)
    assert any(line.startswith(f"paper N=5,,{paper.EPS_N5['step']},,{paper.EPS_N5['linear']}")
               for line in lines)
    bad = _cli("cvg-table", "--N", "five")
    assert bad.returncode == 2 and "Traceback" not in bad.stderr


def test_cvg_regime_map_quick():
    from gyrosim.cvg import regime as rc

    rows, names = rc.run(quick=True, budget=120.0)
    ok = [r for r in rows if r["status"] == "ok"]
    assert len(ok) >= 80
    # the reference segment propagator holds over the whole (quick) map
    assert max(r["err"]["taylor (ref)"] for r in ok) < 1e-12
    # the power series fails somewhere and the Darwin expansion refuses the turning point
    assert max(r["err"]["series (25), 40 terms"] for r in ok
               if not math.isnan(r["err"]["series (25), 40 terms"])) > 1.0
    assert all(math.isnan(r["err"]["Darwin (26), 4 terms"]) for r in ok
               if r["regime"] in ("across", "above") and r["c"] != 0.0
               and abs(r["c"]) * r["h"] > 1e-9)
