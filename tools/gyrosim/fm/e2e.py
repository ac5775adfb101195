"""End to end on the simulated tapered-beam FM gyroscope: ROM time simulation -> pickoff
samples -> C mode-frequency tracker (gyrosim.fm_track.c) -> C estimator (gyrosim.fm.c).

Device: the tapered-beam ROM of gyrosim.fm.beam (weak form, alpha4 = alpha5 = 0) with DC
voltages that set its electrostatic nonlinearity (c21..c32); the sense voltage is tuned so the
two modes are matched at rest (the residual of the tuning, below 1e-9 of the frequency, is set
to zero), as an FM gyroscope is operated. Its modes are then circular for every rate W > 0
(q/p = -/+ i), and both appear in both pickoffs.

Lissajous FM: both modes excited, vector amplitudes rho_lo, rho_hi (tip deflection / gap), from
the linear mode shapes at the input rate; eqs. (46)-(47) integrated with DOP853 (rtol 1e-12)
for all rates at once. Pickoffs x = p, y = q sampled at fs = 16 f0 (f0 = omega1/(2 pi)).

Mode separation (firmware side, before the tracker): for a circular mode of frequency w the
3-tap central difference of the sense pickoff, D[y][n] = (y[n+1] - y[n-1])/2, equals
-/+ sin(w T) x[n] exactly (T = 1/fs; q = -m p shifted by 90 deg, m = +1 for the lower mode,
-1 for the upper one of the matched pair). Hence
    u = x - D[y] / sin(w_hi T)   cancels the upper mode exactly and keeps the lower one,
    v = x + D[y] / sin(w_lo T)   cancels the lower mode and keeps the upper one,
with w_lo, w_hi the frequencies the tracker follows (here the linear model's at the input rate;
an error dw leaves a leakage cot(w T) T dw, ~1e-8 for the nonlinear shifts). The kept mode has
amplitude |P| (1 + sin(w_kept T)/sin(w_cancelled T)), |P| = rho/sqrt(2) on a circular mode.
Tracker mode 0 runs on u, mode 1 on v, D = 16 (the boxcar nulls 2 f0 and DC, i.e. the
quadratic terms' second-harmonic and sum tones and the mixing image), bandwidth bw.

Estimate: the tracker outputs after settling (the first ``settle_frac`` of the run dropped)
averaged; uncorrected rate from the split alone (gk_fm_rate_from_split: the uncorrected pair
fails the two-frequency consistency test, its common mode is shifted), corrected rate from
gk_fm_rate_from_freqs_nl with the tracked amplitudes. The tracker's initial guesses are the
linear model's frequencies at the input rate (acquisition is covered by the tracker's tests).
"""

from __future__ import annotations

import functools
import math
import sys
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from gyrosim.fm import beam as fb
from gyrosim.fm.model import FMModel, _lmat, _null_right, scaled_model

DEG = math.pi / 180.0
SAMPLES_PER_PERIOD = 16
DECIM = 16
FREQ_TOL = 0.01  # rad/s: consistency tolerance of the two-frequency test (tracker + model)


def tuned_beam_config(V: float = 1.0) -> dict[str, Any]:
    """Beam estimator config with V_w = V and V_v tuned (secant) so omega2 = omega1; the
    residual is then set to zero (omega2 := omega1, c3 := c1). Cached per V (a copy)."""
    import copy
    return copy.deepcopy(_tuned_beam_config(float(V)))


@functools.lru_cache(maxsize=4)
def _tuned_beam_config(V: float) -> dict[str, Any]:
    p = fb.BeamParams()

    def gap(vv: float) -> tuple[float, dict]:
        c = fb.estimator_config(p, V_w=V, V_v=vv)
        return c["omega2"] - c["omega1"], c

    a, b = V, V * 1.001
    fa, _ = gap(a)
    fb_, cfg = gap(b)
    for _ in range(12):
        if fb_ == fa:
            break
        a, b, fa = b, b - fb_ * (b - a) / (fb_ - fa), fb_
        fb_, cfg = gap(b)
        if abs(fb_) < 1e-9 * cfg["omega1"]:
            break
    if abs(fb_) > 1e-6 * cfg["omega1"]:
        raise RuntimeError("sense-voltage tuning did not converge")
    cfg = dict(cfg)
    cfg["meta"] = dict(cfg["meta"], V_DC2=b, tuning_residual_rad_s=fb_)
    cfg["omega2"] = cfg["omega1"]
    cfg["c3"] = cfg["c1"]
    return cfg


