"""C TFG demodulator and capacitance inverse (lib/tfg_*.c through ctypes) against the reference
gyrosim.tfg, and the `gyrokit tfg-demod` CLI.

Filter definitions. The reference demodulator (gyrosim.tfg.reference_demod) low-pass-filters at
the input rate and keeps every D-th sample. The C demodulator integrates-and-dumps over D samples
and runs the Butterworth at fs/D with the corner raised to cancel the boxcar droop at the cutoff
(tools/docs/tfg-demod.md). So:

* decim = 1: both are the same transfer function (bilinear Butterworth at fs): compared sample
  for sample.
* decim > 1: the C output is compared sample for sample with `box_bw_model` below, a numpy/scipy
  implementation of the C's documented definition (mixing, boxcar mean, scipy butter/sosfilt at
  fs/D with the compensated corner); and with the reference on settled and slowly varying
  signals, with a tolerance from the difference of the two designed responses.
"""

import math
import shutil
import subprocess

import numpy as np
import pytest
import scipy.signal

from gkpaths import CLI, ROOT
from gyrosim import binding
from gyrosim import tfg
from gyrosim.tfg.c import (CCap, CDemod, GkError, c_cap_forward, c_cap_gain, c_cap_invert,
                           c_cap_linearize, c_cap_status, c_demod)

_ST = binding.status_codes("double")  # the header's values (the same in both real types)
GK_OK, GK_E_CONFIG, GK_E_INVALID = _ST["GK_OK"], _ST["GK_E_CONFIG"], _ST["GK_E_INVALID"]
GK_W_NOT_SETTLED = _ST["GK_W_NOT_SETTLED"]

REALS = [r for r in ("double", "float") if binding.available(r)]
pytestmark = pytest.mark.skipif(not REALS, reason="C library not built")

# Arithmetic floor of the C demodulator relative to the input amplitude: double ~1e-12 (the
# reference's direct-form sosfilt at fc/fs = 5e-4 loses ~eps/(2 pi fc/fs)^2 ~ 2e-11 itself),
# float ~2e-5 (NCO rotator error between re-seeds, 64 samples x ~3 eps, plus rounding of the
# input to float). Tolerances below are 5x these.
FLOOR = {"double": 1e-10, "float": 1e-4}

# The library is built with the default GK_TFG_MAX_ORDER = 4 (instance size budget); orders 5..8
# need -DGK_TFG_MAX_ORDER=8. For those cases the tests build the demodulator sources into a
# private shared library with that option, with its headers preprocessed beside it, and pass
# its path to the binding (lib_path).
DEFAULT_MAX_ORDER = 4


@pytest.fixture(scope="module")
def wide_libs(tmp_path_factory):
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        pytest.skip("no C compiler for the GK_TFG_MAX_ORDER=8 build")
    out = {}
    d = tmp_path_factory.mktemp("tfg_max8")
    for real in REALS:
        sub = d / real
        sub.mkdir()
        so = sub / "libgyrokit_tfg8.so"
        flags = ["-DGK_REAL_FLOAT"] if real == "float" else []
        subprocess.run([cc, "-std=c99", "-O2", "-shared", "-fPIC", "-DGK_TFG_MAX_ORDER=8", *flags,
                        "-I", str(ROOT / "include"), "-I", str(ROOT / "lib"),
                        str(ROOT / "lib/tfg_demod.c"), str(ROOT / "lib/tfg_cap.c"),
                        str(ROOT / "lib/gk_common.c"), "-lm", "-o", str(so)],
                       check=True, capture_output=True, timeout=120)
        # the headers of that build, preprocessed as make does for the default one (the
        # binding reads the layout of gk_tfg_demod, which depends on GK_TFG_MAX_ORDER, there)
        sysinc = sub / "sys"
        sysinc.mkdir()
        (sysinc / "stdint.h").write_text("")
        (sysinc / "stddef.h").write_text("")
        cdef = subprocess.run([cc, "-E", "-P", "-dD", "-nostdinc", "-I", str(sysinc), "-I",
                               str(ROOT / "include"), "-DGK_TFG_MAX_ORDER=8", *flags,
                               str(ROOT / "include/gyrokit/gyrokit.h")],
                              check=True, capture_output=True, text=True, timeout=60).stdout
        (sub / "gyrokit.cdef").write_text(cdef)
        out[real] = so
    return out


