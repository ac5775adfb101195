"""C mode-frequency tracker (lib/fm_track.c through gyrosim.fm_track.c) against the numpy
reference of its design (gyrosim.fm_track.model) and against signals of exactly known
frequency (gyrosim.fm_track.signals).

The accuracy table of the design note is printed by test_accuracy_table (pytest -s)."""

import math

import numpy as np
import pytest

from gyrosim import binding
from gyrosim.fm_track import c as ftc
from gyrosim.fm_track import model as M
from gyrosim.fm_track import signals as S

REALS = [r for r in ("double", "float") if binding.available(r)]
pytestmark = pytest.mark.skipif(not REALS, reason="C library not built")

FS = 200000.0
F1 = 10450.123456789
F2 = 10140.654321987
SPEC = {"double": 1e-7, "float": 2e-6}


def tracker(real, decim=10, bw=10.0, f=(F1 + 2.0, F2 - 3.0), modes=2, **kw):
    return ftc.CTracker(real, fs_hz=FS, f_hz=list(f), bw_hz=bw, decim=decim, modes=modes, **kw)


@pytest.mark.parametrize("real", REALS)
@pytest.mark.parametrize("zeta", [0.4, 1 / math.sqrt(2), 0.9])
def test_design_matches_model(real, zeta):
    tr = tracker(real, decim=20, bw=25.0, damping=zeta)
    info = tr.design()
    ref = M.design(FS, 20, 25.0, zeta)
    tol = 1e-12 if real == "double" else 2e-6
    assert info["kp"] == pytest.approx(ref.kp, rel=tol)
    assert info["ki"] == pytest.approx(ref.ki, rel=max(tol, 1e-12) * 10)
    assert info["fn_hz"] == pytest.approx(ref.wn / (2 * math.pi), rel=tol)
    assert info["noise_bw_hz"] == pytest.approx(M.noise_bw_hz(ref), rel=tol)
    # the analog design is -3.01 dB at bw for every damping
    assert abs(M.freq_response_analog(ref, 25.0)) == pytest.approx(1 / math.sqrt(2), rel=1e-12)


def test_signals_are_exact():
    """The generator's phase: frac(r n) for the tone's exact ratio r = f/fs (as a double, so
    the tone's frequency is exactly r fs) to 1e-13 turns over 1e6 samples."""
    n = np.array([0, 1, 12345, 999999], dtype=np.int64)
    t = S._frac_turns(F1, n, FS)
    from fractions import Fraction
    fr = Fraction(F1 / FS)
    for k, v in zip(n, t):
        want = float((fr * int(k)) % 1)
        assert abs(v - want) < 1e-13
    x, finst, amp = S.tone(FS, 1000, S.Tone(F1, 2.0, 0.5, step_hz=3.0, step_t=0.002))
    assert finst[0] == F1 and finst[-1] == F1 + 3.0 and np.all(amp == 2.0)
    sig = S.noise_sigma(1.0, 80.0)
    assert sig == pytest.approx(math.sqrt(0.5e-8))


@pytest.mark.parametrize("real", REALS)
def test_c_matches_reference_loop(real):
    """Same algorithm with exact trig (model.simulate) vs the C's polynomial/atan
    approximations: after lock they agree to the float/double floor."""
    n = int(FS * 1.0)
    x, _, _ = S.tone(FS, n, S.Tone(F1, 0.7, 0.4))
    fm, am = M.simulate(x, FS, F1 + 2.0, 10, 10.0)
    tr = tracker(real, modes=1)
    out = tr.process(x)
    k0 = int(0.6 * len(fm))  # both settled (2 Hz * exp(-zeta wn 0.6 s) < 1e-10 Hz)
    tol = 1e-6 if real == "double" else 2e-3
    assert np.max(np.abs(out.f_hz[k0:, 0] - fm[k0:])) < tol
    # the C corrects the boxcar droop B(2 Hz) = 1 - 1.6e-8, the reference does not
    assert np.max(np.abs(out.amp[k0:, 0] - am[k0:])) < (1e-7 if real == "double" else 2e-5)


