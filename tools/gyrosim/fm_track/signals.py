"""Test signals with exactly known frequencies for the mode-frequency tracker.

Every generator returns the samples (float64) and the exact instantaneous frequency/amplitude
it used, so accuracy is measured against the definition, not against another estimator.
The phase of a tone is integrated analytically (no sample-by-sample accumulation): for a
constant frequency f, theta_n = 2 pi f n/fs + phi0 is evaluated as 2 pi * frac(f n/fs) with the
product f*n formed in extended precision (two-sum), so a 1e7-sample signal keeps 1e-16 phase
accuracy relative to a turn.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional, Sequence

import numpy as np


@dataclass
class Tone:
    """A component A(t) cos(theta(t)) of one pickoff.

    f_hz: carrier frequency; amp: amplitude (or an array of per-sample amplitudes); phase0: rad;
    fm_dev_hz, fm_hz: sinusoidal FM f(t) = f + dev cos(2 pi fm t); step_hz, step_t: a frequency
    step of step_hz at t = step_t (phase continuous)."""

    f_hz: float
    amp: float | np.ndarray = 1.0
    phase0: float = 0.0
    fm_dev_hz: float = 0.0
    fm_hz: float = 0.0
    step_hz: float = 0.0
    step_t: float = 0.0


def _frac_turns(f_hz: float, n: np.ndarray, fs: float) -> np.ndarray:
    """frac(f n / fs) accurately: split f/fs into a high part with few bits and a remainder."""
    r = f_hz / fs
    # r = hi + lo exactly representable products: hi has 26 significant bits
    hi = float(np.round(r * 2.0 ** 26) / 2.0 ** 26)
    lo = r - hi                            # exact (hi is r to 26 bits)
    a = hi * n.astype(np.float64)          # exact while n < 2^27
    a -= np.floor(a)
    b = lo * n
    t = a + b
    return t - np.floor(t)


def tone(fs: float, n: int, c: Tone) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Samples of one component, its instantaneous frequency (Hz) and amplitude per sample."""
    k = np.arange(n, dtype=np.int64)
    t = k / fs
    turns = _frac_turns(c.f_hz, k, fs)
    finst = np.full(n, float(c.f_hz))
    extra = np.zeros(n)
    if c.fm_dev_hz:
        # integral of dev cos(2 pi fm t) dt = dev/(2 pi fm) sin(2 pi fm t) (rad)
        extra += c.fm_dev_hz / c.fm_hz * np.sin(2 * np.pi * c.fm_hz * t)
        finst = finst + c.fm_dev_hz * np.cos(2 * np.pi * c.fm_hz * t)
    if c.step_hz:
        after = t >= c.step_t
        extra += np.where(after, 2 * np.pi * c.step_hz * (t - c.step_t), 0.0)
        finst = finst + np.where(after, c.step_hz, 0.0)
    theta = 2 * np.pi * turns + c.phase0 + extra
    amp = np.broadcast_to(np.asarray(c.amp, dtype=float), (n,)).copy()
    return amp * np.cos(theta), finst, amp


def noise_sigma(amp: float, snr_db: float) -> float:
    """Standard deviation of white noise that gives the SNR (signal power amp^2/2 over the
    full band 0..fs/2) for a tone of amplitude amp."""
    return float(np.sqrt(amp * amp / 2.0 / 10.0 ** (snr_db / 10.0)))


@dataclass
class Pickoffs:
    """Two pickoffs and the exact truth of both modes."""

    fs: float
    x: np.ndarray
    y: np.ndarray
    f1: np.ndarray
    f2: np.ndarray
    a1: np.ndarray
    a2: np.ndarray


def pickoffs(fs: float, n: int, m1: Tone, m2: Tone, leak: float = 0.0,
             snr_db: Optional[float] = None, seed: int = 1) -> Pickoffs:
    """x = mode 1 + leak * mode 2, y = mode 2 + leak * mode 1, each plus white noise at snr_db
    relative to its own main mode (None: no noise)."""
    s1, f1, a1 = tone(fs, n, m1)
    s2, f2, a2 = tone(fs, n, m2)
    x = s1 + leak * s2
    y = s2 + leak * s1
    if snr_db is not None:
        rng = np.random.default_rng(seed)
        x = x + rng.normal(0.0, noise_sigma(float(np.max(a1)), snr_db), n)
        y = y + rng.normal(0.0, noise_sigma(float(np.max(a2)), snr_db), n)
    return Pickoffs(fs, x, y, f1, f2, a1, a2)


def block_mean(v: np.ndarray, decim: int) -> np.ndarray:
    """Mean over each complete block of decim samples (the truth at the output rate)."""
    m = len(v) // decim
    return v[: m * decim].reshape(m, decim).mean(axis=1)
