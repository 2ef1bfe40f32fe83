"""The workbench's commands that build the document tree: Bag, BagMesh, Fold, Roll, Zigzag,
Tuck, Expand, Coarsen and Check. Each runs its work as console-API lines
(command_base.Command.run)."""
import FreeCADGui

from ..features.bag import Bag
from ..features.base import LayeredMeshStore, is_mesh_feature
from ..core.parameters import REMESH_AFTER_IMPORT
from ..features.check import Check
from ..features.expand import is_fold_sequence
from ..features.imported_bag import imported_upstream
from . import selection
from .command_base import Command, console_ref
from .fold_panel import FoldTaskPanel


def _is_sketch(obj):
    return obj.isDerivedFrom("Sketcher::SketchObject")


def _is_bag(obj):
    return isinstance(getattr(obj, "Proxy", None), Bag)


class BagFromSketch(Command):
    """Bag from one outline sketch, or from two: the top Outline then the BottomOutline."""

    ICON = "AirbagFold_Bag"
    MENU_TEXT = "Bag from sketch"
    TOOLTIP = ("Make a closed two-panel bag from the selected outline sketch.\n"
               "Select two sketches for different panels: first the top "
               "outline, then the bottom outline.")

    def accepts(self, objects):
        return len(objects) in (1, 2) and all(_is_sketch(o) for o in objects)

    def Activated(self):
        sketches = selection.selected()
        bottom = f", bottom_outline={console_ref(sketches[1])}" if len(sketches) == 2 else ""
        self.run(sketches[0].Document, [
            f"bag = api.add_bag({console_ref(sketches[0])}{bottom})",
            "Gui.Selection.clearSelection()",
            "Gui.Selection.addSelection(bag)"])


class MeshBag(Command):
    """Gmsh shell mesh of each selected Bag, with the default element size and type."""

    ICON = "AirbagFold_BagMesh"
    MENU_TEXT = "Mesh bag"
    TOOLTIP = ("Make the FE shell mesh (BagMesh) of the selected bag.\n"
               "Edit ElementSize and ElementType in its properties.")

    def accepts(self, objects):
        return bool(objects) and all(_is_bag(o) for o in objects)

    def Activated(self):
        bags = selection.selected()
        lines = ["Gui.Selection.clearSelection()"]
        for bag in bags:
            lines += [f"mesh = api.add_bag_mesh({console_ref(bag)})",
                      "Gui.Selection.addSelection(mesh)"]
        self.run(bags[0].Document, lines)


class FoldMesh(Command):
    """A Fold after the selected BagMesh, Fold or Coarsen, then its task panel. The fold line
    is the sketch line, straight edge or datum line selected with it, else a line along Y
    through the middle of the mesh (the panel changes it). The fold is created in the
    transaction that the panel's OK commits and Cancel aborts."""

    ICON = "AirbagFold_Fold"
    MENU_TEXT = "Fold"
    TOOLTIP = ("Fold the selected BagMesh, Fold or Coarsen.\n"
               "Select a sketch line, straight edge or datum line too and the "
               "fold follows it.")

    def accepts(self, objects):
        return not FreeCADGui.Control.activeDialog() and selection.selected_mesh() is not None

    # the API call that adds the feature, and what it is called in the recorded lines
    ADD, VARIABLE = "add_fold", "fold"

    def line_arguments(self, base):
        """The API arguments of the line when none is selected: along Y through the
        middle of the mesh (the panel changes it)."""
        return "point=({:g}, {:g}), direction=(0, 1)".format(*_middle_of(base))

    def Activated(self):
        base = selection.selected_mesh()
        doc = base.Document
        line = selection.selected_line()
        if line is not None:
            where = f"line=({console_ref(line[0])}, {line[1]!r})"
        else:
            where = self.line_arguments(base)
        shown = {o.Name: o.ViewObject.Visibility for o in doc.Objects
                 if getattr(o, "ViewObject", None) is not None}
        new = self.run(doc, [f"{self.VARIABLE} = api.{self.ADD}({console_ref(base)}, "
                             f"{where})"], commit=False)
        if new is None:
            return
        # The panel joins the open transaction; its OK commits it, Cancel aborts it and
        # shows again what was shown before the fold hid it.
        FreeCADGui.getDocument(doc.Name).setEdit(new[0].Name, 0)
        if FoldTaskPanel.active is not None:
            FoldTaskPanel.active.visibility.update(shown)


class _FromTheEdge(FoldMesh):
    """A Fold-like command whose default line lies a tenth of the mesh's length inside
    its +X edge, the part beyond it moving."""

    def line_arguments(self, base):
        x, y, _ = _near_edge(base)
        return f"point=({x:g}, {y:g}), direction=(0, 1), side='right'"


class RollMesh(_FromTheEdge):
    """A Roll after the selected mesh, then its task panel: three turns from a line a tenth
    of the mesh's length inside its +X edge, or from the selected line."""

    ICON = "AirbagFold_Roll"
    MENU_TEXT = "Roll"
    TOOLTIP = ("Roll the selected BagMesh, Fold or Coarsen from one side in turns, each\n"
               "turn beside the package the last one landed. Select a sketch line,\n"
               "straight edge or datum line too for the first line.")
    ADD, VARIABLE = "add_roll", "roll"


