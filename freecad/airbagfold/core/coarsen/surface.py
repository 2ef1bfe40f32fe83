"""The input nodes a coarsening keeps the surface near.  Every input node that is no
longer a node of the mesh at its input position (merged away, or moved) is held by an
element (WorkingMesh.holder).  A change (a merge, a flip, a move) is kept only where the
input position of every node held by the elements it replaces, and of the node it
removes or moves, lies within the tolerance of the elements it makes; the nearest of
those then holds it.  So the coarse surface stays within the tolerance of every input
node however many changes follow one another there (a bound added up over the changes
would forbid the second of two merges that each move the surface by 0.03 mm in
different places).
"""
from dataclasses import dataclass

import numpy as np

from ..intersect import closest_points_on_triangles
from ..topology import stable_argsort
from .elements import NodeStars, touching

PART_APART = 1e6                # mm, the parts' references kept apart in a search
NEAREST_TRIANGLES = 8           # an input node the re-mesh removed is held by one of these


@dataclass(frozen=True)
class HeldPoints:
    """Input nodes to keep near the new elements of candidate changes."""
    node: np.ndarray            # the input node
    candidate: np.ndarray       # its candidate (sorted)


def held_points(holder, n_elements, rows_element, rows_candidate, extra_node,
                extra_candidate):
    """The nodes held by the elements of rows (rows_element, with the candidate of each
    row) and the nodes `extra_node` (the removed or moved node of each candidate), as
    HeldPoints sorted by candidate."""
    held = np.flatnonzero(holder >= 0)
    by = holder[held]
    order = stable_argsort(by)
    held, by = held[order], by[order]
    start = np.searchsorted(by, np.arange(n_elements + 1))
    count = start[rows_element + 1] - start[rows_element]
    cand = np.repeat(rows_candidate, count)
    offset = np.arange(len(cand)) - np.repeat(np.cumsum(count) - count, count)
    node = held[np.repeat(start[rows_element], count) + offset]
    node = np.concatenate([node, extra_node])
    cand = np.concatenate([cand, extra_candidate])
    order = np.argsort(cand, kind="stable")
    return HeldPoints(node[order], cand[order])


@dataclass(frozen=True)
class Nearness:
    """The held points against their candidate's new elements."""
    worst: np.ndarray           # per candidate, the largest distance (0 without points)
    row: np.ndarray             # per point, the row (of the new elements) nearest to it


def nearness(pos, origin, new_el, row_candidate, points, n_cand):
    """Per candidate the largest distance of its points' input positions (origin) from
    its new elements (new_el, with the candidate of each row), and per point its nearest
    row; inf for a candidate with points but no new element."""
    worst = np.zeros(n_cand)
    row = np.full(len(points.node), -1, dtype=np.int64)
    if not len(points.node):
        return Nearness(worst, row)
    quad = new_el[:, 3] >= 0
    tris = np.concatenate([new_el[:, :3], new_el[quad][:, [0, 2, 3]]])
    tri_row = np.concatenate([np.arange(len(new_el)), np.flatnonzero(quad)])
    owner = np.concatenate([row_candidate, row_candidate[quad]])
    order = np.argsort(owner, kind="stable")
    tris, tri_row, owner = tris[order], tri_row[order], owner[order]
    start = np.searchsorted(owner, np.arange(n_cand + 1))
    count = (start[1:] - start[:-1])[points.candidate]
    worst[np.unique(points.candidate[count == 0])] = np.inf
    point = np.repeat(np.arange(len(points.node)), count)
    offset = np.arange(len(point)) - np.repeat(np.cumsum(count) - count, count)
    tri = np.repeat(start[:-1][points.candidate], count) + offset
    x = origin[points.node[point]].T
    q, _ = closest_points_on_triangles(x, pos[tris[tri]].transpose(1, 2, 0))
    dist = np.linalg.norm(q - x, axis=0)
    # per point its least distance and that triangle's row
    by = np.lexsort((dist, point))
    first = by[np.flatnonzero(np.concatenate([[True], point[by][1:] != point[by][:-1]]))]
    row[point[first]] = tri_row[tri[first]]
    least = np.full(len(points.node), np.inf)
    least[point[first]] = dist[first]
    has = row >= 0
    np.maximum.at(worst, points.candidate[has], least[has])
    return Nearness(worst, row)


