"""Tuck: one parametric tuck (reverse fold) of the mesh of its Base (a BagMesh, a Fold, a
Tuck, ...): the part beyond the line pushed in between the stationary layers
(core/tuck, docs/method.md "Tucks").

Like a Fold: its line is LineSource when set, else Point and Direction; its result is a
FEM mesh plus layered data; editing the Base or a parameter recomputes it and everything
after it; a failing tuck goes into FreeCAD's error state with the reason, its Base
untouched.
"""
import time

import FreeCAD

from ..core.parameters import TUCK
from ..core.tuck import TuckSpec, tuck
from .base import (LayeredMeshStore, add_parameter_property, add_property,
                   add_result_properties, base_mesh, errors_named, property_value,
                   store_mesh_result)
from .fold import Fold

# the tuck parameters held by properties of their own kind (Point and Direction are vectors)
PROPERTY_TYPES = {"width": "App::PropertyLength", "side": "App::PropertyEnumeration",
                  "depth": "App::PropertyLength", "ramp": "App::PropertyLength",
                  "bend_resolution": "App::PropertyIntegerConstraint",
                  "clearance": "App::PropertyLength", "inner": "App::PropertyBool"}


class Tuck(Fold):
    Type = "AirbagFold::Tuck"

    def add_properties(self, obj):
        add_property(obj, "App::PropertyLink", "Base", "Tuck",
                     "The mesh to tuck: a BagMesh, a Fold, a Tuck, ...")
        add_property(obj, "App::PropertyVectorDistance", "Point", "Tuck",
                     TUCK["point"].description)
        add_property(obj, "App::PropertyVector", "Direction", "Tuck",
                     TUCK["direction"].description, FreeCAD.Vector(0, 1, 0))
        add_property(obj, "App::PropertyLinkSubGlobal", "LineSource", "Tuck",
                     "Geometry the tuck line follows (a sketch line, a straight edge, a "
                     "datum line); when set, it gives Point and Direction")
        for name, type_id in PROPERTY_TYPES.items():
            add_parameter_property(obj, type_id, TUCK[name], "Tuck")
        LayeredMeshStore.add_property(obj)
        add_result_properties(obj)
        add_property(obj, "App::PropertyFloat", "FoldSeconds", "Result",
                     "Time the last recompute of this tuck took (s)", read_only=True)

    def spec(self, obj):
        return TuckSpec(point=(obj.Point.x, obj.Point.y),
                        direction=(obj.Direction.x, obj.Direction.y),
                        **{name: property_value(obj, TUCK[name]) for name in PROPERTY_TYPES})

    def execute(self, obj):
        self.follow_line_source(obj)
        base = base_mesh(obj)
        spec = self.spec(obj)
        started = time.perf_counter()
        with errors_named(obj):
            mesh = tuck(base, spec)
        obj.FoldSeconds = time.perf_counter() - started
        store_mesh_result(obj, mesh)
