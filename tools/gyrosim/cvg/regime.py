"""The CVG regime map: where each segment method holds, against mpmath (``cvg-regime-map``).

One segment of length h with the rate linear from W0 to W1 (c = (W1 - W0)/h, c = 0 included),
K = -0.8, w = 6/sqrt(5) (critical rate Wc = w/sqrt(1-K^2) = 4.472). For every cell
(sign of c, |c|, h*w, rate regime) the 2x2 transition matrix of (y, y') of eq. (11) from each
method is compared with the mpmath Taylor oracle (40 digits); the error is
max|D(M - M_ref)D^-1| / max|D M_ref D^-1|, D = diag(1, 1/w), i.e. relative to the solution
size. Rate regimes by the segment's mid rate: below (Wc/2), near (0.99 Wc), across (Wc, the
segment straddles the turning point), above (2 Wc). Cells whose solution growth exceeds e^650
(not representable in double) or whose oracle cost exceeds the cap are reported as such.
"""

from __future__ import annotations

import math
import time
from typing import Any, Callable

import numpy as np

from gyrosim.cvg import model as cvg

K = cvg.DEFAULT_K
OM = cvg.DEFAULT_OMEGA
WC = cvg.critical_rate(K, OM)
REGIMES = {"below": 0.5, "near": 0.99, "across": 1.0, "above": 2.0}
ABS_C = (1e-12, 1e-9, 1e-6, 1e-3, 1e-2, 1e-1, 1.0, 10.0, 100.0)
HW = (1e-3, 1e-2, 1e-1, 1.0, 10.0, 100.0)
QUICK_ABS_C = (1e-12, 1e-3, 1.0)
QUICK_HW = (1e-3, 1.0, 10.0)
HOLD = 1e-12          # double methods
HOLD_FLOAT = 1e-5     # the C float build


def hold_tol(name):
    return HOLD_FLOAT if "float" in name else HOLD


def growth_log(W0, W1, h, n=2001):
    """ln of the largest possible growth: int sqrt(max(0, -q)) over the segment."""
    tau = np.linspace(0.0, h, n)
    q = cvg.q_of(W0 + (W1 - W0) * tau / h, K, OM)
    from scipy.integrate import trapezoid

    return float(trapezoid(np.sqrt(np.maximum(0.0, -q)), tau))


def _c_methods():
    """Segment propagators of the C library (gk_cvg_phi through gyrosim.cvg.c), if built.
    The float build is judged against the oracle evaluated at its binary32-rounded inputs."""
    out: dict[str, Callable[..., Any]] = {}
    from gyrosim import binding

    for real in ("double", "float"):
        if binding.available(real):
            from gyrosim.cvg import c as cvg_c

            def f(W0, W1, h, real=real):
                try:
                    return cvg_c.phi(h, W0, W1, K, OM, real=real)[0]
                except binding.GkError as exc:
                    raise ValueError(str(exc)) from None
            f.real = real
            out[f"C {real}"] = f
    return out


def _weber_only(f):
    """The Weber-function methods do not exist for c = 0 (the closed form is used there)."""
    def g(W0, W1, h):
        if W0 == W1:
            raise ValueError("c = 0: no Weber form")
        return f(W0, W1, h)
    return g


def methods():
    m = {
        "taylor (ref)": lambda W0, W1, h: cvg.seg_matrix(K, OM, W0, W1, h, method="taylor"),
        "series (25), 40 terms": _weber_only(lambda W0, W1, h: cvg.seg_series(K, OM, W0, W1, h)),
        "Darwin (26), 4 terms": _weber_only(lambda W0, W1, h: cvg.seg_darwin(K, OM, W0, W1, h,
                                                                             nterms=4)),
        "Darwin, 6 terms": _weber_only(lambda W0, W1, h: cvg.seg_darwin(K, OM, W0, W1, h,
                                                                        nterms=6)),
        "Darwin above Wc, 6 terms": _weber_only(lambda W0, W1, h: cvg.seg_darwin_exp(
            K, OM, W0, W1, h, nterms=6)),
    }
    m.update(_c_methods())
    return m


