"""C FM estimator (lib/fm.c through gyrosim.fm.c) against the reference model gyrosim.fm, and the
`gyrokit fm` CLI."""

import math
import subprocess

import numpy as np
import pytest

from gkpaths import CLI
from gyrosim import binding
from gyrosim.fm import FMModel, rate_from_freqs_ref
from gyrosim.fm.model import freqs_nl_pair
from gyrosim.fm.c import Fm

REALS = [r for r in ("double", "float") if binding.available(r)]
pytestmark = pytest.mark.skipif(not REALS, reason="C library not built")

# status values from the header (gk_common.h), never written here
_ST = binding.status_codes(REALS[0]) if REALS else {}
GK_OK, GK_W_DEAD_ZONE = _ST.get("GK_OK"), _ST.get("GK_W_DEAD_ZONE")
GK_E_CONFIG, GK_E_CRITICAL = _ST.get("GK_E_CONFIG"), _ST.get("GK_E_CRITICAL")
GK_E_NO_SOLUTION, GK_E_RANGE = _ST.get("GK_E_NO_SOLUTION"), _ST.get("GK_E_RANGE")
GK_E_NOT_INIT, GK_E_ALIAS = _ST.get("GK_E_NOT_INIT"), _ST.get("GK_E_ALIAS")

MATCHED = dict(omega1=65650.0, omega2=65650.0, c1=1.99998, c2=-0.99, c3=1.99998, c4=-0.99)
MISMATCHED = dict(omega1=65650.0, omega2=63700.0, c1=1.99, c2=-0.98, c3=1.97, c4=-1.01)
EPS = {"double": 2.220446049250313e-16, "float": 1.1920929e-07}


def to_real(x, real):
    return float(np.float32(x)) if real == "float" else float(x)


def model(cfg, real):
    cfg = {k: v for k, v in cfg.items() if k != "meta"}
    """Reference model of the coefficients as the C build stores them (float rounding)."""
    return FMModel.from_dict({k: to_real(v, real) for k, v in cfg.items()})


@pytest.mark.parametrize("real", REALS)
@pytest.mark.parametrize("cfg", [MATCHED, MISMATCHED], ids=["matched", "mismatched"])
def test_forward_vs_reference_and_eigenvalues(real, cfg):
    c = Fm(cfg, real)
    assert c.init_status == GK_OK
    m = model(cfg, real)
    wc = m.critical_rate()
    for W in wc * np.geomspace(1e-7, 0.999, 40):
        W = to_real(W, real)
        st, lo, hi = c.forward(W)
        assert st == GK_OK
        rlo, rhi = (float(v) for v in m.freqs_mp(W))
        # a few ulps of the real type (sqrt/divide chain), times the condition number of
        # wn1 near the critical point, where k = w^2 + c2 W^2 -> 0 cancels (inherent)
        cond = max(m.omega1 ** 2 / m.k1(W), m.omega2 ** 2 / m.k2(W))
        assert lo == pytest.approx(rlo, rel=8 * EPS[real] * cond)
        assert hi == pytest.approx(rhi, rel=8 * EPS[real])
        if W > 1e-3 * wc:
            e = m.eig_freqs(W)  # numerical eigenvalues of eq. (41), float64
            assert lo == pytest.approx(e[0], rel=(8 * EPS[real] + 1e-13) * cond)
            assert hi == pytest.approx(e[1], rel=8 * EPS[real] + 1e-13)


@pytest.mark.parametrize("real", REALS)
@pytest.mark.parametrize("cfg", [MATCHED, MISMATCHED], ids=["matched", "mismatched"])
def test_split_and_sensitivity_vs_reference(real, cfg):
    c = Fm(cfg, real)
    m = model(cfg, real)
    wc = m.critical_rate()
    for W in wc * np.geomspace(1e-9, 0.99, 30):
        W = to_real(W, real)
        st, s, sens = c.split(W)
        assert st == GK_OK
        # cancellation-free split: a few ulps even at W = 1e-9 Wc
        assert s == pytest.approx(float(m.split_mp(W)), rel=16 * EPS[real])
        if W > 1e-4 * wc:
            assert sens == pytest.approx(float(m.sensitivity_mp(W)), rel=64 * EPS[real])


