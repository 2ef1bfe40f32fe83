"""Commands and view providers of the Coarsen and Check features.

Module and class names are stored in saved documents: never rename them.
"""
import FreeCADGui

from .. import icon_path
from ..features.base import LayeredMeshStore
from ..features.check import Check
from . import view_providers
from .commands import _ref, _run_and_report, _selected


class ViewProviderCoarsen(view_providers.ViewProviderFold):
    """Coarsen result: drawn by FEM's mesh view provider; showing it hides its Base."""

    ICON = "AirbagFold_Coarsen"


class ViewProviderCheck(view_providers.ViewProviderProxy):
    """Check: no geometry of its own; double-click opens its task panel."""

    ICON = "AirbagFold_Check"

    def claimChildren(self):
        return []

    def doubleClicked(self, vobj):
        FreeCADGui.ActiveDocument.setEdit(vobj.Object.Name)
        return True

    def setEdit(self, vobj, mode=0):
        from .check_panel import CheckTaskPanel
        self.panel = CheckTaskPanel(vobj.Object)
        FreeCADGui.Control.showDialog(self.panel)
        return True

    def unsetEdit(self, vobj, mode=0):
        FreeCADGui.Control.closeDialog()
        return True


def attach(obj, kind):
    """Give a new Coarsen or Check object its view provider (called by the api)."""
    vobj = obj.ViewObject
    if vobj is None:
        return
    if kind == "Coarsen":
        ViewProviderCoarsen(vobj)
        view_providers._draw_as_mesh(vobj)
        view_providers._hide(obj.Base)
    elif kind == "Check":
        ViewProviderCheck(vobj)
    else:
        raise ValueError(f"unknown view provider kind {kind!r}")


def _is_mesh(obj):
    return LayeredMeshStore.PROPERTY in getattr(obj, "PropertiesList", ())


class _OnOneMesh:
    """A command on the one selected mesh: a BagMesh, Fold or Coarsen."""

    def IsActive(self):
        selection = _selected()
        return len(selection) == 1 and _is_mesh(selection[0])


class CoarsenMesh(_OnOneMesh):
    def GetResources(self):
        return {"Pixmap": icon_path("AirbagFold_Coarsen"), "MenuText": "Coarsen mesh",
                "ToolTip": "Coarsen the selected folded mesh where the folds refined it.\n"
                           "Edit TargetSize, BendRows and Tolerance in its properties."}

    def Activated(self):
        base = _selected()[0]
        _run_and_report("Coarsen mesh", base.Document, [
            f"coarse = api.add_coarsen({_ref(base)})",
            "Gui.Selection.clearSelection()",
            "Gui.Selection.addSelection(coarse)"])


class CheckMesh(_OnOneMesh):
    def GetResources(self):
        return {"Pixmap": icon_path("AirbagFold_Check"), "MenuText": "Check mesh",
                "ToolTip": "FE check of the selected mesh: area, strain, penetrations, "
                           "clearance, element quality and time step.\nDouble-click the "
                           "Check for its table, histogram and offending elements."}

    def Activated(self):
        base = _selected()[0]
        new = _run_and_report("Check mesh", base.Document,
                              [f"check = api.make_check({_ref(base)})"])
        checks = [o for o in new or () if isinstance(getattr(o, "Proxy", None), Check)]
        if checks and "Invalid" not in checks[0].State:
            FreeCADGui.ActiveDocument.setEdit(checks[0].Name)


FreeCADGui.addCommand("AirbagFold_Coarsen", CoarsenMesh())
FreeCADGui.addCommand("AirbagFold_Check", CheckMesh())
COMMANDS = ["AirbagFold_Coarsen", "AirbagFold_Check"]
