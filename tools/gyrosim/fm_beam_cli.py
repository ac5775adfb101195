"""Command-line front ends of the tapered-beam FM model (gyrosim.fm_beam).

``python -m gyrosim fm-table 1|2|pullin``  CSV ``case,paper,ours,diff`` reproducing the paper.
``python -m gyrosim fm-config ...``         ROM coefficients for the C estimator (JSON / CLI args).
``python -m gyrosim fm-beam-plots``         PNG figures (frequency split vs rate, convergence,
                                            pull-in curves).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from gyrosim import fm_beam as fb
from gyrosim.errors import UserError

# --------------------------------------------------------------------------------------------
# Paper values (Zhang et al., Micromachines 2023, 14, 211)
# --------------------------------------------------------------------------------------------
# Table 1: (alpha4, alpha5, direction) -> (DQM omega, {n2: ROM omega}); printed "rad/s" in
# the paper but numerically equal to our frequencies in Hz (see tools/docs/fm-beam.md).
TABLE1 = {
    (0.0, 0.0, "drive"): (10448, {6: 10532, 8: 10448, 10: 10448}),
    (0.0, 0.5, "drive"): (8587, {6: 11905, 8: 9178, 10: 8658, 12: 8609, 14: 8600, 16: 8589}),
    (0.0, 0.5, "sense"): (10137, {6: 10739, 8: 10185, 10: 10141, 12: 10138, 14: 10136}),
    (0.5, 0.5, "drive"): (7963, {6: 15755, 8: 10076, 10: 8296, 12: 8070, 14: 8020, 16: 7964}),
}
# Table 2: (alpha4, alpha5) -> kappa
TABLE2 = {(0.5, 0.5): 0.99999, (0.3, 0.3): 0.99999, (0.4, 0.2): 0.99427, (0.5, 0.2): 0.98555,
          (0.5, 0.1): 0.97667, (0.5, 0.0): 0.96686}
# Rate [rad/s] at which half the slope of the split of the weak ROM best matches the
# asymmetric Table-2 entries (max deviation 1.7e-4; found by scanning 15000..20000 rad/s)
TABLE2_RATE = 17230.0
# Figure 5 (alpha5 = 0): pull-in voltages [V]. The sense list is given for alpha4 = 0.5 ... -0.2
# ("from left to right"); the four drive values match alpha4 = 0.5, 0.3, 0, -0.2.
PULLIN_SENSE = {0.5: 3.86, 0.4: 4.11, 0.3: 4.34, 0.2: 4.54, 0.1: 4.75, 0.0: 4.95, -0.1: 5.12,
                -0.2: 5.3}
PULLIN_DRIVE = {0.5: 4.59, 0.3: 4.74, 0.0: 4.95, -0.2: 5.06}
# Parameters that reproduce Figure 5: electrode area 100x eq. (17) and the fringing length
# h_M in both directions (eq. 36). See the docs.
FIG5_PARAMS = dict(A_w=3.92e-10, A_v=3.92e-10, drive_fringe="h_M")

N_DQM = 20        # converged grid for reference values
N_PAPER = 12      # the paper's grid


def _fmt(a: float) -> str:
    return f"{a:g}"


def _case(a4: float, a5: float, *rest: str) -> str:
    return " ".join([f"a4={_fmt(a4)}", f"a5={_fmt(a5)}", *rest])


def _row(case: str, paper: float, ours: float) -> str:
    # repr() is the shortest round-trip form: paper values print as published
    return f"{case},{paper!r},{float(ours)!r},{float(ours) - paper!r}"


def _progress(iterable, total: int, desc: str, enable: bool):
    if not enable:
        return iterable
    from tqdm import tqdm
    return tqdm(iterable, total=total, desc=desc, file=sys.stderr, leave=False)


def table1_rows(progress: bool = False) -> list[str]:
    p0 = fb.BeamParams()
    hz = p0.tau / (2.0 * math.pi)
    rows = []
    items = list(TABLE1.items())
    for (a4, a5, d), (om_paper, fits) in _progress(items, len(items), "table 1", progress):
        p = p0.replace(alpha4=a4, alpha5=a5)
        om, _, _ = fb.direction_modes(p, d, N_DQM, nmodes=1)
        rows.append(_row(_case(a4, a5, d, "dqm"), om_paper, om[0] * hz))
        for deg, val in fits.items():
            r = fb.rom_coefficients(p, degree=deg, form="paper", n_fit=N_DQM)
            ours = (r.omega1 if d == "drive" else r.omega2) * hz
            rows.append(_row(_case(a4, a5, d, f"n2={deg}"), val, ours))
    return rows


def table2_rows(progress: bool = False) -> list[str]:
    p0 = fb.BeamParams()
    rows = []
    items = list(TABLE2.items())
    for (a4, a5), k in _progress(items, len(items), "table 2", progress):
        p = p0.replace(alpha4=a4, alpha5=a5)
        r = fb.rom_coefficients(p, form="paper", n=N_DQM)
        w = fb.rom_coefficients(p, form="weak", n=N_DQM)
        rows.append(_row(_case(a4, a5, "eq45"), k, r.kappa))
        rows.append(_row(_case(a4, a5, "sym"), k, r.kappa_sym))
        rows.append(_row(_case(a4, a5, "weak-sym"), k, w.kappa_sym))
        # half the local slope of the split at the rate that best matches the paper's
        # asymmetric entries (a fitted rate, see the docs)
        rows.append(_row(_case(a4, a5, f"slope@{TABLE2_RATE:g}rad/s"), k,
                         fb.half_split_slope(w, TABLE2_RATE / p.tau)))
    return rows


def pullin_rows(progress: bool = False) -> list[str]:
    p0 = fb.BeamParams(**FIG5_PARAMS)
    jobs = [(a4, "drive", v) for a4, v in PULLIN_DRIVE.items()]
    jobs += [(a4, "sense", v) for a4, v in PULLIN_SENSE.items()]
    rows = []
    for a4, d, v in _progress(jobs, len(jobs), "pull-in", progress):
        V, _ = fb.pull_in_voltage(p0.replace(alpha4=a4), d, N_DQM)
        rows.append(_row(_case(a4, 0.0, d), v, V))
    # eq. (17) taken literally (A = 3.92e-12 m^2, drive fringing with b_M)
    p17 = fb.BeamParams()
    for d in ("drive", "sense"):
        V, _ = fb.pull_in_voltage(p17, d, N_DQM)
        rows.append(_row(_case(0.0, 0.0, d, "eq17-literal"), 4.95, V))
    return rows


def _table_main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m gyrosim fm-table",
        description="Reproduce Table 1, Table 2 or the Figure-5 pull-in voltages of the "
                    "tapered-beam FM gyroscope paper as CSV rows case,paper,ours,diff.")
    ap.add_argument("which", choices=["1", "2", "pullin"])
    ap.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    a = ap.parse_args(argv)
    prog = not a.no_progress
    rows = {"1": table1_rows, "2": table2_rows, "pullin": pullin_rows}[a.which](prog)
    try:
        print("case,paper,ours,diff")
        for r in rows:
            print(r)
        sys.stdout.flush()
    except BrokenPipeError:  # e.g. piped into head: not an error of ours
        import os
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return 0


# --------------------------------------------------------------------------------------------
# fm-config
# --------------------------------------------------------------------------------------------
CLI_KEYS = ("omega1", "omega2", "c1", "c2", "c3", "c4", "c21", "c31", "c22", "c32")


def _finite(name: str):
    def conv(s: str) -> float:
        try:
            v = float(s)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name}: not a number: {s!r}") from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"{name}: must be finite: {s!r}")
        return v
    return conv


def _config_main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m gyrosim fm-config",
        description="Reduced-order FM coefficients of a tapered cantilever with tip mass "
                    "(parameters of eq. 17 unless overridden), as JSON for the C estimator "
                    "or as arguments for 'gyrokit fm'.")
    ap.add_argument("--alpha4", type=_finite("alpha4"), default=0.0,
                    help="thickness shape factor (< 1), default 0")
    ap.add_argument("--alpha5", type=_finite("alpha5"), default=0.0,
                    help="width shape factor (< 1), default 0")
    ap.add_argument("--vdc1", type=_finite("vdc1"), default=0.0, help="drive DC voltage [V]")
    ap.add_argument("--vdc2", type=_finite("vdc2"), default=0.0, help="sense DC voltage [V]")
    ap.add_argument("--area", type=_finite("area"), default=None,
                    help="electrode area A_w = A_v [m^2] (default 3.92e-12 of eq. 17)")
    ap.add_argument("--form", choices=["weak", "paper"], default="weak",
                    help="Galerkin form: energy-consistent 'weak' (default) or the paper's "
                         "strong form")
    ap.add_argument("--n", type=int, default=16, help="DQM grid points, 8..30 (default 16)")
    out = ap.add_mutually_exclusive_group()
    out.add_argument("--json", metavar="FILE", help="write the JSON config to FILE ('-' = stdout)")
    out.add_argument("--cli-args", action="store_true",
                     help="print '--omega1 X --omega2 Y --c1 ...' for 'gyrokit fm'")
    try:
        a = ap.parse_args(argv)
    except SystemExit as e:
        return int(e.code or 0)
    if not 8 <= a.n <= 30:
        # below 8 the first mode is off by > 1e-3, above 30 rounding in the 4th-derivative
        # weights (~1e-16 n^8) exceeds 1e-8
        raise UserError(f"--n must be in 8..30 (got {a.n})")
    kw = {}
    if a.area is not None:
        if a.area <= 0:
            raise UserError("--area must be > 0")
        kw.update(A_w=a.area, A_v=a.area)
    try:
        p = fb.BeamParams(alpha4=a.alpha4, alpha5=a.alpha5, **kw)
        cfg = fb.estimator_config(p, a.vdc1, a.vdc2, n=a.n, form=a.form)
    except ValueError as e:
        raise UserError(str(e)) from None
    bad = [k for k in CLI_KEYS if not math.isfinite(cfg[k])]
    if bad:
        raise UserError(f"non-finite coefficients {bad} (operating point unstable?)")
    if a.cli_args:
        print(" ".join(f"--{k} {cfg[k]:.17g}" for k in CLI_KEYS))
        return 0
    text = json.dumps(cfg, indent=2, sort_keys=False)
    if a.json and a.json != "-":
        Path(a.json).write_text(text + "\n")
    else:
        print(text)
    return 0


# --------------------------------------------------------------------------------------------
# fm-beam-plots
# --------------------------------------------------------------------------------------------
def _plots_main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m gyrosim fm-beam-plots",
        description="PNG figures of the tapered-beam model: frequency split vs angular rate "
                    "(paper Fig. 8), DQM convergence (Fig. 6a), pull-in curves (Fig. 5).")
    ap.add_argument("--outdir", default=str(Path(__file__).resolve().parents[1] / "docs" / "img"))
    ap.add_argument("--points", type=int, default=41, help="rate samples per curve")
    a = ap.parse_args(argv)
    if a.points < 3 or a.points > 400:
        raise UserError("--points must be in 3..400")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from tqdm import tqdm

    outdir = Path(a.outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    p0 = fb.BeamParams()
    tau = p0.tau

    # Figure 8: coupled DQM frequencies vs rate, alpha4 = alpha5 = 0 and 0.5
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, al in zip(axes, (0.0, 0.5)):
        p = p0.replace(alpha4=al, alpha5=al)
        q = fb.DQM(p, N_PAPER)
        r = fb.rom_coefficients(p, form="weak", n=N_DQM)
        om_max = 1.2 * r.omega1
        Om = np.linspace(0.0, om_max, a.points)
        dq = np.array([fb.coupled_frequencies(p, o, N_PAPER, dqm=q)
                       for o in tqdm(Om, desc=f"fig 8 a={al:g}", file=sys.stderr, leave=False)])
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
            q = fb.DQM(p, N_PAPER)
            Vpi, _ = fb.pull_in_voltage(p, d, N_PAPER)
            Vs = np.linspace(0.0, Vpi * 0.9999, 60)
            u = None
            tips = []
            for V in Vs:
                u, ok, _ = fb.static_deflection(p, d, V, N_PAPER, u0=u, dqm=q)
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
    for f in (f8, f6, f5):
        print(f)
    return 0


# The dispatcher calls <module>.main(argv) without the command name, so each registered
# command has a two-line module (fm_table_cli, fm_config_cli, fm_beam_plots_cli) that binds
# one of these entry points.
table_main = _table_main
config_main = _config_main
plots_main = _plots_main
