"""Driven inside the real FreeCAD GUI by test_tuck_gui.py: the Tuck command on a meshed
disc, its task panel (no sense, the Depth and Ramp box, the line preview, a change of the
width that retucks), OK, editing by double-click and Cancel, Cancel of a second tuck.
Writes $AIRBAGFOLD_GUI_OUT/result.json and screenshots."""
import os
import sys

import FreeCAD
import FreeCADGui
from PySide import QtGui

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # for freecad_gui
from freecad_gui import Session, screenshot, select  # noqa: E402

session = Session("tests/artifacts/gui_tuck")
OUT, results, check = session.out, session.results, session.check


def events(n=20):
    for _ in range(n):
        QtGui.QApplication.processEvents()


def of_type(doc, kind):
    return [o for o in doc.Objects if getattr(getattr(o, "Proxy", None), "Type", "") == kind]


def run():
    from freecad.airbagfold import api
    from freecad.airbagfold.gui.fold_panel import FoldTaskPanel
    from freecad.airbagfold.gui.tuck_panel import TuckTaskPanel
    from freecad.airbagfold.gui.view_providers import ViewProviderTuck

    FreeCADGui.activateWorkbench("AirbagFoldWorkbench")
    check("command_registered", "AirbagFold_Tuck" in FreeCADGui.listCommands())
    doc = FreeCAD.newDocument("TuckSession")
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(300, doc=doc)), size=15)
    doc.recompute()
    select(mesh)
    check("tuck_active_on_mesh", FreeCADGui.Command.get("AirbagFold_Tuck").isActive())

    # the command makes the Tuck (x = 120, a tenth inside the +X edge) and opens its panel
    FreeCADGui.runCommand("AirbagFold_Tuck")
    events()
    tucks = of_type(doc, "AirbagFold::Tuck")
    if not check("tuck_created", len(tucks) == 1, [o.Name for o in doc.Objects]):
        return
    tuck = tucks[0]
    panel = FoldTaskPanel.active
    check("tuck_panel_open", isinstance(panel, TuckTaskPanel), type(panel).__name__)
    check("tuck_view_provider", isinstance(tuck.ViewObject.Proxy, ViewProviderTuck))
    check("tuck_valid", "Invalid" not in tuck.State, (tuck.State, tuck.getStatusString()))
    check("tuck_point", abs(tuck.Point.x - 120.0) < 1e-6, tuck.Point.x)
    check("tuck_panel_box", set(panel.tuck_widgets) == {"Depth", "Ramp"})
    check("tuck_no_sense", panel.sense.isHidden())
    check("tuck_inner_box", not panel.inner.isChecked() and not panel.inner.isHidden())
    check("tuck_preview", panel.preview is not None
          and panel.preview.lines.numVertices.getNum() >= 2)
    check("tuck_status", "layers" in panel.status.text(), panel.status.text())
    top = api.layered_mesh(tuck).positions[:, 2].max()
    panel.width.setProperty("rawValue", 0.6)
    panel.apply()
    events()
    lifted = api.layered_mesh(tuck).positions[:, 2].max()
    check("tuck_width_retucks", abs(tuck.Width.Value - 0.6) < 1e-9
          and abs(lifted - (top + 0.4)) < 1e-6, (tuck.Width.Value, top, lifted))
    panel.tuck_widgets["Ramp"].setProperty("rawValue", 15.0)
    panel.apply()
    events()
    check("tuck_ramp_set", abs(tuck.Ramp.Value - 15.0) < 1e-9 and "Invalid" not in tuck.State,
          (tuck.Ramp.Value, tuck.getStatusString()))
    screenshot(os.path.join(OUT, "tuck_panel.png"), "viewIsometric")
    panel.form.grab().save(os.path.join(OUT, "tuck_panel_form.png"))
    panel.accept()
    events()
    check("tuck_panel_closed", FoldTaskPanel.active is None)

    # editing by double-click opens the panel; Cancel leaves the tuck as it was
    tuck.ViewObject.Proxy.doubleClicked(tuck.ViewObject)
    events()
    panel = FoldTaskPanel.active
    check("tuck_edit_opens_panel", isinstance(panel, TuckTaskPanel))
    if panel is not None:
        panel.tuck_widgets["Depth"].setProperty("rawValue", 80.0)
        panel.apply()
        events()
        check("tuck_depth_set", abs(tuck.Depth.Value - 80.0) < 1e-9, tuck.Depth.Value)
        panel.reject()
        events()
    check("tuck_edit_cancelled", tuck.Depth.Value == 0.0 and "Invalid" not in tuck.State,
          (tuck.Depth.Value, tuck.State))

    # a second Tuck, cancelled: the document is as before
    select(mesh)
    count = len(doc.Objects)
    FreeCADGui.runCommand("AirbagFold_Tuck")
    events()
    panel = FoldTaskPanel.active
    if panel is not None:
        panel.reject()
    events()
    check("second_tuck_cancelled", len(doc.Objects) == count
          and len(of_type(doc, "AirbagFold::Tuck")) == 1, [o.Name for o in doc.Objects])
    FreeCAD.closeDocument(doc.Name)


session.start(run)
