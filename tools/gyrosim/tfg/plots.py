"""TFG plots: Figure 5/7-like output traces, vibration sweeps and the Figure 6-like response
(PNG, matplotlib), from the reference model :mod:`gyrosim.tfg.model`. Entered through
``gyrosim tfg-plots`` (:mod:`gyrosim.tfg.cli`)."""

from __future__ import annotations

import dataclasses
import math
import pathlib
import sys

import numpy as np

from gyrosim import progress
from gyrosim.tfg import model as tfg
from gyrosim.tfg.paper import IR


def fig5(outdir: pathlib.Path) -> pathlib.Path:
    """Figure 5-like: output traces of the four types, ideal / DSIM / SSIM (IR 1.05); drive-axis
    vibration on 0.04-0.06 s, sense-axis vibration on 0.08-0.10 s, 10 kHz, phase 0, 20 g
    (2 g for UU and CU)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axs = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    for ax, ty in zip(axs.flat, tfg.TFG_TYPES):
        p = tfg.TFGParams(ty)
        cal = tfg.calibrate(p)
        g = 2.0 if ty[1] == "U" else 20.0
        vibs = (tfg.Vibration("drive", g * tfg.G0, p.f0, 0.0, 0.04, 0.06),
                tfg.Vibration("sense", g * tfg.G0, p.f0, 0.0, 0.08, 0.10))
        for label, kw in (("ideal", {}), ("DSIM 1.05", {"ak_d": IR}), ("SSIM 1.05", {"ak_s": IR})):
            r = tfg.read_rate(dataclasses.replace(p, **kw), vibs, cal, duration=0.12, window=0.01)
            ax.plot(r.t, r.rate, label=label, lw=1)
        ax.set_title(f"{ty}-type (vibration {g:g} g)")
        ax.axvspan(0.04, 0.06, color="0.9")
        ax.axvspan(0.08, 0.10, color="0.8")
        ax.set_ylabel("rate output (deg/s)")
        ax.grid(True, alpha=0.3)
        ax.set_yscale("symlog", linthresh=200)
    for ax in axs[1]:
        ax.set_xlabel("time (s)")
    axs[0, 0].legend(fontsize=8)
    fig.suptitle("TFG output, input 100 deg/s; drive-axis vibration 0.04-0.06 s (light), sense-axis 0.08-0.10 s (dark)")
    fig.tight_layout()
    path = outdir / "tfg_fig5_traces.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def sweep(tfg_type: str, axis: str, freqs, amp_g_of_f, ir: float = IR, progress=None):
    """Vibration-frequency sweep: vibration-induced rate error (mean, lo, hi over the window,
    deg/s, relative to the same imbalanced device without vibration) at each frequency, with
    stiffness imbalance ``ir`` and the vibration on the same ``axis``."""
    p = tfg.TFGParams(tfg_type)
    cal = tfg.calibrate(p)
    q = dataclasses.replace(p, **({"ak_d": ir} if axis == "drive" else {"ak_s": ir}))
    r0 = tfg.read_rate(q, (), cal, duration=0.08, window=0.04).mean
    out = []
    for f in freqs:
        r = tfg.read_rate(q, (tfg.Vibration(axis, amp_g_of_f(f) * tfg.G0, f, 0.0),), cal,
                          duration=0.08, window=0.04)
        out.append((r.mean - r0, r.lo - r0, r.hi - r0))
        if progress is not None:
            progress.update(1)
    return np.array(out)


def fig7(outdir: pathlib.Path, npts: int = 41):
    """Figure 7-like: (a) UU, (b) CC rate output versus vibration frequency (stiffness
    imbalance 1.05 on the vibration axis, 10 g, 3 g at the CC sense in-phase resonance),
    (c) CC outputs at the sense in-phase resonance versus CR (1 g, SIR 0.95/1/1.05)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    base = np.linspace(2e3, 20e3, npts)
    p_cc = tfg.TFGParams("CC")
    f1_cc = tfg.omega_stiffness(IR, p_cc.b_s, p_cc.k_nominal("sense"), p_cc.m_s)[0] / (2 * math.pi)
    freqs = {
        "UU": np.sort(np.r_[base[np.abs(base - 10e3) > 150], 9.9e3, 10.1e3]),
        "CC": np.sort(np.r_[base[np.abs(base - 10e3) > 150], 9.9e3, 10.1e3, f1_cc]),
    }
    cr = np.array([0.2, 0.5, 0.8, 1.1, 1.4])
    total = 2 * (len(freqs["UU"]) + len(freqs["CC"])) + 3 * len(cr)
    res = {}
    with progress.bar(total=total, desc="tfg vibration sweeps", unit="sim") as bar:
        for ty in ("UU", "CC"):
            for axis in ("drive", "sense"):
                def amp(f, ty=ty, axis=axis):
                    if ty == "CC" and axis == "sense" and abs(f - f1_cc) < 1.0:
                        return 3.0
                    if ty == "UU" and axis == "sense" and abs(f - 10e3) < 500:
                        return 2.0  # 10 g at the uncoupled sense resonance would close the 1 um gap
                    return 10.0
                res[ty, axis] = sweep(ty, axis, freqs[ty], amp, progress=bar)
        c_out = {}
        for sir in (0.95, 1.0, 1.05):
            row = []
            for b in cr:
                p = tfg.TFGParams("CC", b_s=float(b))
                cal = tfg.calibrate(p)
                q = dataclasses.replace(p, ak_s=sir)
                f1 = tfg.omega_stiffness(sir, b, p.k_nominal("sense"), p.m_s)[0] / (2 * math.pi)
                r = tfg.read_rate(q, (tfg.Vibration("sense", tfg.G0, f1, 0.0),), cal, duration=0.08, window=0.04)
                r0 = tfg.read_rate(q, (), cal, duration=0.08, window=0.04)
                row.append(r.mean - r0.mean)  # vibration-induced part
                bar.update(1)
            c_out[sir] = np.array(row)
    fig, axs = plt.subplots(1, 3, figsize=(15, 4.5))
    for ax, ty in zip(axs[:2], ("UU", "CC")):
        for axis, col in (("drive", "C0"), ("sense", "C3")):
            d = res[ty, axis]
            f = freqs[ty] / 1e3
            ax.plot(f, d[:, 0], "o-", color=col, ms=3, label=f"{axis}-axis vib. (mean)")
            ax.fill_between(f, d[:, 1], d[:, 2], color=col, alpha=0.2, label=f"{axis}: min..max")
        if ty == "CC":
            ax.annotate("3 g at the sense in-phase\nresonance (10 g elsewhere)", (f1_cc / 1e3, res["CC", "sense"][
                list(freqs["CC"]).index(f1_cc), 0]), xytext=(12.5, 30), fontsize=7, arrowprops=dict(arrowstyle="->"))
        ax.set_yscale("symlog", linthresh=0.1)
        ax.set_xlabel("vibration frequency (kHz)")
        ax.set_ylabel("vibration-induced error (deg/s)")
        ax.set_title(f"{ty}-type, stiffness IR 1.05 on the vibration axis")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    for sir, row in c_out.items():
        axs[2].plot(cr, row, "o-", label=f"SIR {sir:g}")
    axs[2].set_xlabel("sense coupling ratio CR")
    axs[2].set_ylabel("vibration-induced output error (deg/s)")
    axs[2].set_title("CC, 1 g sense vibration at the in-phase resonance")
    axs[2].grid(True, alpha=0.3)
    axs[2].legend(fontsize=8)
    fig.tight_layout()
    path = outdir / "tfg_fig7_sweeps.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path, c_out


