# Old-style Mod entry point: FreeCAD executes this file at start-up. All code lives in the
# package freecad/airbagfold; this only registers the self-test for `freecadcmd -t`.
import FreeCAD

FreeCAD.__unit_test__ += ["freecad.airbagfold.selftest"]
