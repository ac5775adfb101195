"""The TFG paper's printed tables as data (Fang, Dong, Zhao, Yan, Teh, Wang, "Vibration-Induced
Errors in MEMS Tuning Fork Gyroscopes with Imbalance", Sensors 18 (2018) 1755).

* ``TABLE2``: the structural parameters of Table 2 (SI units), the defaults of
  :class:`gyrosim.tfg.TFGParams`.
* ``PAPER_T3`` / ``PAPER_T4``: Tables 3 and 4, rate output (deg/s) per type and cell.
* ``PAPER_T5`` with ``T5_CR``: Table 5, in-phase sense resonance (Hz) of CC types.
* ``CELLS``, ``CELL_FIELD``, ``IR``: the cells of Tables 3/4 (imbalance kind and axis), the
  TFGParams field each cell scales, and the imbalance ratio of every cell.
"""

from __future__ import annotations

# Table 2: structural parameters (SI). k_d/k_s are the printed stiffnesses (N/m); see
# TFGParams for the 'tuned' rule the model uses by default.
TABLE2: dict[str, float] = {
    "f0": 10e3,       # operating frequency (Hz)
    "m_d": 2e-9,      # drive mass (kg)
    "m_s": 0.8e-9,    # sense mass (kg)
    "c_d": 2.5e-6,    # drive damping (N s/m)
    "c_s": 1.0e-6,    # sense damping (N s/m)
    "F_d": 0.2e-6,    # drive force amplitude (N)
    "k_d": 3.95,      # drive stiffness (N/m)
    "k_s": 2.26,      # sense stiffness (N/m)
    "d1": 1e-6,       # smaller sense gap (m)
    "d2": 2e-6,       # larger sense gap (m)
    "C0": 5.31e-13,   # sense capacitance per gyro (F)
}

CELLS = ("DSIM", "DMIM", "DDIM", "SSIM", "SMIM", "SDIM")
CELL_FIELD = {"DSIM": "ak_d", "DMIM": "am_d", "DDIM": "ac_d", "SSIM": "ak_s", "SMIM": "am_s", "SDIM": "ac_s"}

# Printed values of the paper (deg/s), rows UU, UC, CU, CC.
PAPER_T3 = {
    "UU": (57.13, 56.55, 96.28, 56.70, 57.55, 95.68),
    "UC": (103.95, 98.73, 102.27, 102.98, 95.99, 101.48),
    "CU": (105.06, 93.36, 102.44, 56.70, 57.48, 95.69),
    "CC": (101.02, 103.01, 102.42, 102.98, 95.98, 101.82),
}
PAPER_T4 = {
    "UU": (106.01, 104.09, 104.02, -54.56, -50.44, 112.04),
    "UC": (168.82, 156.94, 107.07, 141.12, 68.29, 102.86),
    "CU": (106.44, 92.92, 104.49, -54.46, -50.44, 112.04),
    "CC": (102.41, 107.24, 102.58, 141.12, 68.29, 102.86),
}
# Table 5: in-phase sense resonance (Hz) of CC types; keys SIR, values per CR.
T5_CR = (0.2, 0.5, 0.8, 1.1, 1.4)
PAPER_T5 = {
    1.05: (8556.5, 7158.9, 6278.8, 5659.6, 5193.6),
    1.0: (8451.5, 7071.1, 6201.7, 5590.2, 5129.9),
    0.95: (8345.2, 6982.1, 6123.7, 5519.9, 5065.4),
}
IR = 1.05
