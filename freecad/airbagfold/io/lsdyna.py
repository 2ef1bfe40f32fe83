"""LS-DYNA keyword deck of a layered mesh: nodes, shells, parts and reference geometry.

Standard fixed-width fields: *NODE and *AIRBAG_REFERENCE_GEOMETRY as I8, 3E16, 2F8;
*ELEMENT_SHELL as I8 x 6 (a triangle repeats n3 as n4); *PART as A70 then I10 fields.
Ids are 1-based in mesh order, so node i of the mesh is id i + 1 (plus an offset).
"""
import numpy as np

from ..core.errors import AirbagFoldError
from ..core.layered_mesh import PART_NAMES
from .atomic import atomic_write

PART_IDS = {code: code for code in PART_NAMES}   # part code -> *PART id


def _real16(values):
    """Format floats in 16-character fields, keeping 9 significant digits."""
    out = []
    for v in values:
        text = f"{v:16.9g}"
        if len(text) > 16:                      # e.g. 1e+100: no fixed-width form exists
            raise AirbagFoldError(f"value {v!r} does not fit a 16-character LS-DYNA field")
        out.append(text)
    return out


def _check_id(value, width, what):
    if value >= 10 ** width:
        raise AirbagFoldError(
            f"{what} id {value} does not fit the {width}-character LS-DYNA field")


def _node_lines(ids, xyz):
    lines = []
    for nid, (x, y, z) in zip(ids, xyz):
        fx, fy, fz = _real16((x, y, z))
        lines.append(f"{nid:8d}{fx}{fy}{fz}       0       0")
    return lines


def keyword_deck(mesh, title="Airbag Fold bag", node_offset=0, element_offset=0):
    """The deck as a string."""
    n, m = mesh.n_nodes, mesh.n_elements
    node_ids = np.arange(1, n + 1) + node_offset
    elem_ids = np.arange(1, m + 1) + element_offset
    if n:
        _check_id(int(node_ids[-1]), 8, "node")
    if m:
        _check_id(int(elem_ids[-1]), 8, "element")
    conn = mesh.elements.copy()
    tri = conn[:, 3] < 0
    conn[tri, 3] = conn[tri, 2]
    conn = conn + 1 + node_offset

    out = ["*KEYWORD", "*TITLE", title[:80]]
    for code, name in PART_NAMES.items():
        out += ["*PART", "$# title", name,
                "$#     pid     secid       mid     eosid      hgid      grav    adpopt      tmid",
                f"{PART_IDS[code]:10d}{1:10d}{1:10d}{0:10d}{0:10d}{0:10d}{0:10d}{0:10d}"]
    out += ["*NODE", "$#   nid               x               y               z      tc      rc"]
    out += _node_lines(node_ids, mesh.positions)
    out += ["*ELEMENT_SHELL", "$#   eid     pid      n1      n2      n3      n4"]
    pids = np.vectorize(PART_IDS.get)(mesh.part) if m else np.zeros(0, dtype=int)
    out += [f"{e:8d}{p:8d}{a:8d}{b:8d}{c:8d}{d:8d}"
            for e, p, (a, b, c, d) in zip(elem_ids, pids, conn)]
    out += ["*AIRBAG_REFERENCE_GEOMETRY",
            "$#   nid               x               y               z"]
    out += [line[:56] for line in _node_lines(node_ids, mesh.reference)]
    out += ["*END"]
    return "\n".join(out) + "\n"


def write_keyword(mesh, path, **options):
    """Write the deck to `path` atomically (no half-written file on failure)."""
    text = keyword_deck(mesh, **options)
    with atomic_write(path) as handle:
        handle.write(text)
    return path
