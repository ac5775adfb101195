"""The CVG paper's Section 5 experiment: eps of the stepwise and piecewise-linear rate models.

W(t) = 1 - exp(-t/2) on [0, 5], x1(0) = 1, x2 = x1' = x2' = 0, K = -0.8, w = 6/sqrt(5).
eps = relative L2 error of x1 of the exact B0 (stepwise, left or mid value) and B1 (piecewise
linear) solutions against eq. (1) with the smooth rate (DOP853, rtol 1e-13). The integrals are
taken by Simpson's rule on a dense uniform grid (default 5001 points) or, with
``quadrature="knots"``, by the trapezoid rule on the N+1 knots only. Reference model only.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from gyrosim.cvg import model as cvg

DEFAULT_N = (5, 10, 20, 50, 100)


def eps_of(model: str, N: int, t: np.ndarray, ref: np.ndarray, ic: str = "model",
           quadrature: str = "dense", variant: str = "carry") -> float:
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


def order(Ns: Sequence[int], eps: Sequence[float]) -> float:
    """Least-squares slope of -log(eps) against log(N)."""
    return float(-np.polyfit(np.log(np.asarray(Ns, float)), np.log(np.asarray(eps)), 1)[0])


def _reference_no_wdot(t: np.ndarray) -> np.ndarray:
    """eq. (1) with the smooth W but without its K W' x term (a common simplification)."""
    return cvg.solve_eq1(lambda s: 1.0 - math.exp(-0.5 * s), lambda s: 0.0, 0.0, 5.0,
                         [1.0, 0.0, 0.0, 0.0], t_eval=t)[1][0]


def table(Ns: Sequence[int] = DEFAULT_N, npts: int = 5001, ic: str = "model",
          quadrature: str = "dense", variant: str = "carry",
          progress=None) -> dict[str, list[float]]:
    """eps of every model for every N; ``progress`` (optional) is called once per (model, N)
    computed."""
    tick = progress if progress is not None else (lambda: None)

    def eps(*args):
        e = eps_of(*args)
        tick()
        return e

    t = np.linspace(0.0, 5.0, npts)
    if variant == "ref-no-wdot":
        ref = _reference_no_wdot(t)
        return {m: [eps(m, N, t, ref, ic, "dense", "carry") for N in Ns] for m in cvg.MODELS}
    ref = cvg.paper_reference(t)[0]
    out = {}
    for model in cvg.MODELS:
        out[model] = [eps(model, N, t, ref, ic, quadrature, variant) for N in Ns]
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
