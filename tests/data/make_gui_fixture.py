"""Writes gui_chain_v0_1.FCStd, the saved-document fixture with view providers: run from the
repository root inside the GUI, `xvfb-run -a freecad tests/data/make_gui_fixture.py`.

    gui_chain_v0_1.FCStd: a 200 mm disc, 20 mm quads, one Fold (x = 40, right, clockwise),
    a Coarsen of it and a Check of the Coarsen; saved by version 0.1.0 in the GUI, so its
    GuiDocument.xml names the view-provider classes where that version kept them
    (gui.view_providers, gui.coarsen_check_commands). Kept as written then: the tests open
    it to show that documents naming the old module paths still get their view providers.
"""
import os

import FreeCAD
import FreeCADGui
from PySide import QtCore

OUT = os.path.join(os.getcwd(), "tests", "data", "gui_chain_v0_1.FCStd")


def main():
    from freecad.airbagfold import api
    try:
        doc = FreeCAD.newDocument("gui_chain_v0_1")
        mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(200, doc=doc)), size=20)
        fold = api.add_fold(mesh, (40, 0), (0, 1), width=4, side="right", sense="clockwise")
        api.add_check(api.add_coarsen(fold))
        doc.recompute()
        doc.saveAs(OUT)
        FreeCAD.closeDocument(doc.Name)
    finally:
        FreeCADGui.getMainWindow().close()
        QtCore.QTimer.singleShot(0, QtCore.QCoreApplication.quit)


QtCore.QTimer.singleShot(0, main)