def fig6(outdir: pathlib.Path) -> pathlib.Path:
    """Figure 6b-d-like, drive axis of a UC-type TFG (uncoupled drive, so the corrected eq. (18)
    applies): rate reading versus vibration amplitude, phase and stiffness IR at 10 kHz, with the
    closed form (corrected, quadrature part kept) and the paper's printed form overlaid."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    p = tfg.TFGParams("UC")
    cal = tfg.calibrate(p)
    xi = p.c_d / (2 * p.m_d * p.w0)
    amps = np.linspace(0.0, 10.0, 11)
    phis = np.linspace(0.0, 2 * np.pi, 25)
    irs = np.linspace(0.9, 1.1, 21)
    fig, axs = plt.subplots(1, 3, figsize=(15, 4.2))
    with progress.bar(total=amps.size + phis.size + irs.size, desc="tfg fig6 sweeps",
                      unit="sim") as bar:
        def rd(ak, g, ph):
            q = dataclasses.replace(p, ak_d=ak)
            vib = (tfg.Vibration("drive", g * tfg.G0, p.f0, ph),) if g > 0 else ()
            bar.update(1)
            return tfg.read_rate(q, vib, cal).mean
        sim_a = [rd(IR, g, 0.0) for g in amps]
        sim_p = [rd(IR, 10.0, ph) for ph in phis]
        sim_i = [rd(ak, 10.0, 0.0) for ak in irs]

    def cf(ak, g, ph, paper=False):
        if abs(ak - 1.0) < 1e-12:
            return 100.0
        return 100 * (1 + tfg.rho_k_uncoupled(ak, xi, p.m_d * g * tfg.G0 / p.F_d, ph, paper=paper))
    fine_p = np.linspace(0, 2 * np.pi, 361)
    fine_i = np.linspace(0.9, 1.1, 401)
    axs[0].plot(amps, sim_a, "o", label="simulation")
    axs[0].plot(amps, [cf(IR, g, 0.0) for g in amps], "-", label="eq. 18 corrected")
    axs[0].set_xlabel("vibration amplitude (g)")
    axs[1].plot(np.degrees(phis), sim_p, "o", label="simulation")
    axs[1].plot(np.degrees(fine_p), [cf(IR, 10.0, ph) for ph in fine_p], "-", label="eq. 18 corrected")
    axs[1].plot(np.degrees(fine_p), [cf(IR, 10.0, ph, True) for ph in fine_p], "--", label="eq. 18 as printed")
    axs[1].set_xlabel("vibration phase (deg)")
    axs[2].plot(irs, sim_i, "o", label="simulation")
    axs[2].plot(fine_i, [cf(ak, 10.0, 0.0) for ak in fine_i], "-", label="eq. 18 corrected")
    axs[2].set_xlabel("drive stiffness IR")
    for ax in axs:
        ax.set_ylabel("rate output (deg/s)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    axs[0].set_title("UC, drive SIM 1.05, 10 kHz, phase 0")
    axs[1].set_title("UC, drive SIM 1.05, 10 g, 10 kHz")
    axs[2].set_title("UC, 10 g drive vibration, 10 kHz, phase 0")
    fig.tight_layout()
    path = outdir / "tfg_fig6_drive_sweeps.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