def renumbered(holder, keep):
    """The holders after the elements are compacted to `keep`."""
    new = np.cumsum(keep) - 1
    ok = holder >= 0
    out = holder.copy()
    out[ok] = np.where(keep[holder[ok]], new[holder[ok]], -1)
    return out


def held_where_moved(work, moved):
    """The holders with every moved node not yet held held by the element at it nearest
    to its input position."""
    nodes = np.flatnonzero(moved)
    return held_at(work, nodes, nodes)


def held_at(work, nodes, at):
    """The holders (of WorkingMesh work) with each of `nodes` not yet held held by the
    element at the node at[k] (the node it went into, or itself where it moved) nearest
    to its input position."""
    holder = work.holder
    new = holder[nodes] < 0
    if not new.any():
        return holder
    nodes, at = nodes[new], at[new]
    el = work.elements
    mask = np.zeros(work.n_nodes, dtype=bool)
    mask[at] = True
    stars = NodeStars.of(el, work.n_nodes, touching(el, mask))
    owner, rows = stars.rows(at, np.arange(len(at)))
    points = HeldPoints(nodes[owner], np.arange(len(owner)))
    # each (node, element) pair its own candidate: its distance is the pair's worst
    near = nearness(work.positions, work.origin, el[rows], np.arange(len(owner)), points,
                    len(owner))
    order = np.lexsort((near.worst, owner))
    first = order[np.flatnonzero(np.concatenate([[True], owner[order][1:]
                                                 != owner[order][:-1]]))]
    out = holder.copy()
    out[nodes[owner[first]]] = rows[first]
    return out


def input_holders(original, mesh, input_node):
    """(holder, origin) for a coarsening of `mesh`, the re-mesh of `original`
    (input_node: per node of mesh, its node in original or -1): mesh's nodes, not held,
    followed by the nodes of original the re-mesh removed, each held by the element of
    mesh nearest to it among those nearest to its reference (in its part)."""
    kept = np.zeros(original.n_nodes, dtype=bool)
    kept[input_node[input_node >= 0]] = True
    used = np.zeros(original.n_nodes, dtype=bool)
    used[original.elements[original.elements >= 0]] = True
    removed = np.flatnonzero(~kept & used)
    holder = np.full(mesh.n_nodes + len(removed), -1, dtype=np.int64)
    origin = np.concatenate([mesh.positions, original.positions[removed]])
    if not len(removed):
        return holder, origin
    from scipy.spatial import cKDTree
    el = mesh.elements
    quad = np.flatnonzero(el[:, 3] >= 0)
    tris = np.concatenate([el[:, :3], el[quad][:, [0, 2, 3]]])
    tri_element = np.concatenate([np.arange(len(el)), quad])
    # parts apart in the search: their references may lie over one another
    apart = PART_APART * np.array([0.0, 0.0, 1.0])
    centre = (mesh.reference[tris].mean(axis=1)
              + mesh.part[tri_element][:, None] * apart)
    node_part = np.zeros(original.n_nodes, dtype=np.int64)
    for part in np.unique(original.part):
        rows = original.elements[original.part == part]
        node_part[rows[rows >= 0]] = part
    query = original.reference[removed] + node_part[removed][:, None] * apart
    k = min(NEAREST_TRIANGLES, len(tris))
    _, near = cKDTree(centre).query(query, k=k)
    near = near.reshape(len(removed), k)
    x = np.repeat(original.positions[removed], k, axis=0).T
    q, _ = closest_points_on_triangles(x, mesh.positions[tris[near.ravel()]].transpose(1, 2, 0))
    dist = np.linalg.norm(q - x, axis=0).reshape(len(removed), k)
    holder[mesh.n_nodes:] = tri_element[near[np.arange(len(removed)), np.argmin(dist, axis=1)]]
    return holder, origin
