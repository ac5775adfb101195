"""The firmware path of the bridge: simulated gyro -> C library -> C frame codec.

Each source simulates one gyro with a gyrosim reference plant, runs its samples through
the C library (the code a gyro's firmware would run) and yields, per output tick, the
data frames built by the C frame codec (include/gyrokit/frame.h) plus a status frame at
``status_hz``. When a module's C part is missing from the loaded library, a documented
Python stand-in takes its place and ``Source.stand_in`` says which (the bridge prints it).

Sources
-------
* ``tfg``: tuning-fork gyro plant of :mod:`gyrosim.tfg` (UU type, 0.1 % sense stiffness
  imbalance, input 100 deg/s, optional sense-axis vibration burst), sampled at 50 kHz,
  demodulated by the C demodulator (:class:`gyrosim.tfg.c.CDemod`; 100 Hz 4th-order
  low-pass, decimated to the frame rate) with the reference calibration of the ideal twin
  (phase, scale). Frames: GK_TFG_RATE (rate, quadrature); the frames of outputs the
  demodulator flags GK_W_NOT_SETTLED carry the warning flag.
* ``fm``: FM gyro, reduced-order model of :mod:`gyrosim.fm_beam` (default beam), input
  rate 100 deg/s + 50 deg/s * sin(2 pi 0.5 Hz t), both tracked frequencies with 1 mHz rms
  white measurement noise (seeded); rate by the C estimator gk_fm_rate_from_split().
  Frames: GK_FM_FREQ (f_ccw, f_cw in Hz), GK_FM_RATE (rate, signed split).
* ``cvg``: the C propagator gk_cvg_* (see :class:`CvgSource`) when the library has it;
  otherwise a STAND-IN: ideal rate-integrating ring (n = 2) whose pattern angle precesses
  relative to the case at -K*Omega, K = 2/(n^2+1) = 0.4, input 100 deg/s; rate =
  -(d theta/dt)/K by first differences (1e-4 deg rms angle noise), amplitude 1, quadrature
  1e-3. Frames: GK_CVG_WAVE (theta, rate), GK_CVG_AMP (amplitude, quadrature).
"""

from __future__ import annotations

import ctypes
import dataclasses
import math
from typing import Iterator

import numpy as np

from .. import binding
from . import c as cf

MODELS = ("tfg", "fm", "cvg")


def source_id(model: str) -> int:
    """Status-frame source of a model (gk_frame_source: GK_FRAME_SRC_TFG, ...)."""
    _, lib = binding.load("double")
    return int(getattr(lib, "GK_FRAME_SRC_" + model.upper()))


@dataclasses.dataclass
class Tick:
    """Frames of one output instant: list of (can_id, data bytes)."""
    t: float
    frames: list
    values: dict


class StatusAgg:
    """Library-status bookkeeping behind the status frame."""

    def __init__(self, source: str, codec: cf.FrameCodec):
        self.src = source_id(source)
        self.codec = codec
        self.err = 0
        self.warn = 0
        self.last = 0
        self.cond = 0

    def note(self, st: int) -> None:
        st = int(st)
        if st < 0:
            self.err = min(self.err + 1, 65535)
        elif st > 0:
            self.warn = min(self.warn + 1, 65535)
        self.last = st
        self.cond |= cf.cond_of(st)

    def frame(self):
        st, fr = self.codec.pack_status(self.src, max(-128, min(127, self.last)), self.cond,
                                        self.err, self.warn)
        self.cond = 0
        return fr


# TRANSITIONAL, used only by the per-module sources below until each is ported to its
# gyrosim.<module>.c binding (then _lib, has_c and the stand-ins go).
def _lib():
    return binding.load_ctypes("double")


def has_c(*symbols: str) -> bool:
    L = _lib()
    return all(hasattr(L, s) for s in symbols)


# ---------------------------------------------------------------------------------------------
# TFG: C demodulator (gyrosim.tfg.c)
# ---------------------------------------------------------------------------------------------

