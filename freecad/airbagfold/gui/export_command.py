"""The "Export for solver" command: a file dialog, the format from the file's extension.

Works on the selected BagMesh, Fold or Coarsen (anything holding a layered mesh); the
write goes through the console API (FreeCADGui.doCommand), so macros record it.  It
changes nothing in the document, so it opens no transaction.
"""
import os

import FreeCAD
import FreeCADGui
from PySide import QtGui

from ..core.errors import AirbagFoldError
from ..features.base import mesh_to_export
from ..io.formats import EXPORT_FILTERS, FORMATS
from . import selection
from .command_base import Command, console_ref

PARAMETERS = "User parameter:BaseApp/Preferences/Mod/AirbagFold"


def _with_extension(path, chosen_filter):
    """`path`, with the chosen filter's first extension if it has none."""
    if os.path.splitext(path)[1]:
        return path
    for description, extensions, _ in FORMATS.values():
        if chosen_filter.startswith(description):
            return path + extensions[0]
    return path


def ask_path(obj):
    """The file name from a save dialog, or None if cancelled."""
    params = FreeCAD.ParamGet(PARAMETERS)
    folder = params.GetString("ExportFolder", "") or os.path.dirname(obj.Document.FileName) \
        or os.path.expanduser("~")
    extra = {}
    # FreeCAD's own preference, as its file dialogs follow it.
    if FreeCAD.ParamGet("User parameter:BaseApp/Preferences/Dialog").GetBool(
            "DontUseNativeDialog", True):
        extra["options"] = QtGui.QFileDialog.DontUseNativeDialog
    path, chosen = QtGui.QFileDialog.getSaveFileName(
        FreeCADGui.getMainWindow(), "Export for solver",
        os.path.join(folder, obj.Label + FORMATS["k"][1][0]),
        ";;".join(EXPORT_FILTERS), EXPORT_FILTERS[0], **extra)
    if not path:
        return None
    path = _with_extension(path, chosen)
    params.SetString("ExportFolder", os.path.dirname(path))
    return path


def _selected_mesh(objects):
    try:
        return mesh_to_export(objects)
    except AirbagFoldError:
        return None


class ExportForSolver(Command):
    """Write the selected mesh as a solver deck, the format chosen by the file name."""

    ICON = "AirbagFold_Export"
    MENU_TEXT = "Export for solver"
    TOOLTIP = ("Write the selected BagMesh, Fold or Coarsen with its reference geometry for "
               "a crash solver:\n"
               + ", ".join(f"{d} ({e[0]})" for d, e, _ in FORMATS.values()))
    CHANGES_DOCUMENT = False

    def accepts(self, objects):
        return _selected_mesh(objects) is not None

    def Activated(self):
        obj = _selected_mesh(selection.selected())
        if obj is None:
            return
        path = ask_path(obj)
        if path is None:
            return
        if self.run(obj.Document, [f"api.export({console_ref(obj)}, {path!r})"]) is not None:
            FreeCAD.Console.PrintMessage(f"Airbag Fold: wrote {obj.Label} to {path}\n")


FreeCADGui.addCommand("AirbagFold_ExportForSolver", ExportForSolver())
COMMANDS = ["AirbagFold_ExportForSolver"]
