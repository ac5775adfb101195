"""C CVG propagator (through gyrosim.cvg.c) against the independent reference gyrosim.cvg.model
and the mpmath oracle, over seeded random draws across the regime map.

Error measure: the reference's ``scaled_error`` (error of (y, y'/w) relative to the size of the
solution, see tools/docs/cvg.md section 5). Tolerances: 1e-12 in double and 1e-5 in float, as
required for one segment; whole trajectories are compared at the bounds justified below.
"""

import math

import numpy as np
import pytest

from gyrosim import binding, cvg

from gyrosim.cvg import c as cb

K = cvg.DEFAULT_K
OM = cvg.DEFAULT_OMEGA
WC = cvg.critical_rate(K, OM)
TOL = {"double": 1e-12, "float": 1e-5}
REGIME_MID = (0.5, 0.99, 1.0, 2.0)        # below, near, across (straddles Wc), above
# largest representable growth ln(max real) less a margin: double e^650, float e^80 (FLT_MAX
# = e^88.7); beyond it the C reports GK_E_OVERFLOW by design
GROWTH_CAP = {"double": 650.0, "float": 80.0}


def need(real):
    if not binding.available(real):
        pytest.skip(f"{binding.library_path(real)} not built (make / make GK_REAL=float)")


def as_real(v, real):
    """Inputs as the C build sees them (float build: rounded to binary32)."""
    return float(np.float32(v)) if real == "float" else float(v)


