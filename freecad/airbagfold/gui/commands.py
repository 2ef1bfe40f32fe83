"""The workbench's commands. Each runs its work as console-API lines through
FreeCADGui.doCommand (so macros record it) inside one document transaction (one undo step)."""
import FreeCAD
import FreeCADGui

from .. import icon_path
from ..features.bag import Bag
from . import selection


def _selected():
    return FreeCADGui.Selection.getSelection() if FreeCAD.ActiveDocument else []


def _is_sketch(obj):
    return obj.isDerivedFrom("Sketcher::SketchObject")


def _is_bag(obj):
    return isinstance(getattr(obj, "Proxy", None), Bag)


def _ref(obj):
    return f"App.getDocument({obj.Document.Name!r}).getObject({obj.Name!r})"


def _run(title, doc, lines):
    """Run console lines as one undoable step; on error roll back and report it."""
    doc.openTransaction(title)
    try:
        FreeCADGui.doCommand("from freecad.airbagfold import api")
        for line in lines:
            FreeCADGui.doCommand(line)
        FreeCADGui.doCommand(f"App.getDocument({doc.Name!r}).recompute()")
    except Exception as error:  # whatever the API raised: the user sees it, the doc is unchanged
        doc.abortTransaction()
        FreeCAD.Console.PrintError(f"{title}: {error}\n")
        return False
    doc.commitTransaction()
    return True


def _report_invalid(objects):
    for obj in objects:
        if "Invalid" in obj.State or "Error" in obj.State:
            FreeCAD.Console.PrintError(f"{obj.Label}: {obj.getStatusString()}\n")


def _new_objects(doc, before):
    return [o for o in doc.Objects if o.Name not in before]


def _run_and_report(title, doc, lines):
    """_run, then report the objects the lines made that failed to recompute. Returns
    those new objects, or None when the lines raised (and were rolled back)."""
    before = set(o.Name for o in doc.Objects)
    if not _run(title, doc, lines):
        return None
    new = _new_objects(doc, before)
    _report_invalid(new)
    return new


class BagFromSketch:
    """Bag from one outline sketch, or from two: the top Outline then the BottomOutline."""

    def GetResources(self):
        return {"Pixmap": icon_path("AirbagFold_Bag"),
                "MenuText": "Bag from sketch",
                "ToolTip": "Make a closed two-panel bag from the selected outline sketch.\n"
                           "Select two sketches for different panels: first the top "
                           "outline, then the bottom outline."}

    def IsActive(self):
        selection = _selected()
        return len(selection) in (1, 2) and all(_is_sketch(o) for o in selection)

    def Activated(self):
        sketches = _selected()
        doc = sketches[0].Document
        bottom = f", bottom_outline={_ref(sketches[1])}" if len(sketches) == 2 else ""
        _run_and_report("Bag from sketch", doc, [
            f"bag = api.make_bag({_ref(sketches[0])}{bottom})",
            "Gui.Selection.clearSelection()",
            "Gui.Selection.addSelection(bag)"])


class MeshBag:
    """Gmsh shell mesh of each selected Bag, with the default element size and type."""

    def GetResources(self):
        return {"Pixmap": icon_path("AirbagFold_BagMesh"),
                "MenuText": "Mesh bag",
                "ToolTip": "Make the FE shell mesh (BagMesh) of the selected bag.\n"
                           "Edit ElementSize and ElementType in its properties."}

    def IsActive(self):
        selection = _selected()
        return bool(selection) and all(_is_bag(o) for o in selection)

    def Activated(self):
        bags = _selected()
        lines = ["Gui.Selection.clearSelection()"]
        for bag in bags:
            lines += [f"mesh = api.make_bag_mesh({_ref(bag)})", "Gui.Selection.addSelection(mesh)"]
        _run_and_report("Mesh bag", bags[0].Document, lines)


class FoldMesh:
    """A Fold after the selected BagMesh, Fold or Coarsen, then its task panel. The fold line
    is the sketch line, straight edge or datum line selected with it, else a line along Y
    through the middle of the mesh (the panel changes it). The fold is created in the
    transaction that the panel's OK commits and Cancel aborts."""

    def GetResources(self):
        return {"Pixmap": icon_path("AirbagFold_Fold"),
                "MenuText": "Fold",
                "ToolTip": "Fold the selected BagMesh, Fold or Coarsen.\n"
                           "Select a sketch line, straight edge or datum line too and the "
                           "fold follows it."}

    def IsActive(self):
        return (bool(FreeCAD.ActiveDocument) and not FreeCADGui.Control.activeDialog()
                and selection.selected_mesh() is not None)

    def Activated(self):
        base = selection.selected_mesh()
        doc = base.Document
        line = selection.selected_line()
        if line is not None:
            where = f"line=({_ref(line[0])}, {line[1]!r})"
        else:
            where = "point=({:g}, {:g}), direction=(0, 1)".format(*_middle_of(base))
        before = set(o.Name for o in doc.Objects)
        shown = {o.Name: o.ViewObject.Visibility for o in doc.Objects
                 if getattr(o, "ViewObject", None) is not None}
        doc.openTransaction("Fold")
        try:
            FreeCADGui.doCommand("from freecad.airbagfold import api")
            FreeCADGui.doCommand(f"fold = api.add_fold({_ref(base)}, {where})")
            FreeCADGui.doCommand(f"App.getDocument({doc.Name!r}).recompute()")
        except Exception as error:  # whatever the API raised: the user sees it, doc unchanged
            doc.abortTransaction()
            FreeCAD.Console.PrintError(f"Fold: {error}\n")
            return
        fold = _new_objects(doc, before)[0]
        # The panel joins the open transaction; its OK commits it, Cancel aborts it and
        # shows again what was shown before the fold hid it.
        FreeCADGui.getDocument(doc.Name).setEdit(fold.Name, 0)
        from .fold_panel import FoldTaskPanel
        if FoldTaskPanel.active is not None:
            FoldTaskPanel.active.visibility.update(shown)


def _middle_of(mesh_obj):
    from ..features.base import LayeredMeshStore
    mesh = LayeredMeshStore.load(mesh_obj)
    if mesh is None:
        return 0.0, 0.0
    lo, hi = mesh.positions.min(axis=0), mesh.positions.max(axis=0)
    return round(float(lo[0] + hi[0]) / 2, 3), round(float(lo[1] + hi[1]) / 2, 3)


FreeCADGui.addCommand("AirbagFold_BagFromSketch", BagFromSketch())
FreeCADGui.addCommand("AirbagFold_MeshBag", MeshBag())
FreeCADGui.addCommand("AirbagFold_Fold", FoldMesh())
COMMANDS = ["AirbagFold_BagFromSketch", "AirbagFold_MeshBag", "AirbagFold_Fold"]
