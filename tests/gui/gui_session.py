"""Driven inside the real FreeCAD GUI by test_gui.py: `freecad tests/gui/gui_session.py`.

Runs the workbench's commands as a user would (selection, runCommand, undo/redo), saves a
screenshot and writes every check's outcome to $AIRBAGFOLD_GUI_OUT/result.json, then quits.
"""
import os
import sys
import tempfile

import FreeCAD
import FreeCADGui
from PySide import QtGui

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # for freecad_gui
from freecad_gui import Session, screenshot, select  # noqa: E402

session = Session("tests/artifacts/gui")
OUT, results, check = session.out, session.results, session.check


def is_active(name):
    return bool(FreeCADGui.Command.get(name).isActive())


def image_stats(path):
    """Share of pixels that are not the white background, and of dark (edge-coloured) ones."""
    image = QtGui.QImage(path)
    w, h, step = image.width(), image.height(), 4
    colours, non_white, dark, n = set(), 0, 0, 0
    for y in range(0, h, step):
        for x in range(0, w, step):
            c = image.pixelColor(x, y)
            colours.add(c.rgb())
            non_white += c.lightness() < 250
            dark += c.lightness() < 80
            n += 1
    return {"width": w, "height": h, "colours": len(colours),
            "non_background": non_white / n, "dark": dark / n}


