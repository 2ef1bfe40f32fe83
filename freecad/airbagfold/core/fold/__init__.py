"""The fold engine: one fold of a layered mesh, the method of the paper's section 4
(docs/method.md, "The fold engine").

Its modules, each importing only those listed before it: spec (FoldSpec, the constants),
axis, rate_field and unbent (the rate field), mapping (the cut, every node placed),
area_correction, patch_relaxation, element_kinds, penetration, attempts (fold()).
"""
from .attempts import fold
from .penetration import penetrating_pairs
from .rate_field import solve_rho
from .spec import (DEFAULT_BEND_RESOLUTION, DEFAULT_CLEARANCE, FLAT_STRAIN, SENSES, SIDES,
                   FoldSpec)

__all__ = ["DEFAULT_BEND_RESOLUTION", "DEFAULT_CLEARANCE", "FLAT_STRAIN", "SENSES", "SIDES",
           "FoldSpec", "fold", "penetrating_pairs", "solve_rho"]
