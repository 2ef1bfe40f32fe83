"""A fold sequence's steps: each simple fold made in turn, refused naming its turn, and the
result (the mesh and the folds made)."""
from dataclasses import dataclass

from ..errors import AirbagFoldError
from ..fold import fold


@dataclass
class SequenceResult:
    """A fold sequence done: the mesh after its last fold and the simple folds made, in
    order (what expanding the feature gives)."""
    mesh: object
    folds: list


def turn(mesh, spec, k):
    """The k-th simple fold of a sequence (fold.fold), refused naming the turn."""
    try:
        return fold(mesh, spec)
    except AirbagFoldError as exc:
        raise AirbagFoldError(f"turn {k} at ({spec.point[0]:.1f}, {spec.point[1]:.1f}) mm: "
                              f"{exc}") from None
