"""Tuning-fork gyroscope (TFG): reference model (:mod:`.model`, re-exported here), the binding
of the C demodulator and capacitance linearisation (:mod:`.c`), the paper's tables as data
(:mod:`.paper`), plots (:mod:`.plots`) and the subcommands (:mod:`.cli`).

``from gyrosim import tfg; tfg.simulate(...)`` uses the reference model; the binding is imported
explicitly (``from gyrosim.tfg import c``) so that the model never needs the C library.
"""

from gyrosim.tfg.model import *  # noqa: F401,F403
from gyrosim.tfg.model import __all__  # noqa: F401
