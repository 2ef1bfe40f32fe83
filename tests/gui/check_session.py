"""Driven inside the real FreeCAD GUI by test_check_gui.py: a folded bag, the Coarsen and
Check commands run from the selection, the Check's task panel (table, histogram) and the
offending elements highlighted in the view.  Writes $AIRBAGFOLD_GUI_OUT/result.json."""
import os
import shutil
import sys
import tempfile
import zipfile

import FreeCAD
import FreeCADGui
from PySide import QtGui

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # for freecad_gui
from freecad_gui import REPO, Session, screenshot, select, view_providers_of  # noqa: E402

# Saved in the GUI by version 0.1: names gui.coarsen_check_commands for two view providers.
GUI_FIXTURE = os.path.join(REPO, "tests", "data", "gui_chain_v0_1.FCStd")
session = Session("tests/artifacts/gui_check", table={})
OUT, results, check = session.out, session.results, session.check


def changed_share(path_a, path_b):
    """Share of pixels that differ between two screenshots of one view (the highlighted
    elements, shown and then cleared)."""
    a, b = QtGui.QImage(path_a), QtGui.QImage(path_b)
    changed = n = 0
    for y in range(0, a.height(), 3):
        for x in range(0, a.width(), 3):
            changed += a.pixel(x, y) != b.pixel(x, y)
            n += 1
    return changed / n


def run():
    from freecad.airbagfold import api
    from freecad.airbagfold.features.check import Check
    from freecad.airbagfold.features.coarsen import Coarsen

    FreeCADGui.activateWorkbench("AirbagFoldWorkbench")
    listed = FreeCADGui.listCommands()
    check("commands_registered", "AirbagFold_Coarsen" in listed and "AirbagFold_Check" in listed)
    doc = FreeCAD.newDocument("CheckSession")
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(300, doc=doc)), size=10)
    fold = api.add_fold(mesh, (60, 0), (0, 1), width=4, side="right", sense="clockwise")
    doc.recompute()
    select(fold)
    check("coarsen_active_on_fold", FreeCADGui.Command.get("AirbagFold_Coarsen").isActive())
    FreeCADGui.runCommand("AirbagFold_Coarsen")
    doc.recompute()
    coarse = [o for o in doc.Objects if isinstance(getattr(o, "Proxy", None), Coarsen)]
    if not check("coarsen_created", len(coarse) == 1, [o.Name for o in doc.Objects]):
        return
    coarse = coarse[0]
    check("coarsen_valid", "Invalid" not in coarse.State and coarse.ElementCount > 0
          and coarse.ElementCount <= fold.ElementCount, (coarse.State, coarse.ElementCount))
    reports = [w.toPlainText() for w in FreeCADGui.getMainWindow().findChildren(QtGui.QTextEdit)
               if "Report" in w.objectName()]
    check("coarsen_stages_reported", any("Coarsen: coarsened" in text and "through Gmsh" in text
                                         for text in reports), [w[-300:] for w in reports])
    check("coarsen_icon", coarse.ViewObject.Proxy.getIcon().endswith("AirbagFold_Coarsen.svg"))
    check("coarsen_hides_fold", coarse.ViewObject.Visibility and not fold.ViewObject.Visibility)
    doc.undo()
    check("coarsen_undone", not any(isinstance(getattr(o, "Proxy", None), Coarsen)
                                    for o in doc.Objects))
    doc.redo()
    doc.recompute()
    coarse = [o for o in doc.Objects if isinstance(getattr(o, "Proxy", None), Coarsen)][0]
    select(coarse)
    FreeCADGui.runCommand("AirbagFold_Check")
    for _ in range(20):
        QtGui.QApplication.processEvents()
    checks = [o for o in doc.Objects if isinstance(getattr(o, "Proxy", None), Check)]
    if not check("check_created", len(checks) == 1):
        return
    chk = checks[0]
    check("check_valid", "Invalid" not in chk.State and chk.ElementCount == coarse.ElementCount,
          chk.State)
    dialog = FreeCADGui.Control.activeDialog()
    check("panel_open", dialog, dialog)
    panel = chk.ViewObject.Proxy.panel
    table = panel.form.findChild(QtGui.QTableWidget, "CheckTable")
    rows = {table.item(r, 0).text(): table.item(r, 1).text() for r in range(table.rowCount())}
    results["table"] = rows
    check("table_rows", len(rows) >= 14, sorted(rows))
    check("table_self_intersections", rows.get("Self-intersections") == str(chk.SelfIntersections))
    check("table_time_step", rows.get("Explicit time step (least)") == f"{chk.MinTimeStep:.4g} s",
          rows.get("Explicit time step (least)"))
    check("table_fidelity", rows.get("Largest stretch") == f"{chk.MaxStretch:.4g} %"
          and rows.get("Mass scaling to it adds") == f"{chk.AddedMass:.3g} % of the mass",
          (rows.get("Largest stretch"), rows.get("Mass scaling to it adds")))
    picture = panel.form.findChild(QtGui.QLabel, "CheckStrainPicture")
    pix = picture.pixmap()
    check("strain_picture_shown", pix is not None and pix.width() >= 500 and pix.height() >= 350,
          None if pix is None else (pix.width(), pix.height()))
    if panel.strain_png:
        QtGui.QPixmap(panel.strain_png).save(os.path.join(OUT, "check_strain.png"))
    plot = panel.form.findChild(QtGui.QLabel, "CheckHistogram")
    pix = plot.pixmap()
    check("histogram_shown", pix is not None and pix.width() > 300 and pix.height() > 150,
          None if pix is None else (pix.width(), pix.height()))
    if panel.png:
        results["histogram"] = panel.png
        QtGui.QPixmap(panel.png).save(os.path.join(OUT, "check_histogram.png"))
    check("offending_highlighted", panel.highlighted == chk.OffendingCount > 0,
          (panel.highlighted, chk.OffendingCount))
    results["offending"] = chk.OffendingCount
    FreeCADGui.Selection.clearSelection()
    shot = screenshot(os.path.join(OUT, "check_highlight.png"), "viewTop")
    panel.form.grab().save(os.path.join(OUT, "check_panel.png"))
    panel.accept()
    QtGui.QApplication.processEvents()
    check("panel_closed", FreeCADGui.Control.activeDialog() is False
          or not FreeCADGui.Control.activeDialog())
    QtGui.QApplication.processEvents()
    after = screenshot(os.path.join(OUT, "check_after_close.png"))
    changed = changed_share(shot, after)
    check("highlight_shown_then_cleared", changed > 1e-4, changed)
    inflation_rows(doc, chk)
    FreeCAD.closeDocument(doc.Name)
    old_gui_document()


