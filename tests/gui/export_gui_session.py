"""Driven inside the real FreeCAD GUI by test_export_gui.py: the "Export for solver" command
with its file dialog filled in as a user would, and File > Export through FreeCAD's own
dispatch.  Writes every check's outcome to $AIRBAGFOLD_GUI_OUT/result.json, then quits."""
import os
import sys

import FreeCAD
import FreeCADGui
from PySide import QtCore, QtGui

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # for freecad_gui
from freecad_gui import REPO, Session, select  # noqa: E402

COMMAND = "AirbagFold_ExportForSolver"
session = Session("tests/artifacts/gui_export")
OUT, results, check = session.out, session.results, session.check


def is_active():
    return bool(FreeCADGui.Command.get(COMMAND).isActive())


def answer_dialog(action, seen):
    """Poll for the modal file dialog and `action` it (fill in and accept, or cancel)."""
    tries = [0]

    def poll():
        dialog = QtGui.QApplication.activeModalWidget()
        if isinstance(dialog, QtGui.QFileDialog):
            seen.append({"title": dialog.windowTitle(), "filters": dialog.nameFilters()})
            action(dialog)
            return
        tries[0] += 1
        if tries[0] < 100:
            QtCore.QTimer.singleShot(100, poll)

    QtCore.QTimer.singleShot(100, poll)


def run_export(path=None, name_filter=None, command=COMMAND):
    """Run `command`; its file dialog gets `path` typed into the file name box, as a user
    would (None: cancel). Returns what the dialog showed."""
    seen = []

    def fill(dialog):
        if path is None:
            dialog.reject()
            return
        if name_filter:
            dialog.selectNameFilter(name_filter)
        dialog.setDirectory(os.path.dirname(path))
        box = dialog.findChild(QtGui.QLineEdit, "fileNameEdit")
        box.setText(os.path.basename(path))
        dialog.accept()

    answer_dialog(fill, seen)
    FreeCADGui.runCommand(command)
    QtGui.QApplication.processEvents()
    return seen


def run():
    from freecad.airbagfold import api
    sys.path += [os.path.join(REPO, "tests", "io"), os.path.join(REPO, ".deps", "test")]
    from solver_readers import READERS

    FreeCADGui.activateWorkbench("AirbagFoldWorkbench")
    check("command_registered", COMMAND in FreeCADGui.listCommands())
    info = FreeCADGui.Command.get(COMMAND).getInfo()
    check("command_icon", os.path.isfile(info["pixmap"]), info["pixmap"])
    check("command_text", info["menuText"] == "Export for solver", info["menuText"])

    doc = FreeCAD.newDocument("ExportSession")
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(240, doc=doc)), size=20)
    fold = api.add_fold(mesh, (50, 0), (0, 1), width=4, side="right", sense="clockwise")
    doc.recompute()
    bag = doc.getObject("Bag")
    check("fold_valid", "Invalid" not in fold.State, fold.State)

    select()
    check("inactive_without_selection", not is_active())
    select(bag)
    check("inactive_on_a_bag", not is_active())
    select(mesh)
    check("active_on_a_bag_mesh", is_active())
    select(fold)
    check("active_on_a_fold", is_active())

    folder = os.path.join(OUT, "decks")
    os.makedirs(folder, exist_ok=True)
    undo_count = doc.UndoCount

    # 1. The fold, written as a Radioss starter deck: the format from the extension.
    target = os.path.join(folder, "driver_bag.rad")
    seen = run_export(target)
    check("dialog_shown", seen and seen[0]["title"] == "Export for solver", seen)
    check("dialog_lists_every_format",
          seen and all(any(ext in f for f in seen[0]["filters"])
                       for ext in ("*.k", "*.pc", "*.rad", "*.inp", "*.bdf", "*.vtu")),
          seen and seen[0]["filters"])
    layered = api.layered_mesh(fold)
    if check("radioss_written", os.path.isfile(target), os.listdir(folder)):
        deck = READERS["rad"](target)
        got = [deck.nodes.get(i + 1) for i in range(layered.n_nodes)]
        ok = (len(deck.nodes) == layered.n_nodes and len(deck.elements) == layered.n_elements
              and all(g is not None and max(abs(a - b) for a, b in zip(g, p)) < 1e-6
                      for g, p in zip(got, layered.positions.tolist())))
        check("radioss_deck_is_the_fold", ok, (len(deck.nodes), layered.n_nodes))
        check("radioss_has_reference", len(deck.reference) == layered.n_nodes)
        check("title_is_the_label", deck.extra["run_name"] == fold.Label, deck.extra["run_name"])

    # 2. A name without extension takes the chosen filter's: PAM-CRASH.
    pam_filter = [f for f in (seen[0]["filters"] if seen else []) if "*.pc" in f]
    run_export(os.path.join(folder, "no_extension"), pam_filter[0] if pam_filter else None)
    target = os.path.join(folder, "no_extension.pc")
    check("extension_from_filter", os.path.isfile(target), os.listdir(folder))
    if os.path.isfile(target):
        check("pamcrash_deck_is_the_fold",
              len(READERS["pc"](target).elements) == layered.n_elements)

    # 3. The flat BagMesh, as VTK.
    select(mesh)
    target = os.path.join(folder, "flat.vtu")
    run_export(target)
    if check("vtu_written", os.path.isfile(target), os.listdir(folder)):
        check("vtu_is_the_flat_mesh",
              len(READERS["vtu"](target).nodes) == api.layered_mesh(mesh).n_nodes)

    # 4. Cancel writes nothing.
    before = sorted(os.listdir(folder))
    run_export(None)
    check("cancel_writes_nothing", sorted(os.listdir(folder)) == before, os.listdir(folder))

    # 5. File > Export (Std_Export): FreeCAD picks the exporter registered for the filter.
    select(fold)
    target = os.path.join(folder, "file_export.k")
    seen = run_export(target, "Airbag Fold LS-DYNA keyword (*.k *.key *.dyn)", "Std_Export")
    check("file_export_lists_the_formats",
          seen and sum("Airbag Fold" in f for f in seen[0]["filters"]) == 6,
          seen and [f for f in seen[0]["filters"] if "Airbag" in f])
    if check("file_export_written", os.path.isfile(target), os.listdir(folder)):
        deck = READERS["k"](target)
        check("file_export_is_the_fold", len(deck.nodes) == layered.n_nodes
              and len(deck.reference) == layered.n_nodes)

    check("no_undo_step", doc.UndoCount == undo_count, (doc.UndoCount, undo_count))
    check("no_temporary_files", not [f for f in os.listdir(folder) if f.endswith(".part")],
          os.listdir(folder))


session.start(run)
