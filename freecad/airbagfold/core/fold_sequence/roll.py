"""The roll: the bag rolled from one side in turns, each a simple fold (core/fold) over
the same side and in the same sense, so that every turn wraps the package the turns
before it made (a driver bag's roll; PRIMER's and HyperMesh's roll fold).

The first line is given (or placed `first_width` inside the moving side's edge); each
later line is placed beside the package the last turn landed, beyond the fabric the bend
takes (placement.line_beside), so that every line crosses flat fabric only and the turns
grow wider as the roll grows.  `turns` turns are made, or, with `length` set, as many as
keep every line within `length` of the edge (and inside the bag: a length beyond it rolls
the whole bag).
"""
from dataclasses import dataclass

from ..errors import AirbagFoldError
from ..fold import FoldSpec
from .placement import edge_offset, first_line, line_beside, moved_nodes
from .sequence import SequenceResult, turn

DEFAULT_TURNS = 3
MAX_TURNS = 32
DEFAULT_MARGIN = 0.5        # mm of flat fabric left between a bend's take and the package


@dataclass
class RollSpec:
    fold: FoldSpec              # the first turn: its line, width, side, sense, resolution
    turns: int = DEFAULT_TURNS  # turns made, when `length` is 0
    length: float = 0.0         # mm: roll as long as every line lies this near the edge
    first_width: float = 0.0    # mm: the first line this far inside the edge (0: as given)
    margin: float = DEFAULT_MARGIN

    def validate(self):
        self.fold.validate()
        if not (isinstance(self.turns, int) and 1 <= self.turns <= MAX_TURNS):
            raise AirbagFoldError(f"roll turns must be a whole number from 1 to "
                                  f"{MAX_TURNS}, got {self.turns!r}")
        for name in ("length", "first_width", "margin"):
            if not getattr(self, name) >= 0:
                raise AirbagFoldError(f"roll {name} must be 0 mm or more, got "
                                      f"{getattr(self, name)!r}")


def roll(mesh, spec, progress=None):
    """Roll `mesh` (a LayeredMesh) by `spec` (a RollSpec); returns a SequenceResult.
    progress(k, n, fold_spec), if given, is called before each turn (n: None when the
    length decides)."""
    spec.validate()
    current = first_line(mesh, spec.fold, spec.first_width)
    depth = edge_offset(mesh, current)          # how far inside the edge the line lies
    if spec.length and depth > spec.length + 1e-9:
        raise AirbagFoldError(f"roll length {spec.length:g} mm is shorter than the first "
                              f"turn ({depth:.1f} mm)")
    limit = MAX_TURNS if spec.length else spec.turns
    made = []
    while True:
        if progress:
            progress(len(made), None if spec.length else spec.turns, current)
        folded = turn(mesh, current, len(made) + 1)
        made.append(current)
        if len(made) == limit:
            return SequenceResult(folded, made)
        following, offset = line_beside(folded, current, moved_nodes(folded, mesh),
                                        spec.margin)
        mesh = folded
        if following is None and not spec.length:
            raise AirbagFoldError(f"turn {len(made) + 1}: the roll reaches the far edge of "
                                  f"the bag after {len(made)} turns")
        if following is None or (spec.length and depth - offset > spec.length + 1e-9):
            return SequenceResult(mesh, made)
        current, depth = following, depth - offset
