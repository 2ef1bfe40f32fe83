"""Driven inside the real FreeCAD GUI by test_fold_workflow.py: the fold workflow as a user
runs it. Builds a bag with the commands, folds it three times through the Fold command and
its task panel (a sketch line, two points picked in the 3D view, typed values), cancels an
edit, edits the first fold's width and side, moves its sketch line, undoes and redoes,
deletes and restores a fold, saves, reopens and compares the meshes node for node, then
opens a saved document whose last fold fails. A screenshot of each step (the combo view
beside the 3D view) goes to $AIRBAGFOLD_GUI_OUT; every check's outcome to result.json.
"""
import os
import shutil
import sys
import tempfile
import time

import FreeCAD
import FreeCADGui
import numpy as np
from PySide import QtCore, QtGui

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # for freecad_gui
import freecad_gui  # noqa: E402

FIXTURE = os.path.join(freecad_gui.REPO, "tests", "data", "fold_chain_v0_1.FCStd")
session = freecad_gui.Session("tests/artifacts/gui/fold_workflow", screenshots=[])
OUT, results, check = session.out, session.results, session.check


def wait(ms):
    """Let Qt run (timers, the panel's delayed preview, redraws) for `ms` milliseconds."""
    end = time.time() + ms / 1000.0
    while time.time() < end:
        QtGui.QApplication.processEvents()
        time.sleep(0.01)


def select(*items):
    freecad_gui.select(*items)
    wait(50)


def combo_view():
    return FreeCADGui.getMainWindow().findChild(QtGui.QDockWidget, "Combo View")


def shot(name, caption):
    """Screenshot: the combo view (tree or task panel) beside the 3D view."""
    wait(400)  # the tree updates its items on a timer
    view = FreeCADGui.ActiveDocument.ActiveView
    view.fitAll()
    camera = view.getCameraNode()
    if hasattr(camera, "height"):  # orthographic: fill the picture
        camera.height.setValue(camera.height.getValue() * 0.75)
    scene = os.path.join(OUT, f".{name}_view.png")
    view.saveImage(scene, 1000, 760, "White")
    left = combo_view().grab()
    right = QtGui.QImage(scene)
    image = QtGui.QImage(left.width() + right.width(), max(left.height(), right.height()),
                         QtGui.QImage.Format_RGB32)
    image.fill(QtGui.QColor("white"))
    painter = QtGui.QPainter(image)
    painter.drawPixmap(0, 0, left)
    painter.drawImage(left.width(), 0, right)
    painter.end()
    path = os.path.join(OUT, f"{name}.png")
    image.save(path)
    os.unlink(scene)
    results["screenshots"].append({"file": f"{name}.png", "caption": caption,
                                   **colour_shares(right)})
    return path


def colour_shares(image, step=4):
    """Shares of the 3D view's pixels: not background, light blue (top panel), orange
    (bends), and the number of distinct colours."""
    colours, n, drawn, blue, orange = set(), 0, 0, 0, 0
    for y in range(0, image.height(), step):
        for x in range(0, image.width(), step):
            c = QtGui.QColor(image.pixel(x, y))
            colours.add(c.rgb())
            n += 1
            r, g, b = c.red(), c.green(), c.blue()
            drawn += c.lightness() < 250
            blue += b > r + 25 and b > 90
            orange += r > b + 60 and r > g + 20
    return {"colours": len(colours), "drawn": drawn / n, "blue": blue / n, "orange": orange / n}


def ok_button(text):
    """The visible OK / Cancel button of the task panel (the user's click)."""
    for button in FreeCADGui.getMainWindow().findChildren(QtGui.QPushButton):
        if button.isVisible() and button.text().replace("&", "") == text:
            return button
    return None


def is_valid(obj):
    return "Invalid" not in obj.State and "Touched" not in obj.State


def meshes_of(doc, names):
    from freecad.airbagfold import api
    return {n: api.layered_mesh(doc.getObject(n)).copy() for n in names}


def same_mesh(a, b):
    return all(np.array_equal(getattr(a, f), getattr(b, f))
               for f in ("positions", "reference", "elements", "part", "kind"))