@pytest.fixture
def order_lib(wide_libs):
    """order_lib(real, order): the library path to use (None: the default build)."""
    return lambda real, order: wide_libs[real] if order > DEFAULT_MAX_ORDER else None


@pytest.mark.parametrize("real", REALS)
def test_orders_above_compiled_maximum_rejected(real):
    for order in range(DEFAULT_MAX_ORDER + 1, 9):
        assert CDemod(1e6, 10e3, 0.0, 100.0, order, 10, 1.0, real).init_status == GK_E_CONFIG
    assert CDemod(1e6, 10e3, 0.0, 100.0, 9, 10, 1.0, real).init_status == GK_E_CONFIG


def box_bw_model(x, fs, f0, phase_rad, cutoff_hz, order, decim, scale):
    """The C demodulator's definition, written independently with numpy/scipy."""
    x = np.asarray(x, dtype=np.float64)
    n = np.arange(x.size)
    th = tfg.reference_phase(n, fs, f0, phase_rad)
    p, q = 2 * x * np.cos(th), 2 * x * np.sin(th)
    m = x.size // decim
    pb = p[: m * decim].reshape(m, decim).mean(axis=1)
    qb = q[: m * decim].reshape(m, decim).mean(axis=1)
    fout = fs / decim
    fc = cutoff_hz
    if decim > 1:
        b = math.sin(math.pi * cutoff_hz * decim / fs) / (decim * math.sin(math.pi * cutoff_hz / fs))
        g = math.tan(math.pi * cutoff_hz / fout) * (2 * b * b - 1) ** (-1.0 / (2 * order))
        fc = math.atan(g) * fout / math.pi
    sos = scipy.signal.butter(order, fc, btype="low", fs=fout, output="sos")
    return scale * scipy.signal.sosfilt(sos, pb), scale * scipy.signal.sosfilt(sos, qb)


