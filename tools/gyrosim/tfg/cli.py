"""The TFG subcommands: ``gyrosim tfg-table N`` (N = 3, 4, 5, lin; :func:`main`) and
``gyrosim tfg-plots`` (:func:`plots_main`): Tables 3-5 (printed values from
:mod:`gyrosim.tfg.paper`) and Figures 5/7-like plots (:mod:`gyrosim.tfg.plots`) of the TFG
vibration/imbalance paper with the reference model (fixed from the paper's description, no
per-cell tuning)."""

from __future__ import annotations

import argparse
import dataclasses
import math
import pathlib
import sys


from gyrosim import progress
from gyrosim.errors import UserError
from gyrosim.tfg import model as tfg
from gyrosim.tfg.paper import CELL_FIELD, CELLS, IR, PAPER_T3, PAPER_T4, PAPER_T5, T5_CR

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
    ap = argparse.ArgumentParser(prog="gyrosim tfg-table",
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
    progress.add_flag(ap)
    args = ap.parse_args(argv)
    progress.configure(args)
    if args.table == "lin":
        print("type,case,plain,linearized,gain")
        for ty, case, e0, e1 in progress.bar(linearization_rows(), desc="tfg-table lin",
                                             unit="case"):
            gain = abs(e0) / abs(e1) if e1 != 0 else math.inf
            print(f"{ty},{case},{e0:.6g},{e1:.6g},{gain:.6g}")
        return 0
    if args.table not in ("3", "4", "5"):
        raise UserError(f"table must be 3, 4, 5 or lin, got {args.table!r}")
    for b in (args.b_drive, args.b_sense):
        if not (math.isfinite(b) and b > 0):
            raise UserError("coupling ratios must be finite and > 0")
    print("type,cell,paper,ours,diff")
    for ty, cell, paper, ours in progress.bar(table_rows(int(args.table), args),
                                              desc=f"tfg-table {args.table}", unit="cell"):
        print(f"{ty},{cell},{paper:.6g},{ours:.6g},{ours - paper:.6g}")
    return 0


def cmd_plots(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="gyrosim tfg-plots",
                                 description="Figure 5/7-like TFG plots (PNG).")
    ap.add_argument("--outdir", default=str(pathlib.Path(__file__).resolve().parents[2] / "docs" / "img"),
                    help="output directory (default tools/docs/img)")
    ap.add_argument("--points", type=int, default=41, help="sweep points 2..20 kHz (default 41)")
    progress.add_flag(ap)
    args = ap.parse_args(argv)
    progress.configure(args)
    if args.points < 3:
        raise UserError("--points must be >= 3")
    out = pathlib.Path(args.outdir)
    out.mkdir(parents=True, exist_ok=True)
    from gyrosim.tfg import plots

    print(plots.fig5(out))
    print(plots.fig6(out))
    path, c_out = plots.fig7(out, args.points)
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
    """Entry of ``tfg-table``."""
    return quiet_broken_pipe(cmd_table, argv)


def plots_main(argv: list[str]) -> int:
    """Entry of ``tfg-plots``."""
    return quiet_broken_pipe(cmd_plots, argv)