def cells(quick=False):
    acs = QUICK_ABS_C if quick else ABS_C
    hws = QUICK_HW if quick else HW
    out = []
    for reg, f in REGIMES.items():
        for hw in hws:
            h = hw / OM
            out.append((reg, 0.0, hw, f * WC, f * WC, h))
            for ac in acs:
                for sgn in (1.0, -1.0):
                    c = sgn * ac
                    mid = f * WC
                    out.append((reg, c, hw, mid - 0.5 * c * h, mid + 0.5 * c * h, h))
    return out


def run(quick=False, budget=600.0, max_substeps=3000, progress=None):
    """Evaluate every method on every cell. Returns (rows, method names); a row is a dict with
    regime, c, hw, W0, W1, h, status ("ok", "overflow", "cost", "time") and errors per method
    (nan where a method refuses the cell)."""
    meths = methods()
    rows = []
    t0 = time.time()
    for reg, c, hw, W0, W1, h in cells(quick):
        row = dict(regime=reg, c=c, hw=hw, W0=W0, W1=W1, h=h, err={})
        if time.time() - t0 > budget:
            row["status"] = "time"
            rows.append(row)
            continue
        g = growth_log(W0, W1, h)
        if g > 650.0:
            row["status"] = "overflow"
            rows.append(row)
            continue
        nsub = cvg.taylor_substeps(K, OM, W0, W1, h, target=1.0) if c != 0.0 else 1
        if nsub > max_substeps:
            row["status"] = "cost"
            rows.append(row)
            continue
        Mref = cvg.seg_mp(K, OM, W0, W1, h, dps=40) if c != 0.0 else \
            _const_mp(cvg.q_of(W0, K, OM), h)
        row["status"] = "ok"
        Mref32 = None
        for name, f in meths.items():
            ref, om = Mref, OM
            if getattr(f, "real", "double") == "float":
                if Mref32 is None:
                    r32 = [float(np.float32(v)) for v in (K, OM, W0, W1, h)]
                    Mref32 = cvg.seg_mp(*r32, dps=40) if r32[2] != r32[3] else \
                        _const_mp(cvg.q_of(r32[2], r32[0], r32[1]), r32[4])
                ref, om = Mref32, float(np.float32(OM))
            try:
                with np.errstate(all="ignore"):
                    M = np.asarray(f(W0, W1, h), float)
                e = cvg.scaled_error(M, ref, om)
                row["err"][name] = e if math.isfinite(e) else math.inf
            except (ValueError, ZeroDivisionError, OverflowError, FloatingPointError):
                row["err"][name] = math.nan
        rows.append(row)
        if progress:
            progress(len(rows))
    return rows, list(meths)


def _const_mp(q, h):
    return cvg.phi_const_mp(q, h, dps=40)


def csign(c):
    return "c=0" if c == 0.0 else ("c>0" if c > 0 else "c<0")


def summary_markdown(rows, names):
    """Markdown: per regime and sign class, per method: worst error and cells that hold."""
    lines = ["| regime | c | cells | " + " | ".join(names) + " |",
             "|---|---|---|" + "---|" * len(names)]
    for reg in REGIMES:
        for sc in ("c>0", "c<0", "c=0"):
            sel = [r for r in rows if r["regime"] == reg and csign(r["c"]) == sc]
            ok = [r for r in sel if r["status"] == "ok"]
            skipped = len(sel) - len(ok)
            cells_txt = f"{len(ok)}" + (f" (+{skipped} n/r)" if skipped else "")
            parts = []
            for n in names:
                es = [r["err"].get(n, math.nan) for r in ok]
                fin = [e for e in es if not math.isnan(e)]
                hold = sum(1 for e in fin if e <= hold_tol(n))
                if not fin:
                    parts.append("n/a")
                    continue
                worst = max(fin)
                ws = "inf" if math.isinf(worst) else f"{worst:.1e}"
                refused = len(es) - len(fin)
                parts.append(f"{hold}/{len(es)} hold, worst {ws}"
                             + (f", {refused} refused" if refused else ""))
            lines.append(f"| {reg} | {sc} | {cells_txt} | " + " | ".join(parts) + " |")
    return "\n".join(lines)