@pytest.mark.parametrize("real", REALS)
def test_matched_split_is_c1_rate(real):
    c = Fm(MATCHED, real)
    c1 = to_real(MATCHED["c1"], real)
    for W in np.geomspace(1e-6, 6.5e4, 25):
        W = to_real(W, real)
        st, s, sens = c.split(W)
        assert st == GK_OK
        assert s == pytest.approx(c1 * W, rel=16 * EPS[real])
        assert sens == pytest.approx(c1, rel=16 * EPS[real])


@pytest.mark.parametrize("real", REALS)
@pytest.mark.parametrize("cfg", [MATCHED, MISMATCHED], ids=["matched", "mismatched"])
def test_round_trip_over_dynamic_range(real, cfg):
    # reference frequencies (60 digits, rounded to the real type) -> C inverse. Error floor:
    # the rounding of the two frequencies, ~2 ulp(w0)/(c1 W): <= 1e-12 (double) from
    # W = 2e-3 Wc and <= 1e-5 (float) from 3e-2 Wc.
    c = Fm(cfg, real)
    m = model(cfg, real)
    wc = m.critical_rate()
    w_lo, tol = (2e-3, 1e-12) if real == "double" else (3e-2, 1e-5)
    for W in wc * np.geomspace(w_lo, 0.95, 40):
        W = to_real(W, real)
        lo, hi = (to_real(float(v), real) for v in m.freqs_mp(W))
        st, est, sens = c.rate_from_freqs(hi, lo)
        if cfg is MISMATCHED and st == GK_W_DEAD_ZONE:
            continue
        assert st == GK_OK, (W, st)
        assert est == pytest.approx(W, rel=tol)


def test_inverse_vs_reference_root_finding():
    # an independent inverse (mpmath root of split(W) = s) agrees with the closed form
    c = Fm(MISMATCHED, "double")
    m = model(MISMATCHED, "double")
    for W in [800.0, 3000.0, 20000.0, 55000.0]:
        lo, hi = (float(v) for v in m.freqs_mp(W))
        st, est, _ = c.rate_from_freqs(lo, hi)
        assert st in (GK_OK, GK_W_DEAD_ZONE)
        ref = rate_from_freqs_ref(m, lo, hi)
        # both see the same double inputs; the dead-zone points amplify the input rounding
        assert est == pytest.approx(ref, rel=1e-9)


@pytest.mark.parametrize("real", REALS)
def test_dead_zone_status_follows_reference_sensitivity(real):
    c = Fm(MISMATCHED, real)
    m = model(MISMATCHED, real)
    thr = 0.5 * math.sqrt(m.c1 * m.c3)
    n_dz = n_ok = 0
    for W in np.geomspace(20.0, 2e4, 60):
        sref = float(m.sensitivity_mp(W))
        if abs(sref / thr - 1) < 1e-3:
            continue  # too close to the boundary for the float build
        lo, hi = (to_real(float(v), real) for v in m.freqs_mp(W))
        st, est, sens = c.rate_from_freqs(lo, hi)
        if sref < thr:
            assert st == GK_W_DEAD_ZONE
            n_dz += 1
        else:
            assert st == GK_OK
            n_ok += 1
    assert n_dz > 5 and n_ok > 5


@pytest.mark.parametrize("real", REALS)
def test_critical_point(real):
    c = Fm(MATCHED, real)
    m = model(MATCHED, real)
    st, wc = c.critical_rate()
    assert st == GK_OK and wc == pytest.approx(m.critical_rate(), rel=4 * EPS[real])
    assert c.forward(wc * (1 + 1e-5))[0] == GK_E_CRITICAL
    # beyond the critical point the (gyroscopically stabilised) frequencies exist, but the
    # estimator must not return a rate for them
    for f in (1.01, 1.3, 2.0):
        e = m.eig_freqs(f * m.critical_rate())
        st, est, _ = c.rate_from_freqs(to_real(e[0], real), to_real(e[1], real))
        assert st == GK_E_CRITICAL


