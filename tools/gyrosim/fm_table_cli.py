"""``python -m gyrosim fm-table``: reproduce the tapered-beam paper's tables as CSV."""

from gyrosim.fm_beam_cli import table_main as main

__all__ = ["main"]
