"""CAN side of gyrosim: the DBC of the gyrokit frames, end-to-end checks, bus bridge.

Modules: ``e2e`` (the independent Python reference of the CRC and the counter rule), ``c`` (the
one binding of the C frame codec), ``firmware`` (simulated gyros run through the C library),
``bridge`` (python-can bus, logs, listener), ``cli`` (the stream, listen and demo commands),
``gyrokit.dbc`` (the frame database).

Note: this subpackage is ``gyrosim.can``; python-can is imported as the top-level ``can``.
"""

from pathlib import Path

DBC_PATH = Path(__file__).with_name("gyrokit.dbc")


def load_dbc():
    """The gyrokit frame database (cantools)."""
    import cantools

    return cantools.database.load_file(str(DBC_PATH))
