"""The tuck (reverse fold): the part beyond a line pushed in between the stationary layers
(docs/method.md, "Tucks").

Its modules, each importing only those listed before it: spec (TuckSpec, the constants),
stack (the groups and the lift), layers (what an inner tuck moves), placement (every node
placed), tuck (tuck()).
"""
from .spec import DEFAULT_RAMP, DEFAULT_TUCK_RESOLUTION, DEFAULT_TUCK_WIDTH, TuckSpec
from .tuck import tuck

__all__ = ["DEFAULT_RAMP", "DEFAULT_TUCK_RESOLUTION", "DEFAULT_TUCK_WIDTH", "TuckSpec",
           "tuck"]