def console_text():
    console = FreeCADGui.getMainWindow().findChild(QtGui.QPlainTextEdit, "Python console")
    return console.toPlainText() if console is not None else ""


def _viewport():
    from PySide2 import QtWidgets
    viewports = [w for w in FreeCADGui.getMainWindow().findChildren(QtWidgets.QOpenGLWidget)
                 if w.isVisible()]
    return viewports[0] if viewports else None


def _viewport_size():
    widget = _viewport()
    return (widget.width(), widget.height()) if widget is not None else None


def click_in_view(x, y):
    """A real left click at 3D-view pixel (x, y), Coin's convention (origin bottom left)."""
    widget = _viewport()
    if widget is None:
        return False
    # Coin counts device pixels, Qt logical ones: scale by their ratio, flip y.
    width, height = FreeCADGui.ActiveDocument.ActiveView.getSize()
    sx, sy = widget.width() / width, widget.height() / height
    pos = QtCore.QPoint(round(x * sx), round(widget.height() - 1 - y * sy))
    for kind in (QtCore.QEvent.MouseButtonPress, QtCore.QEvent.MouseButtonRelease):
        event = QtGui.QMouseEvent(kind, pos, QtCore.Qt.LeftButton, QtCore.Qt.LeftButton,
                                  QtCore.Qt.NoModifier)
        QtGui.QApplication.sendEvent(widget, event)
        wait(30)
    return True


