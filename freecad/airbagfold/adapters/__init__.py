"""FreeCAD adapters: the bag's Part shape, outline sketches, FEM meshes to and from layered
meshes, and FreeCAD as a library for plain Python (they import FreeCAD, never FreeCADGui)."""
