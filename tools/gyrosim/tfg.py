"""Reference model of a MEMS tuning-fork gyroscope (TFG) with imbalance, vibration and
nonlinear parallel-plate sensing, and the reference sense demodulator.

Written from Fang, Dong, Zhao, Yan, Teh, Wang, "Vibration-Induced Errors in MEMS Tuning Fork
Gyroscopes with Imbalance", Sensors 18 (2018) 1755 (equation numbers below refer to it).
The derivations, corrected formulas and the measured tables are in tools/docs/tfg.md.

Public API (stable; the C demodulator of include/gyrokit/tfg.h is compared against it):

* :func:`reference_demod` - mixing + Butterworth low-pass + decimation.
* :func:`diff_capacitance` / :func:`linearize_capacitance` - eqs. A1-A2 and their exact inverse.
* :class:`TFGParams`, :func:`simulate`, :func:`calibrate`, :func:`read_rate` - the plant.
* closed forms of section 4 (``omega_*``, ``rho_*``, ``eta_*``).

Units: SI throughout (m, kg, N, s, F), angles in rad unless a name says ``_deg``/``_dps``.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Iterable, Sequence

import numpy as np
import scipy.linalg
import scipy.signal

G0 = 9.80665          # m/s^2 per g
EPS0 = 8.8541878128e-12  # F/m

# ---------------------------------------------------------------------------------------------
# Reference demodulator
# ---------------------------------------------------------------------------------------------

DEMOD_ORDER_MIN = 1
DEMOD_ORDER_MAX = 8


def demod_check(fs: float, f0: float, cutoff_hz: float, order: int, decim: int) -> None:
    """Raise ValueError unless (fs, f0, cutoff_hz, order, decim) is a valid demodulator setup.

    Rules: all values finite; fs > 0; 0 < f0 < fs/2 (internal reference below Nyquist);
    integer order in [1, 8]; integer decim >= 1; 0 < cutoff_hz < fs/(2*decim) (the low-pass
    corner must lie below the output Nyquist frequency).
    """
    for name, val in (("fs", fs), ("f0", f0), ("cutoff_hz", cutoff_hz)):
        if not np.isfinite(val):
            raise ValueError(f"{name} must be finite, got {val!r}")
    if fs <= 0:
        raise ValueError(f"fs must be > 0, got {fs}")
    if not 0 < f0 < fs / 2:
        raise ValueError(f"f0 must satisfy 0 < f0 < fs/2 = {fs / 2}, got {f0}")
    if int(order) != order or not DEMOD_ORDER_MIN <= order <= DEMOD_ORDER_MAX:
        raise ValueError(f"order must be an integer in [{DEMOD_ORDER_MIN}, {DEMOD_ORDER_MAX}], got {order}")
    if int(decim) != decim or decim < 1:
        raise ValueError(f"decim must be an integer >= 1, got {decim}")
    if not 0 < cutoff_hz < fs / (2 * decim):
        raise ValueError(f"cutoff_hz must satisfy 0 < cutoff < fs/(2*decim) = {fs / (2 * decim)}, got {cutoff_hz}")


def demod_sos(fs: float, cutoff_hz: float = 100.0, order: int = 4) -> np.ndarray:
    """Second-order sections of the demodulator low-pass: ``scipy.signal.butter(order, cutoff_hz,
    btype='low', fs=fs, output='sos')`` (digital Butterworth by the bilinear transform with the
    corner pre-warped, so |H| = 1/sqrt(2) exactly at cutoff_hz and |H(0)| = 1)."""
    return scipy.signal.butter(int(order), cutoff_hz, btype="low", fs=fs, output="sos")


def reference_phase(n: np.ndarray, fs: float, f0: float, phase_rad: float) -> np.ndarray:
    """Reference phase theta[n] = 2*pi*f0*n/fs + phase_rad (n = 0, 1, ... is the input sample
    index, so sample n is taken at t = n/fs). Computed as 2*pi*frac(f0*n/fs) + phase_rad to keep
    full double precision for long records."""
    cyc = np.mod(np.asarray(n, dtype=np.float64) * (f0 / fs), 1.0)
    return 2.0 * np.pi * cyc + phase_rad


def reference_demod(samples, fs: float, f0: float, phase_rad: float = 0.0, cutoff_hz: float = 100.0,
                    order: int = 4, decim: int = 1, scale: float = 1.0, reference=None):
    """Reference synchronous demodulator of the sense signal. Returns ``(rate, quad)``.

    Exact definition (the C demodulator matches it sample for sample up to rounding):

    1. Input sample x[n] is taken at t_n = n/fs, n = 0 .. N-1.
    2. Reference: internal NCO with theta[n] = 2*pi*f0*n/fs + phase_rad, r_i[n] = cos(theta[n]),
       r_q[n] = sin(theta[n]).  External mode (``reference`` given): ``reference`` is an array of
       shape (N,) giving r_i[n] (then r_q is not available and ``quad`` is all NaN) or of shape
       (N, 2) giving columns (r_i[n], r_q[n]); f0 and phase_rad then only enter the validity
       check. External references are used as supplied (unit amplitude expected; any other
       amplitude multiplies the outputs).
    3. Mixing: p[n] = 2*x[n]*r_i[n], q[n] = 2*x[n]*r_q[n].
    4. Low-pass: both through the same ``order``-th order digital Butterworth low-pass with corner
       ``cutoff_hz`` (see :func:`demod_sos`), applied with ``scipy.signal.sosfilt`` from zero
       initial state (the filter starts at rest at n = 0).
    5. Decimation: keep samples n = decim-1, 2*decim-1, ... (output k is the filter output at
       input index n_k = (k+1)*decim - 1, i.e. at t = n_k/fs; with decim = 1 every sample).
    6. Scaling: rate = scale * LP(p)[n_k], quad = scale * LP(q)[n_k].

    Hence an input x[n] = A*cos(theta[n]) + B*sin(theta[n]) settles to rate = scale*A and
    quad = scale*B (the 2*f0 mixing images are attenuated by the low-pass).

    Parameters: samples (N,) real; fs sample rate (Hz); f0 reference frequency (Hz); phase_rad
    reference phase (rad); cutoff_hz low-pass -3 dB corner (Hz); order Butterworth order
    (integer 1..8); decim decimation factor (integer >= 1); scale output scale factor.
    Raises ValueError on an invalid setup (see :func:`demod_check`) or non-finite samples.
    Output length is floor(N/decim).
    """
    demod_check(fs, f0, cutoff_hz, order, decim)
    if not np.isfinite(phase_rad) or not np.isfinite(scale):
        raise ValueError("phase_rad and scale must be finite")
    x = np.asarray(samples, dtype=np.float64)
    if x.ndim != 1:
        raise ValueError("samples must be one-dimensional")
    if not np.all(np.isfinite(x)):
        raise ValueError("samples must be finite")
    n = np.arange(x.size)
    if reference is None:
        th = reference_phase(n, fs, f0, phase_rad)
        ri, rq = np.cos(th), np.sin(th)
    else:
        r = np.asarray(reference, dtype=np.float64)
        if r.shape == (x.size,):
            ri, rq = r, None
        elif r.shape == (x.size, 2):
            ri, rq = r[:, 0], r[:, 1]
        else:
            raise ValueError(f"reference must have shape ({x.size},) or ({x.size}, 2), got {r.shape}")
        if not np.all(np.isfinite(r)):
            raise ValueError("reference must be finite")
    sos = demod_sos(fs, cutoff_hz, order)
    rate = scipy.signal.sosfilt(sos, 2.0 * x * ri)[decim - 1::decim] * scale
    if rq is None:
        quad = np.full_like(rate, np.nan)
    else:
        quad = scipy.signal.sosfilt(sos, 2.0 * x * rq)[decim - 1::decim] * scale
    return rate, quad


def demod_output_times(n_samples: int, fs: float, decim: int = 1) -> np.ndarray:
    """Times (s) of the outputs of :func:`reference_demod`: t_k = ((k+1)*decim - 1)/fs."""
    k = np.arange(n_samples // decim)
    return ((k + 1) * decim - 1) / fs


# ---------------------------------------------------------------------------------------------
# Differential parallel-plate sense capacitance (Appendix A) and its exact inverse
# ---------------------------------------------------------------------------------------------

def diff_capacitance(v, eps_as: float, d1: float, d2: float):
    """Differential readout of one gyro, eqs. (A1)/(A2):
    dC = C1 - C2 = 4*eps_as*v*(1/(d1^2 - v^2) - 1/(d2^2 - v^2)).

    v sense displacement (m, |v| < d1), eps_as permittivity times overlap area of one capacitor
    group (F*m; multiply by the number of plates per group), d1 < d2 the two initial gaps (m).
    """
    v = np.asarray(v, dtype=np.float64)
    v2 = v * v
    return 4.0 * eps_as * v * (1.0 / (d1 * d1 - v2) - 1.0 / (d2 * d2 - v2))


def linearize_capacitance(dC, eps_as: float, d1: float, d2: float, tol: float = 1e-15,
                          max_iter: int = 60):
    """Exact inverse of :func:`diff_capacitance`: the displacement v (m) with |v| < d1 that
    produces the differential readout dC (F).

    Writing y = dC / (4*eps_as*(d2^2 - d1^2)), eq. (A1) is y = g(v) = v / ((d1^2-v^2)(d2^2-v^2)),
    odd and strictly increasing on (-d1, d1) (numerator increasing, denominator positive and
    decreasing in |v|), so the inverse is unique. It is found by Newton's method on g, safeguarded
    by bisection inside the bracket [0, d1) applied to |y| (vectorised over dC).
    Raises ValueError for d1 <= 0, d2 <= d1, eps_as <= 0 or non-finite dC.
    """
    if not (d1 > 0 and d2 > d1 and eps_as > 0):
        raise ValueError("need 0 < d1 < d2 and eps_as > 0")
    dC = np.asarray(dC, dtype=np.float64)
    if not np.all(np.isfinite(dC)):
        raise ValueError("dC must be finite")
    a, c = d1 * d1, d2 * d2
    y = dC / (4.0 * eps_as * (c - a))
    s = np.sign(y)
    ya = np.abs(y)
    lo = np.zeros_like(ya)
    hi = np.full_like(ya, d1)
    v = np.minimum(ya * a * c, 0.5 * d1)  # linear estimate, kept inside the bracket
    for _ in range(max_iter):
        v2 = v * v
        den = (a - v2) * (c - v2)
        f = v / den - ya
        # d/dv [v/((a-v^2)(c-v^2))] = (a*c + v^2*(... )) / den^2 ; written out:
        dg = (den + 2.0 * v2 * ((c - v2) + (a - v2))) / (den * den)
        lo = np.where(f < 0, v, lo)
        hi = np.where(f > 0, v, hi)
        vn = v - f / dg
        bad = ~((vn > lo) & (vn < hi))
        vn = np.where(bad, 0.5 * (lo + hi), vn)
        done = np.abs(vn - v) <= tol * np.maximum(np.abs(vn), 1e-300) + 1e-30 * d1
        v = vn
        if np.all(done):
            break
    return s * v