def run():
    import Part
    from freecad.airbagfold import api
    from freecad.airbagfold.gui import view_providers
    from freecad.airbagfold.gui.fold_panel import FoldTaskPanel

    # Script lines reach the Python console, where the test reads what a macro records.
    FreeCAD.ParamGet("User parameter:BaseApp/Preferences/MacroEditor").SetBool(
        "ScriptToPyConsole", True)
    mw = FreeCADGui.getMainWindow()
    console = mw.findChild(QtGui.QDockWidget, "Python console")
    if console is not None:
        console.show()
    mw.resizeDocks([combo_view()], [360], QtCore.Qt.Horizontal)
    wait(200)
    FreeCADGui.activateWorkbench("AirbagFoldWorkbench")
    check("fold_command_registered", "AirbagFold_Fold" in FreeCADGui.listCommands())
    toolbar = [a.text() for t in mw.findChildren(QtGui.QToolBar) if t.windowTitle() == "Airbag Fold"
               for a in t.actions()]
    check("fold_on_toolbar", "Fold" in toolbar, toolbar)
    menu = [a.text() for m in mw.menuBar().actions() if m.text().replace("&", "") == "Airbag Fold"
            for a in m.menu().actions()]
    check("fold_in_menu", "Fold" in menu, menu)

    doc = FreeCAD.newDocument("Workflow")
    view = FreeCADGui.ActiveDocument.ActiveView
    outline = api.disc_outline(400, doc=doc)
    lines = doc.addObject("Sketcher::SketchObject", "FoldLines")
    lines.addGeometry(Part.LineSegment(FreeCAD.Vector(100, -250, 0), FreeCAD.Vector(100, 250, 0)))
    doc.recompute()
    select(outline)
    FreeCADGui.runCommand("AirbagFold_BagFromSketch")
    bag = FreeCADGui.Selection.getSelection()[0]
    FreeCADGui.runCommand("AirbagFold_MeshBag")
    mesh = FreeCADGui.Selection.getSelection()[0]
    mesh.ElementSize = 12
    doc.recompute()
    if not check("bag_meshed", is_valid(mesh) and mesh.NodeCount > 0, mesh.State):
        return
    select()
    check("fold_inactive_without_mesh", not FreeCADGui.Command.get("AirbagFold_Fold").isActive())
    select(bag)
    check("fold_inactive_on_bag", not FreeCADGui.Command.get("AirbagFold_Fold").isActive())
    view.viewIsometric()
    view.fitAll()
    shot("gui_01_meshed", "The meshed bag: top panel light blue, rim dark, the fold-line sketch")

    # Fold 1: the mesh and a sketch line selected, the Fold command, the panel, OK.
    select(mesh, (lines, "Edge1"))
    check("fold_active_on_mesh", FreeCADGui.Command.get("AirbagFold_Fold").isActive())
    undo_before = doc.UndoCount
    FreeCADGui.runCommand("AirbagFold_Fold")
    wait(200)
    panel = FoldTaskPanel.active
    if not check("panel_opened", panel is not None and FreeCADGui.Control.activeDialog()):
        return
    f1 = panel.fold
    check("fold1_follows_sketch", f1.LineSource is not None and f1.LineSource[0] == lines
          and f1.LineSource[1] == ["Edge1"], f1.LineSource)
    check("fold1_point_from_sketch", abs(f1.Point.x - 100) < 1e-9 and abs(f1.Direction.x) < 1e-9,
          (f1.Point, f1.Direction))
    check("panel_disables_typed_line_when_linked", not panel.point_x.isEnabled())
    check("new_fold_hides_mesh", f1.ViewObject.Visibility and not mesh.ViewObject.Visibility)
    panel.side.setCurrentIndex(panel.side.findText("right"))
    panel.sense.setCurrentIndex(panel.sense.findText("clockwise"))
    panel.width.setProperty("rawValue", 4.0)
    wait(700)  # the delayed live preview
    check("fold1_preview_valid", is_valid(f1) and f1.LayerCount == 4, (f1.State, f1.LayerCount))
    view.viewIsometric()
    view.fitAll()
    shot("gui_02_fold1_panel", "Fold 1 in its task panel: the fold follows the sketch line "
         "(red), the moving side is shaded")
    ok_button("OK").click()
    wait(200)
    check("fold1_committed", FoldTaskPanel.active is None and not doc.HasPendingTransaction
          and doc.UndoCount == undo_before + 1 and doc.UndoNames[0] == "Fold",
          (doc.UndoCount, undo_before, doc.UndoNames))
    check("preview_removed", not _preview_in(view))
    doc.undo()
    check("undo_fold_creation", "Fold" not in [o.Name for o in doc.Objects])
    doc.redo()
    f1 = doc.getObject("Fold")
    doc.recompute()
    check("redo_fold_creation", f1 is not None and is_valid(f1) and f1.LineSource is not None
          and f1.LayerCount == 4, f1.State if f1 else None)
    f1.ViewObject.Visibility = True

    # Fold 2: typed line by two points picked in the 3D view (top view).
    select(f1)
    FreeCADGui.runCommand("AirbagFold_Fold")
    wait(200)
    panel = FoldTaskPanel.active
    f2 = panel.fold
    check("fold2_after_fold1", f2.Base == f1 and not f2.LineSource)
    view.viewTop()
    view.fitAll()
    view.redraw()  # Coin's viewport takes the widget's size on a redraw
    wait(200)
    results["view_size"] = [view.getSize(), _viewport_size()]
    panel.pick_points.setChecked(True)
    clicks = [view.getPointOnScreen(FreeCAD.Vector(-150, -80, 0.4)),
              view.getPointOnScreen(FreeCAD.Vector(50, -80, 0.4))]
    real = all(click_in_view(*c) for c in clicks)
    wait(100)
    if len(panel.picked) < 2:  # clicks did not reach Coin: the same picks through its handler
        real = False
        panel.picked = []
        for c in clicks:
            panel.pick_at(*c)
    results["picked_by_mouse_events"] = real
    wait(700)
    # within two pixels of the clicks (about 0.6 mm a pixel in this view), though Coin
    # picks the mesh edges and nodes within a few pixels of the cursor
    check("fold2_line_from_picks", abs(f2.Point.y + 80) < 1.2 and abs(f2.Direction.y) < 0.01
          and f2.Direction.x > 0.99, (f2.Point, f2.Direction, clicks, real))
    panel.side.setCurrentIndex(panel.side.findText("right"))
    panel.sense.setCurrentIndex(panel.sense.findText("clockwise"))
    wait(700)
    check("fold2_preview_valid", is_valid(f2) and f2.LayerCount == 8, (f2.State, f2.LayerCount))
    shot("gui_03_fold2_picked", "Fold 2: its line picked as two points in the 3D view")
    ok_button("OK").click()
    wait(200)
    # the picked point lies on the mesh: snap it to y = -80 exactly, from the console
    FreeCADGui.doCommand(f"App.getDocument('Workflow').getObject('{f2.Name}').Point = "
                         "App.Vector(0, -80, 0)")
    FreeCADGui.doCommand(f"App.getDocument('Workflow').getObject('{f2.Name}').Direction = "
                         "App.Vector(1, 0, 0)")
    doc.recompute()

    # Fold 3: every value typed in the panel.
    select(f2)
    FreeCADGui.runCommand("AirbagFold_Fold")
    wait(200)
    panel = FoldTaskPanel.active
    f3 = panel.fold
    panel.point_x.setProperty("rawValue", 0.0)
    panel.point_y.setProperty("rawValue", 80.0)
    panel.angle.setProperty("rawValue", 0.0)
    panel.side.setCurrentIndex(panel.side.findText("left"))
    panel.sense.setCurrentIndex(panel.sense.findText("anticlockwise"))
    panel.bend_resolution.setValue(4)
    panel.clearance.setProperty("rawValue", 0.2)
    panel.relax.setChecked(False)
    panel.relax.setChecked(True)  # within the preview delay: one change, one recompute
    wait(700)
    check("fold3_typed", abs(f3.Point.y - 80) < 1e-9 and abs(f3.Direction.x - 1) < 1e-9
          and f3.Side == "left" and f3.Sense == "anticlockwise", (f3.Point, f3.Direction))
    check("fold3_preview_valid", is_valid(f3) and f3.LayerCount == 12, (f3.State, f3.LayerCount))
    check("panel_status_shows_result", "12 layers" in panel.status.text(), panel.status.text())
    view.viewIsometric()
    view.fitAll()
    shot("gui_04_fold3_panel", "Fold 3 typed in the panel, previewed live")
    ok_button("OK").click()
    wait(200)
    check("three_folds_valid", all(is_valid(f) for f in (f1, f2, f3)),
          [f.State for f in (f1, f2, f3)])
    check("only_last_fold_shown", f3.ViewObject.Visibility and not any(
        o.ViewObject.Visibility for o in (f1, f2, mesh, bag)))
    check("fold_icons", f3.ViewObject.Proxy.getIcon().endswith("AirbagFold_Fold.svg")
          and mesh.ViewObject.Proxy.getIcon().endswith("AirbagFold_BagMesh.svg")
          and bag.ViewObject.Proxy.getIcon().endswith("AirbagFold_Bag.svg"))
    check("undo_steps_three_folds", doc.UndoNames[:3] == ["Fold", "Fold", "Fold"] or
          doc.UndoNames.count("Fold") >= 3, doc.UndoNames)
    folded = shot("gui_05_three_folds", "Three folds: bends orange, the tree holds the chain")
    colours = results["screenshots"][-1]
    check("part_colours_readable", colours["blue"] > 0.01 and colours["orange"] > 0.005,
          colours)
    names = [f1.Name, f2.Name, f3.Name]
    before_edit = meshes_of(doc, names)

    # Cancel on a new fold: no new object, no undo step, the shown result as it was.
    objects, undo_names = [o.Name for o in doc.Objects], list(doc.UndoNames)
    select(f3)
    FreeCADGui.runCommand("AirbagFold_Fold")
    wait(300)
    created = FoldTaskPanel.active is not None and len(doc.Objects) == len(objects) + 1
    ok_button("Cancel").click()
    wait(300)
    check("cancel_new_fold", created and [o.Name for o in doc.Objects] == objects
          and list(doc.UndoNames) == undo_names and f3.ViewObject.Visibility
          and not doc.HasPendingTransaction, ([o.Name for o in doc.Objects], doc.UndoNames))

    # A Coarsen is a mesh to fold too (known by its Type, without importing its module).
    coarse = api.add_coarsen(f3)
    select(coarse)
    check("fold_active_on_coarsen", FreeCADGui.Command.get("AirbagFold_Fold").isActive())
    doc.removeObject(coarse.Name)
    f3.ViewObject.Visibility = True
    select()

    # Cancel leaves the document exactly as it was.
    undo_names = list(doc.UndoNames)
    f3.ViewObject.Proxy.doubleClicked(f3.ViewObject)
    wait(200)
    panel = FoldTaskPanel.active
    check("double_click_opens_panel", panel is not None and panel.fold == f3)
    panel.width.setProperty("rawValue", 9.0)
    wait(700)
    check("cancel_preview_changed", abs(f3.Width.Value - 9) < 1e-9
          and not same_mesh(meshes_of(doc, [f3.Name])[f3.Name], before_edit[f3.Name]))
    ok_button("Cancel").click()
    wait(300)
    after_cancel = meshes_of(doc, names)
    check("cancel_restores_document",
          abs(f3.Width.Value - 4) < 1e-9 and list(doc.UndoNames) == undo_names
          and all(same_mesh(after_cancel[n], before_edit[n]) for n in names)
          and all(is_valid(f) for f in (f1, f2, f3)) and FoldTaskPanel.active is None,
          (f3.Width, doc.UndoNames, undo_names))

    # A PartDesign datum line taken from the selection by the panel; Cancel drops the link.
    body = doc.addObject("PartDesign::Body", "Body")
    datum = body.newObject("PartDesign::Line", "DatumLine")
    datum.MapMode = "Deactivated"
    datum.Placement = FreeCAD.Placement(FreeCAD.Vector(0, 80, 0),
                                        FreeCAD.Rotation(FreeCAD.Vector(0, 1, 0), 90))
    doc.recompute()
    undo_names = list(doc.UndoNames)
    f3.ViewObject.Proxy.doubleClicked(f3.ViewObject)
    wait(200)
    panel = FoldTaskPanel.active
    select(datum)
    panel.use_selection.click()
    wait(300)
    check("panel_follows_datum_line", f3.LineSource is not None and f3.LineSource[0] == datum
          and is_valid(f3) and abs(f3.Point.y - 80) < 1e-9 and abs(f3.Direction.x - 1) < 1e-9,
          (f3.LineSource, f3.State, f3.Point, f3.Direction))
    check("panel_shows_source", "DatumLine" in panel.source_label.text(),
          panel.source_label.text())
    ok_button("Cancel").click()
    wait(300)
    check("cancel_drops_link", not f3.LineSource and list(doc.UndoNames) == undo_names
          and same_mesh(api.layered_mesh(f3), before_edit[f3.Name]), f3.LineSource)
    body.ViewObject.Visibility = False

    # Edit the first fold: width and side; the folds after it recompute.
    f1.ViewObject.Proxy.doubleClicked(f1.ViewObject)
    wait(200)
    panel = FoldTaskPanel.active
    panel.width.setProperty("rawValue", 6.0)
    panel.side.setCurrentIndex(panel.side.findText("left"))
    wait(900)
    f3.ViewObject.Visibility = True
    shot("gui_06_edit_first_fold", "Fold 1 edited (width 6 mm, left side, under the bottom): "
         "folds 2 and 3 follow")
    ok_button("OK").click()
    wait(200)
    after_edit = meshes_of(doc, names)
    check("edit_first_fold", abs(f1.Width.Value - 6) < 1e-9 and f1.Side == "left",
          (f1.Width, f1.Side))
    check("downstream_recomputed", all(not same_mesh(after_edit[n], before_edit[n])
                                       for n in names))
    check("downstream_valid", all(is_valid(f) for f in (f1, f2, f3)),
          [(f.State, f.getStatusString()) for f in (f1, f2, f3)])
    try:
        report = api.report(f3)
        check("downstream_closed", report["closed"] and report["inconsistent_edges"] == 0,
              report.get("area_change_percent"))
        check("downstream_area_kept", abs(report["area_change_percent"]) < 0.2,
              report["area_change_percent"])
    except Exception as error:
        check("downstream_closed", False, error)
    check("edit_is_one_undo_step", doc.UndoNames[0] == f"Edit {f1.Label}", doc.UndoNames[:3])

    # Undo and redo the edit; the chain recomputes to the earlier and the later meshes.
    doc.undo()
    doc.recompute()
    undone = meshes_of(doc, names)
    check("undo_edit", abs(f1.Width.Value - 4) < 1e-9 and f1.Side == "right"
          and all(np.allclose(undone[n].positions, before_edit[n].positions, atol=1e-9)
                  and np.array_equal(undone[n].elements, before_edit[n].elements)
                  for n in names), (f1.Width, f1.Side))
    f3.ViewObject.Visibility = True
    shot("gui_07_undo", "Undo: fold 1 back to width 4 mm, right side")
    doc.redo()
    doc.recompute()
    redone = meshes_of(doc, names)
    check("redo_edit", abs(f1.Width.Value - 6) < 1e-9 and f1.Side == "left"
          and all(np.allclose(redone[n].positions, after_edit[n].positions, atol=1e-9)
                  for n in names))
    f3.ViewObject.Visibility = True
    shot("gui_08_redo", "Redo: the edit is back")

    # Moving the sketch line re-folds fold 1 and everything after it.
    doc.openTransaction("Move fold line")  # as the sketcher's edit mode does
    lines.movePoint(0, 1, FreeCAD.Vector(80, -250, 0))
    lines.movePoint(0, 2, FreeCAD.Vector(80, 250, 0))
    doc.commitTransaction()
    doc.recompute()
    check("sketch_moves_fold", abs(f1.Point.x - 80) < 1e-9 and all(is_valid(f) for f in
                                                                    (f1, f2, f3))
          and not same_mesh(api.layered_mesh(f3), redone[f3.Name]), f1.Point)
    doc.undo()
    doc.recompute()
    check("undo_sketch_move", abs(f1.Point.x - 100) < 1e-9 and np.allclose(
        api.layered_mesh(f3).positions, redone[f3.Name].positions, atol=1e-9), f1.Point)

    # Delete the last fold with FreeCAD's Delete command, undo and redo that.
    select(f3)
    FreeCADGui.runCommand("Std_Delete")
    wait(200)
    check("delete_fold", doc.getObject(names[2]) is None)
    doc.undo()
    f3 = doc.getObject(names[2])
    doc.recompute()
    check("undo_delete", f3 is not None and is_valid(f3) and np.allclose(
        api.layered_mesh(f3).positions, redone[names[2]].positions, atol=1e-9))
    doc.redo()
    check("redo_delete", doc.getObject(names[2]) is None)
    doc.undo()
    f3 = doc.getObject(names[2])
    doc.recompute()
    f3.ViewObject.Visibility = True
    final = meshes_of(doc, names)

    # What the panel did is on the console as API lines (what a macro records).
    text = console_text()
    results["console_tail"] = text[-3000:]
    check("macro_lines_recorded", "api.add_fold(" in text and "line=(" in text
          and ".Width = 6.0" in text and ".Side = 'left'" in text and ".Relax = True" in text
          and ".Sense = 'anticlockwise'" in text and ".LineSource = (" in text, text[-500:])

    # Save, close, reopen: identical meshes, no recompute, our view providers and colours.
    folder = tempfile.mkdtemp(prefix="airbagfold-workflow-")
    path = os.path.join(folder, "workflow.FCStd")
    doc.saveAs(path)
    FreeCAD.closeDocument(doc.Name)
    wait(100)
    doc = FreeCAD.openDocument(path)
    wait(300)
    reopened = meshes_of(doc, names)
    check("reopened_identical", all(same_mesh(reopened[n], final[n]) for n in names))
    check("reopened_femmesh_nodes", all(
        np.array_equal(np.array([tuple(doc.getObject(n).FemMesh.Nodes[i + 1])
                                 for i in range(final[n].n_nodes)]), final[n].positions)
        for n in names))
    check("reopened_without_recompute", all(
        "Touched" not in doc.getObject(n).State and "Invalid" not in doc.getObject(n).State
        for n in names), [doc.getObject(n).State for n in names])
    f1 = doc.getObject(names[0])
    check("reopened_line_source", f1.LineSource is not None
          and f1.LineSource[0].Name == "FoldLines", f1.LineSource)
    check("reopened_view_providers", all(isinstance(doc.getObject(n).ViewObject.Proxy,
                                                    view_providers.ViewProviderFold)
                                         for n in names))
    FreeCADGui.ActiveDocument.ActiveView.viewIsometric()
    FreeCADGui.ActiveDocument.ActiveView.fitAll()
    shot("gui_09_reopened", "Saved and reopened: the same meshes, node for node")
    check("reopened_panel_opens", _edit_and_cancel(doc, f1))
    FreeCAD.closeDocument(doc.Name)
    shutil.rmtree(folder, ignore_errors=True)

    # A document (saved by version 0.1, before LineSource) whose last fold fails.
    folder = tempfile.mkdtemp(prefix="airbagfold-failing-")
    path = os.path.join(folder, "fold_chain_v0_1.FCStd")
    shutil.copy(FIXTURE, path)
    doc = FreeCAD.openDocument(path)
    wait(300)
    good, bad = doc.getObject("Fold"), doc.getObject("Fold002")
    stored = meshes_of(doc, ["Fold", "Fold001"])
    # saved without the GUI: the GUI gives each object its view provider as it opens
    check("old_document_gets_view_providers", *freecad_gui.view_providers_of(doc, {
        "Bag": view_providers.ViewProviderBag, "BagMesh": view_providers.ViewProviderBagMesh,
        **{n: view_providers.ViewProviderFold for n in ("Fold", "Fold001", "Fold002")}}))
    check("old_document_gets_line_source", "LineSource" in good.PropertiesList
          and not good.LineSource)
    doc.recompute()
    wait(200)
    check("failing_fold_in_error", "Invalid" in bad.State
          and "Fold002" in bad.getStatusString(), (bad.State, bad.getStatusString()))
    check("failing_fold_error_icon", bad.ViewObject.Proxy.getIcon().endswith(
        "AirbagFold_FoldError.svg"))
    check("failing_fold_keeps_the_rest", all(is_valid(doc.getObject(n)) for n in
                                             ("Fold", "Fold001", "BagMesh"))
          and all(same_mesh(api.layered_mesh(doc.getObject(n)), stored[n]) for n in stored))
    doc.getObject("Fold001").ViewObject.Visibility = True
    FreeCADGui.Selection.clearSelection()
    FreeCADGui.Selection.addSelection(bad)
    combo_view().findChild(QtGui.QTabWidget).setCurrentIndex(0)
    FreeCADGui.ActiveDocument.ActiveView.viewIsometric()
    shot("gui_10_failing_fold", "A saved document whose last fold fails: the error mark on "
         "that fold, the folds before it intact")
    bad.ViewObject.Proxy.doubleClicked(bad.ViewObject)
    wait(300)
    panel = FoldTaskPanel.active
    check("panel_shows_error", panel is not None and "Fold002" in panel.status.text(),
          panel.status.text() if panel else None)
    shot("gui_11_failing_fold_panel", "Its task panel gives the reason; the line is drawn "
         "where it misses the bag")
    if panel is not None:
        ok_button("Cancel").click()
        wait(200)
    check("freecad_alive", FreeCADGui.getMainWindow().isVisible())
    FreeCAD.closeDocument(doc.Name)
    shutil.rmtree(folder, ignore_errors=True)
    results["folded_shot"] = folded


def _preview_in(view):
    from pivy import coin
    search = coin.SoSearchAction()
    search.setName("AirbagFoldLinePreview")
    search.setInterest(coin.SoSearchAction.ALL)
    search.apply(view.getSceneGraph())
    return search.getPaths().getLength() > 0


def _edit_and_cancel(doc, fold):
    from freecad.airbagfold.gui.fold_panel import FoldTaskPanel
    fold.ViewObject.Proxy.doubleClicked(fold.ViewObject)
    wait(200)
    panel = FoldTaskPanel.active
    if panel is None:
        return False
    ok_button("Cancel").click()
    wait(200)
    return FoldTaskPanel.active is None and "Touched" not in fold.State


session.start(run)