class TfgPlantStream:
    """Chunked exact simulation of the tfg plant: each chunk is simulated from
    ``pre`` seconds before its start (steady state of the then-active forcing), so the
    transients of switching vibrations (time constant ~ Q/(pi f0) = 1.6 ms) are carried
    into the chunk; pre and chunk are whole numbers of drive periods, so the drive phase is
    continuous."""

    def __init__(self, p, vibs, fs, pre=0.02):
        from .. import tfg
        self.tfg, self.p, self.vibs, self.fs, self.pre = tfg, p, list(vibs), fs, pre

    def chunk(self, t0: float, n: int) -> np.ndarray:
        shift = max(0.0, t0 - self.pre)
        vibs = []
        for v in self.vibs:
            if v.t_off - shift <= 0:
                continue
            vibs.append(dataclasses.replace(
                v, phase=v.phase + 2 * math.pi * math.fmod(v.freq * shift, 1.0),
                t_on=max(0.0, v.t_on - shift), t_off=v.t_off - shift))
        lead = int(round((t0 - shift) * self.fs))
        res = self.tfg.simulate(self.p, vibs, fs=self.fs, duration=(lead + n) / self.fs,
                                start="steady")
        return res.C_o[lead:lead + n]


class TfgSource:
    name = "tfg"

    def __init__(self, rate_hz=1000.0, duration=5.0, burst=None, vib_g=0.2, vib_hz=10004.0,
                 fs=50e3, seed=1, force_stand_in=False):
        from .. import tfg
        from ..tfg import c as tfg_c
        self.fs = fs
        self.decim = max(1, int(round(fs / rate_hz)))
        self.rate_hz = fs / self.decim
        self.duration = duration
        self.p = tfg.TFGParams(tfg_type="UU", ak_s=1.001, rate_dps=100.0)
        if burst is None:
            burst = (0.4 * duration, 0.6 * duration)
        self.burst = burst
        vibs = []
        if burst and vib_g > 0:
            vibs.append(tfg.Vibration("sense", vib_g * tfg.G0, vib_hz, 0.0, burst[0], burst[1]))
        self.plant = TfgPlantStream(self.p, vibs, fs)
        cal = tfg.calibrate(self.p, fs)
        cutoff = min(100.0, 0.2 * self.rate_hz)
        # The C demodulator limits its own decimation (its alias rule: mixing products that
        # fold into the passband attenuated by >= 40 dB): use the largest divisor of the
        # total decimation it accepts and keep every sub-th of its outputs (the frame rate).
        self.demod = None
        for dc in sorted((d for d in range(1, self.decim + 1) if self.decim % d == 0),
                         reverse=True):
            d = tfg_c.CDemod(fs, self.p.f0, cal.phase_rad, cutoff, 4, dc, cal.scale, "double")
            if d.init_status == 0:
                self.demod, self.sub = d, self.decim // dc
                break
        if self.demod is None:
            raise ValueError(f"gk_tfg_demod_init: no decimation dividing {self.decim} accepted")
        # there is no Python stand-in of the demodulator: the C library always has it
        self.stand_in = ("TFG: the C demodulator runs (it has no Python stand-in)"
                         if force_stand_in else None)
        self.chunk_s = 0.1

    def ticks(self, codec: cf.FrameCodec, status: StatusAgg, status_every: int) -> Iterator[Tick]:
        n_chunk = int(round(self.chunk_s * self.fs))
        k = 0
        t0 = 0.0
        chunk_i = 0
        while t0 < self.duration - 1e-12:
            x = self.plant.chunk(t0, n_chunk)
            st, rate, quad, _, settled_from = self.demod.process_out(x)
            # per output: not settled (GK_W_NOT_SETTLED) for indices below settled_from
            warn = np.arange(rate.size) < settled_from
            if self.sub > 1:
                # outputs at global indices sub-1, 2 sub-1, ... (n_in = chunk multiple of decim)
                sl = slice(self.sub - 1, None, self.sub)
                rate, quad, warn = rate[sl], quad[sl], warn[sl]
            status.note(st)
            for r, q, w in zip(rate, quad, warn):
                flags = cf.FLAG_ERR if st < 0 else (cf.FLAG_WARN if w else 0)
                t = (k + 1) * self.decim / self.fs
                if t > self.duration + 1e-12:
                    return
                sp, fr = codec.pack("tfg_rate", float(r), float(q), flags)
                if sp != 0:
                    status.note(sp)
                frames = [(fr.id, fr.data)]
                if k % status_every == status_every - 1:
                    sf = status.frame()
                    frames.append((sf.id, sf.data))
                yield Tick(t, frames, {"rate": float(r), "quad": float(q)})
                k += 1
            chunk_i += 1
            t0 = chunk_i * self.chunk_s