@dataclass
class E2ERow:
    rate: float            # input rate, rad/s
    f_lo: float            # tracked frequencies, rad/s
    f_hi: float
    rho_lo: float          # tracked vector amplitudes
    rho_hi: float
    rate_uncorr: float     # rad/s, from the split alone
    st_uncorr: int
    rate_corr: float       # rad/s, amplitude-corrected two-frequency estimate
    st_corr: int
    locked: bool


def simulate_pickoffs(m: FMModel, rates_scaled: Sequence[float], rho_lo: float, rho_hi: float,
                      n_samples: int, progress: bool = False) -> np.ndarray:
    """x = p, y = q of eqs. (46)-(47) for each scaled rate (time unit 1/omega1), sampled at
    16 samples per 2 pi. Returns an array (n_rates, 2, n_samples)."""
    from scipy.integrate import solve_ivp
    R = np.asarray(rates_scaled, dtype=float)
    nr = len(R)
    y0 = np.zeros((nr, 4))
    for i, W in enumerate(R):
        wl, wh = (float(v) for v in m.freqs_mp(W))
        for wi, rho, ph in ((wl, rho_lo, 0.0), (wh, rho_hi, 0.7)):
            mu = _null_right(_lmat(m, W, wi))
            z = rho * mu * np.exp(1j * ph)
            y0[i] += [z[0].real, (1j * wi * z[0]).real, z[1].real, (1j * wi * z[1]).real]
    k1 = m.omega1 ** 2 + m.c2 * R ** 2
    k2 = m.omega2 ** 2 + m.c4 * R ** 2
    c11, c12 = m.c1 * R, m.c3 * R

    def f(t, s):
        p, dp, q, dq = s.reshape(nr, 4).T
        out = np.empty((nr, 4))
        out[:, 0] = dp
        out[:, 1] = -k1 * p - c11 * dq - m.c21 * p * p - m.c31 * p ** 3
        out[:, 2] = dq
        out[:, 3] = -k2 * q + c12 * dp - m.c22 * q * q - m.c32 * q ** 3
        return out.ravel()

    dt = 2.0 * math.pi / SAMPLES_PER_PERIOD
    t_eval = np.arange(n_samples) * dt
    sol = solve_ivp(f, (0.0, t_eval[-1]), y0.ravel(), method="DOP853", t_eval=t_eval,
                    rtol=1e-12, atol=1e-15)
    if not sol.success:
        raise RuntimeError(sol.message)
    Y = sol.y.reshape(nr, 4, -1)
    return Y[:, [0, 2], :]


