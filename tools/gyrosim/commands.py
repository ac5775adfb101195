"""Registry of ``python -m gyrosim`` subcommands.

Each entry maps a command name to (module, one-line help). The module defines
``main(argv: list[str]) -> int``.
"""

COMMANDS: dict[str, tuple[str, str]] = {
    "info": ("gyrosim.info_cli", "show the package, the C library it binds and their real types"),
    "fm-plots": ("gyrosim.fm.cli:plots_main", "FM gyroscope: Figures 9-11 and 14 (reference + C estimator)"),
    "cvg-table": ("gyrosim.cvg_cli", "CVG paper Section 5: eps of stepwise/linear rate models, orders, paper figures"),
    "cvg-plots": ("gyrosim.cvg_plots_cli", "CVG PNG plots: rate approximations, x1 dynamics, convergence"),
    "cvg-regime-map": ("gyrosim.cvg_regime_cli", "CVG segment methods vs mpmath over the (c, h*w, rate) regime map"),
    "tfg-table": ("gyrosim.tfg_cli", "reproduce TFG paper Table 3/4/5 as CSV type,cell,paper,ours,diff"),
    "tfg-plots": ("gyrosim.tfg_plots_cli", "TFG Figure 5/7-like output traces and vibration sweeps (PNG)"),
    "fm-table": ("gyrosim.fm.cli:table_main", "tapered-beam FM paper: Table 1/2 and pull-in voltages as CSV"),
    "fm-config": ("gyrosim.fm.cli:config_main", "tapered-beam ROM coefficients as JSON or gyrokit fm arguments"),
    "fm-beam-plots": ("gyrosim.fm.cli:beam_plots_main", "tapered-beam PNG plots: split vs rate, convergence, pull-in"),
    "stream": ("gyrosim.can.stream_cli", "stream a simulated gyro through the C library onto a CAN bus"),
    "listen": ("gyrosim.can.listen_cli", "decode gyrokit CAN frames (bus or log), check CRC/counters, summary"),
    "demo": ("gyrosim.can.demo_cli", "TFG at 100 deg/s with a vibration burst over CAN, decoded live"),
}
