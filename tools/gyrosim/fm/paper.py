"""The printed values of the tapered-beam FM gyroscope paper (Zhang et al., Micromachines 2023,
14, 211) as data, for the reproduction tables (``fm-table``), the plots and the tests.
"""

from __future__ import annotations

# Table 1: (alpha4, alpha5, direction) -> (DQM omega, {n2: ROM omega}); printed "rad/s" in
# the paper but numerically equal to our frequencies in Hz (see tools/docs/fm-beam.md).
TABLE1: dict[tuple[float, float, str], tuple[int, dict[int, int]]] = {
    (0.0, 0.0, "drive"): (10448, {6: 10532, 8: 10448, 10: 10448}),
    (0.0, 0.5, "drive"): (8587, {6: 11905, 8: 9178, 10: 8658, 12: 8609, 14: 8600, 16: 8589}),
    (0.0, 0.5, "sense"): (10137, {6: 10739, 8: 10185, 10: 10141, 12: 10138, 14: 10136}),
    (0.5, 0.5, "drive"): (7963, {6: 15755, 8: 10076, 10: 8296, 12: 8070, 14: 8020, 16: 7964}),
}
# Table 2: (alpha4, alpha5) -> kappa
TABLE2: dict[tuple[float, float], float] = {
    (0.5, 0.5): 0.99999, (0.3, 0.3): 0.99999, (0.4, 0.2): 0.99427, (0.5, 0.2): 0.98555,
    (0.5, 0.1): 0.97667, (0.5, 0.0): 0.96686}
# Rate [rad/s] at which half the slope of the split of the weak ROM best matches the
# asymmetric Table-2 entries (max deviation 1.7e-4; found by scanning 15000..20000 rad/s).
# Not printed in the paper: a fitted value (see tools/docs/fm-beam.md).
TABLE2_RATE = 17230.0
# Figure 5 (alpha5 = 0): pull-in voltages [V]. The sense list is given for alpha4 = 0.5 ... -0.2
# ("from left to right"); the four drive values match alpha4 = 0.5, 0.3, 0, -0.2.
PULLIN_SENSE: dict[float, float] = {0.5: 3.86, 0.4: 4.11, 0.3: 4.34, 0.2: 4.54, 0.1: 4.75,
                                    0.0: 4.95, -0.1: 5.12, -0.2: 5.3}
PULLIN_DRIVE: dict[float, float] = {0.5: 4.59, 0.3: 4.74, 0.0: 4.95, -0.2: 5.06}
# Parameters that reproduce Figure 5: electrode area 100x eq. (17) and the fringing length
# h_M in both directions (eq. 36). See the docs.
FIG5_PARAMS: dict[str, object] = dict(A_w=3.92e-10, A_v=3.92e-10, drive_fringe="h_M")
# Electrode area giving the paper's ~5 V pull-in (the Figure-5 area), used by fm-plots.
AREA_X100 = 3.92e-10