# ---------------------------------------------------------------------------------------------
# FM: C estimator
# ---------------------------------------------------------------------------------------------

class _FmCfg(ctypes.Structure):
    _fields_ = [(n, ctypes.c_double) for n in ("omega1", "omega2", "c1", "c2", "c3", "c4", "c21",
                                               "c31", "c22", "c32", "dead_zone_ratio",
                                               "freq_tol")]


class CFmEstimator:
    def __init__(self, cfg: dict):
        L = _lib()
        P = ctypes.POINTER
        L.gk_fm_config_default.argtypes = [P(_FmCfg)]
        L.gk_fm_init.argtypes = [ctypes.c_void_p, P(_FmCfg)]
        L.gk_fm_rate_from_split.argtypes = [ctypes.c_void_p, ctypes.c_double,
                                            P(ctypes.c_double), P(ctypes.c_double)]
        for f in (L.gk_fm_config_default, L.gk_fm_init, L.gk_fm_rate_from_split):
            f.restype = ctypes.c_int
        self.L = L
        c = _FmCfg()
        L.gk_fm_config_default(ctypes.byref(c))
        for k in ("omega1", "omega2", "c1", "c2", "c3", "c4", "c21", "c31", "c22", "c32"):
            setattr(c, k, float(cfg[k]))
        self.buf = (ctypes.c_double * 512)()  # >> sizeof(gk_fm)
        st = L.gk_fm_init(self.buf, ctypes.byref(c))
        if st != 0:
            raise ValueError(f"gk_fm_init: {binding.status_str(st)}")

    def rate_from_split(self, split_rad_s: float):
        r = ctypes.c_double()
        s = ctypes.c_double()
        st = self.L.gk_fm_rate_from_split(self.buf, split_rad_s, ctypes.byref(r), ctypes.byref(s))
        return st, r.value


class PyFmEstimator:
    """Stand-in: linear split inversion rate = split / sqrt(c1*c3) (small-rate limit)."""

    def __init__(self, cfg):
        self.g = math.sqrt(float(cfg["c1"]) * float(cfg["c3"]))

    def rate_from_split(self, split):
        return 0, split / self.g


