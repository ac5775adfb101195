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
* ``fm``: FM gyro, tapered-beam ROM of :mod:`gyrosim.fm.beam` tuned to a matched pair,
  Lissajous FM, input rate 100 deg/s + 50 deg/s * sin(2 pi 0.5 Hz t): pickoff samples
  (x, y) -> mode-separating combinations -> C tracker (:mod:`gyrosim.fm_track.c`) -> C
  estimator with the amplitude correction (:mod:`gyrosim.fm.c`), see :class:`FmSource`.
  Frames: GK_FM_FREQ (f_ccw, f_cw in Hz), GK_FM_RATE (rate, signed split, FM lock field);
  GK_W_NOT_SETTLED in the status frame while the tracker acquires.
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
    """FM gyro from simulated pickoff samples through the C tracker and the C estimator.

    Device: the tapered beam of :mod:`gyrosim.fm.beam` at 1 V, sense voltage tuned to a
    matched pair (:func:`gyrosim.fm.e2e.tuned_beam_config`); Lissajous FM with both circular
    modes excited (vector amplitudes ``amp_lo``, ``amp_hi``, tip deflection / gap). Input
    rate 100 deg/s + 50 deg/s sin(2 pi 0.5 Hz t). Pickoffs x = p, y = q: the adiabatic (WKB)
    solution of the matched ROM, each mode at its instantaneous frequency of eq. (43) plus the
    amplitude-dependent shift of the coupled-pair backbone (gyrosim.fm.model), with white
    pickoff noise (``noise`` relative to the amplitude, seeded), sampled at
    fs = rate_hz * 16 * sub (sub: fs >= 12 f0). Firmware path per sample: the mode-separating
    combinations of :mod:`gyrosim.fm.e2e` (3-tap difference of y, coefficients from the
    tracker's current frequencies), the C tracker (gk_fm_track, D = 16, ``bw_hz``), and per
    frame (every sub-th tracker output) the C estimator gk_fm_rate_from_freqs_nl with the
    tracked amplitudes. The tracker starts at the model's frequencies for the initial rate
    with the modes in phase with its reference (the drive loops of a running gyro), so its
    frequencies are valid while it acquires; acquiring frames carry the WARN flag, the lock
    field of FM_RATE and GK_W_NOT_SETTLED in the status frame.
    """

    name = "fm"
    DECIM = 16

    def __init__(self, rate_hz=1000.0, duration=5.0, noise=1e-5, seed=1, amp_lo=0.02,
                 amp_hi=0.01, bw_hz=100.0, force_stand_in=False):
        from ..fm import e2e
        from ..fm.c import Fm
        from ..fm.model import FMModel, nl_pair_coefficients
        from ..fm_track.c import CTracker
        if force_stand_in:
            raise ValueError("the FM source has no Python stand-in: it always runs the C "
                             "tracker and estimator (gk_fm_track_*, gk_fm_*)")
        self.rate_hz = float(rate_hz)
        self.duration = duration
        cfg = e2e.tuned_beam_config()
        self.w0 = cfg["omega1"]
        self.c = cfg["c1"]
        self.c2 = cfg["c2"]
        f0 = self.w0 / (2 * math.pi)
        self.sub = max(1, int(math.ceil(12.0 * f0 / (self.rate_hz * self.DECIM))))
        self.fs = self.rate_hz * self.DECIM * self.sub
        self.noise = noise
        self.rng = np.random.default_rng(seed)
        self.amp = (float(amp_lo), float(amp_hi))
        m = FMModel.from_dict({k: v for k, v in cfg.items() if k != "meta"})
        alpha, _ = nl_pair_coefficients(m, math.radians(100.0))
        r2 = np.array([amp_lo ** 2, amp_hi ** 2])
        self.dlo, self.dhi = (float(v) for v in alpha @ r2)  # rad/s, W > 0: lo = cw
        self.est = Fm(dict(cfg, freq_tol=e2e.FREQ_TOL), "double", check=True)
        w_cw, w_ccw = self._freqs(np.array([math.radians(self.rate_dps(0.0))]))
        self.tracker = CTracker("double", fs_hz=self.fs,
                                f_hz=[float(w_cw[0]) / (2 * math.pi),
                                      float(w_ccw[0]) / (2 * math.pi)],
                                bw_hz=bw_hz, decim=self.DECIM, modes=2)
        self.stand_in = None

    def rate_dps(self, t):
        return 100.0 + 50.0 * np.sin(2 * np.pi * 0.5 * t)

    def _freqs(self, W):
        """Instantaneous (w_cw, w_ccw) in rad/s of the matched pair at rates W (rad/s, > 0)."""
        k = self.w0 ** 2 + self.c2 * W * W
        r = np.sqrt(k + 0.25 * (self.c * W) ** 2)
        return r - 0.5 * self.c * W + self.dlo, r + 0.5 * self.c * W + self.dhi

    def _gen(self, j0, n):
        """Pickoffs x, y for signal samples j0 .. j0+n-1 (consecutive calls), phase 0 at j=1."""
        j = np.arange(j0, j0 + n)
        W = np.radians(self.rate_dps((j - 1) / self.fs))
        w_cw, w_ccw = self._freqs(W)
        th = []
        for w, acc in ((w_cw, 0), (w_ccw, 1)):
            inc = np.cumsum((w - self.w0) / self.fs)
            base = 2 * np.pi * np.mod(self.w0 / (2 * np.pi) * (j - 1) / self.fs, 1.0)
            th.append(base + self._acc[acc] + np.concatenate(([0.0], inc[:-1])))
            self._acc[acc] += inc[-1]
        a_cw, a_ccw = self.amp[0] / math.sqrt(2.0), self.amp[1] / math.sqrt(2.0)
        x = a_cw * np.cos(th[0]) + a_ccw * np.cos(th[1])
        y = -a_cw * np.sin(th[0]) + a_ccw * np.sin(th[1])
        if self.noise > 0:
            s = self.noise * max(self.amp)
            x = x + self.rng.normal(0.0, s, n)
            y = y + self.rng.normal(0.0, s, n)
        return x, y

    @staticmethod
    def lock_field(lock_row) -> int:
        """Combined FM lock field (gk_frame_fm_lock) from the per-mode tracker states."""
        if any(int(v) == 2 for v in lock_row):
            return 2
        if any(int(v) == 0 for v in lock_row):
            return 0
        return 1

    def ticks(self, codec, status, status_every):
        n_out = int(round(self.duration * self.rate_hz))
        per = self.DECIM * self.sub            # samples per frame
        chunk = 100                             # frames per chunk
        self._acc = [0.0, 0.0]
        # signal sample j feeds tracker sample k = j - 1 (the 3-tap difference looks ahead)
        j = 0
        cx = cy = None
        f_cw = float(self.tracker.cfg.f_hz[0])
        f_ccw = float(self.tracker.cfg.f_hz[1])
        k = 0
        while k < n_out:
            nf = min(chunk, n_out - k)
            L = nf * per
            if cx is None:
                X, Y = self._gen(j, L + 2)
                j += L + 2
            else:
                x, y = self._gen(j, L)
                j += L
                X, Y = np.concatenate((cx, x)), np.concatenate((cy, y))
            cx, cy = X[-2:], Y[-2:]
            dy = 0.5 * (Y[2:] - Y[:-2])
            s_cw = math.sin(2 * math.pi * f_cw / self.fs)
            s_ccw = math.sin(2 * math.pi * f_ccw / self.fs)
            u = X[1:-1] - dy / s_ccw            # keeps the cw mode
            v = X[1:-1] + dy / s_cw             # keeps the ccw mode
            out = self.tracker.process(u, v)
            status.note(out.status)
            g = np.array([float(self.tracker.cfg.f_hz[0]), float(self.tracker.cfg.f_hz[1])])
            for i in range(nf):
                o = (i + 1) * self.sub - 1      # the last tracker output of frame i
                fa, fb = g + out.df_hz[o]       # Hz: cw, ccw
                f_cw, f_ccw = float(fa), float(fb)
                lock = self.lock_field(out.lock[o])
                sa = 2 * math.pi * f_cw / self.fs
                sb = 2 * math.pi * f_ccw / self.fs
                rho_cw = math.sqrt(2.0) * out.amp[o][0] / (1.0 + math.sin(sa) / math.sin(sb))
                rho_ccw = math.sqrt(2.0) * out.amp[o][1] / (1.0 + math.sin(sb) / math.sin(sa))
                split_hz = f_ccw - f_cw
                lo_hi = (rho_cw, rho_ccw) if split_hz >= 0 else (rho_ccw, rho_cw)
                st, rate, _ = self.est.rate_from_freqs_nl(2 * math.pi * f_cw, 2 * math.pi * f_ccw,
                                                          *lo_hi)
                status.note(st)
                if lock != 1:
                    status.note(int(binding.status_codes("double")["GK_W_NOT_SETTLED"]))
                flags = cf.FLAG_ERR if st < 0 else (cf.FLAG_WARN if (st > 0 or lock != 1) else 0)
                rate_dps = math.copysign(math.degrees(rate), split_hz) if st >= 0 else 0.0
                s1, fa_ = codec.pack("fm_freq", f_ccw, f_cw, 0)
                s2, fb_ = codec.pack_fm_rate(rate_dps, split_hz, flags, lock)
                for s in (s1, s2):
                    if s != 0:
                        status.note(s)
                frames = [(fa_.id, fa_.data), (fb_.id, fb_.data)]
                if (k + i) % status_every == status_every - 1:
                    sf = status.frame()
                    frames.append((sf.id, sf.data))
                t = (k + i + 1) / self.rate_hz
                yield Tick(float(t), frames, {"rate": rate_dps, "f1": f_ccw, "f2": f_cw,
                                              "lock": lock})
            k += nf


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
