"""Reference model of the mode-frequency tracker's loop (numpy; independent of the C code).

Design (tools/docs/fm-track-design.md): the analog type-2 loop
    Hf(s) = wn^2 / (s^2 + 2 zeta wn s + wn^2)            (input frequency -> frequency output)
    H(s)  = (2 zeta wn s + wn^2) / (s^2 + 2 zeta wn s + wn^2)  (input phase -> loop phase)
with wn chosen so that |Hf| = 1/sqrt(2) at bw; discretised at T = D/fs by mapping its poles
with z = exp(sT) onto the loop
    nu_{k+1} = nu_k + Ki e_k,  phi_{k+1} = phi_k + nu_{k+1} + Kp e_k,
whose frequency response is Hf(z) = Ki z^2 / (z^2 + (Kp + Ki - 2) z + 1 - Kp).

:func:`simulate` is a straightforward numpy/Python re-implementation of the whole tracker from
its definition (exact cos/sin mixing, exact atan2) for comparisons with the C code.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np


@dataclass(frozen=True)
class LoopDesign:
    fs: float
    decim: int
    bw_hz: float
    zeta: float
    wn: float      # rad/s
    kp: float
    ki: float

    @property
    def fout(self) -> float:
        return self.fs / self.decim

    @property
    def T(self) -> float:
        return self.decim / self.fs


def corner_ratio(zeta: float) -> float:
    """wn / (2 pi f_3dB) of wn^2/(s^2 + 2 zeta wn s + wn^2): solves |Hf(j x wn)|^2 = 1/2."""
    # |Hf|^2 = 1/((1 - x^2)^2 + 4 zeta^2 x^2) = 1/2  -> quadratic in x^2
    b = 4 * zeta ** 2 - 2
    x2 = (-b + np.sqrt(b * b + 4)) / 2
    return float(np.sqrt(x2))


def design(fs: float, decim: int, bw_hz: float, zeta: float = 1 / np.sqrt(2)) -> LoopDesign:
    T = decim / fs
    wn = 2 * np.pi * bw_hz / corner_ratio(zeta)
    p = np.exp(complex(-zeta * wn, wn * np.sqrt(1 - zeta ** 2)) * T)  # one pole, z = e^{sT}
    # z^2 - 2 Re(p) z + |p|^2 = z^2 + (Kp + Ki - 2) z + (1 - Kp)
    kp = 1 - abs(p) ** 2
    ki = 2 - kp - 2 * p.real
    return LoopDesign(fs, decim, bw_hz, zeta, wn, kp, ki)


def freq_response_analog(d: LoopDesign, f_hz) -> np.ndarray:
    s = 2j * np.pi * np.asarray(f_hz, dtype=float)
    return d.wn ** 2 / (s * s + 2 * d.zeta * d.wn * s + d.wn ** 2)


def freq_response(d: LoopDesign, f_hz, measured: bool = True) -> np.ndarray:
    """Discrete frequency response of the frequency output to a frequency modulation at f_hz.
    measured=True includes what the signal path does before the loop: the block mean of the
    phase (boxcar of D samples, |B(f)| = |sin(pi f D/fs)/(D sin(pi f/fs))|) and the first
    difference of block phases (a mean of the frequency over one output interval)."""
    f = np.asarray(f_hz, dtype=float)
    z = np.exp(2j * np.pi * f * d.T)
    h = d.ki * z ** 2 / (z ** 2 + (d.kp + d.ki - 2) * z + (1 - d.kp))
    if measured:
        D = d.decim
        with np.errstate(invalid="ignore", divide="ignore"):
            box = np.where(f == 0, 1.0, np.sin(np.pi * f * D / d.fs) / (D * np.sin(np.pi * f / d.fs)))
            dif = np.where(f == 0, 1.0, np.sin(np.pi * f * d.T) / (np.pi * f * d.T))
        h = h * box * dif
    return h


def step_response(d: LoopDesign, n_out: int) -> np.ndarray:
    """Frequency output (fraction of the step) of the discrete loop after a unit step of the
    per-block frequency at output 0 (linear loop)."""
    # nu_{k+1} = Hf(z) Omega: Ki z^2/(z^2 + a1 z + a0) -> y_k = Ki u_k - a1 y_{k-1} - a0 y_{k-2}
    a1 = d.kp + d.ki - 2
    a0 = 1 - d.kp
    y = np.zeros(n_out)
    for k in range(n_out):
        y[k] = d.ki - a1 * (y[k - 1] if k >= 1 else 0.0) - a0 * (y[k - 2] if k >= 2 else 0.0)
    return y


def noise_bw_hz(d: LoopDesign) -> float:
    """One-sided noise bandwidth of H(s) (Hz): integral of |H|^2 over 0..inf = wn (zeta +
    1/(4 zeta)) / 2."""
    return d.wn * (d.zeta + 1 / (4 * d.zeta)) / 2


def simulate(x: np.ndarray, fs: float, f0: float, decim: int, bw_hz: float,
             zeta: float = 1 / np.sqrt(2)) -> tuple[np.ndarray, np.ndarray]:
    """Reference tracker on one pickoff: exact mixing exp(-j theta_n) with theta_n = 2 pi f0
    n/fs + phi_k, block mean times 2, removal of the mixing image (z = a + g conj(a),
    g = exp(-j 2 theta_last) (1/D) sum_{m<D} exp(j 2 w m)), exact arg, the loop above.
    Returns (f_hz, amp) per output (amplitude without droop correction)."""
    d = design(fs, decim, bw_hz, zeta)
    D = decim
    m = len(x) // D
    n = np.arange(m * D)
    base = np.exp(-2j * np.pi * ((f0 / fs * n) % 1.0))
    blocks = (2.0 / D) * (x[: m * D] * base).reshape(m, D).sum(axis=1)
    w = 2 * np.pi * f0 / fs
    C = np.exp(2j * w * np.arange(D)).mean()
    last = 2 * np.pi * ((f0 / fs * (np.arange(m) * D + D - 1)) % 1.0)
    phi = 0.0
    nu = 0.0
    fo = np.empty(m)
    am = np.empty(m)
    for k in range(m):
        z = blocks[k] * np.exp(-1j * phi)
        g = C * np.exp(-2j * (last[k] + phi))
        z = (z - g * np.conj(z)) / (1 - abs(C) ** 2)
        e = float(np.angle(z))
        nu = nu + d.ki * e
        phi = phi + nu + d.kp * e
        fo[k] = f0 + nu * d.fout / (2 * np.pi)
        am[k] = abs(z)
    return fo, am


def fit_sinusoid(y: np.ndarray, t: np.ndarray, f_hz: float) -> tuple[float, float, float]:
    """Least-squares y ~ c + a cos(2 pi f t) + b sin(2 pi f t): (c, amplitude, phase)."""
    A = np.column_stack([np.ones_like(t), np.cos(2 * np.pi * f_hz * t), np.sin(2 * np.pi * f_hz * t)])
    c, a, b = np.linalg.lstsq(A, y, rcond=None)[0]
    return float(c), float(np.hypot(a, b)), float(np.arctan2(-b, a))
