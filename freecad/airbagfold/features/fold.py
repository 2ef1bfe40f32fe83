"""Fold: one parametric fold of the mesh of its Base (a BagMesh or the previous Fold).

Its result is a FEM mesh plus layered data, like BagMesh's. Editing the Base or any
parameter recomputes it, and every Fold downstream after it, through FreeCAD's dependency
graph. A failing fold goes into FreeCAD's error state with the reason; its Base is untouched.

The fold line is LineSource when it is set (a sketch line, a straight edge, a datum line:
moving it re-folds this fold and everything after it), else the typed Point and Direction.
"""
import time

import FreeCAD

from ..core.fold import FoldSpec, fold
from ..core.parameters import FOLD
from . import fold_line
from .base import (FeatureProxy, LayeredMeshStore, add_parameter_property, add_property,
                   add_result_properties, base_mesh, errors_named, property_value,
                   store_mesh_result)

# the fold parameters held by properties of their own kind (Point and Direction are vectors)
PROPERTY_TYPES = {"width": "App::PropertyLength", "side": "App::PropertyEnumeration",
                  "sense": "App::PropertyEnumeration",
                  "bend_resolution": "App::PropertyIntegerConstraint",
                  "clearance": "App::PropertyLength", "relax": "App::PropertyBool"}


class Fold(FeatureProxy):
    Type = "AirbagFold::Fold"
    # what a subclass of the same shape (a line, parameters, one operation) changes
    NOUN = "fold"
    SPEC_PARAMETERS = FOLD
    SPEC_TYPES = PROPERTY_TYPES
    BASE_DOC = "The mesh to fold: a BagMesh or the previous Fold"

    def add_properties(self, obj):
        group, noun = self.NOUN.capitalize(), self.NOUN
        add_property(obj, "App::PropertyLink", "Base", group, self.BASE_DOC)
        add_property(obj, "App::PropertyVectorDistance", "Point", group,
                     self.SPEC_PARAMETERS["point"].description)
        add_property(obj, "App::PropertyVector", "Direction", group,
                     self.SPEC_PARAMETERS["direction"].description, FreeCAD.Vector(0, 1, 0))
        # Added in 0.2: documents of 0.1 get it, empty, on restore.
        add_property(obj, "App::PropertyLinkSubGlobal", "LineSource", group,
                     f"Geometry the {noun} line follows (a sketch line, a straight edge, a "
                     "datum line); when set, it gives Point and Direction")
        for name, type_id in self.SPEC_TYPES.items():
            add_parameter_property(obj, type_id, self.SPEC_PARAMETERS[name], group)
        LayeredMeshStore.add_property(obj)
        add_result_properties(obj)
        add_property(obj, "App::PropertyFloat", "FoldSeconds", "Result",
                     f"Time the last recompute of this {noun} took (s)", read_only=True)

    def onDocumentRestored(self, obj):
        super().onDocumentRestored(obj)
        # Saved without a result (it failed, or was never recomputed): a recompute shows why.
        if LayeredMeshStore.load(obj) is None:
            obj.touch()

    def bag(self, obj):
        """What this result covers in the 3D view (the view provider hides it)."""
        return obj.Base

    def spec_values(self, obj):
        """The operation's parameters from the properties: point, direction and the rest."""
        return dict(point=(obj.Point.x, obj.Point.y),
                    direction=(obj.Direction.x, obj.Direction.y),
                    **{name: property_value(obj, self.SPEC_PARAMETERS[name])
                       for name in self.SPEC_TYPES})

    def spec(self, obj):
        return FoldSpec(**self.spec_values(obj))

    def operate(self, base, spec):
        """The new mesh: `base` folded by `spec`."""
        return fold(base, spec)

    def follow_line_source(self, obj):
        """Take Point and Direction from LineSource, if set (no change when they agree)."""
        source = obj.LineSource
        if not source:
            return
        with errors_named(obj):
            point, direction = fold_line.resolve(source[0], source[1])
        if (point - obj.Point).Length > 1e-9:
            obj.Point = point
        if (direction - obj.Direction).Length > 1e-12:
            obj.Direction = direction

    def execute(self, obj):
        self.follow_line_source(obj)
        base = base_mesh(obj)
        spec = self.spec(obj)
        started = time.perf_counter()
        with errors_named(obj):
            mesh = self.operate(base, spec)
        obj.FoldSeconds = time.perf_counter() - started
        store_mesh_result(obj, mesh)
