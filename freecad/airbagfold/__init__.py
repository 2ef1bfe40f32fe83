"""Airbag Fold: a FreeCAD workbench that folds flat airbags into FE meshes for crash solvers.

Layers, each importing only from those before it (tests/core/test_layers.py): core (pure
numpy), io (solver decks, pictures), meshing (Gmsh runs), adapters (FreeCAD shapes,
sketches, FEM meshes, FEM's Gmsh run for the BagMesh), features (App-side proxies), gui (commands,
panels, view providers; init_gui.py), then api.py and export.py (the console API, File >
Export) and batch (plans, the command line; selftest.py). This package file imports
neither FreeCAD nor Qt: ``freecad.airbagfold.core`` and ``freecad.airbagfold.io`` run in
plain Python.
"""
import os

__version__ = "0.1.0"

PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__))
RESOURCE_DIR = os.path.join(os.path.dirname(os.path.dirname(PACKAGE_DIR)), "resources")
ICON_DIR = os.path.join(RESOURCE_DIR, "icons")


def icon_path(name):
    """Path of the SVG icon ``resources/icons/<name>.svg``."""
    return os.path.join(ICON_DIR, name + ".svg")