class FmSource:
    name = "fm"

    def __init__(self, rate_hz=1000.0, duration=5.0, noise_hz=1e-3, seed=1,
                 force_stand_in=False):
        from .. import fm_beam
        self.rate_hz = rate_hz
        self.duration = duration
        bp = fm_beam.BeamParams()
        self.rom = fm_beam.rom_coefficients(bp, n=16)
        self.tau = bp.tau
        cfg = self.rom.dimensional()
        self.noise = noise_hz
        self.rng = np.random.default_rng(seed)
        if has_c("gk_fm_init", "gk_fm_rate_from_split") and not force_stand_in:
            self.est = CFmEstimator(cfg)
            self.stand_in = None
        else:
            self.est = PyFmEstimator(cfg)
            self.stand_in = "FM estimator: Python stand-in (C gk_fm_* not in the library)"

    def rate_dps(self, t):
        return 100.0 + 50.0 * np.sin(2 * np.pi * 0.5 * t)

    def ticks(self, codec, status, status_every):
        from .. import fm_beam
        n = int(round(self.duration * self.rate_hz))
        block = 1000
        for b0 in range(0, n, block):
            k = np.arange(b0, min(n, b0 + block))
            t = (k + 1) / self.rate_hz
            W = np.radians(self.rate_dps(t))
            lo, hi = fm_beam.rom_frequencies(self.rom, W / self.tau)
            lo, hi = lo * self.tau, hi * self.tau        # rad/s
            ccw = np.where(W >= 0, hi, lo)
            cw = np.where(W >= 0, lo, hi)
            f1 = ccw / (2 * np.pi) + self.rng.normal(0, self.noise, k.size)
            f2 = cw / (2 * np.pi) + self.rng.normal(0, self.noise, k.size)
            for i in range(k.size):
                split_hz = f1[i] - f2[i]
                st, rate = self.est.rate_from_split(2 * np.pi * split_hz)
                status.note(st)
                flags = cf.FLAG_ERR if st < 0 else (cf.FLAG_WARN if st > 0 else 0)
                rate_dps = math.degrees(rate) if st >= 0 else 0.0
                s1, fa = codec.pack("fm_freq", float(f1[i]), float(f2[i]), 0)
                s2, fb = codec.pack("fm_rate", rate_dps, float(split_hz), flags)
                for s in (s1, s2):
                    if s != 0:
                        status.note(s)
                frames = [(fa.id, fa.data), (fb.id, fb.data)]
                if k[i] % status_every == status_every - 1:
                    sf = status.frame()
                    frames.append((sf.id, sf.data))
                yield Tick(float(t[i]), frames, {"rate": rate_dps, "f1": float(f1[i]),
                                                 "f2": float(f2[i])})


# ---------------------------------------------------------------------------------------------
# CVG: stand-in
# ---------------------------------------------------------------------------------------------

class _CvgCfg(ctypes.Structure):
    _fields_ = [("K", ctypes.c_double), ("omega", ctypes.c_double)]


class _CvgWave(ctypes.Structure):
    _fields_ = [(n, ctypes.c_double) for n in ("E", "Q", "R", "S", "theta", "amp", "quad")]


class CCvgPropagator:
    """gk_cvg_* of the double library (default ring: K = -0.8, omega = 6/sqrt(5))."""

    def __init__(self):
        L = _lib()
        P = ctypes.POINTER
        L.gk_cvg_config_default.argtypes = [P(_CvgCfg)]
        L.gk_cvg_init.argtypes = [ctypes.c_void_p, P(_CvgCfg), ctypes.c_double,
                                  P(ctypes.c_double), ctypes.c_double]
        L.gk_cvg_step.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double]
        L.gk_cvg_wave_params.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_double,
                                         P(_CvgWave)]
        for f in (L.gk_cvg_config_default, L.gk_cvg_init, L.gk_cvg_step, L.gk_cvg_wave_params):
            f.restype = ctypes.c_int
        self.L = L
        self.cfg = _CvgCfg()
        L.gk_cvg_config_default(ctypes.byref(self.cfg))
        self.buf = (ctypes.c_double * 1024)()  # >> sizeof(gk_cvg)
        x0 = (ctypes.c_double * 4)(1.0, 0.0, 0.0, 0.0)
        st = L.gk_cvg_init(self.buf, ctypes.byref(self.cfg), 0.0, x0, 0.0)
        if st != 0:
            raise ValueError(f"gk_cvg_init: {binding.status_str(st)}")

    def step(self, h, w):
        st = self.L.gk_cvg_step(self.buf, h, w)
        wv = _CvgWave()
        st2 = self.L.gk_cvg_wave_params(self.buf, 0, 0.0, ctypes.byref(wv))  # pick-off frame
        return (st if st != 0 else st2), wv.theta, wv.amp, wv.quad


