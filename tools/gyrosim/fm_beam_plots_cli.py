"""``python -m gyrosim fm-beam-plots``: PNG figures of the tapered-beam model."""

from gyrosim.fm_beam_cli import plots_main as main

__all__ = ["main"]
