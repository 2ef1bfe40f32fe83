"""The zigzag (accordion): simple folds (core/fold) along parallel lines `pitch` apart,
from the first line inwards, the part beyond each line moving, the senses alternating
(over the top, under the bottom, ...), so that the pleats stack as a Z.

This placement is the one whose layers nest (measured on the 640 mm disc, docs/method.md
"Rolls and zigzags"): each fold moves the pleats made before it with its own strip, and
the strip of every later fold carries the earlier pleats' bend (lying at its far end) into
its own bend, nested.  The first pleat (the fabric beyond the first line) should be no
wider than the pitch, or it reaches past the next line and that fold crosses it.
"""
from dataclasses import dataclass

from ..errors import AirbagFoldError
from ..fold import SENSES, FoldSpec
from .placement import first_line, line_at
from .roll import MAX_TURNS
from .sequence import SequenceResult, turn

DEFAULT_COUNT = 4


@dataclass
class ZigzagSpec:
    fold: FoldSpec              # the first fold: its line, width, side, first sense
    pitch: float = 60.0         # mm between lines
    count: int = DEFAULT_COUNT  # folds
    first_width: float = 0.0    # mm: the first line this far inside the edge (0: as given)

    def validate(self):
        self.fold.validate()
        if not self.pitch > 0:
            raise AirbagFoldError(f"zigzag pitch must be greater than 0 mm, got "
                                  f"{self.pitch!r}")
        if not (isinstance(self.count, int) and 1 <= self.count <= MAX_TURNS):
            raise AirbagFoldError(f"zigzag count must be a whole number from 1 to "
                                  f"{MAX_TURNS}, got {self.count!r}")
        if not self.first_width >= 0:
            raise AirbagFoldError(f"zigzag first_width must be 0 mm or more, got "
                                  f"{self.first_width!r}")


def zigzag_folds(mesh, spec):
    """The zigzag's simple folds on `mesh`, in order: lines `pitch` apart into the
    stationary side, senses alternating from the first fold's."""
    spec.validate()
    first = first_line(mesh, spec.fold, spec.first_width)
    other = SENSES[1 - SENSES.index(first.sense)]
    folds = []
    for k in range(spec.count):
        placed = line_at(first, -k * spec.pitch)
        placed.sense = first.sense if k % 2 == 0 else other
        folds.append(placed)
    return folds


def zigzag(mesh, spec, progress=None):
    """Fold `mesh` (a LayeredMesh) by `spec` (a ZigzagSpec); returns a SequenceResult.
    progress(k, n, fold_spec), if given, is called before each fold."""
    folds = zigzag_folds(mesh, spec)
    for k, placed in enumerate(folds):
        if progress:
            progress(k, len(folds), placed)
        mesh = turn(mesh, placed, k + 1)
    return SequenceResult(mesh, folds)