def draws(n, seed, max_substeps=1500, real="double"):
    """Seeded random segments over the regime map: sign of c, |c| log-uniform 1e-12..1e2 (and
    c = 0 exactly), h*w log-uniform 1e-3..1e2, mid rate at one of the regimes or uniform in
    [-3 Wc, 3 Wc]. Cells whose solution growth exceeds e^650 (not representable) or whose
    oracle would need more than max_substeps Taylor sub-steps are redrawn."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        hw = 10.0 ** rng.uniform(-3, 2)
        h = hw / OM
        c = 0.0 if rng.random() < 0.1 else \
            (1 if rng.random() < 0.5 else -1) * 10.0 ** rng.uniform(-12, 2)
        k = rng.integers(0, 5)
        mid = REGIME_MID[k] * WC if k < 4 else rng.uniform(-3, 3) * WC
        W0, W1 = mid - 0.5 * c * h, mid + 0.5 * c * h
        if W0 == W1:
            W1 = W0
        if _growth(W0, W1, h) > GROWTH_CAP[real]:
            continue
        if cvg.taylor_substeps(K, OM, W0, W1, h, target=1.0) > max_substeps:
            continue
        out.append((W0, W1, h))
    return out


def _growth(W0, W1, h):
    tau = np.linspace(0.0, h, 1001)
    q = cvg.q_of(W0 + (W1 - W0) * tau / h, K, OM)
    return float(np.trapezoid(np.sqrt(np.maximum(0.0, -q)), tau)) if hasattr(np, "trapezoid") \
        else float(np.trapz(np.sqrt(np.maximum(0.0, -q)), tau))


def oracle(W0, W1, h, real):
    k, om = as_real(K, real), as_real(OM, real)
    w0, w1, hh = as_real(W0, real), as_real(W1, real), as_real(h, real)
    if w0 == w1:
        return _const_mp(k, om, w0, hh)
    return cvg.seg_mp(k, om, w0, w1, hh, dps=40)


def _const_mp(k, om, w, h):
    import mpmath as mp

    with mp.workdps(40):
        q = mp.mpf(om) ** 2 - (1 - mp.mpf(k) ** 2) * mp.mpf(w) ** 2
    return cvg.phi_const_mp(q, h, dps=40)


def _check_draws(real, cells):
    need(real)
    worst = (0.0, None)
    for W0, W1, h in cells:
        P, method, _ = cb.phi(h, W0, W1, K, OM, real=real)
        e = cvg.scaled_error(P, oracle(W0, W1, h, real), as_real(OM, real))
        if not e <= worst[0]:
            worst = (e, (W0, W1, h, method))
    assert worst[0] <= TOL[real], f"worst {worst[0]:.3e} at W0, W1, h, method = {worst[1]}"


@pytest.mark.parametrize("real", ["double", "float"])
def test_segment_random_draws_against_mpmath(real):
    _check_draws(real, draws(40, seed=20210203, real=real))


def corner_cells(real, max_substeps):
    """Deterministic corners: c = 0, +-1e-12, +-1e-3, +-1, +-1e2; h*w = 1e-3, 1, 100; every
    regime; representable cells whose oracle needs at most max_substeps sub-steps."""
    cells = []
    for f in REGIME_MID:
        for hw in (1e-3, 1.0, 100.0):
            h = hw / OM
            for c in (0.0, 1e-12, -1e-12, 1e-3, -1e-3, 1.0, -1.0, 100.0, -100.0):
                W0, W1 = f * WC - 0.5 * c * h, f * WC + 0.5 * c * h
                if _growth(W0, W1, h) > GROWTH_CAP[real]:
                    continue
                if cvg.taylor_substeps(K, OM, W0, W1, h, target=1.0) > max_substeps:
                    continue
                cells.append((W0, W1, h))
    return cells


@pytest.mark.parametrize("real", ["double", "float"])
def test_segment_regime_grid_corners_against_mpmath(real):
    cells = corner_cells(real, 150)     # the long-oracle corners are in the slow test
    assert len(cells) >= 85
    _check_draws(real, cells)


@pytest.mark.slow
@pytest.mark.parametrize("real", ["double", "float"])
def test_segment_regime_grid_all_corners_against_mpmath(real):
    _check_draws(real, corner_cells(real, 5000))


@pytest.mark.slow
@pytest.mark.parametrize("real", ["double", "float"])
def test_segment_many_random_draws_against_mpmath(real):
    _check_draws(real, draws(400, seed=7, max_substeps=3000, real=real))


def test_segment_reference_and_c_agree_with_each_other():
    """C vs the double reference (sub-stepped Taylor; its own error <= 3.1e-13, docs sec. 7)."""
    need("double")
    for W0, W1, h in draws(150, seed=99, max_substeps=800):
        P, _, _ = cb.phi(h, W0, W1, K, OM)
        M = cvg.seg_matrix(K, OM, W0, W1, h) if W0 != W1 else cvg.seg_const(cvg.q_of(W0), h)
        assert cvg.scaled_error(P, M, OM) < 1e-12, (W0, W1, h)


def _random_knots(rng, n):
    dt = rng.uniform(0.05, 1.5, n)
    t = np.concatenate([[0.0], np.cumsum(dt)])
    w = rng.uniform(-1.2 * WC, 1.2 * WC, n + 1)
    return t, w


@pytest.mark.parametrize("model", ["step", "step-mid", "linear"])
def test_trajectory_against_reference(model):
    """Whole B0/B1 trajectories (x, x' at the knots, value after a jump) on random non-uniform
    knots through both regimes (rates up to 1.2 Wc, segments 0.05..1.5 long, so the reference's
    own error is ~1e-15 per segment). Bound: the required 1e-12 of the solution size
    (measured 8e-15 worst)."""
    need("double")
    rng = np.random.default_rng({"step": 1, "step-mid": 2, "linear": 3}[model])
    for _ in range(5):
        t, w = _random_knots(rng, 20)
        x0 = rng.uniform(-1, 1, 4)
        c = cb.propagate(t, w, x0, K, OM, method=model)
        r = cvg.propagate(t, w, x0[:2], x0[2:], K, OM, model=model)
        ref = np.vstack([r.x, r.v]).T
        size = np.abs(ref).max()
        assert np.abs(c - ref).max() <= 1e-12 * size


@pytest.mark.parametrize("model", ["step", "linear"])
def test_trajectory_inside_segments_against_eq1_dop853(model):
    """Evaluation inside segments (no extra propagation) vs DOP853 on eq. (1) with the knot
    impulses (DOP853 at rtol 1e-13; measured 1.7e-13 of the solution size; bound 1e-10 leaves
    room for the oracle's own error)."""
    need("double")
    rng = np.random.default_rng(11)
    t, w = _random_knots(rng, 8)
    t_out = np.sort(rng.uniform(t[0], t[-1], 60))
    x0 = [1.0, 0.0, 0.0, 0.0]
    c = cb.propagate(t, w, x0, K, OM, method=model, t_out=t_out)
    _, s = cvg.solve_eq1_piecewise(t, w, x0, K, OM, model=model, t_eval=t_out)
    assert np.abs(c - s.T).max() <= 1e-10 * np.abs(s).max()


def test_paper_table_through_c():
    """The Section 5 eps values computed with the C propagator equal the reference's."""
    need("double")
    tt = np.linspace(0, 5, 2001)
    ref = cvg.paper_reference(tt)[0]
    for model in ("step", "step-mid", "linear"):
        for N in (5, 20):
            tk = np.linspace(0, 5, N + 1)
            wk = cvg.paper_rate(tk)
            xc = cb.propagate(tk, wk, (1, 0, 0, 0), K, OM, method=model, t_out=tt)[:, 0]
            xr = cvg.propagate(tk, wk, [1, 0], [0, 0], K, OM, model=model, t_eval=tt).x[0]
            assert np.abs(xc - xr).max() < 1e-12
            assert cvg.l2_rel(xc, ref, tt) == pytest.approx(cvg.l2_rel(xr, ref, tt), rel=1e-9)


def test_rotating_state_and_bryan_phase():
    """C's rotating-frame state (y, y', gamma) equals the reference's after B1 segments."""
    need("double")
    rng = np.random.default_rng(5)
    t, w = _random_knots(rng, 10)
    x0 = np.array([0.7, -0.2, 0.3, 0.1])
    inst = cb.Cvg(K, OM).set_state(t[0], x0, w[0])
    for j in range(10):
        inst.step_linear(t[j + 1] - t[j], w[j], w[j + 1])
    y1, y2, y1p, y2p, g = inst.rotating()
    r = cvg.propagate(t, w, x0[:2], x0[2:], K, OM, model="linear")
    kn = r.knots[:, -1]
    assert g == pytest.approx(kn[4], rel=1e-13, abs=1e-13)
    size = np.abs(r.knots[:4]).max()
    assert np.abs(np.array([y1, y2, y1p, y2p]) - kn[:4]).max() < 1e-12 * 10 * size


@pytest.mark.parametrize("real", ["double", "float"])
def test_c_float_double_trajectory_paper(real):
    """Paper experiment, N = 50 B1, x1 at the knots: double to 1e-12, float to 1e-5 of the
    solution size (50 segments of float rounding, each <= ~1e-6: bound 1e-5 holds with margin
    only if the C keeps the per-segment error near the float epsilon)."""
    need(real)
    tk = np.linspace(0, 5, 51)
    wk = cvg.paper_rate(tk)
    c = cb.propagate(tk, wk, (1, 0, 0, 0), K, OM, method="linear", real=real)
    r = cvg.propagate(tk, wk, [1, 0], [0, 0], K, OM, model="linear")
    ref = np.vstack([r.x, r.v]).T
    tol = 1e-12 if real == "double" else 1e-5
    assert np.abs(c - ref).max() <= tol * np.abs(ref).max()


@pytest.mark.parametrize("real", ["double", "float"])
def test_config_only_init_set_state_reset(real):
    """gk_cvg_init takes the configuration only (x = 0, t = 0); the initial condition is
    gk_cvg_set_state; gk_cvg_reset returns to the post-init state; a bad configuration is
    GK_E_CONFIG, a NaN initial state GK_E_INVALID (statuses from the header's enum)."""
    need(real)
    ffi, lib = binding.load(real)
    c = cb.Cvg(K, OM, real=real)
    assert list(c.get()) == [0.0, 0.0, 0.0, 0.0] and c.time() == 0.0
    assert c.rotating()[4] == 0.0
    x0 = (0.7, -0.2, 0.3, 0.1)
    c.set_state(2.0, x0, 0.5)
    assert c.time() == 2.0
    assert np.allclose(c.get(), x0, rtol=0, atol=1e-7)
    c.step(0.25, 0.5)
    c.reset()
    assert list(c.get()) == [0.0, 0.0, 0.0, 0.0] and c.time() == 0.0
    with pytest.raises(binding.GkError) as e:
        cb.Cvg(1.5, OM, real=real)
    assert e.value.status == lib.GK_E_CONFIG
    with pytest.raises(binding.GkError) as e:
        cb.Cvg(K, float("nan"), real=real)
    assert e.value.status == lib.GK_E_CONFIG
    with pytest.raises(binding.GkError) as e:
        c.set_state(0.0, (float("nan"), 0, 0, 0), 0.0)
    assert e.value.status == lib.GK_E_INVALID


@pytest.mark.parametrize("real", ["double", "float"])
def test_wave_of_large_state_finite(real):
    """Lynch's parameters of a large finite state: amp = |x1| (pure displacement), not +Inf;
    a state whose E truly overflows is GK_E_OVERFLOW."""
    need(real)
    _, lib = binding.load(real)
    big = math.sqrt(0.75 * (1.7976931348623157e308 if real == "double" else 3.4028234e38))
    big = as_real(big, real)
    w = cb.wave_of((big, 0.0, 0.0, 0.0), 1.0, real=real)
    assert math.isfinite(w["amp"]) and w["amp"] == pytest.approx(big, rel=1e-6)
    assert w["theta"] == 0.0
    huge = 1.7976931348623157e308 if real == "double" else 3.4e38
    with pytest.raises(binding.GkError) as e:
        cb.wave_of((huge, 0.0, 0.0, 0.0), 1.0, real=real)
    assert e.value.status == lib.GK_E_OVERFLOW
