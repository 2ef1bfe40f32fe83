"""Half-edge topology checks through OpenMesh: what counting edges cannot see.

A mesh can have every edge shared by two elements and still be pinched at a vertex (two
fans of elements meeting at one node); OpenMesh's half-edge structure detects such
non-manifold vertices, and refuses faces that would make an edge complex.
"""
import numpy as np


def _openmesh():
    try:
        import openmesh
    except ImportError as exc:  # set-up installs it into FreeCAD's AdditionalPythonPackages
        raise ImportError("OpenMesh is not installed for this Python; run 'make setup'") from exc
    return openmesh


def to_polymesh(mesh):
    """An openmesh.PolyMesh of the layered mesh (triangles and quads)."""
    om = _openmesh()
    return om.PolyMesh(mesh.positions, mesh.elements)


def manifold_report(mesh):
    """Elements OpenMesh could not insert (complex edges) and non-manifold vertices."""
    poly = to_polymesh(mesh)
    nonmanifold = int(sum(1 for v in poly.vertices() if not poly.is_manifold(v)))
    return {"rejected_elements": int(mesh.n_elements - poly.n_faces()),
            "nonmanifold_vertices": nonmanifold}