@pytest.mark.parametrize("real", REALS)
def test_never_ok_for_inconsistent_measurements(real):
    # random pairs of frequencies: an OK/dead-zone answer must reproduce both measured
    # frequencies through the reference forward model; anything else must be an error
    rng = np.random.default_rng(5)
    c = Fm(MISMATCHED, real)
    m = model(MISMATCHED, real)
    n_ok = 0
    pairs = list(rng.uniform(3e4, 1.2e5, size=(300, 2)))
    for W in rng.uniform(0, 6e4, 100):  # plus consistent pairs, perturbed or not
        lo, hi = (float(v) for v in m.freqs_mp(W))
        pairs.append((lo, hi))
        pairs.append((lo * (1 + 1e-4), hi))
    for wa, wb in pairs:
        wa, wb = to_real(wa, real), to_real(wb, real)
        st, est, _ = c.rate_from_freqs(wa, wb)
        if st >= 0:
            n_ok += 1
            lo, hi = (float(v) for v in m.freqs_mp(est))
            tol = 200 * EPS[real] * max(wa, wb)
            assert abs(lo - min(wa, wb)) < tol + (1e-9 * max(wa, wb) if st == GK_W_DEAD_ZONE else 0)
            assert abs(hi - max(wa, wb)) < tol + (1e-9 * max(wa, wb) if st == GK_W_DEAD_ZONE else 0)
        else:
            assert st in (GK_E_NO_SOLUTION, GK_E_CRITICAL)
    assert n_ok >= 90


@pytest.mark.parametrize("real", REALS)
def test_amplitude_correction_recovers_linear_sensitivity(real):
    # reference amplitude-dependent frequencies of the coupled pair (gyrosim.fm.model,
    # generic complex multiple scales) for a softening device, both modes excited
    cfg = dict(MATCHED, c21=-1.2e9, c31=-2.0e9, c22=-1.1e9, c32=-1.9e9)
    m = model(cfg, real)
    c = Fm(cfg, real)
    rl, rh = 0.2, 0.15
    tol = 1e-9 if real == "double" else 5e-5
    for W in [2000.0, 8000.0, 12000.0, 40000.0]:
        wl, wh = freqs_nl_pair(m, W, rl, rh)
        wl, wh = to_real(wl, real), to_real(wh, real)
        # uncorrected: the split reads a wrong rate
        st0, s0, _ = c.rate_from_split(wh - wl)
        assert st0 == GK_OK and abs(s0 / W - 1) > 1e-3
        st, est, sens = c.rate_from_freqs_nl(wh, wl, rl, rh)
        assert st == GK_OK
        assert est == pytest.approx(W, rel=tol)
        assert sens == pytest.approx(float(m.sensitivity_mp(W)), rel=tol)


@pytest.mark.parametrize("real", REALS)
@pytest.mark.parametrize("which", ["matched", "mismatched", "mismatched_rev", "beam"])
def test_forward_nl_matches_reference_backbone(real, which):
    # C (real-arithmetic reduction) vs the reference (complex linear algebra) over the rate
    # range, every coefficient on, unequal amplitudes
    from gyrosim.fm import beam
    cfgs = {"matched": dict(MATCHED, c21=-1.2e9, c31=-2.0e9, c22=-1.1e9, c32=-1.9e9),
            "mismatched": dict(MISMATCHED, c21=0.8e9, c31=-1.0e9, c22=-0.5e9, c32=0.4e9),
            "mismatched_rev": dict(MISMATCHED, omega1=MISMATCHED["omega2"],
                                   omega2=MISMATCHED["omega1"], c21=0.8e9, c31=-1.0e9,
                                   c22=-0.5e9, c32=0.4e9),
            "beam": beam.estimator_config(beam.BeamParams(), V_w=1.0, V_v=1.0)}
    cfg = cfgs[which]
    m = model(cfg, real)
    c = Fm(cfg, real)
    wc = m.critical_rate()
    tol = 1e-9 if real == "double" else 2e-3
    for f in (1e-6, 1e-3, 0.05, 0.2, 0.45):
        W = f * wc
        wl, wh = (float(v) for v in m.freqs_mp(W))
        rl, rh = freqs_nl_pair(m, W, 0.15, 0.1)
        st, a, b = c.forward_nl(W, 0.15, 0.1)
        assert st == GK_OK, (W, st)
        # relative to the reference shifts, plus the rounding of the frequency itself
        # (float: a few ulps of 6e-8)
        rnd = 2.5e-7 if real == "float" else 4e-16
        assert abs(a - rl) <= tol * abs(rl - wl) + rnd * wl, (W, a, rl)
        assert abs(b - rh) <= tol * abs(rh - wh) + rnd * wh, (W, b, rh)


@pytest.mark.parametrize("real", REALS)
def test_bad_config_rejected_with_config(real):
    # every rejected configuration field is GK_E_CONFIG, NaN/Inf included
    for bad in (dict(MATCHED, omega1=0.0), dict(MATCHED, c3=-1.0), dict(MATCHED, c2=float("nan")),
                dict(MATCHED, c31=float("inf")), dict(MATCHED, c1=0.0),
                dict(MATCHED, dead_zone_ratio=1.5), dict(MATCHED, freq_tol=-1.0)):
        assert Fm(bad, real).init_status == GK_E_CONFIG, bad


