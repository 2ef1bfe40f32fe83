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
        from .gui import coarsen_check_commands
        self.appendToolbar("Airbag Fold", coarsen_check_commands.COMMANDS)
        self.appendMenu("Airbag Fold", coarsen_check_commands.COMMANDS)
        from .gui import export_command
        self.appendToolbar("Airbag Fold", export_command.COMMANDS)
        self.appendMenu("Airbag Fold", export_command.COMMANDS)

    def Activated(self):
        return

    def Deactivated(self):
        return

    def GetClassName(self):
        return "Gui::PythonWorkbench"


# FreeCAD 0.20 may import this module twice (freecad.* namespace scan and InitGui.py shim).
if "AirbagFoldWorkbench" not in FreeCADGui.listWorkbenches():
    FreeCADGui.addWorkbench(AirbagFoldWorkbench())
