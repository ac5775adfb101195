"""Numerics of the validation report, written from the documented designs (no gyrosim model
imported): the TFG demodulator's designed magnitude response, the FM reduced-order model's
natural frequencies, the simulated noise (white and flicker-like) and its Allan-deviation
read-off.

Noise conventions (IEEE Std 952 style, rate in deg/s):
  white rate noise of one-sided PSD 2 N^2  ->  sigma_A(tau) = N / sqrt(tau)  (N = ARW)
  flicker rate noise of two-sided PSD B^2 / (2 pi f) (one-sided B^2 / (pi f))
                       ->  sigma_A = B sqrt(2 ln 2 / pi) = 0.664 B  (B = bias instability)
A discrete white sequence of standard deviation s at rate fs has N = s / sqrt(fs).
"""

from __future__ import annotations

import math

import numpy as np

FLICKER_FLOOR = math.sqrt(2.0 * math.log(2.0) / math.pi)  # 0.6643...


# ---- TFG demodulator: design response (tools/docs/tfg-demod.md, section 2) ----

def boxcar_mag(f: np.ndarray, fs: float, decim: int) -> np.ndarray:
    """|B(f)| of integrate-and-dump over decim samples at fs."""
    f = np.asarray(f, float)
    x = np.pi * f / fs
    with np.errstate(invalid="ignore", divide="ignore"):
        b = np.sin(decim * x) / (decim * np.sin(x))
    return np.abs(np.where(np.abs(np.sin(x)) < 1e-300, 1.0, b))


def design_response(f: np.ndarray, fs: float, decim: int, cutoff: float, order: int) -> np.ndarray:
    """|H(f)| = |B(f)| |W(f)|: boxcar times a bilinear (pre-warped) order-N Butterworth at
    fs/decim whose corner is raised so that |H(cutoff)| = 1/sqrt(2) exactly."""
    fout = fs / decim
    b = float(boxcar_mag(np.array([cutoff]), fs, decim)[0])
    g = math.tan(math.pi * cutoff / fout)
    if decim > 1:
        g *= (2.0 * b * b - 1.0) ** (-1.0 / (2 * order))
    f = np.asarray(f, float)
    ff = np.abs((f + 0.5 * fout) % fout - 0.5 * fout)  # folded by fout
    w = 1.0 / np.sqrt(1.0 + (np.tan(np.pi * ff / fout) / g) ** (2 * order))
    return boxcar_mag(f, fs, decim) * w


def tone_amplitudes(z: np.ndarray, fout: float, freqs: list[float]) -> np.ndarray:
    """|projection of z onto exp(-i 2 pi f t)| (amplitude of a negative-frequency tone f in the
    complex record z sampled at fout; the record holds an integer number of periods)."""
    n = np.arange(len(z))
    return np.array([abs(np.mean(z * np.exp(2j * np.pi * f * n / fout))) for f in freqs])


# ---- FM reduced-order model (tools/docs/fm.md, section 1) ----

def fm_natural_freqs(W: float, omega1: float, omega2: float, c1: float, c2: float, c3: float,
                     c4: float) -> tuple[float, float]:
    """Natural frequencies (rad/s, low <= high) of p'' + c1 W q' + (omega1^2 + c2 W^2) p = 0,
    q'' - c3 W p' + (omega2^2 + c4 W^2) q = 0: roots of
    w^4 - (a + b + c1 c3 W^2) w^2 + a b = 0, a = omega1^2 + c2 W^2, b = omega2^2 + c4 W^2."""
    a = omega1 ** 2 + c2 * W * W
    b = omega2 ** 2 + c4 * W * W
    g = c1 * c3 * W * W
    s = a + b + g
    # s^2 - 4ab written without cancellation (a, b > 0 below the critical rate)
    d = math.sqrt(max((a - b) ** 2 + 2.0 * (a + b) * g + g * g, 0.0))
    hi = 0.5 * (s + d)
    lo = a * b / hi
    return math.sqrt(lo), math.sqrt(hi)


