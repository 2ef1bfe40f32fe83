"""Driven inside the real FreeCAD GUI by test_fold_sequence_gui.py: the Roll and Zigzag
commands on a meshed bag, their task panels (the sequence's own box, the preview of every
fold line, a change of the turns that refolds), Cancel, Expand into folds and its undo.
Writes $AIRBAGFOLD_GUI_OUT/result.json and a screenshot of each panel."""
import os
import sys

import FreeCAD
import FreeCADGui
from PySide import QtGui

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # for freecad_gui
from freecad_gui import Session, screenshot, select  # noqa: E402

session = Session("tests/artifacts/gui_fold_sequence")
OUT, results, check = session.out, session.results, session.check


def events(n=20):
    for _ in range(n):
        QtGui.QApplication.processEvents()


def of_type(doc, kind):
    return [o for o in doc.Objects if getattr(getattr(o, "Proxy", None), "Type", "") == kind]


def preview_lines(panel):
    """Line strips the panel's preview draws (first line, arrow, each later line)."""
    return panel.preview.lines.numVertices.getNum() if panel.preview else 0


def run():
    from freecad.airbagfold import api
    from freecad.airbagfold.gui.fold_panel import FoldTaskPanel
    from freecad.airbagfold.gui.sequence_panel import SequenceTaskPanel
    from freecad.airbagfold.gui.view_providers import ViewProviderRoll, ViewProviderZigzag

    FreeCADGui.activateWorkbench("AirbagFoldWorkbench")
    listed = FreeCADGui.listCommands()
    check("commands_registered", all(c in listed for c in (
        "AirbagFold_Roll", "AirbagFold_Zigzag", "AirbagFold_Expand")))
    doc = FreeCAD.newDocument("SequenceSession")
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(300, doc=doc)), size=15)
    doc.recompute()
    select(mesh)
    check("roll_active_on_mesh", FreeCADGui.Command.get("AirbagFold_Roll").isActive())
    check("expand_inactive_on_mesh", not FreeCADGui.Command.get("AirbagFold_Expand").isActive())

    # Roll: the command makes it and opens its panel
    FreeCADGui.runCommand("AirbagFold_Roll")
    events()
    rolls = of_type(doc, "AirbagFold::Roll")
    if not check("roll_created", len(rolls) == 1, [o.Name for o in doc.Objects]):
        return
    roll = rolls[0]
    panel = FoldTaskPanel.active
    check("roll_panel_open", isinstance(panel, SequenceTaskPanel), type(panel).__name__)
    check("roll_view_provider", isinstance(roll.ViewObject.Proxy, ViewProviderRoll))
    check("roll_valid", "Invalid" not in roll.State and len(roll.FoldPoints) == 3,
          (roll.State, len(roll.FoldPoints), roll.getStatusString()))
    check("roll_panel_box", "Turns" in panel.sequence_widgets
          and panel.sequence_widgets["Turns"].value() == 3)
    check("roll_preview_every_line", preview_lines(panel) == 2 + 2, preview_lines(panel))
    check("roll_status_counts_folds", panel.status.text().startswith("3 folds: "),
          panel.status.text())
    panel.sequence_widgets["Turns"].setValue(2)
    panel.apply()
    events()
    check("roll_turns_refold", len(roll.FoldPoints) == 2 and roll.Turns == 2,
          (len(roll.FoldPoints), roll.Turns))
    screenshot(os.path.join(OUT, "roll_panel.png"), "viewIsometric")
    panel.form.grab().save(os.path.join(OUT, "roll_panel_form.png"))
    panel.accept()
    events()
    check("roll_panel_closed", FoldTaskPanel.active is None)

    # a Zigzag of the mesh, cancelled: the document is as before
    select(mesh)
    count = len(doc.Objects)
    FreeCADGui.runCommand("AirbagFold_Zigzag")
    events()
    panel = FoldTaskPanel.active
    zigzags = of_type(doc, "AirbagFold::Zigzag")
    check("zigzag_created", len(zigzags) == 1 and isinstance(panel, SequenceTaskPanel))
    if zigzags:
        check("zigzag_view_provider", isinstance(zigzags[0].ViewObject.Proxy,
                                                 ViewProviderZigzag))
        check("zigzag_panel_pitch", "Pitch" in panel.sequence_widgets)
    if panel is not None:
        panel.reject()
    events()
    check("zigzag_cancelled", len(doc.Objects) == count and not of_type(doc,
                                                                        "AirbagFold::Zigzag"))

    # Expand the roll into its folds, then undo
    select(roll)
    check("expand_active_on_roll", FreeCADGui.Command.get("AirbagFold_Expand").isActive())
    FreeCADGui.runCommand("AirbagFold_Expand")
    events()
    folds = of_type(doc, "AirbagFold::Fold")
    check("expanded", len(folds) == 2 and not of_type(doc, "AirbagFold::Roll")
          and all("Invalid" not in f.State for f in folds), [o.Name for o in doc.Objects])
    screenshot(os.path.join(OUT, "roll_expanded.png"), "viewIsometric")
    doc.undo()
    events()
    check("expand_undone", len(of_type(doc, "AirbagFold::Roll")) == 1
          and not of_type(doc, "AirbagFold::Fold"), [o.Name for o in doc.Objects])
    FreeCAD.closeDocument(doc.Name)


session.start(run)