class ZigzagMesh(_FromTheEdge):
    """A Zigzag after the selected mesh, then its task panel: three folds a tenth of the
    mesh's length apart from its +X edge, or from the selected line."""

    ICON = "AirbagFold_Zigzag"
    MENU_TEXT = "Zigzag"
    TOOLTIP = ("Fold the selected BagMesh, Fold or Coarsen as an accordion: folds a\n"
               "pitch apart, their senses alternating. Select a sketch line, straight\n"
               "edge or datum line too for the first line.")
    ADD, VARIABLE = "add_zigzag", "zigzag"

    def line_arguments(self, base):
        x, y, pitch = _near_edge(base)
        return (f"point=({x:g}, {y:g}), direction=(0, 1), side='right', pitch={pitch:g}, "
                f"count=3")


class TuckMesh(_FromTheEdge):
    """A Tuck after the selected mesh, then its task panel: the part beyond a line a tenth
    of the mesh's length inside its +X edge pushed in, or beyond the selected line."""

    ICON = "AirbagFold_Tuck"
    MENU_TEXT = "Tuck"
    TOOLTIP = ("Tuck the selected BagMesh, Fold or Coarsen: push the part beyond the line\n"
               "in between the layers (a reverse fold). Select a sketch line, straight\n"
               "edge or datum line too for the line.")
    ADD, VARIABLE = "add_tuck", "tuck"


class ExpandSequence(Command):
    """Replace the selected Roll or Zigzag by its simple Folds (one undo step)."""

    ICON = "AirbagFold_Expand"
    MENU_TEXT = "Expand into folds"
    TOOLTIP = ("Replace the selected Roll or Zigzag by the simple Folds it is made of,\n"
               "for editing each by hand. Undo brings it back.")

    def accepts(self, objects):
        return len(objects) == 1 and is_fold_sequence(objects[0])

    def Activated(self):
        sequence = selection.selected()[0]
        self.run(sequence.Document, [f"folds = api.expand({console_ref(sequence)})",
                                     "Gui.Selection.clearSelection()",
                                     "Gui.Selection.addSelection(folds[-1])"])


def _box(mesh_obj):
    """The lowest and highest corner of the mesh's positions, or None without a mesh."""
    mesh = LayeredMeshStore.load(mesh_obj)
    if mesh is None:
        return None
    return mesh.positions.min(axis=0), mesh.positions.max(axis=0)


def _near_edge(mesh_obj):
    """(x, y, d): a point a tenth of the mesh's X extent d inside its +X edge, at its
    middle in Y."""
    box = _box(mesh_obj)
    if box is None:
        return 0.0, 0.0, 50.0
    lo, hi = box
    tenth = round(float(hi[0] - lo[0]) / 10, 1) or 1.0
    return round(float(hi[0]) - tenth, 3), round(float(lo[1] + hi[1]) / 2, 3), tenth


def _middle_of(mesh_obj):
    box = _box(mesh_obj)
    if box is None:
        return 0.0, 0.0
    lo, hi = box
    return round(float(lo[0] + hi[0]) / 2, 3), round(float(lo[1] + hi[1]) / 2, 3)


class _OnOneMesh(Command):
    """A command on the one selected mesh: a BagMesh, Fold or Coarsen."""

    def accepts(self, objects):
        return len(objects) == 1 and is_mesh_feature(objects[0])


class CoarsenMesh(_OnOneMesh):
    """A Coarsen after the selected mesh."""

    ICON = "AirbagFold_Coarsen"
    MENU_TEXT = "Coarsen mesh"
    TOOLTIP = ("Coarsen the selected folded mesh where the folds refined it.\n"
               "Edit TargetSize, BendRows and Tolerance in its properties.")

    def Activated(self):
        base = selection.selected()[0]
        # an imported bag's panels are the analyst's mesh: not re-meshed, its ids kept
        remesh = f", remesh={REMESH_AFTER_IMPORT}" if imported_upstream(base) else ""
        self.run(base.Document, [
            f"coarse = api.add_coarsen({console_ref(base)}{remesh})",
            "Gui.Selection.clearSelection()",
            "Gui.Selection.addSelection(coarse)"])


class CheckMesh(_OnOneMesh):
    """A Check of the selected mesh; its task panel opens when the check succeeds."""

    ICON = "AirbagFold_Check"
    MENU_TEXT = "Check mesh"
    TOOLTIP = ("FE check of the selected mesh: area, strain, penetrations, "
               "clearance, element quality and time step.\nDouble-click the "
               "Check for its table, histogram and offending elements.")

    def Activated(self):
        base = selection.selected()[0]
        new = self.run(base.Document, [f"check = api.add_check({console_ref(base)})"])
        checks = [o for o in new or () if isinstance(getattr(o, "Proxy", None), Check)]
        if checks and "Invalid" not in checks[0].State:
            FreeCADGui.ActiveDocument.setEdit(checks[0].Name)


FreeCADGui.addCommand("AirbagFold_BagFromSketch", BagFromSketch())
FreeCADGui.addCommand("AirbagFold_MeshBag", MeshBag())
FreeCADGui.addCommand("AirbagFold_Fold", FoldMesh())
FreeCADGui.addCommand("AirbagFold_Roll", RollMesh())
FreeCADGui.addCommand("AirbagFold_Zigzag", ZigzagMesh())
FreeCADGui.addCommand("AirbagFold_Tuck", TuckMesh())
FreeCADGui.addCommand("AirbagFold_Expand", ExpandSequence())
FreeCADGui.addCommand("AirbagFold_Coarsen", CoarsenMesh())
FreeCADGui.addCommand("AirbagFold_Check", CheckMesh())
COMMANDS = ["AirbagFold_BagFromSketch", "AirbagFold_MeshBag", "AirbagFold_Fold",
            "AirbagFold_Roll", "AirbagFold_Zigzag", "AirbagFold_Tuck", "AirbagFold_Expand",
            "AirbagFold_Coarsen", "AirbagFold_Check"]