@pytest.mark.parametrize("real", REALS)
def test_runtime_statuses_and_reset(real):
    c = Fm(MISMATCHED, real, check=True)
    assert c.reset() == GK_OK
    for wa, wb in ((0.0, 65650.0), (-1.0, 65650.0), (65650.0, 0.0)):
        assert c.rate_from_freqs(wa, wb)[0] == GK_E_RANGE
    assert c.rate_from_freqs_nl(63000.0, 66000.0, -1.0)[0] == GK_E_RANGE
    assert c.rate_from_freqs_nl(63000.0, 66000.0, 0.1, -1.0)[0] == GK_E_RANGE
    # a corrupted instance: valid magic, a field that failed init's checks
    c.inst.scale = 0.0
    assert c.forward(10.0)[0] == GK_E_NOT_INIT
    assert c.reset() == GK_E_NOT_INIT


@pytest.mark.parametrize("real", REALS)
def test_init_config_inside_instance_is_alias(real):
    from gyrosim import binding as b
    ffi, lib = b.load(real)
    inst = ffi.new("gk_fm *")
    before = bytes(ffi.buffer(inst))
    inside = ffi.cast("gk_fm_config *", inst)
    assert lib.gk_fm_init(inst, inside) == GK_E_ALIAS
    assert bytes(ffi.buffer(inst)) == before


# the float estimator accepted this equal pair with a rate whose model pair is 11-18 % away
ISSUE_EQUAL_PAIR = dict(omega1=53247.6367, omega2=3320.7373, c1=0.0100637656, c2=-53.4887657,
                        c3=0.140315667, c4=0.215829596)


@pytest.mark.parametrize("real", REALS)
def test_equal_pair_without_model_rate_is_no_solution(real):
    c = Fm(ISSUE_EQUAL_PAIR, real, check=True)
    m = model(ISSUE_EQUAL_PAIR, real)
    # reference: the smallest split below the critical rate is far from 0
    W = np.linspace(0.0, m.critical_rate() * (1 - 1e-9), 4001)
    smin = min(float(m.split_mp(w, dps=30)) for w in W[::10])
    assert smin > 100.0
    assert c.rate_from_freqs(4129.97314, 4129.97314)[0] == GK_E_NO_SOLUTION


@pytest.mark.parametrize("real", REALS)
def test_perturbed_pairs_accepted_only_near_the_model(real):
    # random valid models near veering and critical points, perturbed model pairs: an accepted
    # pair lies within 2 freq_tol + 1e-3 hi (float) / 1e-6 hi (double) of the reference model
    # pair at the returned rate (fm.h consistency contract; measured worst 3.8e-4 in float)
    rng = np.random.default_rng(17)
    allow = 1e-3 if real == "float" else 1e-6
    n_acc = 0
    for _ in range(150):
        w1 = 10 ** rng.uniform(2, 5)
        cfg = dict(omega1=w1, omega2=w1 * 10 ** rng.uniform(-1.2, 1.2), c1=10 ** rng.uniform(-2, 1),
                   c3=10 ** rng.uniform(-2, 1), c2=rng.uniform(-60, 60), c4=rng.uniform(-2, 2))
        c = Fm(cfg, real)
        if c.init_status != GK_OK:
            continue
        m = model(cfg, real)
        wc = m.critical_rate()
        wmax = 0.999 * wc if math.isfinite(wc) else 3 * max(cfg["omega1"], cfg["omega2"])
        for _ in range(20):
            lo, hi = (float(v) for v in m.freqs_mp(rng.uniform(0, wmax), dps=30))
            if rng.uniform() < 0.3:
                lo = hi = (lo if rng.uniform() < 0.5 else hi) * (1 + 0.1 * (rng.uniform() - 0.5))
            else:
                lo *= 1 + 10 ** rng.uniform(-6, -1) * rng.choice((-1, 1))
                hi *= 1 + 10 ** rng.uniform(-6, -1) * rng.choice((-1, 1))
            wa, wb = to_real(lo, real), to_real(hi, real)
            st, est, _ = c.rate_from_freqs(wa, wb)
            if st >= 0:
                n_acc += 1
                ml, mh = (float(v) for v in m.freqs_mp(est, dps=30))
                err = max(abs(ml - min(wa, wb)), abs(mh - max(wa, wb))) / max(wa, wb)
                assert err <= allow, (cfg, wa, wb, est, err)
    assert n_acc > 0 or real == "double"


