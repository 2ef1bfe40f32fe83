"""Fold: one parametric fold of the mesh of its Base (a BagMesh or the previous Fold).

Its result is a FEM mesh plus layered data, like BagMesh's. Editing the Base or any
parameter recomputes it, and every Fold downstream after it, through FreeCAD's dependency
graph. A failing fold goes into FreeCAD's error state with the reason; its Base is untouched.

The fold line is LineSource when it is set (a sketch line, a straight edge, a datum line:
moving it re-folds this fold and everything after it), else the typed Point and Direction.
"""
import time

import FreeCAD

from ..core.errors import AirbagFoldError
from ..core.fold import (DEFAULT_BEND_RESOLUTION, DEFAULT_CLEARANCE, SENSES, SIDES, FoldSpec,
                         fold)
from . import fold_line
from .base import FeatureProxy, LayeredMeshStore, add_property, base_mesh, store_mesh_result

DEFAULT_WIDTH = 4.0  # mm


class Fold(FeatureProxy):
    Type = "AirbagFold::Fold"

    def add_properties(self, obj):
        add_property(obj, "App::PropertyLink", "Base", "Fold",
                     "The mesh to fold: a BagMesh or the previous Fold")
        add_property(obj, "App::PropertyVectorDistance", "Point", "Fold",
                     "A point of the fold line (its Z is ignored)")
        add_property(obj, "App::PropertyVector", "Direction", "Fold",
                     "Direction of the fold line in XY", FreeCAD.Vector(0, 1, 0))
        # Added in 0.2: documents of 0.1 get it, empty, on restore.
        add_property(obj, "App::PropertyLinkSubGlobal", "LineSource", "Fold",
                     "Geometry the fold line follows (a sketch line, a straight edge, a datum "
                     "line); when set, it gives Point and Direction")
        add_property(obj, "App::PropertyLength", "Width", "Fold",
                     "Distance between the two innermost layers that face each other after "
                     "the fold", DEFAULT_WIDTH)
        if add_property(obj, "App::PropertyEnumeration", "Side", "Fold",
                        "The part that moves: left (X-P).N > 0 or right, N = Z x Direction"):
            obj.Side = list(SIDES)
            obj.Side = "right"
        if add_property(obj, "App::PropertyEnumeration", "Sense", "Fold",
                        "anticlockwise: +180 deg about Direction (right-hand rule); "
                        "clockwise: -180 deg. left+anticlockwise and right+clockwise fold "
                        "over the top"):
            obj.Sense = list(SENSES)
            obj.Sense = "clockwise"
        if add_property(obj, "App::PropertyIntegerConstraint", "BendResolution", "Fold",
                        "Element rows across a half turn of the bend"):
            obj.BendResolution = (DEFAULT_BEND_RESOLUTION, 1, 64, 1)
        add_property(obj, "App::PropertyLength", "Clearance", "Fold",
                     "Least distance kept between layers that do not touch on the fabric",
                     DEFAULT_CLEARANCE)
        if add_property(obj, "App::PropertyBool", "Relax", "Fold",
                        "Relax the strained fabric (transient patches) on its layers by least "
                        "squares: less strain on coarse meshes, two to three times the fold "
                        "time on fine ones"):
            obj.Relax = False
        LayeredMeshStore.add_property(obj)
        add_property(obj, "App::PropertyFloat", "AreaChange", "Result",
                     "Fabric area change against the unfolded bag, percent", read_only=True)
        add_property(obj, "App::PropertyInteger", "LayerCount", "Result",
                     "Distinct heights of flat layers", read_only=True)
        add_property(obj, "App::PropertyVector", "Extent", "Result",
                     "Size of the folded package along X, Y, Z (mm)", read_only=True)
        add_property(obj, "App::PropertyFloat", "FoldSeconds", "Result",
                     "Time the last recompute of this fold took (s)", read_only=True)
        add_property(obj, "App::PropertyInteger", "NodeCount", "Result", "Nodes",
                     read_only=True)
        add_property(obj, "App::PropertyInteger", "ElementCount", "Result", "Shell elements",
                     read_only=True)

    def onDocumentRestored(self, obj):
        super().onDocumentRestored(obj)
        # Saved without a result (it failed, or was never recomputed): a recompute shows why.
        if LayeredMeshStore.load(obj) is None:
            obj.touch()

    def bag(self, obj):
        """What this result covers in the 3D view (the view provider hides it)."""
        return obj.Base

    def spec(self, obj):
        return FoldSpec(point=(obj.Point.x, obj.Point.y),
                        direction=(obj.Direction.x, obj.Direction.y),
                        width=float(obj.Width.Value), side=obj.Side, sense=obj.Sense,
                        bend_resolution=int(obj.BendResolution),
                        clearance=float(obj.Clearance.Value), relax=bool(obj.Relax))

    def follow_line_source(self, obj):
        """Take Point and Direction from LineSource, if set (no change when they agree)."""
        source = obj.LineSource
        if not source:
            return
        try:
            point, direction = fold_line.resolve(source[0], source[1])
        except AirbagFoldError as exc:
            raise AirbagFoldError(f"{obj.Label}: {exc}") from None
        if (point - obj.Point).Length > 1e-9:
            obj.Point = point
        if (direction - obj.Direction).Length > 1e-12:
            obj.Direction = direction

    def execute(self, obj):
        self.follow_line_source(obj)
        base = base_mesh(obj)
        started = time.perf_counter()
        try:
            mesh = fold(base, self.spec(obj))
        except AirbagFoldError as exc:
            raise AirbagFoldError(f"{obj.Label}: {exc}") from None
        obj.FoldSeconds = time.perf_counter() - started
        store_mesh_result(obj, mesh)
