"""A tuck's parameters (TuckSpec) and the tuck's constants.

A tuck (the reverse fold) pushes the part beyond the line in between the stationary
layers: the moving part's top group of layers turns down, its bottom group up, each
through a half turn of its own, and the stationary top group is lifted over the tuck's
depth to make room (docs/method.md, "Tucks").
"""
from dataclasses import dataclass

import numpy as np

from ..errors import AirbagFoldError
from ..fold import DEFAULT_CLEARANCE, SIDES

DEFAULT_TUCK_WIDTH = 0.4        # mm, between the tucked flats and the stationary layers
# one chord per half turn: the bend is a wall the width high, like the rim strip, so it does
# not lower the flat bag's time step (two chords on a 300 mm disc: 0.27 % added mass)
DEFAULT_TUCK_RESOLUTION = 1
DEFAULT_RAMP = 20.0             # mm, over which the lifted layers come down again
MARGIN_ELEMENTS = 1.0         # the lift reaches this many element sizes past the tucked tip
MAX_TUCK_AREA_CHANGE = 1e-3     # a tuck that changes the fabric area more than this is refused


@dataclass
class TuckSpec:
    point: tuple                # (x, y) mm, a point of the tuck line
    direction: tuple            # (dx, dy), the line's direction
    width: float = DEFAULT_TUCK_WIDTH   # mm, the gap each bend keeps between its layers
    side: str = "right"         # 'left' or 'right': the part pushed in
    depth: float = 0.0          # mm, how far beyond the line the fabric goes in (0: all of it)
    ramp: float = DEFAULT_RAMP  # mm, the length of the lift's slopes
    bend_resolution: int = DEFAULT_TUCK_RESOLUTION
    clearance: float = DEFAULT_CLEARANCE
    inner: bool = False         # tuck only the layers inside the outermost two (a tuck into
                                # the flap of an earlier tuck: the outer layers stay)

    def validate(self):
        p = np.asarray(self.point, dtype=float)
        d = np.asarray(self.direction, dtype=float)
        if p.shape != (2,) or not np.all(np.isfinite(p)):
            raise AirbagFoldError(f"tuck point must be (x, y), got {self.point!r}")
        if d.shape != (2,) or not np.all(np.isfinite(d)) or np.hypot(*d) == 0:
            raise AirbagFoldError(f"tuck direction must be a non-zero (dx, dy), "
                                  f"got {self.direction!r}")
        if self.side not in SIDES:
            raise AirbagFoldError(f"tuck side must be 'left' or 'right', got {self.side!r}")
        if not (isinstance(self.bend_resolution, (int, np.integer))
                and self.bend_resolution >= 1):
            raise AirbagFoldError(f"bend resolution must be a whole number >= 1, "
                                  f"got {self.bend_resolution!r}")
        if not self.clearance > 0:
            raise AirbagFoldError(f"clearance must be greater than 0 mm, got {self.clearance}")
        if not self.width >= self.clearance:
            raise AirbagFoldError(f"tuck width {self.width:g} mm is below the clearance "
                                  f"{self.clearance:g} mm")
        if not (np.isfinite(self.depth) and self.depth >= 0):
            raise AirbagFoldError(f"tuck depth must be 0 (all of the part beyond the line) "
                                  f"or more, got {self.depth!r}")
        if not isinstance(self.inner, (bool, np.bool_)):
            raise AirbagFoldError(f"inner must be true or false, got {self.inner!r}")
        if not (np.isfinite(self.ramp) and self.ramp > 0):
            raise AirbagFoldError(f"tuck ramp must be greater than 0 mm, got {self.ramp!r}")

    @property
    def chord_factor(self):
        """rho / R at which each chord of a half turn carries its length of fabric."""
        x = np.pi / (2 * int(self.bend_resolution))
        return np.sin(x) / x
