"""What the GUI selection holds for the workbench's commands: the selected objects, a mesh
feature to fold, a fold line."""
import FreeCAD
import FreeCADGui
import Part

from ..features.base import is_mesh_feature

DATUM_LINE_TYPES = ("App::Line", "PartDesign::Line")


def selected():
    """The selected objects (none without an active document)."""
    return FreeCADGui.Selection.getSelection() if FreeCAD.ActiveDocument else []


def _is_straight(edge):
    return isinstance(edge.Curve, (Part.Line, Part.LineSegment))


def line_of(selection_object):
    """(object, subname) of a fold line in one SelectionObject, or None: a picked straight
    edge (of a sketch or any shape), a datum line, or a shape that is one straight edge."""
    obj = selection_object.Object
    for sub in selection_object.SubElementNames:
        if sub.startswith("Edge") and _is_straight(obj.Shape.getElement(sub)):
            return obj, sub
    if any(obj.isDerivedFrom(t) for t in DATUM_LINE_TYPES):
        return obj, ""
    shape = getattr(obj, "Shape", None)
    if (not is_mesh_feature(obj) and shape is not None and not shape.isNull()
            and len(shape.Edges) == 1 and _is_straight(shape.Edges[0])):
        return obj, ""
    return None


def selected_line():
    """The first fold line in the selection, or None."""
    for sel in FreeCADGui.Selection.getSelectionEx():
        line = line_of(sel)
        if line is not None:
            return line
    return None


def selected_mesh():
    """The one mesh feature selected (a fold line may be selected with it), or None."""
    meshes = [s.Object for s in FreeCADGui.Selection.getSelectionEx()
              if is_mesh_feature(s.Object)]
    return meshes[0] if len(meshes) == 1 else None
