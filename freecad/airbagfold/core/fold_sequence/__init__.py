"""Fold sequences as one step: the roll and the zigzag, each a list of simple folds
(core/fold) along parallel lines, placed against the mesh as it folds.

Its modules, each importing only those listed before it: placement (where a line goes),
sequence (each fold in turn, SequenceResult), roll (RollSpec, roll(), SequenceResult), zigzag (ZigzagSpec, zigzag()).
"""
from .roll import DEFAULT_MARGIN, DEFAULT_TURNS, MAX_TURNS, RollSpec, roll
from .sequence import SequenceResult
from .zigzag import DEFAULT_COUNT, ZigzagSpec, zigzag, zigzag_folds

__all__ = ["DEFAULT_COUNT", "DEFAULT_MARGIN", "DEFAULT_TURNS", "MAX_TURNS", "RollSpec",
           "SequenceResult", "ZigzagSpec", "roll", "zigzag", "zigzag_folds"]
