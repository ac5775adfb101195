"""``python -m gyrosim cvg-table``: the CVG paper's Section 5 experiment as CSV.

W(t) = 1 - exp(-t/2) on [0, 5], x1(0) = 1, x2 = x1' = x2' = 0, K = -0.8, w = 6/sqrt(5).
eps = relative L2 error of x1 of the exact B0 (stepwise, left or mid value) and B1 (piecewise
linear) solutions against eq. (1) with the smooth rate (DOP853, rtol 1e-13). The integrals are
taken by Simpson's rule on a dense uniform grid (default 5001 points) or, with
``--quadrature knots``, by the trapezoid rule on the N+1 knots only.
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from gyrosim import cvg
from gyrosim.errors import UserError

PAPER = {"step": 0.316, "linear": 0.013}   # N = 5 figures of the paper (Section 5)
DEFAULT_N = (5, 10, 20, 50, 100)


def eps_of(model, N, t, ref, ic="model", quadrature="dense", variant="carry"):
    """eps for one model and N. variant: "carry" (exact B0/B1 solution), "gamma-true" (phase
    from the exact integral of W), "restart" / "restart-printed" (restart in x at every knot with
    the derived / the printed eq. (13))."""
    tk = np.linspace(0.0, 5.0, N + 1)
    wk = cvg.paper_rate(tk)
    tt = tk if quadrature == "knots" else t
    if variant in ("carry", "darwin", "series"):
        meth = "taylor" if variant == "carry" else variant
        with np.errstate(all="ignore"):
            x1 = cvg.propagate(tk, wk, [1, 0], [0, 0], model=model, t_eval=tt, ic=ic,
                               method=meth).x[0]
    elif variant == "gamma-true":
        x1 = cvg.propagate(tk, wk, [1, 0], [0, 0], model=model, t_eval=tt, ic=ic,
                           gamma_mode="true", W_true=cvg.paper_rate_integral).x[0]
    elif variant in ("restart", "restart-printed"):
        x1 = cvg.propagate_restart(tk, wk, [1, 0], [0, 0], model=model, t_eval=tt,
                                   ic13="printed" if variant.endswith("printed") else "correct")[1][0]
    else:
        raise ValueError(variant)
    r = ref if quadrature == "dense" else cvg.paper_reference(tk)[0]
    if quadrature == "knots":
        from scipy.integrate import trapezoid

        return math.sqrt(trapezoid((x1 - r) ** 2, x=tk) / trapezoid(r ** 2, x=tk))
    return cvg.l2_rel(x1, r, tt)


def order(Ns, eps):
    """Least-squares slope of -log(eps) against log(N)."""
    return float(-np.polyfit(np.log(np.asarray(Ns, float)), np.log(np.asarray(eps)), 1)[0])


def _reference_no_wdot(t):
    """eq. (1) with the smooth W but without its K W' x term (a common simplification)."""
    return cvg.solve_eq1(lambda s: 1.0 - math.exp(-0.5 * s), lambda s: 0.0, 0.0, 5.0,
                         [1.0, 0.0, 0.0, 0.0], t_eval=t)[1][0]


def table(Ns=DEFAULT_N, npts=5001, ic="model", quadrature="dense", variant="carry"):
    t = np.linspace(0.0, 5.0, npts)
    if variant == "ref-no-wdot":
        ref = _reference_no_wdot(t)
        return {m: [eps_of(m, N, t, ref, ic, "dense", "carry") for N in Ns] for m in cvg.MODELS}
    ref = cvg.paper_reference(t)[0]
    out = {}
    for model in cvg.MODELS:
        out[model] = [eps_of(model, N, t, ref, ic, quadrature, variant) for N in Ns]
    return out


VARIANTS = [
    # (label, ic, quadrature, variant)
    ("exact B0/B1; x'(0) in the model (default)", "model", "dense", "carry"),
    ("exact B0/B1; x'(0) at the true rate W(0)", "true", "dense", "carry"),
    ("exact B0/B1; eps from the knots only (trapezoid)", "model", "knots", "carry"),
    ("B0/B1 y with the exact phase (K/2)int W", "model", "dense", "gamma-true"),
    ("restart in x at knots, derived eq. (13) (drops impulse)", "model", "dense", "restart"),
    ("restart in x at knots, printed eq. (13)", "model", "dense", "restart-printed"),
    ("segments by the corrected Darwin expansion, 4 terms", "model", "dense", "darwin"),
    ("segments by the paper's 40-term power series", "model", "dense", "series"),
    ("reference without the K W' x term of eq. (1)", "model", "dense", "ref-no-wdot"),
]


def _fmt(v):
    return f"{v:.6g}"


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="python -m gyrosim cvg-table", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--N", default=",".join(str(n) for n in DEFAULT_N),
                    help="comma-separated segment counts (default 5,10,20,50,100)")
    ap.add_argument("--points", type=int, default=5001,
                    help="dense grid points for the L2 integrals (default 5001)")
    ap.add_argument("--ic", choices=("model", "true"), default="model",
                    help="x'(0) holds in the model at t0+ (default) or at the true rate W(0)")
    ap.add_argument("--quadrature", choices=("dense", "knots"), default="dense")
    ap.add_argument("--variants", action="store_true",
                    help="also print the error-budget variants (explains the paper's figures)")
    a = ap.parse_args(argv)
    try:
        Ns = [int(s) for s in a.N.split(",") if s.strip()]
    except ValueError:
        raise UserError(f"--N must be a comma-separated list of integers, not {a.N!r}") from None
    if not Ns or min(Ns) < 1 or max(Ns) > 10000:
        raise UserError("--N values must be in 1..10000")
    if a.points < 11 or a.points > 200001:
        raise UserError("--points must be in 11..200001")
    w = sys.stdout
    res = table(Ns, a.points, a.ic, a.quadrature)
    w.write(f"# eps of x1 (relative L2 on [0,5]); ic={a.ic}, quadrature={a.quadrature}, "
            f"points={a.points}\n")
    w.write("N,h,step,step-mid,linear\n")
    for i, N in enumerate(Ns):
        w.write(f"{N},{_fmt(5.0 / N)},{_fmt(res['step'][i])},{_fmt(res['step-mid'][i])},"
                f"{_fmt(res['linear'][i])}\n")
    if len(Ns) >= 2:
        w.write("order,," + ",".join(f"{order(Ns, res[m]):.3f}" for m in cvg.MODELS) + "\n")
    if 5 in Ns:
        i = Ns.index(5)
        w.write(f"paper N=5,,{PAPER['step']},,{PAPER['linear']}\n")
        w.write(f"ours/paper N=5,,{res['step'][i] / PAPER['step']:.3f},,"
                f"{res['linear'][i] / PAPER['linear']:.3f}\n")
    if a.variants:
        w.write("\n# (B0 segments are closed-form in every variant; Darwin/series differ for B1 "
                "only)\n")
        w.write("\n# error-budget variants (orders fitted over the N above)\n")
        w.write("variant," + ",".join(f"{m} N={N}" for m in cvg.MODELS for N in Ns)
                + ",order step,order step-mid,order linear\n")
        for label, ic, quad, var in VARIANTS:
            r = table(Ns, a.points, ic, quad, var)
            vals = ",".join(_fmt(r[m][i]) for m in cvg.MODELS for i in range(len(Ns)))
            ords = ",".join(f"{order(Ns, r[m]):.3f}" if len(Ns) >= 2 else "" for m in cvg.MODELS)
            w.write(f"\"{label}\",{vals},{ords}\n")
    return 0
