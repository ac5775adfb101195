"""The FM commands of ``gyrosim`` (registered in gyrosim/commands.py).

``fm-plots``                  Figures 9-11 and 14: reference model with the C estimator over it
                              (``plots_main``).
``fm-table 1|2|pullin``       CSV ``case,paper,ours,diff`` reproducing the tapered-beam paper
                              (``table_main``).
``fm-config ...``             tapered-beam ROM coefficients for the C estimator (JSON / CLI args)
                              (``config_main``).
``fm-beam-plots``             PNG figures of the beam model: split vs rate, convergence, pull-in
                              (``beam_plots_main``).
``fm-nl-check``               amplitude-dependent frequencies of the coupled pair: the backbone
                              (gyrosim.fm.model.freqs_nl_pair) against the time simulation of
                              eqs. 46-47 (``nl_check_main``).
``fm-e2e``                    end to end on the simulated tapered-beam gyro: ROM pickoff samples
                              -> C tracker -> C estimator, rate error with and without the
                              amplitude correction (``e2e_main``, gyrosim.fm.e2e).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from gyrosim import progress
from gyrosim.errors import UserError
from gyrosim.fm import beam as fb
from gyrosim.fm.paper import FIG5_PARAMS, PULLIN_DRIVE, PULLIN_SENSE, TABLE1, TABLE2, TABLE2_RATE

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
    return progress.bar(iterable, total=total, desc=desc)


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
        prog="gyrosim fm-table",
        description="Reproduce Table 1, Table 2 or the Figure-5 pull-in voltages of the "
                    "tapered-beam FM gyroscope paper as CSV rows case,paper,ours,diff.")
    ap.add_argument("which", choices=["1", "2", "pullin"])
    progress.add_flag(ap)
    a = ap.parse_args(argv)
    progress.configure(a)
    prog = progress.enabled()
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
        prog="gyrosim fm-config",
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
# fm-beam-plots, fm-plots (figures in gyrosim.fm.plots)
# --------------------------------------------------------------------------------------------
def beam_plots_main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(
        prog="gyrosim fm-beam-plots",
        description="PNG figures of the tapered-beam model: frequency split vs angular rate "
                    "(paper Fig. 8), DQM convergence (Fig. 6a), pull-in curves (Fig. 5).")
    ap.add_argument("--outdir", default=str(Path(__file__).resolve().parents[2] / "docs" / "img"))
    ap.add_argument("--points", type=int, default=41, help="rate samples per curve")
    progress.add_flag(ap)
    a = ap.parse_args(argv)
    progress.configure(a)
    if a.points < 3 or a.points > 400:
        raise UserError("--points must be in 3..400")
    from gyrosim.fm import plots
    for f in plots.beam_figures(Path(a.outdir), a.points, N_PAPER, N_DQM):
        print(f)
    return 0


def plots_main(argv: list[str]) -> int:
    from gyrosim.fm import plots
    ap = argparse.ArgumentParser(prog="gyrosim fm-plots", description=plots.__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, default=plots.DEFAULT_OUT, help="output folder (PNG files)")
    ap.add_argument("--real", choices=("double", "float"), default="double",
                    help="C build drawn over the reference")
    ap.add_argument("--only", choices=("9", "10", "11", "14"), help="draw one figure only")
    ap.add_argument("--report", action="store_true",
                    help="print the measured accuracy and errata figures instead of plotting")
    progress.add_flag(ap)
    args = ap.parse_args(argv)
    progress.configure(args)
    from gyrosim import binding
    if not binding.available(args.real):
        print(f"gyrosim fm-plots: C library ({args.real}) not built: run make", file=sys.stderr)
        return 2
    if args.report:
        plots.report(args.real)
        return 0
    import matplotlib
    matplotlib.use("Agg")
    args.out.mkdir(parents=True, exist_ok=True)
    figs = {"9": plots.fig9, "10": plots.fig10, "11": plots.fig11, "14": plots.fig14}
    chosen = [(k, f) for k, f in figs.items() if not args.only or k == args.only]
    with progress.bar(total=len(chosen), desc="fm-plots", unit="figure") as bar:
        for k, f in chosen:
            bar.set_postfix_str(f"figure {k}")
            path = f(args.out, args.real)
            bar.update(1)
            print(path)
    return 0


def nl_check_cases(quick: bool = False) -> list[tuple[str, dict, float, float, float]]:
    """(label, config, W/omega1, rho_lo, rho_hi) of the backbone check."""
    bcfg = fb.estimator_config(fb.BeamParams(), V_w=1.0, V_v=1.0)
    matched = dict(omega1=1.0, omega2=1.0, c1=2.0, c2=-0.99, c3=2.0, c4=-0.99,
                   c21=0.2, c22=-0.15, c31=-0.05, c32=0.03)
    mism = dict(omega1=1.0, omega2=0.97, c1=1.99, c2=-0.98, c3=1.97, c4=-1.01,
                c21=0.2, c22=-0.15, c31=-0.05, c32=0.03)
    cases = [("beam 1 V", bcfg, 1e-3, 0.3, 0.2), ("beam 1 V", bcfg, 0.05, 1.0, 0.7)]
    if quick:
        return cases
    cases += [("beam 1 V", bcfg, 1e-4, 1.0, 0.7), ("beam 1 V", bcfg, 1e-4, 0.3, 0.2),
              ("beam 1 V", bcfg, 1e-3, 1.0, 0.7), ("beam 1 V", bcfg, 0.05, 0.3, 0.2),
              ("beam 1 V", bcfg, 0.3, 0.3, 0.2), ("beam 1 V", bcfg, 0.3, 1.0, 0.7),
              ("beam 1 V", bcfg, 0.3, 1.0, 0.0), ("beam 1 V", bcfg, 0.3, 0.0, 1.0),
              ("matched, all c", matched, 5000 / 65650, 0.15, 0.1),
              ("matched, all c", matched, 5000 / 65650, 0.3, 0.2),
              ("mismatched, all c", mism, 0.01, 0.15, 0.1),
              ("mismatched, all c", mism, 0.2, 0.15, 0.1)]
    return cases


def nl_check_main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(
        prog="gyrosim fm-nl-check",
        description="Amplitude-dependent frequencies of the coupled pair (both modes excited): "
                    "multiple-scales backbone vs the time simulation of eqs. 46-47, as a "
                    "markdown table (shifts relative to the linear frequencies).")
    ap.add_argument("--quick", action="store_true", help="two cases only")
    ap.add_argument("--periods", type=float, default=600.0, help="simulated periods per case")
    a = ap.parse_args(argv)
    if not (50.0 <= a.periods <= 1e5):
        raise UserError("--periods must be in 50..1e5")
    from gyrosim.fm.model import backbone_check, scaled_model
    cases = nl_check_cases(a.quick)
    print("| case | W/omega1 | rho_lo | rho_hi | sim d w_lo/w_lo | backbone | ratio | "
          "sim d w_hi/w_hi | backbone | ratio |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for label, cfg, wr, rl, rh in _progress(cases, len(cases), "fm-nl-check", True):
        m, _ = scaled_model(cfg)
        r = backbone_check(m, wr, rl, rh, periods=a.periods)
        cells = []
        for k in ("lo", "hi"):
            w = r["w_" + k]
            if (rl if k == "lo" else rh) == 0.0:
                cells += ["(not excited)", f"{r['pred_' + k] / w:+.4e}", "-"]
            else:
                cells += [f"{r['sim_' + k] / w:+.4e}", f"{r['pred_' + k] / w:+.4e}",
                          f"{r['ratio_' + k]:.4f}"]
        print(f"| {label} | {wr:g} | {rl:g} | {rh:g} | " + " | ".join(cells) + " |",
              flush=True)
    return 0


def e2e_main(argv: list[str]) -> int:
    from gyrosim.fm import e2e
    ap = argparse.ArgumentParser(
        prog="gyrosim fm-e2e",
        description="End to end on the simulated tapered-beam FM gyroscope: ROM pickoff "
                    "samples -> C tracker -> C estimator; rate error vs input rate with and "
                    "without the amplitude correction (markdown table on stdout, PNG plot).")
    ap.add_argument("--quick", action="store_true", help="3 rates, short run (tests)")
    ap.add_argument("--real", choices=("double", "float"), default="double")
    ap.add_argument("--amp-lo", type=_finite("--amp-lo"), default=0.02,
                    help="vector amplitude of the lower mode (tip deflection / gap)")
    ap.add_argument("--amp-hi", type=_finite("--amp-hi"), default=0.01)
    ap.add_argument("--periods", type=_finite("--periods"), default=None,
                    help="simulated periods of f0 (default 800, --quick 500)")
    ap.add_argument("--bw", type=_finite("--bw"), default=250.0, help="tracker bandwidth (Hz)")
    ap.add_argument("--plot", type=Path,
                    default=Path(__file__).resolve().parents[2] / "docs" / "img" / "fm_e2e.png")
    ap.add_argument("--no-plot", action="store_true")
    a = ap.parse_args(argv)
    periods = a.periods if a.periods is not None else (500.0 if a.quick else 800.0)
    if not (50.0 <= periods <= 1e5):
        raise UserError("--periods must be in 50..1e5")
    if not (0.0 <= a.amp_lo <= 1.0 and 0.0 <= a.amp_hi <= 1.0):
        raise UserError("--amp-lo/--amp-hi must be in 0..1 (tip deflection / gap)")
    from gyrosim import binding
    if not binding.available(a.real):
        print(f"gyrosim fm-e2e: C library ({a.real}) not built: run make", file=sys.stderr)
        return 2
    rows, info = e2e.run(e2e.default_rates(a.quick), a.amp_lo, a.amp_hi, periods, a.bw,
                         real=a.real, progress=True)
    print(f"device: tapered beam, V_DC1 = {info['V_DC1']:g} V, V_DC2 = {info['V_DC2']:.9g} V "
          f"(tuned), f0 = {info['f0_hz']:.6g} Hz, Wc = {info['critical_rate']:.6g} rad/s; "
          f"fs = {info['fs_hz']:.6g} Hz, D = {info['decim']}, bw = {info['bw_hz']:g} Hz, "
          f"{info['duration_s'] * 1e3:.1f} ms simulated, {a.real}")
    print()
    for line in e2e.table(rows, lambda st: binding.status_str(st, a.real)):
        print(line)
    if not a.no_plot:
        a.plot.parent.mkdir(parents=True, exist_ok=True)
        e2e.plot(rows, info, a.plot)
        print(f"\nplot: {a.plot}", file=sys.stderr)
    return 0


table_main = _table_main
config_main = _config_main
