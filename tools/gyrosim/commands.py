"""Registry of ``gyrosim`` subcommands.

Each entry maps a command name to (entry point, one-line help). The entry point is a module
that defines ``main(argv: list[str]) -> int``, or ``module:function`` naming such a function.
"""

COMMANDS: dict[str, tuple[str, str]] = {
    "info": ("gyrosim.info_cli", "show the package, the C library it binds and their real types"),
    "fm-plots": ("gyrosim.fm.cli:plots_main", "FM gyroscope: Figures 9-11 and 14 (reference + C estimator)"),
    "cvg-table": ("gyrosim.cvg.cli:table_main", "CVG paper Section 5: eps of stepwise/linear rate models, orders, paper figures"),
    "cvg-plots": ("gyrosim.cvg.cli:plots_main", "CVG PNG plots: rate approximations, x1 dynamics, convergence"),
    "cvg-regime-map": ("gyrosim.cvg.cli:regime_main", "CVG segment methods vs mpmath over the (c, h*w, rate) regime map"),
    "tfg-table": ("gyrosim.tfg.cli", "reproduce TFG paper Table 3/4/5 as CSV type,cell,paper,ours,diff"),
    "tfg-plots": ("gyrosim.tfg.cli:plots_main", "TFG Figure 5/7-like output traces and vibration sweeps (PNG)"),
    "fm-table": ("gyrosim.fm.cli:table_main", "tapered-beam FM paper: Table 1/2 and pull-in voltages as CSV"),
    "fm-config": ("gyrosim.fm.cli:config_main", "tapered-beam ROM coefficients as JSON or gyrokit fm arguments"),
    "fm-beam-plots": ("gyrosim.fm.cli:beam_plots_main", "tapered-beam PNG plots: split vs rate, convergence, pull-in"),
    "fm-nl-check": ("gyrosim.fm.cli:nl_check_main", "FM amplitude-dependent frequencies: backbone vs time simulation"),
    "fm-e2e": ("gyrosim.fm.cli:e2e_main", "FM end to end: ROM pickoffs -> C tracker -> C estimator, rate error table + plot"),
    "stream": ("gyrosim.can.cli:stream_main", "stream a simulated gyro through the C library onto a CAN bus"),
    "listen": ("gyrosim.can.cli:listen_main", "decode gyrokit CAN frames (bus or log), check CRC/counters, summary"),
    "demo": ("gyrosim.can.cli:demo_main", "TFG at 100 deg/s with a vibration burst over CAN, decoded live"),
    "report": ("gyrosim.report.build", "validation report: build/report/index.html from live runs (--quick: reduced)"),
}
