"""Figures 9-11 and 14 of the FM tapered-beam paper from the reference model (gyrosim.fm), with
the C estimator's output drawn over them (``gyrosim fm-plots``), and the tapered-beam
figures (``gyrosim fm-beam-plots``).

Device coefficients come from the tapered-beam reduced-order model (gyrosim.fm.beam,
weak form). Curves: reference (numerical eigenvalues of eq. 41 / eq. 76). Markers: the C
library (lib/fm.c through gyrosim.fm.c) - the estimate Omega_hat of the C inverse applied to the
reference frequencies, drawn at (Omega_hat, reference value): on the curve when the inverse is
right; hollow markers flag GK_W_DEAD_ZONE, no marker means an error status (critical point).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from gyrosim.fm.paper import AREA_X100  # electrode area of the paper's ~5 V pull-in

DEFAULT_OUT = Path(__file__).resolve().parents[2] / "docs" / "img"


def _config(alpha4, alpha5, V_w=0.0, V_v=0.0, area=None):
    from gyrosim.fm.beam import BeamParams, estimator_config
    kw = dict(alpha4=alpha4, alpha5=alpha5)
    if area is not None:
        kw.update(A_w=area, A_v=area)
    cfg = estimator_config(BeamParams(**kw), V_w, V_v)
    cfg.pop("meta", None)
    return cfg


def _ref_freqs(m, W):
    out = np.array([m.eig_freqs(w) for w in W])
    return out[:, 0], out[:, 1]


def _c_estimates(c, lo, hi, gamma=None):
    est, ok, dz = [], [], []
    for a, b in zip(lo, hi):
        if gamma is None:
            st, w, _ = c.rate_from_freqs(a, b)
        else:
            st, w, _ = c.rate_from_freqs_nl(a, b, gamma)
        est.append(w)
        ok.append(st == 0)
        dz.append(st == 1)
    return np.array(est), np.array(ok), np.array(dz)


def _overlay(ax, x, y, ok, dz, color):
    ax.plot(x[ok], y[ok], "o", ms=4, color=color, zorder=3)
    ax.plot(x[dz], y[dz], "o", ms=4, mfc="none", color=color, zorder=3)


def fig9(out: Path, real: str) -> Path:
    import matplotlib.pyplot as plt
    from gyrosim.fm.c import Fm
    from gyrosim.fm.model import FMModel
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for alpha, col in zip((-0.3, 0.0, 0.3, 0.5), ("C0", "C1", "C2", "C3")):
        cfg = _config(alpha, alpha)
        m, c = FMModel.from_dict(cfg), Fm(cfg, real)
        wc = m.critical_rate()
        W = np.linspace(0.0, 1.6 * wc, 400)
        lo, hi = _ref_freqs(m, W)
        a1.plot(W / 1e3, lo / (2e3 * np.pi), "-", color=col, label=f"alpha4=alpha5={alpha}")
        a1.plot(W / 1e3, hi / (2e3 * np.pi), "--", color=col)
        a2.plot(W / 1e3, (hi - lo) / (2e3 * np.pi), "-", color=col, label=f"alpha={alpha}")
        Wm = np.linspace(0.04, 1.5, 18) * wc
        lo_m, hi_m = _ref_freqs(m, Wm)
        est, ok, dz = _c_estimates(c, lo_m, hi_m)
        _overlay(a1, est / 1e3, lo_m / (2e3 * np.pi), ok, dz, col)
        _overlay(a2, est / 1e3, (hi_m - lo_m) / (2e3 * np.pi), ok, dz, col)
    a1.set(xlabel="angular rate Omega [krad/s]", ylabel="natural frequency [kHz]",
           title="Fig. 9a: wn1 (solid), wn2 (dashed)")
    a2.set(xlabel="angular rate Omega [krad/s]", ylabel="split wn2 - wn1 [kHz]",
           title="Fig. 9b: split; markers = C estimate (none beyond critical)")
    a1.legend(fontsize=7)
    a2.legend(fontsize=7)
    return _save(fig, out / "fm_fig9.png")


def fig10(out: Path, real: str) -> Path:
    import matplotlib.pyplot as plt
    from gyrosim.fm.c import Fm
    from gyrosim.fm.model import FMModel
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2))
    cases = ((0.5, 0.5), (0.4, 0.2), (0.5, 0.2), (0.5, 0.1), (0.5, 0.0))
    for (a4, a5), col in zip(cases, ("k", "C0", "C1", "C2", "C3")):
        cfg = _config(a4, a5)
        m, c = FMModel.from_dict(cfg), Fm(cfg, real)
        W = np.linspace(0.0, 6000.0, 300)
        lo, hi = _ref_freqs(m, W)
        lab = f"alpha4={a4}, alpha5={a5}"
        a1.plot(W, lo / (2e3 * np.pi), "-", color=col, label=lab)
        a1.plot(W, hi / (2e3 * np.pi), "--", color=col)
        a2.plot(W, (hi - lo) / (2 * np.pi), "-", color=col, label=lab)
        Wm = np.linspace(100.0, 5900.0, 16)
        lo_m, hi_m = _ref_freqs(m, Wm)
        est, ok, dz = _c_estimates(c, lo_m, hi_m)
        _overlay(a2, est, (hi_m - lo_m) / (2 * np.pi), ok, dz, col)
    a1.set(xlabel="Omega [rad/s]", ylabel="natural frequency [kHz]",
           title="Fig. 10a: unequal shape factors")
    a2.set(xlabel="Omega [rad/s]", ylabel="split [Hz]",
           title="Fig. 10b: split; hollow = C dead-zone flag")
    a2.legend(fontsize=7)
    return _save(fig, out / "fm_fig10.png")


def fig11(out: Path, real: str) -> Path:
    import matplotlib.pyplot as plt
    from gyrosim.fm.c import Fm
    from gyrosim.fm.model import FMModel
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for (v1, v2), col in zip(((2.5, 2.5), (3.0, 2.0), (3.5, 1.5)), ("k", "C3", "C0")):
        cfg = _config(0.0, 0.0, v1, v2, area=AREA_X100)
        m, c = FMModel.from_dict(cfg), Fm(cfg, real)
        W = np.linspace(0.0, 5000.0, 300)
        lo, hi = _ref_freqs(m, W)
        lab = f"V_DC1={v1} V, V_DC2={v2} V"
        a1.plot(W, lo / (2e3 * np.pi), "-", color=col, label=lab)
        a1.plot(W, hi / (2e3 * np.pi), "--", color=col)
        a2.plot(W, (hi - lo) / (2 * np.pi), "-", color=col, label=lab)
        Wm = np.linspace(50.0, 4900.0, 18)
        lo_m, hi_m = _ref_freqs(m, Wm)
        est, ok, dz = _c_estimates(c, lo_m, hi_m)
        _overlay(a2, est, (hi_m - lo_m) / (2 * np.pi), ok, dz, col)
    a1.set(xlabel="Omega [rad/s]", ylabel="natural frequency [kHz]",
           title="Fig. 11a: DC-voltage asymmetry (alpha = 0)")
    a2.set(xlabel="Omega [rad/s]", ylabel="split [Hz]",
           title="Fig. 11b: split; hollow = C dead-zone flag")
    a2.legend(fontsize=7)
    return _save(fig, out / "fm_fig11.png")


def fig14(out: Path, real: str, gamma: float = 1.0) -> Path:
    import matplotlib.pyplot as plt
    from gyrosim.fm.c import Fm
    from gyrosim.fm.model import FMModel, freqs_nl_pair
    fig, axs = plt.subplots(2, 3, figsize=(14, 7.5))
    for j, alpha in enumerate((0.3, 0.0, -0.3)):
        cfg = _config(alpha, alpha, 1.0, 1.0, area=AREA_X100)
        m, c = FMModel.from_dict(cfg), Fm(cfg, real)
        W = np.linspace(50.0, 0.9 * m.critical_rate(), 120)
        lo, hi = _ref_freqs(m, W)
        nl = np.array([freqs_nl_pair(m, w, gamma, gamma) for w in W])
        pp = np.array([m.freqs_nl(w, gamma, "paper") for w in W])
        ax = axs[0, j]
        ax.plot(W / 1e3, lo / (2e3 * np.pi), "k--", lw=1, label="linear (eq. 43)")
        ax.plot(W / 1e3, hi / (2e3 * np.pi), "k--", lw=1)
        ax.plot(W / 1e3, nl[:, 0] / (2e3 * np.pi), "C3-", label=f"coupled pair, rho_lo=rho_hi={gamma}")
        ax.plot(W / 1e3, nl[:, 1] / (2e3 * np.pi), "C3-")
        ax.plot(W / 1e3, pp[:, 0] / (2e3 * np.pi), "C0:", label="eq. 76 as printed")
        ax.plot(W / 1e3, pp[:, 1] / (2e3 * np.pi), "C0:")
        ax.set(title=f"Fig. 14: alpha4=alpha5={alpha}", xlabel="Omega [krad/s]",
               ylabel="frequency [kHz]")
        ax.legend(fontsize=7)
        ax = axs[1, j]
        ax.plot(W / 1e3, (hi - lo) / (2e3 * np.pi), "k--", lw=1, label="linear split")
        ax.plot(W / 1e3, (nl[:, 1] - nl[:, 0]) / (2e3 * np.pi), "C3-", label="nonlinear split")
        Wm = np.linspace(0.05, 0.85, 14) * m.critical_rate()
        lo_m, hi_m = _ref_freqs(m, Wm)
        nl_m = np.array([freqs_nl_pair(m, w, gamma, gamma) for w in Wm])
        est, ok, dz = _c_estimates(c, nl_m[:, 0], nl_m[:, 1], gamma)
        _overlay(ax, est / 1e3, (hi_m - lo_m) / (2e3 * np.pi), ok, dz, "C2")
        ax.plot([], [], "o", color="C2", ms=4, label="C: amplitude-corrected estimate")
        ax.set(xlabel="Omega [krad/s]", ylabel="split [kHz]",
               title="C: corrected estimate at linear split")
        ax.legend(fontsize=7)
    return _save(fig, out / "fm_fig14.png")


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt
    plt.close(fig)
    return path


def beam_figures(outdir: Path, points: int = 41, n_paper: int = 12, n_dqm: int = 20) -> list[Path]:
    """Tapered-beam figures: split vs rate (paper Fig. 8), DQM convergence (Fig. 6a), pull-in
    curves (Fig. 5). Returns the PNG paths."""
    from gyrosim.fm import beam as fb
    from gyrosim.fm.paper import FIG5_PARAMS
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from gyrosim import progress

    outdir.mkdir(parents=True, exist_ok=True)
    p0 = fb.BeamParams()
    tau = p0.tau

    # Figure 8: coupled DQM frequencies vs rate, alpha4 = alpha5 = 0 and 0.5
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, al in zip(axes, (0.0, 0.5)):
        p = p0.replace(alpha4=al, alpha5=al)
        q = fb.DQM(p, n_paper)
        r = fb.rom_coefficients(p, form="weak", n=n_dqm)
        om_max = 1.2 * r.omega1
        Om = np.linspace(0.0, om_max, points)
        dq = np.array([fb.coupled_frequencies(p, o, n_paper, dqm=q)
                       for o in progress.bar(Om, desc=f"fig 8 a={al:g}")])
        lo, hi = fb.rom_frequencies(r, Om)
        ax.plot(Om * tau, dq[:, 0] * tau, "o", ms=3, label="DQM $\\omega_{n1}$")
        ax.plot(Om * tau, dq[:, 1] * tau, "s", ms=3, label="DQM $\\omega_{n2}$")
        ax.plot(Om * tau, lo * tau, "-", lw=1, label="ROM eq. 43")
        ax.plot(Om * tau, hi * tau, "-", lw=1)
        ax.set_title(f"$\\alpha_4=\\alpha_5={al:g}$")
        ax.set_xlabel("angular rate $\\Omega$ [rad/s]")
        ax.set_ylabel("natural frequency [rad/s]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    f8 = outdir / "fm-beam-fig8-split.png"
    fig.savefig(f8, dpi=110)
    plt.close(fig)

    # Figure 6a analogue: convergence of the first frequency in the grid size
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ns = np.arange(6, 25)
    for al in (0.0, 0.3, 0.5):
        p = p0.replace(alpha4=al, alpha5=al)
        ref = fb.direction_modes(p, "drive", 30, nmodes=1)[0][0]
        err = [abs(fb.direction_modes(p, "drive", int(n), nmodes=1)[0][0] / ref - 1) + 1e-16
               for n in ns]
        ax.semilogy(ns, err, "o-", ms=3, label=f"$\\alpha_4=\\alpha_5={al:g}$")
    ax.set_xlabel("DQM grid points n")
    ax.set_ylabel("|omega1(n)/omega1(30) - 1|")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    f6 = outdir / "fm-beam-convergence.png"
    fig.savefig(f6, dpi=110)
    plt.close(fig)

    # Figure 5 analogue: tip deflection vs DC voltage up to pull-in (Fig.-5 parameters)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    pf = fb.BeamParams(**FIG5_PARAMS)
    for ax, d in zip(axes, ("drive", "sense")):
        for a4 in (-0.2, 0.0, 0.2, 0.5):
            p = pf.replace(alpha4=a4)
            q = fb.DQM(p, n_paper)
            Vpi, _ = fb.pull_in_voltage(p, d, n_paper)
            Vs = np.linspace(0.0, Vpi * 0.9999, 60)
            u = None
            tips = []
            for V in Vs:
                u, ok, _ = fb.static_deflection(p, d, V, n_paper, u0=u, dqm=q)
                tips.append(u[-1] if ok else np.nan)
            ax.plot(Vs, tips, label=f"$\\alpha_4={a4:g}$: {Vpi:.2f} V")
        ax.set_title(f"{d} direction ($\\alpha_5=0$)")
        ax.set_xlabel("DC voltage [V]")
        ax.set_ylabel("tip deflection / gap")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    f5 = outdir / "fm-beam-pullin.png"
    fig.savefig(f5, dpi=110)
    plt.close(fig)
    return [f8, f6, f5]




# ---- figures for the documentation (printed by --report) ------------------------------------

def report(real: str = "double") -> None:
    """Print the measured figures quoted in tools/docs/fm.md."""
    import math

    from gyrosim.fm.c import Fm
    from gyrosim.fm.model import FMModel, measure_frequency

    eps = 2.220446049250313e-16 if real == "double" else 1.1920929e-07
    r32 = (lambda x: float(np.float32(x))) if real == "float" else float
    cfgs = {
        "matched": dict(omega1=65650.0, omega2=65650.0, c1=1.99998, c2=-0.99, c3=1.99998, c4=-0.99),
        "mismatched": dict(omega1=65650.0, omega2=63700.0, c1=1.99, c2=-0.98, c3=1.97, c4=-1.01),
    }
    print(f"== C ({real}) vs reference (mpmath eq. 43, 60 digits)")
    for name, cfg in cfgs.items():
        cfg = {k: r32(v) for k, v in cfg.items()}
        m, c = FMModel.from_dict(cfg), Fm(cfg, real)
        wc = m.critical_rate()
        fwd = spl = rt = 0.0
        rt_lo = 2e-3 if real == "double" else 3e-2
        for W in wc * np.geomspace(1e-6, 0.95, 80):
            W = r32(W)
            st, lo, hi = c.forward(W)
            rlo, rhi = (float(v) for v in m.freqs_mp(W))
            fwd = max(fwd, abs(lo / rlo - 1) / eps, abs(hi / rhi - 1) / eps)
            st, s, _ = c.split(W)
            spl = max(spl, abs(s / float(m.split_mp(W)) - 1) / eps)
            if W >= rt_lo * wc:
                st, est, _ = c.rate_from_freqs(r32(rlo), r32(rhi))
                if st == 0:
                    rt = max(rt, abs(est / W - 1))
        print(f"  {name:10s} forward max {fwd:5.1f} ulp, split max {spl:5.1f} ulp (1e-6..0.95 Wc), "
              f"round trip max rel {rt:.2e} ({rt_lo:g}..0.95 Wc)")
    print("== eq. (76): multiple-scales coefficient vs time simulation (nearly uncoupled p)")
    m = FMModel(1.0, 1.7, 1e-3, 0.0, 1e-3, 0.0, c21=0.3, c31=0.0)
    c = m.imm(1.0, 2)
    t, y = m.simulate(1.0, [0.1, 0.0, 0.0, c["b1"] * 0.1], periods=200, points_per_period=48)
    f = measure_frequency(t, y[0])
    Gm = 0.5 * (y[0].max() - y[0].min())
    lin = float(m.freqs_mp(1.0)[0])
    print(f"  e2=0.3, Gamma={Gm:.5f}: simulated shift {f / lin - 1:+.4e}, "
          f"eq.76 printed {m.freqs_nl(1.0, Gm, 'paper')[0] / lin - 1:+.4e}, "
          f"corrected {m.freqs_nl(1.0, Gm, 'corrected')[0] / lin - 1:+.4e}")
    print("== eq. (76) vs simulation, matched gyro (W = 5000 rad/s, Gamma = 0.2)")
    W = 5000.0
    k1 = 65650.0 ** 2 - 0.99 * W * W
    base = dict(omega1=65650.0, omega2=65650.0, c1=2.0, c2=-0.99, c3=2.0, c4=-0.99)
    for lab, extra in (("c31=-0.05 k1", dict(c31=-0.05 * k1)), ("c21=0.2 k1", dict(c21=0.2 * k1)),
                       ("c32=-0.05 k1", dict(c32=-0.05 * k1)), ("c22=0.2 k1", dict(c22=0.2 * k1))):
        mm = FMModel(**base, **extra)
        row = []
        for which, i in (("lo", 0), ("hi", 1)):
            cc = mm.imm(W, 2 if which == "lo" else 1)
            y0 = [0.2, 0, 0, cc["b1"] * 0.2 + cc["b3"] * 0.04 + cc["b5"] * 0.008]
            t, y = mm.simulate(W, y0, periods=150, points_per_period=48)
            f = measure_frequency(t, y[0])
            Gm = 0.5 * (y[0].max() - y[0].min())
            l0 = float(mm.freqs_mp(W)[i])
            txt = f"{which}: sim {f / l0 - 1:+.3e} eq76 {mm.freqs_nl(W, Gm)[i] / l0 - 1:+.3e}"
            if mm.c21 == 0.0 and mm.c22 == 0.0:
                txt += f" pair {mm.freqs_nl_cubic_pair(W, Gm)[i] / l0 - 1:+.3e}"
            row.append(txt)
        print(f"  {lab:13s} " + "; ".join(row))
    print("== Appendix D sign of s8 (c12 = -c3 W in eq. 47): eigenvalues of eq. 41 at W = 1000")
    mm = FMModel(**cfgs["matched"])
    M, G, K = mm.matrices(1000.0)
    G[1, 0] = -G[1, 0]
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-K, -G]])
    lam = np.linalg.eigvals(A)
    print("  max Re(lambda) = %.4g 1/s (divergent), correct sign: %.1e" % (
        lam.real.max(), np.linalg.eigvals(np.block([[np.zeros((2, 2)), np.eye(2)],
                                                     [-K, -mm.matrices(1000.0)[1]]])).real.max()))
    print("== Appendix C labels (c2 gyroscopic, c3 stiffness) inserted literally into eq. 43")
    mm = FMModel(65650.0, 65650.0, 2.0, 2.0, -1.0, -1.0)
    lo, hi = mm.freqs_eq43(1000.0)
    print(f"  W = 1000 rad/s: wn1 = {lo:.6g}, wn2 = {hi:.6g} rad/s (correct: split 2000 rad/s)")
    print("== labels of eqs. 56/57 (mismatched, W = 5000 rad/s)")
    mm = FMModel(**cfgs["mismatched"])
    lo, hi = mm.freqs_mp(5000.0)
    print(f"  eq.56 'mode 1' wn = {mm.imm(5000.0, 1)['omega_n']:.10g} (= upper {float(hi):.10g}), "
          f"eq.57 'mode 2' wn = {mm.imm(5000.0, 2)['omega_n']:.10g} (= lower {float(lo):.10g})")
    g = 1.99 * 1.97
    print(f"== dead zone (mismatched, eta = 0.5): small-rate estimate |w1-w2|/sqrt(3 c1 c3) = "
          f"{1950.0 / math.sqrt(3 * g):.2f} rad/s")