def steady(real, decim, leak=0.0, split_hz=None, snr=80.0, seconds=1.6):
    f1 = F1
    f2 = F2 if split_hz is None else F1 + split_hz
    n = int(FS * seconds)
    p = S.pickoffs(FS, n, S.Tone(f1, 1.0, 0.3), S.Tone(f2, 0.8, 1.1), leak=leak, snr_db=snr)
    bw = 10.0 if decim <= 20 else FS / decim / 20
    tr = tracker(real, decim=decim, bw=bw, f=(f1 + 2.0, f2 - 3.0))
    out = tr.process(p.x, p.y)
    fout = FS / decim
    k0 = int(0.6 * fout)
    if split_hz is not None:  # whole beat periods
        per = fout / abs(f2 - f1)
        nk = int((len(out.f_hz) - k0) // per * per)
    else:
        nk = len(out.f_hz) - k0
    sl = slice(k0, k0 + nk)
    e1 = (out.f_hz[sl, 0].mean() - f1) / f1
    e2 = (out.f_hz[sl, 1].mean() - f2) / f2
    g1, g2 = float(tr.cfg.f_hz[0]), float(tr.cfg.f_hz[1])
    es = ((out.df_hz[sl, 1] - out.df_hz[sl, 0]).mean() + (g2 - g1)) - (f2 - f1)
    rms = float(np.std(out.f_hz[sl, 0]))
    assert np.all(out.locked[sl] == 1)
    return e1, e2, es, rms, f1


@pytest.mark.parametrize("real", REALS)
@pytest.mark.parametrize("decim", [10, 20])
def test_steady_state_spec(real, decim):
    e1, e2, es, rms, f1 = steady(real, decim)
    assert abs(e1) <= SPEC[real] and abs(e2) <= SPEC[real]
    assert abs(es) <= SPEC[real] * f1


@pytest.mark.parametrize("real", REALS)
@pytest.mark.parametrize("leak,split", [(0.3, 50.0), (0.5, 20.0)])
def test_near_matching_split(real, leak, split):
    """Both modes in both pickoffs (leak of each into the other), split 5 bw and 2 bw: the
    mean over whole beat periods keeps the spec."""
    e1, e2, es, rms, f1 = steady(real, 10, leak=leak, split_hz=split)
    assert abs(e1) <= SPEC[real] and abs(e2) <= SPEC[real]
    assert abs(es) <= SPEC[real] * f1


@pytest.mark.parametrize("real", REALS)
def test_fm_response_matches_design(real):
    bw = 10.0
    d = M.design(FS, 10, bw)
    for fmod in (bw / 4, bw / 2, bw, 1.5 * bw):
        n = int(FS * (0.4 + 12 / fmod))
        p = S.pickoffs(FS, n, S.Tone(F1, 1.0, 0.2, fm_dev_hz=1.0, fm_hz=fmod),
                       S.Tone(F2, 0.8), snr_db=80.0)
        tr = tracker(real, f=(F1, F2))
        out = tr.process(p.x, p.y)
        k0 = 8000
        per = 20000.0 / fmod
        nk = int((len(out.f_hz) - k0) // per * per)
        t = ((np.arange(len(out.f_hz)) + 1) * 10) / FS
        _, amp, _ = M.fit_sinusoid(out.f_hz[k0:k0 + nk, 0], t[k0:k0 + nk], fmod)
        meas = 20 * math.log10(amp / 1.0)
        model = 20 * math.log10(abs(M.freq_response(d, fmod)))
        analog = 20 * math.log10(abs(M.freq_response_analog(d, fmod)))
        assert meas == pytest.approx(model, abs=0.1)
        assert meas == pytest.approx(analog, abs=0.5)
        if fmod == bw:
            assert meas == pytest.approx(-3.0103, abs=0.1)


@pytest.mark.parametrize("real", REALS)
def test_step_follows_linear_model(real):
    """A 2 Hz step (inside the lock-in range) follows the linear discrete loop's step
    response (model.step_response) within 2 % of the step."""
    n = int(FS * 0.8)
    nstep = int(FS * 0.3)
    x, finst, _ = S.tone(FS, n, S.Tone(F1, 1.0, step_hz=2.0, step_t=nstep / FS))
    tr = tracker(real, modes=1, f=(F1,))
    out = tr.process(x)
    k = nstep // 10
    y = (out.f_hz[k:, 0] - F1) / 2.0
    ref = M.step_response(M.design(FS, 10, 10.0), len(y))
    assert np.max(np.abs(y - ref)) < 0.02
    assert np.all(out.lock[k:, 0] == 1)


@pytest.mark.parametrize("real", REALS)
def test_accuracy_table(real, capsys):
    rows = []
    for decim in (10, 20):
        rows.append((decim, "separate", *steady(real, decim)[:4]))
    rows.append((10, "leak 0.3, split 50 Hz", *steady(real, 10, leak=0.3, split_hz=50.0)[:4]))
    with capsys.disabled():
        print(f"\n{real}: D, case, rel err f1, rel err f2, split err (Hz), rms f1 (Hz)")
        for r in rows:
            print(f"  {r[0]:3d} {r[1]:24s} {r[2]: .2e} {r[3]: .2e} {r[4]: .2e} {r[5]:.2e}")
    for r in rows:
        assert abs(r[2]) <= SPEC[real] and abs(r[3]) <= SPEC[real]
