"""VTK XML unstructured grid (.vtu, ASCII) of a layered mesh, for viewing (ParaView).

Points are the folded positions; point data carry the node ids and the reference
(unfolded) positions, cell data the element ids, part ids and element kinds.
"""
from xml.sax.saxutils import escape

import numpy as np

from .atomic import write_text
from .fields import floats, ints
from .numbering import number

VTK_TRIANGLE, VTK_QUAD = 5, 9
REAL = "%.15g"
PER_LINE = 12


def _data(values, fmt, name=None, components=1, vtk_type="Float64"):
    values = np.asarray(values).ravel()
    name_attr = f' Name="{name}"' if name else ""
    head = (f'<DataArray type="{vtk_type}"{name_attr} NumberOfComponents="{components}" '
            f'format="ascii">')
    objects = values.astype(object).tolist()
    lines = []
    for k in range(0, len(objects), PER_LINE):
        chunk = objects[k:k + PER_LINE]
        lines.append(" ".join([fmt] * len(chunk)) % tuple(chunk))
    return [head] + lines + ["</DataArray>"]


def deck_text(numbered, kind):
    o = numbered.options
    tri = numbered.is_triangle
    local = numbered.local
    sizes = np.where(tri, 3, 4)
    conn = local[np.arange(4)[None, :] < sizes[:, None]]     # row by row, 3 or 4 nodes
    offsets = np.cumsum(sizes)
    types = np.where(tri, VTK_TRIANGLE, VTK_QUAD)
    title = escape(o.title).replace("--", "- -")
    out = ['<?xml version="1.0"?>',
           f"<!-- {title}; Airbag Fold mesh, units {', '.join(o.units)} -->",
           '<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian">',
           "<UnstructuredGrid>",
           f'<Piece NumberOfPoints="{numbered.n_nodes}" NumberOfCells="{numbered.n_elements}">',
           "<Points>"]
    out += _data(floats(numbered.positions), REAL, "positions", 3)
    out += ["</Points>", "<Cells>"]
    out += _data(ints(conn), "%d", "connectivity", vtk_type="Int64")
    out += _data(ints(offsets), "%d", "offsets", vtk_type="Int64")
    out += _data(ints(types), "%d", "types", vtk_type="UInt8")
    out += ["</Cells>", '<PointData Vectors="reference">']
    out += _data(floats(numbered.reference), REAL, "reference", 3)
    out += _data(ints(numbered.node_ids), "%d", "node_id", vtk_type="Int64")
    out += ["</PointData>", '<CellData Scalars="part_id">']
    out += _data(ints(numbered.element_ids), "%d", "element_id", vtk_type="Int64")
    out += _data(ints(numbered.part_ids), "%d", "part_id", vtk_type="Int64")
    out += _data(ints(kind), "%d", "kind", vtk_type="Int64")
    out += ["</CellData>", "</Piece>", "</UnstructuredGrid>", "</VTKFile>"]
    return "\n".join(out) + "\n"


def write(mesh, path, options):
    return write_text(path, deck_text(number(mesh, options), mesh.kind))
