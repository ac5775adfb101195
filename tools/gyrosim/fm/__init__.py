"""FM gyroscope (include/gyrokit/fm.h): the reference models and everything around them.

* :mod:`gyrosim.fm.model` - the reduced-order model and the estimator reference (re-exported
  here: ``from gyrosim import fm; fm.FMModel``);
* :mod:`gyrosim.fm.beam` - the tapered-beam DQM model that gives the model coefficients;
* :mod:`gyrosim.fm.paper` - the paper's printed tables as data;
* :mod:`gyrosim.fm.c` - the one binding of the C estimator (cffi, from the headers);
* :mod:`gyrosim.fm.plots`, :mod:`gyrosim.fm.cli` - figures and the ``fm-*`` commands.

The reference modules (model, beam, paper) never call the C library.
"""

from gyrosim.fm.model import (FMModel, measure_frequency, measure_frequency_fft,
                              rate_from_freqs_ref)

__all__ = ["FMModel", "measure_frequency", "measure_frequency_fft", "rate_from_freqs_ref"]
