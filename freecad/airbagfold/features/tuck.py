"""Tuck: one parametric tuck (reverse fold) of the mesh of its Base (a BagMesh, a Fold, a
Tuck, ...): the part beyond the line pushed in between the stationary layers
(core/tuck, docs/method.md "Tucks").

Like a Fold: its line is LineSource when set, else Point and Direction; its result is a
FEM mesh plus layered data; editing the Base or a parameter recomputes it and everything
after it; a failing tuck goes into FreeCAD's error state with the reason, its Base
untouched.
"""
from ..core.parameters import TUCK
from ..core.tuck import TuckSpec, tuck
from .fold import Fold

# the tuck parameters held by properties of their own kind (Point and Direction are vectors)
PROPERTY_TYPES = {"width": "App::PropertyLength", "side": "App::PropertyEnumeration",
                  "depth": "App::PropertyLength", "ramp": "App::PropertyLength",
                  "bend_resolution": "App::PropertyIntegerConstraint",
                  "clearance": "App::PropertyLength", "inner": "App::PropertyBool"}


class Tuck(Fold):
    """A Fold's feature with the tuck's parameters and operation."""
    Type = "AirbagFold::Tuck"
    NOUN = "tuck"
    SPEC_PARAMETERS = TUCK
    SPEC_TYPES = PROPERTY_TYPES
    BASE_DOC = "The mesh to tuck: a BagMesh, a Fold, a Tuck, ..."

    def spec(self, obj):
        return TuckSpec(**self.spec_values(obj))

    def operate(self, base, spec):
        return tuck(base, spec)
