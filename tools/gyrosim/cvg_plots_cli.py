"""``python -m gyrosim cvg-plots``: PNG plots of the CVG paper's Section 5 experiment.

cvg_fig2_rate.png        stepwise (left, mid) and piecewise-linear rate approximations, N = 5
cvg_fig3_x1.png          x1(t): reference (eq. (1), smooth rate) vs stepwise and vs piecewise
                         linear (exact segments, Darwin expansion, the paper's 40-term series)
cvg_convergence.png      eps against N for the three models (log-log) with slopes 1 and 2
cvg_regime_map.png       is written by 'python -m gyrosim cvg-regime-map --png'.
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

from gyrosim import cvg
from gyrosim.errors import UserError


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def fig2(path, N=5):
    plt = _plt()
    t = np.linspace(0, 5, 1001)
    tk = np.linspace(0, 5, N + 1)
    wk = cvg.paper_rate(tk)
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
    for a in ax:
        a.plot(t, cvg.paper_rate(t), "k", lw=2, label="W = 1 - exp(-t/2)")
        a.grid(alpha=0.3)
        a.set_xlabel("t")
    for model, style, lab in (("step", "C0-", "left value"), ("step-mid", "C1--", "mid value")):
        segs = cvg.segment_rates(wk, model)
        for j, (wa, _) in enumerate(segs):
            ax[0].plot([tk[j], tk[j + 1]], [wa, wa], style, label=lab if j == 0 else None)
    ax[0].set_title(f"(a) stepwise (B0), N = {N}")
    ax[1].plot(tk, wk, "C2o-", label="piecewise linear (B1)")
    ax[1].set_title(f"(b) piecewise linear (B1), N = {N}")
    ax[0].set_ylabel("angular rate W")
    for a in ax:
        a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fig3(path, N=5):
    plt = _plt()
    t = np.linspace(0, 5, 2001)
    ref = cvg.paper_reference(t)[0]
    tk = np.linspace(0, 5, N + 1)
    wk = cvg.paper_rate(tk)
    st = cvg.propagate(tk, wk, [1, 0], [0, 0], model="step", t_eval=t).x[0]
    lin = cvg.propagate(tk, wk, [1, 0], [0, 0], model="linear", t_eval=t).x[0]
    dar = cvg.propagate(tk, wk, [1, 0], [0, 0], model="linear", t_eval=t, method="darwin").x[0]
    with np.errstate(all="ignore"):
        ser = cvg.propagate(tk, wk, [1, 0], [0, 0], model="linear", t_eval=t,
                            method="series").x[0]
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.8), sharey=True)
    for a in ax:
        a.plot(t, ref, "k", lw=2.2, label="eq. (1), smooth W (DOP853)")
        a.grid(alpha=0.3)
        a.set_xlabel("t")
        for x in tk:
            a.axvline(x, color="0.85", lw=0.8)
    e_st = cvg.l2_rel(st, ref, t)
    e_lin = cvg.l2_rel(lin, ref, t)
    e_dar = cvg.l2_rel(dar, ref, t)
    ax[0].plot(t, st, "C0--", label=f"stepwise B0 (left), eps = {e_st:.3f}")
    ax[0].set_title(f"(a) stepwise rate, N = {N}")
    ax[1].plot(t, lin, "C2--", label=f"piecewise linear B1, exact, eps = {e_lin:.4f}")
    ax[1].plot(t, dar, "C1:", lw=2, label=f"B1 via Darwin (26), 4 terms, eps = {e_dar:.4f}")
    ser_c = np.clip(ser, -3, 3)
    ax[1].plot(t, ser_c, "C3-", lw=0.8, label="B1 via power series (25), 40 terms (clipped)")
    ax[1].set_title(f"(b) piecewise-linear rate, N = {N}")
    ax[0].set_ylabel("x1")
    ax[0].set_ylim(-2.0, 2.0)
    for a in ax:
        a.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def convergence(path):
    from gyrosim.cvg_cli import table

    plt = _plt()
    Ns = [5, 10, 20, 50, 100, 200]
    r = table(Ns, 5001)
    rt = table(Ns, 5001, ic="true")
    fig, ax = plt.subplots(figsize=(6, 4.2))
    ax.loglog(Ns, r["step"], "C0o-", label="stepwise, left value")
    ax.loglog(Ns, r["step-mid"], "C1s-", label="stepwise, mid value, x'(0) in the model")
    ax.loglog(Ns, rt["step-mid"], "C1s--", label="stepwise, mid value, x'(0) at W(0)")
    ax.loglog(Ns, r["linear"], "C2^-", label="piecewise linear")
    n = np.array(Ns, float)
    ax.loglog(n, 1.6 / n, "k:", lw=0.8, label="slope -1")
    ax.loglog(n, 0.62 / n ** 2, "k-.", lw=0.8, label="slope -2")
    ax.plot([5], [0.316], "kx", ms=9, label="paper, stepwise N=5")
    ax.plot([5], [0.013], "k+", ms=11, label="paper, linear N=5")
    ax.set_xlabel("N (segments on [0, 5])")
    ax.set_ylabel("eps (relative L2 error of x1)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="python -m gyrosim cvg-plots", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    here = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "docs",
                        "img")
    ap.add_argument("--out", default=here, help=f"output folder (default {here})")
    ap.add_argument("--N", type=int, default=5, help="segments for Figures 2 and 3 (default 5)")
    a = ap.parse_args(argv)
    if a.N < 1 or a.N > 1000:
        raise UserError("--N must be in 1..1000")
    if not os.path.isdir(a.out):
        raise UserError(f"output folder {a.out} does not exist")
    fig2(os.path.join(a.out, "cvg_fig2_rate.png"), a.N)
    fig3(os.path.join(a.out, "cvg_fig3_x1.png"), a.N)
    convergence(os.path.join(a.out, "cvg_convergence.png"))
    for f in ("cvg_fig2_rate.png", "cvg_fig3_x1.png", "cvg_convergence.png"):
        sys.stdout.write(os.path.join(a.out, f) + "\n")
    return 0
