"""The base of the workbench's commands, after FEM's CommandManager: resources and the
active test from class attributes, the work as console-API lines through
FreeCADGui.doCommand (so a macro records it) in one document transaction (one undo step)."""
import FreeCAD
import FreeCADGui

from .. import icon_path
from . import selection


def console_ref(obj):
    """The console expression of a document object, for lines run through doCommand."""
    return f"App.getDocument({obj.Document.Name!r}).getObject({obj.Name!r})"


class Command:
    """A command: set ICON (a resources/icons name), MENU_TEXT (also the undo step's name)
    and TOOLTIP; override accepts(objects) for what it needs selected, and Activated."""

    ICON = "AirbagFold"
    MENU_TEXT = ""
    TOOLTIP = ""
    # False for a command that only reads the document: no transaction, no recompute.
    CHANGES_DOCUMENT = True

    def GetResources(self):
        return {"Pixmap": icon_path(self.ICON), "MenuText": self.MENU_TEXT,
                "ToolTip": self.TOOLTIP}

    def IsActive(self):
        return FreeCAD.ActiveDocument is not None and self.accepts(selection.selected())

    def accepts(self, objects):
        """Whether the command can run on the selected `objects`."""
        return True

    def run(self, doc, lines, commit=True):
        """Run console-API lines (then a recompute) in a transaction named MENU_TEXT; on an
        error abort it and report the error. commit=False leaves the transaction open for a
        task panel to commit or abort. Returns the objects the lines made, or None on an
        error; those that failed to recompute are reported when committed (an open panel
        shows the state itself)."""
        before = {o.Name for o in doc.Objects}
        if self.CHANGES_DOCUMENT:
            doc.openTransaction(self.MENU_TEXT)
            lines = list(lines) + [f"App.getDocument({doc.Name!r}).recompute()"]
        try:
            FreeCADGui.doCommand("from freecad.airbagfold import api")
            for line in lines:
                FreeCADGui.doCommand(line)
        except Exception as error:  # whatever the API raised: the user sees it, doc unchanged
            if self.CHANGES_DOCUMENT:
                doc.abortTransaction()
            FreeCAD.Console.PrintError(f"{self.MENU_TEXT}: {error}\n")
            return None
        new = [o for o in doc.Objects if o.Name not in before]
        if self.CHANGES_DOCUMENT and commit:
            doc.commitTransaction()
            for obj in new:
                if "Invalid" in obj.State or "Error" in obj.State:
                    FreeCAD.Console.PrintError(f"{obj.Label}: {obj.getStatusString()}\n")
        return new
