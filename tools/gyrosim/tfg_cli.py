"""``python -m gyrosim tfg-table N`` (N = 3, 4, 5) and ``python -m gyrosim tfg-plots``:
reproduce Tables 3-5 and Figures 5/7-like plots of the TFG vibration/imbalance paper with the
reference model gyrosim.tfg (model fixed from the paper's description, no per-cell tuning)."""

from __future__ import annotations

import argparse
import dataclasses
import math
import pathlib
import sys

import numpy as np

from gyrosim import tfg
from gyrosim.errors import UserError

CELLS = ("DSIM", "DMIM", "DDIM", "SSIM", "SMIM", "SDIM")
CELL_FIELD = {"DSIM": "ak_d", "DMIM": "am_d", "DDIM": "ac_d", "SSIM": "ak_s", "SMIM": "am_s", "SDIM": "ac_s"}

# Printed values of the paper (deg/s), rows UU, UC, CU, CC.
PAPER_T3 = {
    "UU": (57.13, 56.55, 96.28, 56.70, 57.55, 95.68),
    "UC": (103.95, 98.73, 102.27, 102.98, 95.99, 101.48),
    "CU": (105.06, 93.36, 102.44, 56.70, 57.48, 95.69),
    "CC": (101.02, 103.01, 102.42, 102.98, 95.98, 101.82),
}
PAPER_T4 = {
    "UU": (106.01, 104.09, 104.02, -54.56, -50.44, 112.04),
    "UC": (168.82, 156.94, 107.07, 141.12, 68.29, 102.86),
    "CU": (106.44, 92.92, 104.49, -54.46, -50.44, 112.04),
    "CC": (102.41, 107.24, 102.58, 141.12, 68.29, 102.86),
}
# Table 5: in-phase sense resonance (Hz) of CC types; keys SIR, values per CR.
T5_CR = (0.2, 0.5, 0.8, 1.1, 1.4)
PAPER_T5 = {
    1.05: (8556.5, 7158.9, 6278.8, 5659.6, 5193.6),
    1.0: (8451.5, 7071.1, 6201.7, 5590.2, 5129.9),
    0.95: (8345.2, 6982.1, 6123.7, 5519.9, 5065.4),
}
IR = 1.05


def base_params(tfg_type: str, args) -> tfg.TFGParams:
    return tfg.TFGParams(tfg_type, stiffness=args.stiffness, b_d=args.b_drive, b_s=args.b_sense,
                         retune=args.retune)


def table4_amplitude_g(tfg_type: str, cell: str) -> float:
    """Table 4 caption: 10 g, but 2 g for UU and CU with sense-axis imbalance/vibration."""
    return 2.0 if (cell.startswith("S") and tfg_type[1] == "U") else 10.0


def table_rows(n: int, args):
    """Yield (type, cell, paper, ours) for Table n."""
    if n == 5:
        for sir, row in PAPER_T5.items():
            for cr, paper in zip(T5_CR, row):
                p = tfg.TFGParams("CC", b_s=cr, ak_s=sir, stiffness="tuned")
                k = p.k_nominal("sense")
                w1, _ = tfg.omega_stiffness(sir, cr, k, p.m_s)
                yield "CC", f"SIR={sir:g};CR={cr:g}", paper, w1 / (2 * math.pi)
        return
    paper = PAPER_T3 if n == 3 else PAPER_T4
    for ty in tfg.TFG_TYPES:
        p = base_params(ty, args)
        cal = tfg.calibrate(p, linearize=args.linearize, reference=args.reference)
        for cell, pv in zip(CELLS, paper[ty]):
            q = dataclasses.replace(p, **{CELL_FIELD[cell]: IR})
            vibs = ()
            if n == 4:
                axis = "drive" if cell.startswith("D") else "sense"
                vibs = (tfg.Vibration(axis, table4_amplitude_g(ty, cell) * tfg.G0, p.f0, 0.0),)
            r = tfg.read_rate(q, vibs, cal, linearize=args.linearize)
            yield ty, cell, pv, r.mean


def linearization_rows():
    """Yield (type, case, error_plain, error_linearized) in deg/s: vibration-induced rate error
    with and without per-gyro inversion of eqs. A1-A2 (ideal and imbalanced designs)."""
    cases = []
    for g in (0.5, 1.0, 2.0, 3.0):
        cases.append(("UU", f"ideal;sense {g:g}g @ f0", {}, g, None))
    cases.append(("UU", "SSIM1.05;sense 2g @ f0", {"ak_s": IR}, 2.0, None))
    for g in (1.0, 3.0):
        cases.append(("CC", f"ideal;sense {g:g}g @ f1(in-phase)", {}, g, "f1"))
    cases.append(("CC", "SSIM1.05;sense 3g @ f1(in-phase)", {"ak_s": IR}, 3.0, "f1"))
    cases.append(("CC", "SSIM1.05;sense 10g @ f0", {"ak_s": IR}, 10.0, None))
    for ty, case, kw, g, fsel in cases:
        p = tfg.TFGParams(ty)
        q = dataclasses.replace(p, **kw)
        if fsel == "f1":
            f = tfg.omega_stiffness(q.ak_s, p.b_s, p.k_nominal("sense"), p.m_s)[0] / (2 * math.pi)
        else:
            f = p.f0
        vib = (tfg.Vibration("sense", g * tfg.G0, f, 0.0),)
        errs = []
        for lin in (False, True):
            cal = tfg.calibrate(p, linearize=lin)
            r = tfg.read_rate(q, vib, cal, linearize=lin, duration=0.08, window=0.04)
            r0 = tfg.read_rate(q, (), cal, linearize=lin, duration=0.08, window=0.04)
            errs.append(r.mean - r0.mean)
        yield ty, case, errs[0], errs[1]