def run():
    from freecad.airbagfold import api
    from freecad.airbagfold.features.bag import Bag
    from freecad.airbagfold.gui import view_providers

    FreeCADGui.activateWorkbench("AirbagFoldWorkbench")
    check("workbench_active", FreeCADGui.activeWorkbench().name() == "AirbagFoldWorkbench",
          FreeCADGui.activeWorkbench().name())
    icons = [FreeCADGui.getWorkbench("AirbagFoldWorkbench").Icon] + [
        FreeCADGui.Command.get(c).getInfo()["pixmap"]
        for c in ("AirbagFold_BagFromSketch", "AirbagFold_MeshBag", "AirbagFold_Fold")]
    check("icons_exist", all(os.path.isfile(i) for i in icons), icons)
    listed = FreeCADGui.listCommands()
    check("commands_registered",
          all(c in listed for c in ("AirbagFold_BagFromSketch", "AirbagFold_MeshBag",
                                    "AirbagFold_Fold")))

    doc = FreeCAD.newDocument("GuiSession")
    check("undo_enabled", doc.UndoMode == 1, doc.UndoMode)
    sketch = api.disc_outline(300, doc=doc)
    doc.recompute()

    select()
    check("nothing_selected_inactive",
          not is_active("AirbagFold_BagFromSketch") and not is_active("AirbagFold_MeshBag"))
    select(sketch)
    check("bag_from_sketch_active", is_active("AirbagFold_BagFromSketch"))
    check("mesh_bag_inactive_on_sketch", not is_active("AirbagFold_MeshBag"))

    FreeCADGui.runCommand("AirbagFold_BagFromSketch")
    bags = [o for o in doc.Objects if isinstance(getattr(o, "Proxy", None), Bag)]
    if not check("bag_created", len(bags) == 1, [o.Name for o in doc.Objects]):
        return
    bag = bags[0]
    check("bag_valid", "Invalid" not in bag.State and not bag.Shape.isNull(), bag.State)
    check("bag_outline", bag.Outline == sketch and bag.BottomOutline is None)
    check("bag_view_provider", isinstance(bag.ViewObject.Proxy, view_providers.ViewProviderBag),
          bag.ViewObject.Proxy)
    check("bag_claims_sketch", bag.ViewObject.claimChildren() == [sketch])
    check("sketch_hidden", not sketch.ViewObject.Visibility)
    check("bag_selected_after_command", FreeCADGui.Selection.getSelection() == [bag])

    select(bag)
    check("bag_from_sketch_inactive_on_bag", not is_active("AirbagFold_BagFromSketch"))
    check("mesh_bag_active_on_bag", is_active("AirbagFold_MeshBag"))
    FreeCADGui.runCommand("AirbagFold_MeshBag")
    doc.recompute()
    meshes = [o for o in doc.Objects if o.isDerivedFrom("Fem::FemMeshObject")]
    if not check("mesh_created", len(meshes) == 1, [o.Name for o in doc.Objects]):
        return
    mesh = meshes[0]
    try:
        api.require_valid(mesh)
        report = api.report(mesh)
        check("mesh_valid", True, f"{report['nodes']} nodes, {report['elements']} elements")
        check("mesh_closed", report["closed"], report.get("boundary_edges"))
    except Exception as error:
        check("mesh_valid", False, error)
    vobj = mesh.ViewObject
    check("mesh_view_provider", isinstance(vobj.Proxy, view_providers.ViewProviderBagMesh),
          vobj.Proxy)
    check("mesh_icon", vobj.Proxy.getIcon().endswith("AirbagFold_BagMesh.svg"))
    check("mesh_display_mode", "Wireframe" in vobj.DisplayMode, vobj.DisplayMode)
    vobj.Visibility = False
    bag.ViewObject.Visibility = True
    vobj.Visibility = True
    check("showing_mesh_hides_bag", not bag.ViewObject.Visibility)
    check("mesh_visible_bag_hidden", vobj.Visibility and not bag.ViewObject.Visibility)
    check("mesh_claims_nothing", vobj.claimChildren() == [])

    # Double-click / setEdit must not open FEM's Gmsh task panel.
    FreeCADGui.ActiveDocument.setEdit(mesh.Name)
    QtGui.QApplication.processEvents()
    check("no_gmsh_task_panel", not FreeCADGui.Control.activeDialog()
          and FreeCADGui.ActiveDocument.getInEdit() is None)
    FreeCADGui.Control.closeDialog()

    # A failing command line rolls its transaction back and leaves the document as it was.
    from freecad.airbagfold.gui import commands
    count, objects = doc.UndoCount, len(doc.Objects)
    check("failed_command_rolled_back",
          commands.BagFromSketch().run(doc, ["api.add_bag(None)"]) is None
          and doc.UndoCount == count and len(doc.Objects) == objects
          and not doc.HasPendingTransaction, (doc.UndoCount, count))

    names = doc.UndoNames
    check("undo_steps", names[:2] == ["Mesh bag", "Bag from sketch"], names)
    mesh_name = mesh.Name
    doc.undo()
    check("undo_removes_mesh", doc.getObject(mesh_name) is None and bag.Name in
          [o.Name for o in doc.Objects])
    doc.redo()
    mesh = doc.getObject(mesh_name)
    check("redo_restores_mesh", mesh is not None and mesh.FemMesh.FaceCount > 0)
    doc.recompute()

    select()
    shot = screenshot(os.path.join(OUT, "meshed_bag.png"), "viewIsometric")
    stats = image_stats(shot) if os.path.isfile(shot) else {}
    results["screenshot"] = {"path": shot, **stats}
    check("screenshot", stats.get("non_background", 0) > 0.1 and stats.get("dark", 0) > 0.01,
          stats)

    # A fold from the console in the GUI: its view provider, and the mesh it covers hidden.
    fold = api.add_fold(mesh, (60, 0), (0, 1), width=4, side="right", sense="clockwise")
    doc.recompute()
    check("fold_valid", "Invalid" not in fold.State and fold.LayerCount == 4,
          (fold.State, fold.LayerCount))
    check("fold_view_provider", isinstance(fold.ViewObject.Proxy,
                                           view_providers.ViewProviderFold)
          and fold.ViewObject.Proxy.getIcon().endswith("AirbagFold_Fold.svg"))
    check("fold_hides_mesh", fold.ViewObject.Visibility and not mesh.ViewObject.Visibility)
    screenshot(os.path.join(OUT, "folded_bag.png"), "viewIsometric")

    # Two sketches: first the top Outline, then the BottomOutline.
    bottom = api.disc_outline(300, doc=doc, name="BottomOutline")
    doc.recompute()
    select(sketch, bottom)
    check("bag_from_two_sketches_active", is_active("AirbagFold_BagFromSketch"))
    FreeCADGui.runCommand("AirbagFold_BagFromSketch")
    bag2 = FreeCADGui.Selection.getSelection()
    check("bag_from_two_sketches", len(bag2) == 1 and bag2[0].Outline == sketch
          and bag2[0].BottomOutline == bottom and "Invalid" not in bag2[0].State)

    # View providers survive save and reopen (their module and class names are in the file).
    path = os.path.join(tempfile.mkdtemp(prefix="airbagfold-gui-"), "session.FCStd")
    bag_name, fold_name = bag.Name, fold.Name
    doc.saveAs(path)
    FreeCAD.closeDocument(doc.Name)
    doc = FreeCAD.openDocument(path)
    mesh, bag = doc.getObject(mesh_name), doc.getObject(bag_name)
    fold = doc.getObject(fold_name)
    check("reopened_view_providers",
          isinstance(bag.ViewObject.Proxy, view_providers.ViewProviderBag)
          and isinstance(mesh.ViewObject.Proxy, view_providers.ViewProviderBagMesh),
          (bag.ViewObject.Proxy, mesh.ViewObject.Proxy))
    check("reopened_visibility", fold.ViewObject.Visibility and not mesh.ViewObject.Visibility
          and not bag.ViewObject.Visibility)


session.start(run)