def run(rates: Sequence[float], rho_lo: float = 0.02, rho_hi: float = 0.01,
        periods: float = 600.0, bw_hz: float = 250.0, settle_frac: float = 0.5,
        real: str = "double", V: float = 1.0, progress: bool = False,
        cfg: dict | None = None) -> tuple[list[E2ERow], dict]:
    """The end-to-end run; rates in rad/s (> 0). Returns (rows, info)."""
    from gyrosim.fm.c import Fm
    from gyrosim.fm_track.c import CTracker
    cfg = tuned_beam_config(V) if cfg is None else cfg
    m, s = scaled_model(cfg)
    f0 = cfg["omega1"] / (2.0 * math.pi)
    fs = SAMPLES_PER_PERIOD * f0
    n = int(periods * SAMPLES_PER_PERIOD)
    if progress:
        print(f"fm-e2e: simulating {len(rates)} rates x {periods:g} periods", file=sys.stderr)
    XY = simulate_pickoffs(m, [r / s for r in rates], rho_lo, rho_hi, n, progress)
    est = Fm(dict(cfg, freq_tol=FREQ_TOL), real, check=True)
    rows = []
    it = range(len(rates))
    if progress:
        from tqdm import tqdm
        it = tqdm(it, desc="fm-e2e tracker+estimator", file=sys.stderr, leave=False)
    for i in it:
        W = float(rates[i])
        x, y = XY[i, 0], XY[i, 1]
        st, wl, wh = est.forward(W)
        sl, sh = math.sin(wl / fs), math.sin(wh / fs)
        dy = 0.5 * (y[2:] - y[:-2])
        u = x[1:-1] - dy / sh        # lower mode kept, upper cancelled
        v = x[1:-1] + dy / sl        # upper mode kept, lower cancelled
        tr = CTracker(real, fs_hz=fs, f_hz=[wl / (2 * math.pi), wh / (2 * math.pi)],
                      bw_hz=bw_hz, decim=DECIM, modes=2)
        out = tr.process(u, v)
        k0 = int(settle_frac * len(out.df_hz))
        df = out.df_hz[k0:].mean(axis=0)
        amp = out.amp[k0:].mean(axis=0)
        f_lo = 2 * math.pi * (wl / (2 * math.pi) + df[0])
        f_hi = 2 * math.pi * (wh / (2 * math.pi) + df[1])
        r_lo = math.sqrt(2.0) * amp[0] / (1.0 + sl / sh)
        r_hi = math.sqrt(2.0) * amp[1] / (1.0 + sh / sl)
        su, ru, _ = est.rate_from_split(f_hi - f_lo)
        sc, rc, _ = est.rate_from_freqs_nl(f_lo, f_hi, r_lo, r_hi)
        rows.append(E2ERow(W, f_lo, f_hi, r_lo, r_hi, ru, su, rc, sc,
                           bool(out.locked[k0:].all())))
    info = {"fs_hz": fs, "f0_hz": f0, "decim": DECIM, "bw_hz": bw_hz, "periods": periods,
            "duration_s": n / fs, "rho_lo": rho_lo, "rho_hi": rho_hi, "real": real,
            "V_DC1": cfg["meta"]["V_DC1"], "V_DC2": cfg["meta"]["V_DC2"],
            "critical_rate": FMModel.from_dict(cfg).critical_rate()}
    return rows, info


def default_rates(quick: bool = False) -> list[float]:
    """1 deg/s .. 0.45 Wc of the beam (Wc = omega1; 0.5 Wc is the 3:1 internal resonance
    w_hi = 3 w_lo of this device, 1/3 Wc the 2:1 one)."""
    wc = fb.estimator_config(fb.BeamParams(), V_w=1.0, V_v=1.0)["omega1"]
    if quick:
        return [1.0 * DEG, 100.0 * DEG, 0.1 * wc]
    return [1.0 * DEG, 3.0 * DEG, 10.0 * DEG, 100.0 * DEG, 1e3 * DEG, 1e4 * DEG,
            0.05 * wc, 0.15 * wc, 0.25 * wc, 0.45 * wc]


def table(rows: list[E2ERow], status_str) -> list[str]:
    out = ["| input rate (deg/s) | tracked split (rad/s) | rho_lo | rho_hi | "
           "error uncorrected (deg/s) | rel. | error corrected (deg/s) | rel. | status | locked |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        eu = (r.rate_uncorr - r.rate) / DEG
        ec = (r.rate_corr - r.rate) / DEG
        out.append(f"| {r.rate / DEG:.6g} | {r.f_hi - r.f_lo:.6g} | {r.rho_lo:.4g} | "
                   f"{r.rho_hi:.4g} | {eu:+.3e} | {eu * DEG / r.rate:+.2e} | {ec:+.3e} | "
                   f"{ec * DEG / r.rate:+.2e} | {status_str(r.st_corr)} | "
                   f"{'yes' if r.locked else 'no'} |")
    return out


def plot(rows: list[E2ERow], info: dict, path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    W = np.array([r.rate for r in rows]) / DEG
    eu = np.abs([(r.rate_uncorr - r.rate) / r.rate for r in rows])
    ec = np.abs([(r.rate_corr - r.rate) / r.rate for r in rows])
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.loglog(W, eu, "o-", color="C3", label="uncorrected (split only)")
    ax.loglog(W, np.maximum(ec, 1e-16), "s-", color="C2",
              label="amplitude-corrected (gk_fm_rate_from_freqs_nl)")
    ax.set(xlabel="input rate [deg/s]", ylabel="|rate error| / rate",
           title=f"FM end to end, tapered beam (rho_lo={info['rho_lo']:g}, "
                 f"rho_hi={info['rho_hi']:g}, {info['real']})")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
