"""Mode-frequency tracker: reference model of the loop (model), test signals (signals) and
the binding of the C tracker (c)."""

from gyrosim.fm_track.model import (  # noqa: F401
    LoopDesign, design, freq_response, freq_response_analog, step_response, simulate,
)