class CvgSource:
    """CVG: the C propagator (gk_cvg_*) when the library has it, else the stand-in.

    C path: the default ring (K = -0.8, omega = 6/sqrt(5) in its time unit T) with T chosen so
    that omega is a 5 kHz mode (T = omega/(2 pi 5000 Hz)); input 100 deg/s; started as a
    standing wave of amplitude 1 at theta = 0. Every frame period the state is propagated
    exactly (gk_cvg_step, constant rate) and Lynch's parameters are taken from the pick-off
    velocities: theta (on the ring, (-45, 45] deg), amplitude, quadrature. The firmware rate
    estimate is 2*dtheta/(K dt) (theta unwrapped over its 90 deg period).
    """

    name = "cvg"
    F_MODE = 5000.0

    def __init__(self, rate_hz=1000.0, duration=5.0, seed=1, force_stand_in=False):
        self.rate_hz = rate_hz
        self.duration = duration
        self.rng = np.random.default_rng(seed)
        self.prop = None
        if has_c("gk_cvg_init", "gk_cvg_step", "gk_cvg_wave_params") and not force_stand_in:
            self.prop = CCvgPropagator()
            self.stand_in = None
        else:
            self.stand_in = ("CVG: Python stand-in (ideal rate-integrating ring, K = 0.4; "
                             "C gk_cvg_* not in the library)")

    def ticks(self, codec, status, status_every):
        if self.prop is not None:
            yield from self._ticks_c(codec, status, status_every)
        else:
            yield from self._ticks_stand_in(codec, status, status_every)

    def _emit(self, codec, status, k, status_every, theta_deg, rate, amp, quad, flags):
        s1, fa = codec.pack("cvg_wave", theta_deg, rate, flags)
        s2, fb = codec.pack("cvg_amp", amp, quad, flags)
        for s in (s1, s2):
            if s != 0:
                status.note(s)
        frames = [(fa.id, fa.data), (fb.id, fb.data)]
        if k % status_every == status_every - 1:
            sf = status.frame()
            frames.append((sf.id, sf.data))
        return frames

    def _ticks_c(self, codec, status, status_every):
        n = int(round(self.duration * self.rate_hz))
        K, omega = self.prop.cfg.K, self.prop.cfg.omega
        T = omega / (2 * math.pi * self.F_MODE)          # s per model time unit
        W = math.radians(100.0) * T                       # model rate
        h = (1.0 / self.rate_hz) / T
        prev = 0.0
        unwrapped = 0.0
        for k in range(n):
            st, theta, amp, quad = self.prop.step(h, W)
            status.note(st)
            d = theta - prev
            d -= (math.pi / 2) * round(d / (math.pi / 2))
            prev = theta
            unwrapped += d
            rate = math.degrees(2 * d / (K * h) / T) if st >= 0 else 0.0
            flags = cf.FLAG_ERR if st < 0 else (cf.FLAG_WARN if st > 0 else 0)
            t = (k + 1) / self.rate_hz
            frames = self._emit(codec, status, k, status_every,
                                math.degrees(theta) if st >= 0 else 0.0, rate,
                                amp if st >= 0 else 0.0, quad if st >= 0 else 0.0, flags)
            yield Tick(t, frames, {"rate": rate, "theta": math.degrees(theta)})

    def _ticks_stand_in(self, codec, status, status_every):
        K = 0.4  # 2/(n^2+1), n = 2
        n = int(round(self.duration * self.rate_hz))
        dt = 1.0 / self.rate_hz
        theta_prev = None
        for k in range(n):
            t = (k + 1) * dt
            theta = -K * 100.0 * t + self.rng.normal(0, 1e-4)
            wrapped = (theta + 180.0) % 360.0 - 180.0
            rate = 100.0 if theta_prev is None else -(theta - theta_prev) / dt / K
            theta_prev = theta
            status.note(0)
            frames = self._emit(codec, status, k, status_every, wrapped, rate, 1.0, 1e-3, 0)
            yield Tick(t, frames, {"rate": rate, "theta": wrapped})


def make_source(model: str, rate_hz: float, duration: float, seed: int = 1, **kw):
    """The simulated gyro of a model ("tfg", "fm", "cvg"); kw go to its source class."""
    if model == "tfg":
        return TfgSource(rate_hz=rate_hz, duration=duration, seed=seed, **kw)
    if model == "fm":
        return FmSource(rate_hz=rate_hz, duration=duration, seed=seed, **kw)
    if model == "cvg":
        return CvgSource(rate_hz=rate_hz, duration=duration, seed=seed, **kw)
    raise ValueError(f"unknown model {model!r}")
