"""Expanding a Roll or Zigzag into its simple Folds, for hand editing: the Folds its last
recompute made, in order, after its Base; whatever followed it follows the last Fold;
the Roll or Zigzag itself goes.  Run inside a transaction (the GUI command opens one),
it is undone in one step."""
import FreeCAD

from ..core.errors import AirbagFoldError
from ..core.parameters import FOLD
from .fold import PROPERTY_TYPES, Fold
from .fold_sequence import FoldSequence

LINK_TYPES = ("App::PropertyLink", "App::PropertyLinkGlobal", "App::PropertyLinkChild")
LIST_TYPES = ("App::PropertyLinkList", "App::PropertyLinkListGlobal",
              "App::PropertyLinkListChild")


def is_fold_sequence(obj):
    """A Roll or a Zigzag."""
    return isinstance(getattr(obj, "Proxy", None), FoldSequence)


def expand(obj):
    """Replace the Roll or Zigzag `obj` by its simple Folds; returns them, in order."""
    if not is_fold_sequence(obj):
        raise AirbagFoldError(f"only a Roll or a Zigzag expands into folds, got "
                              f"{getattr(obj, 'Label', obj)!r}")
    state = obj.State
    if "Invalid" in state or "Error" in state or "Touched" in state or not obj.FoldPoints:
        raise AirbagFoldError(f"{obj.Label}: recompute it without error first: its folds "
                              f"are those of its last recompute")
    doc = obj.Document
    followers = [o for o in obj.InList if o is not obj]
    folds, base = [], obj.Base
    for k, (point, sense) in enumerate(zip(obj.FoldPoints, obj.FoldSenses), start=1):
        fold = doc.addObject("Fem::FemMeshObjectPython", f"{obj.Name}Fold{k:03d}")
        Fold(fold)
        fold.Label = f"{obj.Label} fold {k}"
        fold.Base = base
        for prop in ["Direction"] + [FOLD[name].feature_property for name in PROPERTY_TYPES]:
            setattr(fold, prop, getattr(obj, prop))
        fold.Point = FreeCAD.Vector(point.x, point.y, 0)
        fold.Sense = sense
        folds.append(fold)
        base = fold
    if obj.LineSource and not getattr(obj, "FirstWidth", None):
        folds[0].LineSource = obj.LineSource     # the first line keeps following it
    for follower in followers:
        relink(follower, obj, folds[-1])
    doc.removeObject(obj.Name)
    return folds


def relink(obj, old, new):
    """Every link of `obj` to `old` (single links and link lists) to `new` instead."""
    for prop in obj.PropertiesList:
        kind = obj.getTypeIdOfProperty(prop)
        if kind in LINK_TYPES and getattr(obj, prop) is old:
            setattr(obj, prop, new)
        elif kind in LIST_TYPES and old in getattr(obj, prop):
            setattr(obj, prop, [new if o is old else o for o in getattr(obj, prop)])