def make_signal(fs, f0, n, seed=1):
    """Carrier with a slowly varying rate (A(t)), constant quadrature, an out-of-band tone and
    white noise: exercises pass band, transition and stop band at once."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / fs
    th = 2 * np.pi * np.mod(np.arange(n) * (f0 / fs), 1.0)
    A = 0.5 + 0.3 * np.sin(2 * np.pi * 7.0 * t)
    B = -0.8
    tone = 0.2 * np.cos(2 * np.pi * (f0 + 450.0) * t)
    return A * np.cos(th + 0.4) + B * np.sin(th + 0.4) + tone + 0.05 * rng.standard_normal(n)


def to_real(x, real):
    return np.asarray(x, dtype=np.float32 if real == "float" else np.float64).astype(np.float64)


@pytest.mark.parametrize("real", REALS)
@pytest.mark.parametrize("order", [1, 4, 7])
def test_decim1_equals_reference(real, order, order_lib):
    lib_path = order_lib(real, order)
    fs, f0 = 200e3, 10e3
    fs_r, f0_r = float(to_real(fs, real)), float(to_real(f0, real))
    x = to_real(make_signal(fs, f0, 60000), real)
    r_c, q_c = c_demod(x, fs, f0, 0.4, 100.0, order, 1, 2.0, real=real, lib_path=lib_path)
    r_r, q_r = tfg.reference_demod(x, fs_r, f0_r, float(to_real(0.4, real)), 100.0, order, 1, 2.0)
    assert r_c.shape == r_r.shape
    amp = 2.0 * 1.3
    assert np.max(np.abs(r_c - r_r)) <= 5 * FLOOR[real] * amp
    assert np.max(np.abs(q_c - q_r)) <= 5 * FLOOR[real] * amp


@pytest.mark.parametrize("real", REALS)
@pytest.mark.parametrize("order,decim", [(1, 10), (4, 10), (4, 24), (8, 7), (3, 16)])
def test_decimating_equals_definition(real, order, decim, order_lib):
    lib_path = order_lib(real, order)
    fs, f0 = 1e6, 10e3
    x = to_real(make_signal(fs, f0, 200000, seed=order), real)
    f0_r = float(to_real(f0, real))
    r_c, q_c = c_demod(x, fs, f0, 0.4, 100.0, order, decim, -1.5, real=real,
                       lib_path=lib_path)
    r_m, q_m = box_bw_model(x, fs, f0_r, float(to_real(0.4, real)), 100.0, order, decim, -1.5)
    assert r_c.size == x.size // decim
    amp = 1.5 * 1.3
    assert np.max(np.abs(r_c - r_m)) <= 5 * FLOOR[real] * amp
    assert np.max(np.abs(q_c - q_m)) <= 5 * FLOOR[real] * amp


@pytest.mark.parametrize("real", REALS)
def test_decimating_vs_reference(real):
    """Against the reference demodulator itself (full-rate Butterworth, every D-th sample).
    Input: rate A(t) = 0.5 + 0.3 sin(2 pi 7 t), quadrature -0.8. The two filters differ by
    |H_c(7 Hz) - H_r(7 Hz)| (boxcar delay (D-1)/(2 fs) and the warping of the two bilinear
    maps), computed from the designs: the outputs may differ by 0.3 x that (+ floor) after
    settling. The noise and the tone are left out (their stop-band residues differ by design)."""
    fs, f0, D, N = 1e6, 10e3, 20, 4
    n = 300000
    t = np.arange(n) / fs
    th = 2 * np.pi * np.mod(np.arange(n) * (f0 / fs), 1.0)
    A = 0.5 + 0.3 * np.sin(2 * np.pi * 7.0 * t)
    x = to_real(A * np.cos(th) - 0.8 * np.sin(th), real)
    f0_r = float(to_real(f0, real))
    r_c, q_c = c_demod(x, fs, f0, 0.0, 100.0, N, D, 1.0, real=real)
    r_r, q_r = tfg.reference_demod(x, fs, f0_r, 0.0, 100.0, N, D, 1.0)
    # designed responses at 7 Hz, including the output-time convention (both outputs are
    # taken at input index (k+1)D - 1)
    sos_r = tfg.demod_sos(fs, 100.0, N)
    _, h_r = scipy.signal.sosfreqz(sos_r, worN=[7.0], fs=fs)
    b = math.sin(math.pi * 100 * D / fs) / (D * math.sin(math.pi * 100 / fs))
    g = math.tan(math.pi * 100 * D / fs) * (2 * b * b - 1) ** (-1 / (2 * N))
    sos_c = scipy.signal.butter(N, math.atan(g) * fs / D / math.pi, fs=fs / D, output="sos")
    _, h_w = scipy.signal.sosfreqz(sos_c, worN=[7.0], fs=fs / D)
    w = 2 * np.pi * 7.0 / fs
    # boxcar mean of samples kD..kD+D-1 seen from sample kD+D-1: delay (D-1)/2
    h_box = np.sinc(7.0 * D / fs) / np.sinc(7.0 / fs) * np.exp(-1j * w * (D - 1) / 2)
    dh = abs(h_box * h_w[0] - h_r[0])
    k0 = int(0.1 * fs) // D
    tol = 0.3 * dh * 1.2 + 5 * FLOOR[real]
    assert np.max(np.abs(r_c[k0:] - r_r[k0:])) <= tol
    assert np.max(np.abs(q_c[k0:] - q_r[k0:])) <= 5 * FLOOR[real] + 1e-9
    # and the difference is real: the bound is not vacuous
    assert dh > 1e-6


@pytest.mark.parametrize("real", REALS)
def test_external_reference_vs_reference(real):
    fs, f0 = 200e3, 10e3
    n = 40000
    x = to_real(make_signal(fs, f0, n, seed=5), real)
    th = 2 * np.pi * np.mod(np.arange(n) * (f0 / fs), 1.0) + 0.4
    ref2 = to_real(np.column_stack([np.cos(th), np.sin(th)]), real)
    r_c, q_c = c_demod(x, fs, f0, 0.0, 100.0, 4, 1, 1.0, reference=ref2, real=real)
    r_r, q_r = tfg.reference_demod(x, fs, float(to_real(f0, real)), 0.0, 100.0, 4, 1, 1.0,
                                   reference=ref2)
    assert np.max(np.abs(r_c - r_r)) <= 5 * FLOOR[real] * 1.3
    assert np.max(np.abs(q_c - q_r)) <= 5 * FLOOR[real] * 1.3
    # single reference stream: quadrature NaN in both
    r_c1, q_c1 = c_demod(x, fs, f0, 0.0, 100.0, 4, 1, 1.0, reference=ref2[:, 0], real=real)
    r_r1, q_r1 = tfg.reference_demod(x, fs, f0, 0.0, 100.0, 4, 1, 1.0, reference=ref2[:, 0])
    assert np.all(np.isnan(q_c1)) and np.all(np.isnan(q_r1))
    assert np.max(np.abs(r_c1 - r_r1)) <= 5 * FLOOR[real] * 1.3


CONFIGS = [
    # (fs, f0, cutoff, order, decim)
    (1e6, 10e3, 100.0, 4, 10), (1e6, 10e3, 100.0, 4, 24), (1e6, 10e3, 100.0, 4, 25),
    (200e3, 10e3, 100.0, 4, 10), (200e3, 10e3, 100.0, 4, 4), (200e3, 10e3, 100.0, 0, 1),
    (200e3, 10e3, 100.0, 9, 1), (200e3, 100e3, 100.0, 4, 1), (200e3, 10e3, 0.0, 4, 1),
    (200e3, 10e3, 20e3, 4, 1), (200e3, 10e3, 100.0, 4, 0), (-1.0, 10e3, 100.0, 4, 1),
    (40e3, 9.96e3, 100.0, 4, 1), (1e6, 100.0, 100.0, 4, 1), (1e6, 10e3, 2e3, 8, 50),
]


@pytest.mark.parametrize("real", REALS)
@pytest.mark.parametrize("cfg", CONFIGS)
def test_config_validation_is_at_least_as_strict(real, cfg):
    """Every configuration the reference rejects, the C rejects; the C additionally demands
    cutoff < f0, cutoff < fs/(4D) and the alias rule: every mixing product folding into the
    passband attenuated by >= 40 dB (figure from the independent numpy computation of
    test_tfg_alias.py)."""
    fs, f0, fc, order, decim = cfg
    try:
        tfg.demod_check(fs, f0, fc, order, decim)
        ref_ok = True
    except ValueError:
        ref_ok = False
    d = CDemod(fs, f0, 0.0, fc, order, max(decim, 0), 1.0, real)
    c_ok = d.init_status == GK_OK
    if not ref_ok:
        assert not c_ok
    own = 0 < fc < f0 and decim >= 1 and fc < fs / (4 * decim)
    if own and ref_ok:
        from test_tfg_alias import ref_alias_db
        own = ref_alias_db(fs, f0, fc, decim, order) >= 40.0
    assert c_ok == (ref_ok and own)
    if not c_ok:
        assert d.init_status == GK_E_CONFIG  # every rejected configuration


@pytest.mark.parametrize("real", REALS)
def test_nonfinite_sample_stops_and_keeps_state(real):
    fs, f0 = 1e6, 10e3
    x = to_real(make_signal(fs, f0, 30000), real)
    bad = 12345
    xb = x.copy()
    xb[bad] = np.nan
    with pytest.raises(ValueError):
        tfg.reference_demod(xb, fs, f0, 0.0, 100.0, 4, 10, 1.0)
    d = CDemod(fs, f0, 0.0, 100.0, 4, 10, 1.0, real).ok()
    st, r1, q1, used = d.process_raw(xb)
    assert st == GK_E_INVALID and used == bad and r1.size == bad // 10
    r2, q2 = d.process(xb[bad + 1:])
    e = CDemod(fs, f0, 0.0, 100.0, 4, 10, 1.0, real).ok()
    r_ref, q_ref = e.process(np.delete(x, bad))
    np.testing.assert_array_equal(np.concatenate([r1, r2]), r_ref)
    np.testing.assert_array_equal(np.concatenate([q1, q2]), q_ref)


# ------------------------------- capacitance ------------------------------------------------

EPS_AS = tfg.EPS0 * 1e-9


@pytest.mark.parametrize("real", REALS)
@pytest.mark.parametrize("d2", [1.05e-6, 2e-6, 10e-6, 100e-6])
def test_cap_invert_vs_reference(real, d2):
    """C closed-form inverse vs the reference's safeguarded Newton inverse, on readouts from
    the reference forward model (rounded to the real type). Against a 60-digit bisection the
    C inverse is within 3.5 eps of its build and the reference within 4.5 double eps for these
    gap ratios (tools/docs/tfg-demod.md), so they must agree to 16 eps of the build."""
    d1 = 1e-6
    v = d1 * np.concatenate([-np.geomspace(0.9999, 1e-9, 60), [0.0], np.geomspace(1e-9, 0.9999, 60)])
    dC = tfg.diff_capacitance(v, EPS_AS, d1, d2)
    dC = to_real(dC, real)
    e, a, b = (float(to_real(z, real)) for z in (EPS_AS, d1, d2))
    v_ref = tfg.linearize_capacitance(dC, e, a, b)
    v_c = c_cap_invert(dC, e, a, b, real=real)
    eps = binding.real_epsilon(real)
    assert np.all(np.abs(v_c - v_ref) <= 16 * eps * np.abs(v_ref) + 1e-300)
    assert np.all(np.abs(v_c) < a)
    # forward model agrees too; its condition number is ~ 1 + |v|/(d1 - |v|) (pole at v = d1)
    v_in = to_real(v_ref, real)
    f_c = c_cap_forward(v_in, e, a, b, real=real)
    f_r = tfg.diff_capacitance(v_in, e, a, b)
    cond = 1 + np.abs(v_in) / (a - np.abs(v_in))
    assert np.all(np.abs(f_c - f_r) <= 16 * eps * cond * np.abs(f_r))


def _fit_error_ref(n, xm, d1, d2):
    """Independent error figure of an n-term fit of the fast path's form (v/d1 = t p(2t^2 - 1),
    t = s/s(xm d1), p a degree n-1 Chebyshev series): numpy's Chebyshev interpolant of the
    reference inverse (gyrosim) at n nodes, its largest error (units of d1) on 4001 points."""
    s_max = tfg.diff_capacitance(xm * d1, EPS_AS, d1, d2)

    def g(u):
        t = np.sqrt(0.5 * (1.0 + np.asarray(u)))
        return tfg.linearize_capacitance(t * s_max, EPS_AS, d1, d2) / d1 / t

    p = np.polynomial.chebyshev.Chebyshev(np.polynomial.chebyshev.chebinterpolate(g, n - 1))
    t = np.linspace(1e-6, 1.0, 4001)
    x_ref = tfg.linearize_capacitance(t * s_max, EPS_AS, d1, d2) / d1
    return float(np.max(np.abs(t * p(2 * t * t - 1) - x_ref)))


@pytest.mark.parametrize("real", REALS)
@pytest.mark.parametrize("d2,xm", [(1.05e-6, 0.5), (2e-6, 0.5), (2e-6, 0.1), (10e-6, 0.3),
                                   (100e-6, 0.5)])
def test_cap_fast_path_vs_reference(real, d2, xm):
    """gk_tfg_cap_linearize(dC, 0)/G is the fast path's v(dC) (v(0) = 0). Over |v| <= xm d1 it
    agrees with the reference inverse to 4x the error of numpy's n-term Chebyshev interpolant
    of the same form (n the C fit's term count; a truncated series and the interpolant of one
    degree are within a factor 2 of each other), plus rounding: 8 eps xm d1 (Clenshaw sum of
    coefficients of size <= xm, G v and the division by G). The C fit's reported bound covers
    the observed error, and is below GK_TFG_CAP_FAST_TOL d1 where the build's terms reach it
    (float: these cases; double: d2/d1 >= 2). Beyond the range the exact inverse answers."""
    d1 = 1e-6
    c = CCap(EPS_AS, d1, d2, real, fast_range=xm).ok()
    n, err_c = c.fast_info()
    eps = binding.real_epsilon(real)
    e_ref = _fit_error_ref(n, xm, d1, d2)
    v = d1 * xm * np.linspace(-1.0, 1.0, 801) * (1 - 1e-6)
    dC = to_real(tfg.diff_capacitance(v, EPS_AS, d1, d2), real)
    v_ref = tfg.linearize_capacitance(dC, EPS_AS, d1, d2)
    G = c.gain()
    v_c = np.array([c.linearize(float(x), 0.0) for x in dC]) / G
    dev = np.max(np.abs(v_c - v_ref))
    assert dev <= 4 * e_ref * d1 + 8 * eps * xm * d1
    assert dev <= err_c + 8 * eps * xm * d1
    tol = 1e-6 if real == "float" else 1e-11
    if real == "float" or d2 >= 2 * d1:
        assert err_c <= tol * d1
    vo = d1 * np.linspace(xm * 1.01, 0.999, 40)
    dCo = to_real(tfg.diff_capacitance(vo, EPS_AS, d1, d2), real)
    vo_ref = tfg.linearize_capacitance(dCo, EPS_AS, d1, d2)
    vo_c = np.array([c.linearize(float(x), 0.0) for x in dCo]) / G
    assert np.all(np.abs(vo_c - vo_ref) <= 16 * eps * np.abs(vo_ref))


@pytest.mark.parametrize("real", REALS)
def test_cap_fast_range_refused(real):
    for xm in (0.0, 1.0, -0.5, 2.0, float("nan")):
        assert CCap(EPS_AS, 1e-6, 2e-6, real, fast_range=xm).init_status == GK_E_CONFIG


@pytest.mark.parametrize("real", REALS)
def test_cap_bad_configs(real):
    assert c_cap_status(EPS_AS, 1e-6, 1e-6, real) == GK_E_CONFIG
    assert c_cap_status(EPS_AS, 2e-6, 1e-6, real) == GK_E_CONFIG
    assert c_cap_status(-EPS_AS, 1e-6, 2e-6, real) == GK_E_CONFIG
    assert c_cap_status(EPS_AS, 1e-6, 2e-6, real) == GK_OK
    with pytest.raises(GkError):
        c_cap_invert(np.array([np.inf]), EPS_AS, 1e-6, 2e-6, real=real)


def test_linearisation_removes_vibration_error():
    """Sense-axis vibration at a non-operating frequency on an ideal TFG (v_L = V0 sin(w0 t) +
    V sin(wv t), v_R = -V0 sin(w0 t) + V sin(wv t), the setting of eqs. 10-12): the rate channel
    read from dC_L - dC_R is off by eta (reference eta_exact; its V^2 term is the corrected
    eq. 12, 3/2 V^2 (1/d1^2 + 1/d2^2), not the printed 3/2 V^2 (1/d1^2 - 1/d2^2)); after the C
    per-gyro linearisation the error is at the demodulator floor."""
    fs, f0, fv = 1e6, 10e3, 3.1e3
    d1, d2 = 1e-6, 2e-6
    V0, V = 2e-9, 0.2e-6
    n = 300000
    t = np.arange(n) / fs
    s0 = np.sin(2 * np.pi * np.mod(np.arange(n) * (f0 / fs), 1.0))
    sv = np.sin(2 * np.pi * fv * t)
    vl, vr = V0 * s0 + V * sv, -V0 * s0 + V * sv
    dcl = tfg.diff_capacitance(vl, EPS_AS, d1, d2)
    dcr = tfg.diff_capacitance(vr, EPS_AS, d1, d2)
    G = c_cap_gain(EPS_AS, d1, d2)
    assert G == pytest.approx(4 * EPS_AS * (1 / d1**2 - 1 / d2**2), rel=1e-14)
    lin = c_cap_linearize(dcl, dcr, EPS_AS, d1, d2)
    # demodulate with the sine reference: phase -pi/2 turns sin into the rate channel
    ideal = 2 * V0 * G
    k0 = int(0.15 * fs) // 10
    raw_r, _ = c_demod(dcl - dcr, fs, f0, -np.pi / 2, 100.0, 4, 10, 1.0 / ideal)
    lin_r, _ = c_demod(lin, fs, f0, -np.pi / 2, 100.0, 4, 10, 1.0 / ideal)
    eta_raw = np.mean(raw_r[k0:]) - 1.0
    eta_lin = np.mean(lin_r[k0:]) - 1.0
    eta_ref = tfg.eta_exact(V, d1, d2)
    assert eta_raw == pytest.approx(eta_ref, rel=2e-3)
    assert eta_raw == pytest.approx(1.5 * V * V * (1 / d1**2 + 1 / d2**2), rel=0.1)
    assert abs(eta_raw / (1.5 * V * V * (1 / d1**2 - 1 / d2**2)) - 5 / 3) < 0.2
    assert abs(eta_lin) < 1e-6


# ------------------------------- CLI --------------------------------------------------------

def run_cli(real, args, text):
    return subprocess.run([str(CLI[real]), "tfg-demod", *args], input=text, capture_output=True,
                          text=True, timeout=60)


def csv_in(t, x):
    return "t,sense\n" + "".join(f"{a!r},{b!r}\n" for a, b in zip(t.tolist(), x.tolist()))


@pytest.mark.parametrize("real", [r for r in REALS if CLI[r].exists()])
def test_cli_matches_library_and_reference(real):
    fs, f0, D = 1e6, 10e3, 10
    n = 150000
    x = make_signal(fs, f0, n, seed=9)
    t = np.arange(n) / fs
    p = run_cli(real, ["--fs", "1e6", "--f0", "1e4", "--phase", "22.918311805232928",
                       "--decim", str(D), "--scale", "2"], csv_in(t, x))
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    assert lines[0] == "t,rate,quad,settled"
    out = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])
    assert out.shape == (n // D, 4)
    # the settled column flips once, at the library's settling count
    k_set = CDemod(fs, f0, 0.0, 100.0, 4, D, 2.0, real).ok().settling()
    np.testing.assert_array_equal(out[:, 3], (np.arange(n // D) >= k_set).astype(float))
    np.testing.assert_array_equal(out[:, 0], t[D - 1::D][: n // D])
    r_c, q_c = c_demod(x, fs, f0, math.radians(22.918311805232928), 100.0, 4, D, 2.0, real=real)
    np.testing.assert_array_equal(out[:, 1], r_c)
    np.testing.assert_array_equal(out[:, 2], q_c)
    # and the settled rate/quad are the definition's 2A, 2B at phase 0.4 rad (A varies at 7 Hz:
    # compare with the definition-level model instead)
    r_m, q_m = box_bw_model(to_real(x, real), fs, float(to_real(f0, real)),
                            float(to_real(math.radians(22.918311805232928), real)), 100.0, 4, D, 2.0)
    assert np.max(np.abs(out[:, 1] - r_m)) <= 5 * FLOOR[real] * 2.6


@pytest.mark.parametrize("real", [r for r in REALS if CLI[r].exists()])
def test_cli_errors(real):
    ok_in = "t,sense\n0,1\n1e-6,0.5\n"
    assert run_cli(real, ["--fs", "1e6"], ok_in).returncode == 2
    assert run_cli(real, ["--fs", "1e6", "--f0", "1e4", "--order", "9"], ok_in).returncode == 2
    assert run_cli(real, ["--fs", "1e6", "--f0", "1e4", "--bogus", "1"], ok_in).returncode == 2
    # the alias rule's refusal names its figure (34.17 dB, see test_tfg_alias.py)
    p = run_cli(real, ["--fs", "5e4", "--f0", "4e3", "--decim", "50"], ok_in)
    assert p.returncode == 2 and "alias rejection 34.17 dB < 40 dB" in p.stderr
    p = run_cli(real, ["--fs", "2e5", "--f0", "1e4", "--decim", "500"], ok_in)
    assert p.returncode == 2 and "cutoff < fs/(4*decim)" in p.stderr
    p = run_cli(real, ["--fs", "1e6", "--f0", "1e4"], "time,x\n0,1\n")
    assert p.returncode == 3 and "<stdin>:1:" in p.stderr
    p = run_cli(real, ["--fs", "1e6", "--f0", "1e4"], "t,sense\n0,1\n1e-6,nan\n")
    assert p.returncode == 3 and "<stdin>:3:" in p.stderr
    p = run_cli(real, ["--fs", "1e6", "--f0", "1e4"], "t,sense\n0,1\n1e-6\n")
    assert p.returncode == 3 and "<stdin>:3:" in p.stderr
    p = run_cli(real, ["--fs", "1e6", "--f0", "1e4"], "t,sense\n")
    assert p.returncode == 0 and p.stdout == "t,rate,quad,settled\n"
    p = run_cli(real, ["--help"], "")
    assert p.returncode == 0 and "tfg-demod" in p.stdout
