"""From a mesher's panel meshes to the closed layered mesh of a flat bag.

Gmsh meshes the bag's closed shell; its panels are kept, oriented outwards (bottom -Z,
top +Z), and its rim mesh is replaced by a structured strip between the two panel
boundary loops: a rim only a gap high would otherwise come out as Gmsh's slivers.  The
strip pairs the loops by arc length, so identical outlines give one row of quads.
"""
import numpy as np

from .errors import AirbagFoldError
from .geometry import element_vector_areas
from .layered_mesh import (KIND_FLAT, KIND_RIM, PART_BOTTOM, PART_RIM, PART_TOP,
                           LayeredMesh)
from .topology import (boundary_loops, duplicate_node_pairs, edge_use_report, flip_elements,
                       inconsistent_edge_count, used_nodes_mask)


def classify_panels(positions, elements, gap, tolerance):
    """Part of each element by height: bottom (z = 0), top (z = gap), else rim (0)."""
    z = positions[:, 2][np.where(elements < 0, elements[:, :1], elements)]
    bottom = np.all(np.abs(z) <= tolerance, axis=1)
    top = np.all(np.abs(z - gap) <= tolerance, axis=1)
    part = np.zeros(len(elements), dtype=np.int8)
    part[bottom] = PART_BOTTOM
    part[top] = PART_TOP
    return part


def _single_loop(elements, n_nodes, name):
    try:
        loops = boundary_loops(elements, n_nodes)
    except ValueError as exc:
        raise AirbagFoldError(f"the {name} mesh has a broken boundary: {exc}") from None
    if len(loops) != 1:
        raise AirbagFoldError(
            f"the {name} mesh has {len(loops)} boundary loops, expected 1 "
            "(openings in a panel are not supported)")
    return loops[0]


def _arc_parameters(points):
    """Normalised arc length at each loop point, starting at 0 (closed loop)."""
    seg = np.linalg.norm(np.roll(points, -1, axis=0) - points, axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)[:-1]])
    return s / seg.sum(), seg / seg.sum()


def _rungs(bottom_loop, top_loop, positions):
    """Pairs (bottom node, top node) walked along both loops; consecutive rungs share a
    node (a triangle) or advance on both loops (a quad)."""
    pb, pt = positions[bottom_loop], positions[top_loop]
    start = int(np.argmin(np.linalg.norm(pt[:, :2] - pb[0, :2], axis=1)))
    top_loop = np.roll(top_loop, -start)
    pt = np.roll(pt, -start, axis=0)
    sb, db = _arc_parameters(pb)
    st, dt = _arc_parameters(pt)
    nb, nt = len(bottom_loop), len(top_loop)
    sb = np.append(sb, 1.0)
    st = np.append(st, 1.0)
    i = j = 0
    rungs = [(0, 0)]
    while i < nb or j < nt:
        if i < nb and j < nt:
            tol = 0.5 * min(db[i], dt[j])
            if abs(sb[i + 1] - st[j + 1]) < tol:
                i, j = i + 1, j + 1
            elif sb[i + 1] < st[j + 1]:
                i += 1
            else:
                j += 1
        elif i < nb:
            i += 1
        else:
            j += 1
        rungs.append((i % nb, j % nt))
    return [(bottom_loop[a], top_loop[b]) for a, b in rungs]


def rim_strip(positions, bottom_loop, top_loop, size):
    """Nodes and elements of the rim strip between two loops that run the same way.

    Returns (new node positions, elements) with new nodes numbered after the given ones.
    Rows across the strip: enough that no row is wider than the element size.
    """
    rungs = _rungs(bottom_loop, top_loop, positions)
    width = max(np.linalg.norm(positions[a] - positions[b]) for a, b in rungs)
    rows = max(1, int(np.ceil(width / size - 1e-9)))
    n = len(positions)
    new_points = []
    rung_nodes = {}

    def nodes_of(rung):
        if rung not in rung_nodes:
            a, b = rung
            ids = [a]
            for k in range(1, rows):
                new_points.append(positions[a] + (positions[b] - positions[a]) * (k / rows))
                ids.append(n + len(new_points) - 1)
            ids.append(b)
            rung_nodes[rung] = ids
        return rung_nodes[rung]

    elements = []
    for r in range(len(rungs) - 1):
        p, q = nodes_of(rungs[r]), nodes_of(rungs[r + 1])
        for k in range(rows):
            if p[k] == q[k]:
                elements.append((p[k], p[k + 1], q[k + 1], -1))
            elif p[k + 1] == q[k + 1]:
                elements.append((q[k], p[k], p[k + 1], -1))
            else:
                elements.append((q[k], p[k], p[k + 1], q[k + 1]))
    points = np.array(new_points, dtype=np.float64).reshape(-1, 3)
    return points, np.array(elements, dtype=np.int64).reshape(-1, 4)


