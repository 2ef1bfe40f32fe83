"""Roll and Zigzag: a fold sequence (core/fold_sequence) as one parametric feature, after
its Base (a BagMesh, a Fold, ...) like a Fold.

Each holds the Fold's properties (its first line, by Point and Direction or LineSource,
the width, side, sense, ...) and its own (Turns, RollLength, ...; Pitch, Count, ...). Its
result is the mesh after the sequence's last simple fold, and those folds' lines
(FoldPoints, FoldSenses: what expanding it into Folds gives, features/expand.py). A failing
turn puts it into FreeCAD's error state, naming the turn; its Base is untouched.
"""
import time

import FreeCAD

from ..core.errors import AirbagFoldError
from ..core.fold_sequence import RollSpec, ZigzagSpec, roll, zigzag
from ..core.parameters import ROLL, ZIGZAG
from .base import (add_parameter_property, add_property, base_mesh, property_value,
                   stage_messages, store_mesh_result)
from .fold import Fold

# the sequence's own parameters held by properties of their own kind
ROLL_TYPES = {"turns": "App::PropertyIntegerConstraint", "length": "App::PropertyLength",
              "first_width": "App::PropertyLength", "margin": "App::PropertyLength"}
ZIGZAG_TYPES = {"pitch": "App::PropertyLength", "count": "App::PropertyIntegerConstraint",
                "first_width": "App::PropertyLength"}


class FoldSequence(Fold):
    """Base of Roll and Zigzag: the Fold's properties for the first fold, the sequence's
    own (GROUP, TYPES) and the simple folds made."""

    GROUP, PARAMETERS, TYPES = "", {}, {}

    def add_properties(self, obj):
        super().add_properties(obj)
        for name, type_id in self.TYPES.items():
            add_parameter_property(obj, type_id, self.PARAMETERS[name], self.GROUP)
        add_property(obj, "App::PropertyVectorList", "FoldPoints", "Result",
                     "A point of each simple fold's line, in order (mm)", read_only=True)
        add_property(obj, "App::PropertyStringList", "FoldSenses", "Result",
                     "Each simple fold's sense, in order", read_only=True)

    def sequence_values(self, obj):
        """{name: checked value} of the sequence's own parameters."""
        return {name: property_value(obj, self.PARAMETERS[name]) for name in self.TYPES}

    def run(self, mesh, obj, progress):
        """The SequenceResult of the sequence on `mesh`."""
        raise NotImplementedError

    def execute(self, obj):
        self.follow_line_source(obj)
        base = base_mesh(obj)
        report = stage_messages(obj.Label)

        def progress(k, n, spec):
            report(k / n if n else 0.0, f"fold {k + 1}{f' of {n}' if n else ''} at "
                                        f"({spec.point[0]:.1f}, {spec.point[1]:.1f}) mm")
        started = time.perf_counter()
        try:
            result = self.run(base, obj, progress)
        except AirbagFoldError as exc:
            raise AirbagFoldError(f"{obj.Label}: {exc}") from None
        obj.FoldSeconds = time.perf_counter() - started
        store_mesh_result(obj, result.mesh)
        obj.FoldPoints = [FreeCAD.Vector(s.point[0], s.point[1], 0) for s in result.folds]
        obj.FoldSenses = [s.sense for s in result.folds]


class Roll(FoldSequence):
    Type = "AirbagFold::Roll"
    GROUP, PARAMETERS, TYPES = "Roll", ROLL, ROLL_TYPES

    def run(self, mesh, obj, progress):
        return roll(mesh, RollSpec(self.spec(obj), **self.sequence_values(obj)), progress)


class Zigzag(FoldSequence):
    Type = "AirbagFold::Zigzag"
    GROUP, PARAMETERS, TYPES = "Zigzag", ZIGZAG, ZIGZAG_TYPES

    def run(self, mesh, obj, progress):
        return zigzag(mesh, ZigzagSpec(self.spec(obj), **self.sequence_values(obj)),
                      progress)