def fm_split_slope(W: float, coef: dict, dW: float | None = None) -> float:
    """d(wn2 - wn1)/dW of the model above, central difference."""
    dW = dW or max(abs(W) * 1e-5, 1e-3)
    args = [coef[k] for k in ("omega1", "omega2", "c1", "c2", "c3", "c4")]
    lo1, hi1 = fm_natural_freqs(W + dW, *args)
    lo0, hi0 = fm_natural_freqs(W - dW, *args)
    return ((hi1 - lo1) - (hi0 - lo0)) / (2.0 * dW)


# ---- noise ----

def flicker(n: int, fs: float, B: float, rng: np.random.Generator) -> np.ndarray:
    """Flicker-like rate noise: white noise shaped in the frequency domain to the one-sided PSD
    B^2 / (pi f) (two-sided B^2 / (2 pi f), the IEEE 952 bias-instability form) for
    fs/n <= f <= fs/2 (zero mean)."""
    m = n // 2 + 1
    f = np.fft.rfftfreq(n, 1.0 / fs)
    psd = np.zeros(m)
    psd[1:] = B * B / (np.pi * f[1:])
    # a one-sided PSD S gives rfft coefficient variance S * fs * n / 2 (split on re and im)
    sd = np.sqrt(psd * fs * n / 4.0)
    spec = sd * (rng.standard_normal(m) + 1j * rng.standard_normal(m))
    spec[0] = 0.0
    if n % 2 == 0:
        spec[-1] = spec[-1].real * math.sqrt(2.0)
    return np.fft.irfft(spec, n)


def allan(x: np.ndarray, rate: float, n_taus: int = 40):
    """Overlapping Allan deviation of a rate record (allantools.oadev, 'freq' data).
    Returns (taus, adev, errors)."""
    import allantools

    taus = np.unique(np.logspace(0, math.log10(max(len(x) // 5, 2)), n_taus).astype(int)) / rate
    t, ad, ade, _ = allantools.oadev(np.asarray(x, float), rate=rate, data_type="freq", taus=taus)
    return np.asarray(t), np.asarray(ad), np.asarray(ade)


def read_off(taus: np.ndarray, adev: np.ndarray) -> dict:
    """Angle random walk and bias instability read off an Allan-deviation curve, the usual way:
    ARW = value of the fitted -1/2 slope line at tau = 1 s (fit over the points whose local
    slope is within 0.15 of -1/2, else sigma(1 s) interpolated); BI = min(sigma) / 0.664."""
    lt, la = np.log10(taus), np.log10(adev)
    slope = np.gradient(la, lt)
    sel = np.abs(slope + 0.5) < 0.15
    if sel.sum() >= 3:
        c = np.mean(la[sel] + 0.5 * lt[sel])
        arw = 10.0 ** c
    else:
        arw = float(10.0 ** np.interp(0.0, lt, la))
    i = int(np.argmin(adev))
    return {"arw": float(arw), "bi": float(adev[i] / FLICKER_FLOOR), "tau_min": float(taus[i]),
            "sigma_min": float(adev[i])}


def predicted_adev(taus: np.ndarray, N: float, B: float) -> np.ndarray:
    """White + flicker model: sqrt(N^2/tau + (0.664 B)^2)."""
    return np.sqrt(N * N / taus + (FLICKER_FLOOR * B) ** 2)


def rate_noise(n: int, fs: float, N: float, B: float, fmax: float,
               rng: np.random.Generator) -> np.ndarray:
    """Band-limited rate noise sampled at fs: white of ARW N (two-sided PSD N^2, one-sided
    2 N^2) plus flicker of bias instability B (one-sided B^2 / (pi f)), both only for
    fs/n <= f <= fmax. A physical rate input has no content near the carrier; a white sequence
    at the carrier's sample rate would also reach the demodulator through the 2 f0 mixing
    product and raise the baseband noise by sqrt(1.5)."""
    m = n // 2 + 1
    f = np.fft.rfftfreq(n, 1.0 / fs)
    psd = np.zeros(m)
    band = (f > 0) & (f <= fmax)
    psd[band] = 2.0 * N * N + B * B / (np.pi * f[band])
    sd = np.sqrt(psd * fs * n / 4.0)
    spec = sd * (rng.standard_normal(m) + 1j * rng.standard_normal(m))
    return np.fft.irfft(spec, n)
