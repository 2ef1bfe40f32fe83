"""Registers the Airbag Fold workbench with FreeCAD's GUI, and the view providers of
restored objects that a file saved without the GUI lacks."""
import FreeCADGui

from . import icon_path
from .features import restore_hooks


class AirbagFoldWorkbench(FreeCADGui.Workbench):
    MenuText = "Airbag Fold"
    ToolTip = "Fold flat airbags into FE shell meshes for crash solvers"
    Icon = icon_path("AirbagFold")

    def Initialize(self):
        # FreeCAD's way: a workbench loads its commands when first activated.
        from .gui import commands, export_command, import_command
        for names in (import_command.COMMANDS + commands.COMMANDS, export_command.COMMANDS):
            self.appendToolbar("Airbag Fold", names)
            self.appendMenu("Airbag Fold", names)

    def Activated(self):
        return

    def Deactivated(self):
        return

    def GetClassName(self):
        return "Gui::PythonWorkbench"


def _attach_missing_view_provider(obj):
    # Loaded with the first restored object, not at start-up: the view providers load FEM.
    from .gui.view_providers import attach_missing
    attach_missing(obj)


restore_hooks.add(_attach_missing_view_provider)
# FreeCAD 0.20 may import this module twice (freecad.* namespace scan and InitGui.py shim).
if "AirbagFoldWorkbench" not in FreeCADGui.listWorkbenches():
    FreeCADGui.addWorkbench(AirbagFoldWorkbench())
