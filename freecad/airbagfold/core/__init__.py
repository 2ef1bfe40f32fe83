"""Pure-numpy core: mesh model, topology, geometry, quality. Imports neither FreeCAD nor Qt."""
