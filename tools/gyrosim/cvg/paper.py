"""The CVG paper's printed figures and the settings of its Section 5 experiment, as data.

Basarab & Lunin, Mathematics 9 (2021) 292. Tests and the ``cvg-table`` command take the printed
values from here (the reproduction and the discussion of the differences: tools/docs/cvg.md).
"""

from __future__ import annotations

import math

#: coupling (Bryan) factor of the ring's n = 2 mode, K = -2n/(n^2 + 1)
K = -0.8
#: natural frequency of that mode (dimensionless), 6/sqrt(5)
OMEGA = 6.0 / math.sqrt(5.0)
#: Section 5: the rate W(t) = 1 - exp(-t/2) on [0, T_END]
T_END = 5.0
#: Section 5: initial state x1 = 1, x2 = x1' = x2' = 0
X0 = (1.0, 0.0, 0.0, 0.0)
#: Section 5: number of segments of the printed figures
N_PRINTED = 5
#: Section 5: printed relative L2 errors of x1 at N = 5, per rate model
EPS_N5: dict[str, float] = {"step": 0.316, "linear": 0.013}
