"""CVG ring gyroscope: the independent reference model and its tools.

``gyrosim.cvg`` re-exports the reference model (:mod:`gyrosim.cvg.model`), so
``from gyrosim import cvg; cvg.propagate(...)`` works. The other modules are imported explicitly:

- :mod:`gyrosim.cvg.model`   reference model written from the paper (never calls the C library)
- :mod:`gyrosim.cvg.c`       the one binding of the C module (include/gyrokit/cvg.h)
- :mod:`gyrosim.cvg.paper`   the paper's printed figures and experiment settings, as data
- :mod:`gyrosim.cvg.experiment`  the paper's Section 5 experiment (eps table)
- :mod:`gyrosim.cvg.regime`  segment methods against mpmath over the regime map
- :mod:`gyrosim.cvg.plots`   PNG plots
- :mod:`gyrosim.cvg.cli`     the ``cvg-table``, ``cvg-plots`` and ``cvg-regime-map`` commands
"""

from gyrosim.cvg.model import *  # noqa: F401,F403
from gyrosim.cvg.model import __all__  # noqa: F401
