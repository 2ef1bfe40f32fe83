"""Reading a bag mesh from a file, in the format named or told by the extension:
LS-DYNA keyword and Abaqus input by our readers (lsdyna_reader.py, abaqus_reader.py),
Nastran bulk data and the neutral formats (VTK, Gmsh, MED, ...) through meshio.

Through meshio, ids come from Nastran's GRID and element ids, or from the point and cell
data `node_id`, `element_id` (as our VTK export writes them), else by order from 1; parts
from Nastran's property ids, or the cell data `part_id`, `gmsh:physical` or `medit:ref`,
else from the cell sets, else part 1.
"""
import os

import meshio
import numpy as np

from ..core.errors import AirbagFoldError
from .abaqus_reader import read_abaqus
from .deck_cards import Collected, imported_mesh
from .lsdyna_reader import read_keyword

# format name -> (description, file extensions); "meshio:<name>" reads any meshio format
IMPORT_FORMATS = {
    "k": ("LS-DYNA keyword", (".k", ".key", ".dyn")),
    "inp": ("Abaqus input", (".inp",)),
    "bdf": ("Nastran bulk data", (".bdf", ".nas", ".fem")),
    "vtu": ("VTK unstructured grid", (".vtu",)),
    "vtk": ("VTK legacy", (".vtk",)),
    "msh": ("Gmsh", (".msh",)),
    "med": ("MED (Salome, FreeCAD FEM)", (".med",)),
}
MESHIO_NAMES = {"bdf": "nastran", "vtu": "vtu", "vtk": "vtk", "msh": "gmsh", "med": "med"}
PART_DATA = ("nastran:ref", "part_id", "gmsh:physical", "medit:ref")
IMPORT_FILTERS = [f"{description} ({' '.join('*' + e for e in extensions)})"
                  for description, extensions in IMPORT_FORMATS.values()]


def import_format_of(path, format=None):
    """The import format name for `path`: `format` if given, else by the extension."""
    if format is not None:
        name = str(format).lower().lstrip(".")
        if name not in IMPORT_FORMATS:
            raise AirbagFoldError(f"import format {format!r} is not one of "
                                  f"{', '.join(IMPORT_FORMATS)}")
        return name
    ext = os.path.splitext(str(path))[1].lower()
    for name, (_, extensions) in IMPORT_FORMATS.items():
        if ext in extensions:
            return name
    known = ", ".join(e for _, exts in IMPORT_FORMATS.values() for e in exts)
    raise AirbagFoldError(f"cannot tell the mesh format of {os.path.basename(str(path))!r} "
                          f"(extension {ext or 'missing'}; known: {known}); name it with "
                          "format=")


def read_mesh(path, format=None):
    """The ImportedMesh (core/imported_bag.py) in the file at `path`."""
    if not isinstance(path, (str, os.PathLike)) or not str(path).strip():
        raise AirbagFoldError(f"path must be a file name, got {path!r}")
    path = os.fspath(path)
    name = import_format_of(path, format)
    if not os.path.isfile(path):
        raise AirbagFoldError(f"mesh file {path!r} not found")
    if name == "k":
        return read_keyword(path)
    if name == "inp":
        return read_abaqus(path)
    return _read_meshio(path, MESHIO_NAMES[name])


def _cell_values(mesh, block, key, count):
    values = mesh.cell_data.get(key)
    if values is None or values[block] is None or len(values[block]) != count:
        return None
    return np.asarray(values[block]).reshape(count, -1)[:, 0].astype(np.int64)


def _read_meshio(path, file_format):
    try:
        mesh = meshio.read(path, file_format=file_format)
    except Exception as exc:  # meshio raises its own, ValueError, KeyError, ...: name them
        raise AirbagFoldError(f"{os.path.basename(path)}: cannot read as {file_format} "
                              f"(meshio: {type(exc).__name__}: {exc})") from None
    n = len(mesh.points)
    node_ids = np.asarray(getattr(mesh, "points_id", None) if hasattr(mesh, "points_id")
                          else mesh.point_data.get("node_id", np.arange(1, n + 1)))
    found = Collected(path, node_ids.astype(np.int64).tolist(),
                      np.asarray(mesh.points, dtype=np.float64).reshape(n, -1)[:, :3].tolist(),
                      [], [], [], {})
    cells_id = getattr(mesh, "cells_id", None)
    sets = {name: blocks for name, blocks in getattr(mesh, "cell_sets", {}).items()}
    next_id = 1
    for b, block in enumerate(mesh.cells):
        if block.type not in ("triangle", "quad"):
            continue
        data = np.asarray(block.data, dtype=np.int64)
        count = len(data)
        if cells_id is not None:
            eids = np.asarray(cells_id[b], dtype=np.int64)
        else:
            eids = _cell_values(mesh, b, "element_id", count)
            if eids is None:
                eids = np.arange(next_id, next_id + count)
        next_id = int(max(next_id, eids.max() + 1))
        parts = next((p for p in (_cell_values(mesh, b, key, count) for key in PART_DATA)
                      if p is not None), None)
        if parts is None:
            parts = np.ones(count, dtype=np.int64)
            for k, (set_name, blocks) in enumerate(sets.items(), start=1):
                if b < len(blocks) and blocks[b] is not None and len(blocks[b]):
                    parts[np.asarray(blocks[b], dtype=np.int64)] = k
                    found.part_names.setdefault(k, set_name)
        node_of = node_ids[data]
        if data.shape[1] == 3:
            node_of = np.concatenate([node_of, np.zeros((count, 1), dtype=np.int64)], axis=1)
        found.element_ids += eids.tolist()
        found.element_parts += parts.tolist()
        found.element_nodes += node_of.tolist()
    return imported_mesh(found)
