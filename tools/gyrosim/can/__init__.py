"""CAN side of gyrosim: the DBC of the gyrokit frames, end-to-end checks, bus bridge.

Modules: ``e2e`` (the independent Python reference of the CRC and the counter rule), ``c`` (the
one binding of the C frame codec), ``firmware`` (simulated gyros run through the C library),
``bridge`` (python-can bus, logs, listener), ``cli`` (the stream, listen and demo commands),
``gyrokit.dbc`` (the frame database), ``gyrokit_j1939.dbc`` (the J1939 profile: PGN 61482).

Note: this subpackage is ``gyrosim.can``; python-can is imported as the top-level ``can``.
"""

from pathlib import Path

DBC_PATH = Path(__file__).with_name("gyrokit.dbc")


def load_dbc():
    """The gyrokit frame database (cantools)."""
    import cantools

    return cantools.database.load_file(str(DBC_PATH))


J1939_DBC_PATH = Path(__file__).with_name("gyrokit_j1939.dbc")


def load_j1939_dbc():
    """The J1939 profile's database (PGN 61482 Angular Rate Information, cantools)."""
    import cantools

    return cantools.database.load_file(str(J1939_DBC_PATH))
