"""Registers the Airbag Fold workbench with FreeCAD's GUI."""
import FreeCADGui

from . import icon_path


class AirbagFoldWorkbench(FreeCADGui.Workbench):
    MenuText = "Airbag Fold"
    ToolTip = "Fold flat airbags into FE shell meshes for crash solvers"
    Icon = icon_path("AirbagFold")

    def Initialize(self):
        from .gui import commands
        self.appendToolbar("Airbag Fold", commands.COMMANDS)
        self.appendMenu("Airbag Fold", commands.COMMANDS)

    def Activated(self):
        return

    def Deactivated(self):
        return

    def GetClassName(self):
        return "Gui::PythonWorkbench"


# FreeCAD 0.20 may import this module twice (freecad.* namespace scan and InitGui.py shim).
if "AirbagFoldWorkbench" not in FreeCADGui.listWorkbenches():
    FreeCADGui.addWorkbench(AirbagFoldWorkbench())
