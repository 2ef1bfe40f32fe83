"""Solver deck writers. Pure Python and numpy: no FreeCAD import."""