def cmd_table(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="python -m gyrosim tfg-table",
                                 description="Reproduce Table 3, 4 or 5 of the TFG paper; CSV type,cell,paper,ours,diff "
                                             "(diff = ours - paper; deg/s for 3/4, Hz for 5).")
    ap.add_argument("table", help="3, 4 or 5; or 'lin' for the capacitance-linearisation gain "
                                  "(CSV type,case,plain,linearized,gain: vibration-induced error in deg/s)")
    ap.add_argument("--stiffness", default="tuned", choices=("tuned", "table2"),
                    help="stiffness rule (default tuned: every ideal anti-phase mode at 10 kHz)")
    ap.add_argument("--b-drive", type=float, default=0.5, help="drive coupling ratio (default 0.5)")
    ap.add_argument("--b-sense", type=float, default=0.5, help="sense coupling ratio (default 0.5)")
    ap.add_argument("--linearize", action="store_true", help="invert eqs. A1-A2 per gyro before differencing")
    ap.add_argument("--reference", default="nco", choices=("nco", "pickoff"),
                    help="demodulator reference: internal NCO (default) or the left drive pickoff")
    ap.add_argument("--retune", action="store_true",
                    help="tested assumption: rescale an imbalanced coupled axis so its anti-phase mode stays at 10 kHz")
    args = ap.parse_args(argv)
    if args.table == "lin":
        print("type,case,plain,linearized,gain")
        for ty, case, e0, e1 in linearization_rows():
            gain = abs(e0) / abs(e1) if e1 != 0 else math.inf
            print(f"{ty},{case},{e0:.6g},{e1:.6g},{gain:.6g}")
        return 0
    if args.table not in ("3", "4", "5"):
        raise UserError(f"table must be 3, 4, 5 or lin, got {args.table!r}")
    for b in (args.b_drive, args.b_sense):
        if not (math.isfinite(b) and b > 0):
            raise UserError("coupling ratios must be finite and > 0")
    print("type,cell,paper,ours,diff")
    for ty, cell, paper, ours in table_rows(int(args.table), args):
        print(f"{ty},{cell},{paper:.6g},{ours:.6g},{ours - paper:.6g}")
    return 0


# ---------------------------------------------------------------------------------------------
# Plots
# ---------------------------------------------------------------------------------------------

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
    from tqdm import tqdm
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
    with tqdm(total=total, desc="tfg vibration sweeps", unit="sim", file=sys.stderr) as bar:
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
    from tqdm import tqdm
    p = tfg.TFGParams("UC")
    cal = tfg.calibrate(p)
    xi = p.c_d / (2 * p.m_d * p.w0)
    amps = np.linspace(0.0, 10.0, 11)
    phis = np.linspace(0.0, 2 * np.pi, 25)
    irs = np.linspace(0.9, 1.1, 21)
    fig, axs = plt.subplots(1, 3, figsize=(15, 4.2))
    with tqdm(total=amps.size + phis.size + irs.size, desc="tfg fig6 sweeps", unit="sim", file=sys.stderr) as bar:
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


def cmd_plots(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="python -m gyrosim tfg-plots",
                                 description="Figure 5/7-like TFG plots (PNG).")
    ap.add_argument("--outdir", default=str(pathlib.Path(__file__).resolve().parents[1] / "docs" / "img"),
                    help="output directory (default tools/docs/img)")
    ap.add_argument("--points", type=int, default=41, help="sweep points 2..20 kHz (default 41)")
    args = ap.parse_args(argv)
    if args.points < 3:
        raise UserError("--points must be >= 3")
    out = pathlib.Path(args.outdir)
    out.mkdir(parents=True, exist_ok=True)
    print(fig5(out))
    print(fig6(out))
    path, c_out = fig7(out, args.points)
    print(path)
    print("fig7c CC vibration-induced error at the sense in-phase resonance, 1 g (deg/s), CR="
          + ",".join(f"{c:g}" for c in (0.2, 0.5, 0.8, 1.1, 1.4)))
    for sir, row in c_out.items():
        print(f"  SIR {sir:g}: " + ", ".join(f"{v:.3f}" for v in row))
    return 0


def quiet_broken_pipe(fn, argv: list[str]) -> int:
    """Run fn(argv); if the reader of stdout went away (``... | head``), stop quietly."""
    import os
    try:
        return fn(argv)
    except BrokenPipeError:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0


def main(argv: list[str]) -> int:
    """Entry of ``tfg-table`` (``tfg-plots`` enters through gyrosim.tfg_plots_cli)."""
    return quiet_broken_pipe(cmd_table, argv)
