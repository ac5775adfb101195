"""B1 (linear rate) over the regime map of the WCET contract (tools/docs/cvg-c.md): the C
transition matrix against the mpmath oracle of the independent reference (gyrosim.cvg.model
seg_mp, 40 digits), and the Taylor sub-step count of every call against the contract
GK_CVG_WCET_SUBSTEPS (read from the public header).

Cells: mid rate below (0.5 Wc), near (0.99 Wc), at (Wc, the segment straddles it) or above
(2 Wc) the critical rate, or a segment starting or ending exactly at Wc; |c|/w^2 from 1e-9 to 1,
both signs; h*w 1e-2 .. 1000 (float: .. 100); solutions beyond e^650 (float e^80) excluded (the
C reports GK_E_OVERFLOW there by design). Error: the reference's scaled_error (relative to the
solution size). Tolerances: 1e-12 double, 1e-5 float.
"""

import math
import re
from pathlib import Path

import numpy as np
import pytest

from gyrosim import binding, cvg
from gyrosim.cvg import c as cb

K = cvg.DEFAULT_K
OM = cvg.DEFAULT_OMEGA
WC = cvg.critical_rate(K, OM)
TOL = {"double": 1e-12, "float": 1e-5}
GROWTH_CAP = {"double": 650.0, "float": 80.0}
HEADER = Path(__file__).resolve().parents[2] / "include/gyrokit/cvg.h"


def wcet_substeps():
    m = re.search(r"#define\s+GK_CVG_WCET_SUBSTEPS\s+(\d+)u?", HEADER.read_text())
    assert m, "GK_CVG_WCET_SUBSTEPS not in cvg.h"
    return int(m.group(1))


def growth(w0, w1, h, n=801):
    t = (np.arange(n) + 0.5) / n * h
    q = cvg.q_of(w0 + (w1 - w0) * t / h, K, OM)
    return float(np.sum(np.sqrt(np.maximum(0.0, -q))) * h / n)


def cells(real):
    hws = (1e-2, 1.0, 10.0, 100.0) + ((1000.0,) if real == "double" else ())
    out = []
    for reg in ("below", "near", "across", "above", "start", "end"):
        for hw in hws:
            for ac in (1e-9, 1e-4, 1e-2, 0.1, 1.0):
                for sg in (1.0, -1.0):
                    if hw == 1000.0 and ac not in (1e-4, 1e-2):
                        continue  # the slow oracle cells: two slopes suffice there
                    h = hw / OM
                    c = sg * ac * OM * OM
                    if reg in ("start", "end"):
                        w0 = WC if reg == "start" else WC - c * h
                    else:
                        mid = {"below": 0.5, "near": 0.99, "across": 1.0, "above": 2.0}[reg]
                        w0 = mid * WC - 0.5 * c * h
                    w1 = w0 + c * h
                    if real == "float":
                        w0, w1, h = (float(np.float32(v)) for v in (w0, w1, h))
                    if w0 == w1 or growth(w0, w1, h) > GROWTH_CAP[real]:
                        continue
                    out.append((reg, ac * sg, hw, w0, w1, h))
    return out


@pytest.mark.parametrize("real", ["double", "float"])
def test_b1_regime_map_accuracy_and_substeps(real):
    if not binding.available(real):
        pytest.skip(f"{binding.library_path(real)} not built")
    bound = wcet_substeps()
    Kr, OMr = (float(np.float32(K)), float(np.float32(OM))) if real == "float" else (K, OM)
    worst, methods, maxsub = (0.0, None), set(), 0
    for reg, c, hw, w0, w1, h in cells(real):
        M, meth, nsub = cb.phi(h, w0, w1, K, OM, real=real)
        ref = cvg.seg_mp(Kr, OMr, w0, w1, h, dps=40)
        e = cvg.scaled_error(M, ref, OMr)
        assert math.isfinite(e) and e <= TOL[real], (reg, c, hw, w0, w1, meth, nsub, e)
        assert nsub <= bound, (reg, c, hw, w0, w1, meth, nsub)
        methods.add(meth)
        maxsub = max(maxsub, nsub)
        if e > worst[0]:
            worst = (e, (reg, c, hw, meth))
    print(f"\n{real}: worst error {worst[0]:.2e} at {worst[1]}, largest sub-step count {maxsub}"
          f" (contract {bound}), methods {sorted(methods)}")
    # the map exercises every B1 path of the build: WKB and the zone paths in double, the
    # Taylor series alone in float (tools/docs/cvg-c.md)
    if real == "double":
        assert {"taylor", "wkb", "hybrid"} <= methods
    else:
        assert methods == {"taylor"}
