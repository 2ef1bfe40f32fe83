"""Solver deck writers and the PNG pictures of a layered mesh (render.py). Pure Python and
numpy (matplotlib for the pictures): no FreeCAD import."""
