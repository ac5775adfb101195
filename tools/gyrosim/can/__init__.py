"""CAN side of gyrosim: the DBC of the gyrokit frames, end-to-end checks, bus bridge.

Note: this subpackage is ``gyrosim.can``; python-can is imported as the top-level ``can``.
"""

from pathlib import Path

DBC_PATH = Path(__file__).with_name("gyrokit.dbc")


def load_dbc():
    """The gyrokit frame database (cantools)."""
    import cantools

    return cantools.database.load_file(str(DBC_PATH))
