"""The firmware path of the bridge: simulated gyro -> C library -> C frame codec.

Each source simulates one gyro with a gyrosim reference plant, runs its samples through
the C library (the code a gyro's firmware would run) and yields, per output tick, the
data frames built by the C frame codec (include/gyrokit/frame.h) plus a status frame at
``status_hz``. Every source runs the C library: there are no Python stand-ins.

Sources
-------
* ``tfg``: tuning-fork gyro plant of :mod:`gyrosim.tfg` (UU type, 0.1 % sense stiffness
  imbalance, input 100 deg/s, optional sense-axis vibration burst), sampled at 50 kHz,
  demodulated by the C demodulator (:class:`gyrosim.tfg.c.CDemod`; 100 Hz 4th-order
  low-pass, decimated to the frame rate) with the reference calibration of the ideal twin
  (phase, scale). Frames: GK_TFG_RATE (rate, quadrature); the frames of outputs the
  demodulator flags GK_W_NOT_SETTLED carry the warning flag.
* ``fm``: FM gyro, reduced-order model of :mod:`gyrosim.fm.beam` (default beam), input
  rate 100 deg/s + 50 deg/s * sin(2 pi 0.5 Hz t), both tracked frequencies with 1 mHz rms
  white measurement noise (seeded); rate by the C estimator gk_fm_rate_from_split()
  (through :mod:`gyrosim.fm.c`).
  Frames: GK_FM_FREQ (f_ccw, f_cw in Hz), GK_FM_RATE (rate, signed split).
* ``cvg``: the C propagator gk_cvg_* through :mod:`gyrosim.cvg.c` (see :class:`CvgSource`).
  Frames: GK_CVG_WAVE (theta, rate), GK_CVG_AMP (amplitude, quadrature).
"""

from __future__ import annotations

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

class FmSource:
    name = "fm"

    def __init__(self, rate_hz=1000.0, duration=5.0, noise_hz=1e-3, seed=1,
                 force_stand_in=False):
        from ..fm import beam as fm_beam
        from ..fm.c import Fm
        if force_stand_in:
            raise ValueError("the FM source has no Python stand-in: it always runs the C "
                             "estimator (gk_fm_*)")
        self.rate_hz = rate_hz
        self.duration = duration
        bp = fm_beam.BeamParams()
        self.rom = fm_beam.rom_coefficients(bp, n=16)
        self.tau = bp.tau
        cfg = self.rom.dimensional()
        self.noise = noise_hz
        self.rng = np.random.default_rng(seed)
        self.est = Fm(cfg, "double", check=True)  # binding.GkError if gk_fm_init refuses cfg
        self.stand_in = None

    def rate_dps(self, t):
        return 100.0 + 50.0 * np.sin(2 * np.pi * 0.5 * t)

    def ticks(self, codec, status, status_every):
        from ..fm import beam as fm_beam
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
                st, rate, _ = self.est.rate_from_split(2 * np.pi * split_hz)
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
# CVG: the C propagator through gyrosim.cvg.c
# ---------------------------------------------------------------------------------------------

class CvgSource:
    """CVG: the C propagator (gk_cvg_* through :mod:`gyrosim.cvg.c`, double build).

    The default ring (K = -0.8, omega = 6/sqrt(5) in its time unit T) with T chosen so that
    omega is a 5 kHz mode (T = omega/(2 pi 5000 Hz)); input 100 deg/s; started as a standing
    wave of amplitude 1 at theta = 0. Every frame period the state is propagated exactly
    (gk_cvg_step, constant rate) and Lynch's parameters are taken from the pick-off
    velocities: theta (on the ring, (-45, 45] deg), amplitude, quadrature. The firmware rate
    estimate is 2*dtheta/(K dt) (theta unwrapped over its 90 deg period).

    Frame-rate limit: the pattern precesses by |K|/2 * W per second and theta is known only
    modulo 90 deg, so a frame period in which it turns by 45 deg or more aliases (at 0.5 Hz a
    +100 deg/s input decodes as -12.5 deg/s). The source refuses (ValueError) a frame rate
    below ``min_rate_hz(full_scale_dps)``: the rate at which a full-scale input turns the
    pattern by 0.9 * 45 deg per frame (10 % guard for the pick-off frame's deviation from the
    pure precession). ``full_scale_dps`` (default: the 100 deg/s input) is the largest
    |rate| the stream must decode; it is at least the input rate.
    """

    name = "cvg"
    F_MODE = 5000.0
    INPUT_DPS = 100.0
    ALIAS_GUARD = 0.9

    @classmethod
    def min_rate_hz(cls, full_scale_dps: float, K: float = -0.8) -> float:
        """Lowest frame rate (Hz) that decodes every |rate| <= full_scale_dps unambiguously."""
        turn_dps = 0.5 * abs(K) * abs(full_scale_dps)     # pattern precession, deg/s
        return turn_dps / (cls.ALIAS_GUARD * 45.0)

    def __init__(self, rate_hz=1000.0, duration=5.0, seed=1, full_scale_dps=None):
        from ..cvg import c as cvg_c

        fs = self.INPUT_DPS if full_scale_dps is None else float(full_scale_dps)
        if not (math.isfinite(fs) and fs >= self.INPUT_DPS):
            raise ValueError(f"cvg: full_scale_dps must be finite and >= the "
                             f"{self.INPUT_DPS:g} deg/s input (got {fs!r})")
        self.prop = cvg_c.Cvg(real="double").set_state(0.0, (1.0, 0.0, 0.0, 0.0), 0.0)
        K = self.prop.config[0]
        lo = self.min_rate_hz(fs, K)
        if not rate_hz >= lo:
            raise ValueError(f"cvg: frame rate {rate_hz:g} Hz is below {lo:.4g} Hz, the lowest "
                             f"that decodes +-{fs:g} deg/s without aliasing (the pattern angle "
                             f"repeats every 90 deg)")
        self.rate_hz = rate_hz
        self.duration = duration
        self.full_scale_dps = fs
        self.seed = seed  # the propagation is deterministic (no noise drawn)
        self.stand_in = None

    def _step(self, h, w):
        """One frame period: (status, theta, amp, quad) from the pick-off frame."""
        try:
            self.prop.step(h, w)
            wv = self.prop.wave("pickoff", 0.0)
        except binding.GkError as exc:
            return exc.status, 0.0, 0.0, 0.0
        return 0, wv["theta"], wv["amp"], wv["quad"]

    def ticks(self, codec, status, status_every):
        yield from self._ticks_c(codec, status, status_every)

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
        K, omega = self.prop.config
        T = omega / (2 * math.pi * self.F_MODE)          # s per model time unit
        W = math.radians(100.0) * T                       # model rate
        h = (1.0 / self.rate_hz) / T
        prev = 0.0
        unwrapped = 0.0
        for k in range(n):
            st, theta, amp, quad = self._step(h, W)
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


def make_source(model: str, rate_hz: float, duration: float, seed: int = 1, **kw):
    """The simulated gyro of a model ("tfg", "fm", "cvg"); kw go to its source class."""
    if model == "tfg":
        return TfgSource(rate_hz=rate_hz, duration=duration, seed=seed, **kw)
    if model == "fm":
        return FmSource(rate_hz=rate_hz, duration=duration, seed=seed, **kw)
    if model == "cvg":
        return CvgSource(rate_hz=rate_hz, duration=duration, seed=seed, **kw)
    raise ValueError(f"unknown model {model!r}")