# ---- CLI -----------------------------------------------------------------------------------

ARGS = ["--omega1", "65650", "--omega2", "63700", "--c1", "1.99", "--c2", "-0.98",
        "--c3", "1.97", "--c4", "-1.01"]


def cli(real, *args, stdin=None):
    return subprocess.run([str(CLI[real]), "fm", *ARGS, *args], capture_output=True, text=True,
                          input=stdin, timeout=30)


@pytest.mark.parametrize("real", [r for r in REALS if CLI[r].exists()])
def test_cli_rate_freqs_split(real):
    m = model(MISMATCHED, real)
    p = cli(real, "--rate", "5000")
    assert p.returncode == 0
    lo, hi = (float(x) for x in p.stdout.strip().split(","))
    rlo, rhi = (float(v) for v in m.freqs_mp(5000.0))
    assert lo == pytest.approx(rlo, rel=8 * EPS[real]) and hi == pytest.approx(rhi, rel=8 * EPS[real])
    p = cli(real, "--freqs", f"{rhi!r},{rlo!r}")
    assert p.returncode == 0
    w, sens, status = p.stdout.strip().split(",")
    assert status == "ok" and float(w) == pytest.approx(5000.0, rel=1e-10 if real == "double" else 1e-4)
    assert float(sens) == pytest.approx(float(m.sensitivity_mp(5000.0)), rel=1e-6)
    p = cli(real, "--split", repr(-(rhi - rlo)))
    assert p.returncode == 0
    assert float(p.stdout.split(",")[0]) == pytest.approx(-5000.0, rel=1e-10 if real == "double" else 1e-4)


def test_cli_batch_one_line_each():
    m = model(MISMATCHED, "double")
    rates = [100.0, 5000.0, 30000.0]
    p = cli("double", "--rate", "--batch", stdin="".join(f"{w}\n" for w in rates))
    assert p.returncode == 0
    lines = p.stdout.strip().splitlines()
    assert len(lines) == 3
    for w, line in zip(rates, lines):
        assert float(line.split(",")[1]) == pytest.approx(float(m.freqs_mp(w)[1]), rel=1e-15)
    pairs = "\n".join(",".join(repr(float(v)) for v in m.freqs_mp(w)) for w in rates) + "\n"
    p = cli("double", "--batch", "--freqs", stdin=pairs + "64000,65000\nfoo\n")
    assert p.returncode == 3
    lines = p.stdout.strip().splitlines()
    assert len(lines) == 5
    assert lines[0].endswith(",dead_zone") and lines[1].endswith(",ok")
    assert lines[3] == "nan,nan,no_solution" and lines[4] == "nan,nan,invalid"
    assert "line 4" in p.stderr and "line 5" in p.stderr


def test_cli_errors():
    assert cli("double").returncode == 2
    assert cli("double", "--rate").returncode == 2
    assert cli("double", "--rate", "1", "--split", "2").returncode == 2
    assert cli("double", "--rate", "abc").returncode == 3
    p = cli("double", "--rate", "1e6")
    assert p.returncode == 3 and "critical" in p.stderr
    p = cli("double", "--freqs", "64000,65000")
    assert p.returncode == 3 and p.stdout.strip() == "nan,nan,no_solution"
    p = subprocess.run([str(CLI["double"]), "fm", "--omega1", "1"], capture_output=True,
                       text=True, timeout=30)
    assert p.returncode == 2 and "--omega2" in p.stderr


def test_cli_amplitude_correction():
    cfg = dict(MISMATCHED, c21=-1.2e9, c31=-2.0e9)
    m = model(cfg, "double")
    wl, wh = freqs_nl_pair(m, 8000.0, 0.3, 0.3)
    p = cli("double", "--c21", "-1.2e9", "--c31", "-2.0e9", "--gamma", "0.3", "--freqs",
            f"{wl!r},{wh!r}")
    assert p.returncode == 0, p.stderr
    w, sens, status = p.stdout.strip().split(",")
    assert status == "ok" and float(w) == pytest.approx(8000.0, rel=1e-9)
    assert float(sens) == pytest.approx(float(m.sensitivity_mp(8000.0)), rel=1e-9)
    assert cli("double", "--gamma", "-1", "--freqs", "1,2").returncode == 2
    assert cli("double", "--gamma", "0.3", "--rate", "1").returncode == 2
