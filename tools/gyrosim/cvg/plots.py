"""PNG plots of the CVG paper's Section 5 experiment and of the regime map.

cvg_fig2_rate.png        stepwise (left, mid) and piecewise-linear rate approximations, N = 5
cvg_fig3_x1.png          x1(t): reference (eq. (1), smooth rate) vs stepwise and vs piecewise
                         linear (exact segments, Darwin expansion, the paper's 40-term series)
cvg_convergence.png      eps against N for the three models (log-log) with slopes 1 and 2
cvg_regime_map.png       (plot_map) the regime map, written by 'cvg-regime-map --png'.
"""

from __future__ import annotations

import math

import numpy as np

from gyrosim.cvg import model as cvg
from gyrosim.cvg import paper


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def fig2(path: str, N: int = 5) -> None:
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


def fig3(path: str, N: int = 5) -> None:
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


def convergence(path: str) -> None:
    from gyrosim.cvg.experiment import table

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
    ax.plot([paper.N_PRINTED], [paper.EPS_N5["step"]], "kx", ms=9, label="paper, stepwise N=5")
    ax.plot([paper.N_PRINTED], [paper.EPS_N5["linear"]], "k+", ms=11, label="paper, linear N=5")
    ax.set_xlabel("N (segments on [0, 5])")
    ax.set_ylabel("eps (relative L2 error of x1)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_map(rows: list[dict], names: list[str], path: str) -> None:
    from gyrosim.cvg.regime import REGIMES, hold_tol

    plt = _plt()

    acs = sorted({abs(r["c"]) for r in rows if r["c"] != 0.0})
    hws = sorted({r["hw"] for r in rows})
    xs = [0.0] + acs
    fig, axes = plt.subplots(len(names), len(REGIMES), figsize=(3.2 * len(REGIMES),
                                                                 2.5 * len(names)),
                             squeeze=False, sharex=True, sharey=True)
    cmap = plt.get_cmap("viridis_r").copy()
    cmap.set_bad("lightgrey")
    im = None
    for i, n in enumerate(names):
        for j, reg in enumerate(REGIMES):
            A = np.full((len(hws), len(xs)), np.nan)
            for r in rows:
                if r["regime"] != reg:
                    continue
                iy = hws.index(r["hw"])
                ix = 0 if r["c"] == 0.0 else xs.index(abs(r["c"]))
                if r["status"] != "ok":
                    v = np.nan
                else:
                    e = r["err"].get(n, math.nan)
                    v = math.nan if math.isnan(e) else math.log10(max(min(e, 1.0), 1e-17))
                A[iy, ix] = v if math.isnan(A[iy, ix]) else np.nanmax([A[iy, ix], v])
            ax = axes[i][j]
            im = ax.imshow(np.ma.masked_invalid(A), origin="lower", aspect="auto", cmap=cmap,
                           vmin=-17, vmax=0)
            for iy in range(len(hws)):
                for ix in range(len(xs)):
                    if not math.isnan(A[iy, ix]) and A[iy, ix] <= math.log10(hold_tol(n)):
                        ax.text(ix, iy, "+", ha="center", va="center", color="w", fontsize=7)
            if i == 0:
                ax.set_title(f"{reg} (mid rate {REGIMES[reg]:g} Wc)", fontsize=9)
            if j == 0:
                ax.set_ylabel(f"{n}\nlog10 h*w", fontsize=8)
            ax.set_yticks(range(len(hws)))
            ax.set_yticklabels([f"{math.log10(v):g}" for v in hws], fontsize=7)
            ax.set_xticks(range(len(xs)))
            ax.set_xticklabels(["0"] + [f"{math.log10(v):g}" for v in acs], fontsize=7)
            if i == len(names) - 1:
                ax.set_xlabel("log10 |c| (0: c = 0)", fontsize=8)
    fig.colorbar(im, ax=axes, shrink=0.6, label="log10 error / solution size (worst of c>0, c<0)")
    fig.suptitle("CVG segment methods vs mpmath; '+': error <= 1e-12 (float: 1e-5); grey: "
                 "refused / not representable", fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)
