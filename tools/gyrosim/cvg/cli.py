"""The CVG commands of ``gyrosim``.

- ``cvg-table``       the paper's Section 5 experiment as CSV (:mod:`gyrosim.cvg.experiment`)
- ``cvg-plots``       PNG plots of that experiment (:mod:`gyrosim.cvg.plots`)
- ``cvg-regime-map``  segment methods vs mpmath over the regime map (:mod:`gyrosim.cvg.regime`)
"""

from __future__ import annotations

import argparse
import math
import os
import sys

from gyrosim.cvg import experiment, paper, plots, regime
from gyrosim.cvg import model as cvg
from gyrosim import progress
from gyrosim.errors import UserError


def _fmt(v):
    return f"{v:.6g}"


def table_main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="gyrosim cvg-table",
                                 description=experiment.__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--N", default=",".join(str(n) for n in experiment.DEFAULT_N),
                    help="comma-separated segment counts (default 5,10,20,50,100)")
    ap.add_argument("--points", type=int, default=5001,
                    help="dense grid points for the L2 integrals (default 5001)")
    ap.add_argument("--ic", choices=("model", "true"), default="model",
                    help="x'(0) holds in the model at t0+ (default) or at the true rate W(0)")
    ap.add_argument("--quadrature", choices=("dense", "knots"), default="dense")
    ap.add_argument("--variants", action="store_true",
                    help="also print the error-budget variants (explains the paper's figures)")
    progress.add_flag(ap)
    a = ap.parse_args(argv)
    progress.configure(a)
    try:
        Ns = [int(s) for s in a.N.split(",") if s.strip()]
    except ValueError:
        raise UserError(f"--N must be a comma-separated list of integers, not {a.N!r}") from None
    if not Ns or min(Ns) < 1 or max(Ns) > 10000:
        raise UserError("--N values must be in 1..10000")
    if a.points < 11 or a.points > 200001:
        raise UserError("--points must be in 11..200001")
    w = sys.stdout
    n_tables = 1 + (len(experiment.VARIANTS) if a.variants else 0)
    bar = progress.bar(total=n_tables * len(cvg.MODELS) * len(Ns), desc="cvg-table",
                       unit="eps")
    res = experiment.table(Ns, a.points, a.ic, a.quadrature, progress=bar.update)
    w.write(f"# eps of x1 (relative L2 on [0,5]); ic={a.ic}, quadrature={a.quadrature}, "
            f"points={a.points}\n")
    w.write("N,h,step,step-mid,linear\n")
    for i, N in enumerate(Ns):
        w.write(f"{N},{_fmt(5.0 / N)},{_fmt(res['step'][i])},{_fmt(res['step-mid'][i])},"
                f"{_fmt(res['linear'][i])}\n")
    if len(Ns) >= 2:
        w.write("order,," + ",".join(f"{experiment.order(Ns, res[m]):.3f}"
                                     for m in cvg.MODELS) + "\n")
    if paper.N_PRINTED in Ns:
        i = Ns.index(paper.N_PRINTED)
        w.write(f"paper N=5,,{paper.EPS_N5['step']},,{paper.EPS_N5['linear']}\n")
        w.write(f"ours/paper N=5,,{res['step'][i] / paper.EPS_N5['step']:.3f},,"
                f"{res['linear'][i] / paper.EPS_N5['linear']:.3f}\n")
    if a.variants:
        w.write("\n# (B0 segments are closed-form in every variant; Darwin/series differ for B1 "
                "only)\n")
        w.write("\n# error-budget variants (orders fitted over the N above)\n")
        w.write("variant," + ",".join(f"{m} N={N}" for m in cvg.MODELS for N in Ns)
                + ",order step,order step-mid,order linear\n")
        for label, ic, quad, var in experiment.VARIANTS:
            r = experiment.table(Ns, a.points, ic, quad, var, progress=bar.update)
            vals = ",".join(_fmt(r[m][i]) for m in cvg.MODELS for i in range(len(Ns)))
            ords = ",".join(f"{experiment.order(Ns, r[m]):.3f}" if len(Ns) >= 2 else ""
                            for m in cvg.MODELS)
            w.write(f"\"{label}\",{vals},{ords}\n")
    bar.close()
    return 0


def plots_main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="gyrosim cvg-plots", description=plots.__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    here = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
        os.path.abspath(__file__)))), "docs", "img")
    ap.add_argument("--out", default=here, help=f"output folder (default {here})")
    ap.add_argument("--N", type=int, default=5, help="segments for Figures 2 and 3 (default 5)")
    progress.add_flag(ap)
    a = ap.parse_args(argv)
    progress.configure(a)
    if a.N < 1 or a.N > 1000:
        raise UserError("--N must be in 1..1000")
    if not os.path.isdir(a.out):
        raise UserError(f"output folder {a.out} does not exist")
    steps = (("fig2", lambda: plots.fig2(os.path.join(a.out, "cvg_fig2_rate.png"), a.N)),
             ("fig3", lambda: plots.fig3(os.path.join(a.out, "cvg_fig3_x1.png"), a.N)),
             ("convergence", lambda: plots.convergence(os.path.join(a.out, "cvg_convergence.png"))))
    with progress.bar(total=len(steps), desc="cvg-plots", unit="figure") as bar:
        for name, fn in steps:
            bar.set_postfix_str(name)
            fn()
            bar.update(1)
    for f in ("cvg_fig2_rate.png", "cvg_fig3_x1.png", "cvg_convergence.png"):
        sys.stdout.write(os.path.join(a.out, f) + "\n")
    return 0


def regime_main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="gyrosim cvg-regime-map",
                                 description=regime.__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="small grid (for tests)")
    ap.add_argument("--budget", type=float, default=600.0,
                    help="wall-time cap in seconds; later cells are reported as 'time'")
    ap.add_argument("--png", default=None, help="write the PNG map to this path")
    ap.add_argument("--csv", action="store_true", help="also print every cell as CSV")
    progress.add_flag(ap)
    a = ap.parse_args(argv)
    progress.configure(a)
    if not (a.budget > 0.0):
        raise UserError("--budget must be positive")
    n_cells = sum(1 for _ in regime.cells(a.quick))
    with progress.bar(total=n_cells, desc="cvg-regime-map", unit="cell") as bar:
        rows, names = regime.run(a.quick, a.budget,
                                 progress=lambda k: bar.update(k - bar.n))
    w = sys.stdout
    w.write(regime.summary_markdown(rows, names) + "\n")
    n_ok = sum(1 for r in rows if r["status"] == "ok")
    w.write(f"\n{n_ok} cells evaluated; n/r = not representable in double (growth > e^650), "
            f"oracle too costly or over the time budget; 'hold' = error <= {regime.HOLD:g} "
            f"({regime.HOLD_FLOAT:g} for the C float build)\n")
    if a.csv:
        w.write("\nregime,c,hw,W0,W1,status," + ",".join(names) + "\n")
        for r in rows:
            w.write(f"{r['regime']},{r['c']:.3g},{r['hw']:.3g},{r['W0']:.17g},{r['W1']:.17g},"
                    f"{r['status']}," + ",".join(f"{r['err'].get(n, math.nan):.3e}" for n in names)
                    + "\n")
    if a.png:
        plots.plot_map(rows, names, a.png)
        w.write(f"wrote {a.png}\n")
    return 0
