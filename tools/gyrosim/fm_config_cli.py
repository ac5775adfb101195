"""``python -m gyrosim fm-config``: tapered-beam ROM coefficients for the FM estimator."""

from gyrosim.fm_beam_cli import config_main as main

__all__ = ["main"]