def split_quads(positions, elements):
    """Split each quad into two triangles along its shorter diagonal."""
    quad = elements[:, 3] >= 0
    q = elements[quad]
    d02 = np.linalg.norm(positions[q[:, 0]] - positions[q[:, 2]], axis=1)
    d13 = np.linalg.norm(positions[q[:, 1]] - positions[q[:, 3]], axis=1)
    use02 = d02 <= d13
    t1 = np.where(use02[:, None], q[:, [0, 1, 2]], q[:, [0, 1, 3]])
    t2 = np.where(use02[:, None], q[:, [0, 2, 3]], q[:, [1, 2, 3]])
    tris = np.concatenate([elements[~quad][:, :3], t1, t2])
    return np.concatenate([tris, -np.ones((len(tris), 1), dtype=np.int64)], axis=1)


def assemble_bag(positions, elements, gap, size, triangles_only=False):
    """The closed layered mesh of a flat bag from a mesher's mesh of its shell.

    positions (n, 3) and elements (m, 4, -1 for triangles) as the mesher gave them; the
    bottom panel must lie at z = 0 and the top at z = gap.
    """
    positions = np.asarray(positions, dtype=np.float64)
    elements = np.asarray(elements, dtype=np.int64)
    tol = 1e-6 * max(gap, 1e-3)
    part = classify_panels(positions, elements, gap, tol)
    keep = part != 0
    elements, part = elements[keep], part[keep]
    if not np.any(part == PART_BOTTOM) or not np.any(part == PART_TOP):
        raise AirbagFoldError("the mesher returned no elements for one of the panels")

    # drop the mesher's rim-only nodes and renumber
    used = used_nodes_mask(elements, len(positions))
    renumber = -np.ones(len(positions), dtype=np.int64)
    renumber[used] = np.arange(np.count_nonzero(used))
    positions = positions[used]
    elements = np.where(elements >= 0, renumber[np.maximum(elements, 0)], -1)

    # outward normals: bottom panel faces -Z, top panel +Z
    nz = element_vector_areas(positions, elements)[:, 2]
    flip = ((part == PART_BOTTOM) & (nz > 0)) | ((part == PART_TOP) & (nz < 0))
    elements = flip_elements(elements, flip)

    n = len(positions)
    bottom_loop = _single_loop(elements[part == PART_BOTTOM], n, "bottom panel")
    top_loop = _single_loop(elements[part == PART_TOP], n, "top panel")
    # The bottom panel faces down, so its boundary half-edges run clockwise seen from
    # above; the top panel's run anticlockwise: reverse it so both loops run alike.
    top_loop = top_loop[::-1]
    rim_points, rim_elements = rim_strip(positions, bottom_loop, top_loop, size)
    positions = np.concatenate([positions, rim_points])
    if triangles_only:
        rim_elements = split_quads(positions, rim_elements)
    elements = np.concatenate([elements, rim_elements])
    part = np.concatenate([part, np.full(len(rim_elements), PART_RIM, dtype=np.int8)])
    kind = np.where(part == PART_RIM, KIND_RIM, KIND_FLAT).astype(np.int8)
    mesh = LayeredMesh(positions, positions.copy(), elements, part, kind)
    check_closed_bag(mesh, tolerance=1e-3 * min(gap, size))
    return mesh


def check_closed_bag(mesh, tolerance):
    """Raise unless the mesh is closed, consistently oriented and free of duplicate nodes."""
    edges = edge_use_report(mesh.elements, mesh.n_nodes)
    if edges["boundary_edges"] or edges["nonmanifold_edges"]:
        raise AirbagFoldError(
            f"the bag mesh is not closed: {edges['boundary_edges']} open edges, "
            f"{edges['nonmanifold_edges']} edges shared by more than two elements")
    flips = inconsistent_edge_count(mesh.elements, mesh.n_nodes)
    if flips:
        raise AirbagFoldError(f"the bag mesh is not consistently oriented ({flips} edges)")
    dups = duplicate_node_pairs(mesh.positions, tolerance)
    if len(dups):
        raise AirbagFoldError(f"the bag mesh has {len(dups)} pairs of duplicate nodes")