def inflation_rows(doc, chk):
    """MeasureInflation switched on in the property editor's place: the recomputed Check's
    panel shows the inflated volumes and the solves' residual."""
    chk.MeasureInflation = True
    doc.recompute()
    chk.ViewObject.Proxy.doubleClicked(chk.ViewObject)
    QtGui.QApplication.processEvents()
    table = chk.ViewObject.Proxy.panel.form.findChild(QtGui.QTableWidget, "CheckTable")
    rows = {table.item(r, 0).text(): table.item(r, 1).text() for r in range(table.rowCount())}
    shown = rows.get("Inflated volume, folded / reference", "")
    check("inflation_rows", chk.InflatedVolumeRatio > 0
          and f"ratio {chk.InflatedVolumeRatio:.4f}" in shown
          and "(converged)" in rows.get("Inflation residual", ""), (shown, rows.keys()))
    chk.ViewObject.Proxy.panel.accept()
    QtGui.QApplication.processEvents()


def old_gui_document():
    """A document of version 0.1 opens with its view providers, those of Coarsen and Check
    from the module path it names; saved again, it names where they live now."""
    from freecad.airbagfold.gui import view_providers
    folder = tempfile.mkdtemp(prefix="airbagfold-old-gui-")
    path = os.path.join(folder, "gui_chain_v0_1.FCStd")
    shutil.copy(GUI_FIXTURE, path)
    doc = FreeCAD.openDocument(path)
    QtGui.QApplication.processEvents()
    check("old_gui_document_view_providers", *view_providers_of(doc, {
        "Bag": view_providers.ViewProviderBag, "BagMesh": view_providers.ViewProviderBagMesh,
        "Fold": view_providers.ViewProviderFold, "Coarsen": view_providers.ViewProviderCoarsen,
        "Check": view_providers.ViewProviderCheck}))
    check("old_gui_document_not_touched", not any(
        "Touched" in o.State or "Invalid" in o.State for o in doc.Objects),
        [(o.Name, o.State) for o in doc.Objects])
    chk = doc.getObject("Check")
    chk.ViewObject.Proxy.doubleClicked(chk.ViewObject)
    QtGui.QApplication.processEvents()
    check("old_gui_document_check_panel", FreeCADGui.Control.activeDialog()
          and chk.ViewObject.Proxy.panel.table.rowCount() >= 14)
    chk.ViewObject.Proxy.panel.accept()
    QtGui.QApplication.processEvents()
    again = os.path.join(folder, "saved_again.FCStd")
    doc.saveAs(again)
    FreeCAD.closeDocument(doc.Name)
    with zipfile.ZipFile(again) as fcstd:
        gui_xml = fcstd.read("GuiDocument.xml").decode()
    check("saved_again_names_view_providers",
          "coarsen_check_commands" not in gui_xml
          and gui_xml.count('module="freecad.airbagfold.gui.view_providers"') == 5,
          gui_xml.count('module="freecad.airbagfold.gui.view_providers"'))
    shutil.rmtree(folder, ignore_errors=True)


session.start(run)
