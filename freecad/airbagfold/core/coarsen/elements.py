"""The mesh a coarsening works on (WorkingMesh) and what its changes do to element rows:
a node merged into another shrinks the rows holding both (shrink_rows), and a change is
undone where it leaves an edge open, over-shared or flipped (bad_elements).  Shared by
the merges, the strips' collapse and the driver.
"""
from dataclasses import dataclass, replace

import numpy as np

from ..layered_mesh import kind_family
from ..topology import directed_edges, stable_argsort


@dataclass(frozen=True)
class WorkingMesh:
    """The arrays of the mesh between two steps of a coarsening: the nodes keep their
    index throughout (removed ones are left unused until the end), and only relocation
    changes their positions and references."""
    positions: np.ndarray       # (n, 3)
    reference: np.ndarray       # (n, 3)
    elements: np.ndarray        # (m, 4), -1 in column 3 for triangles
    part: np.ndarray            # (m,)
    kind: np.ndarray            # (m,)
    # per node, the element holding its input position where the node is no longer
    # there (merged away or moved), else -1 (surface: changes keep the surface near it);
    # then the same for the input nodes the re-mesh removed
    holder: np.ndarray
    origin: np.ndarray          # (len(holder), 3) the input positions

    @classmethod
    def of(cls, mesh, holder=None, origin=None):
        """The working copy of a LayeredMesh; without holder, every node where it is
        (holder and origin may run on past the mesh's nodes: input nodes already removed,
        surface.input_holders)."""
        if holder is None:
            holder, origin = np.full(mesh.n_nodes, -1, dtype=np.int64), mesh.positions
        return cls(mesh.positions, mesh.reference, mesh.elements.copy(), mesh.part.copy(),
                   mesh.kind.copy(), holder.copy(), origin)

    @property
    def n_nodes(self):
        return len(self.positions)

    def with_elements(self, elements, part, kind, holder):
        return replace(self, elements=elements, part=part, kind=kind, holder=holder)

    def groups(self):
        """Per element, its part and kind family in one number: a feature line separates
        elements of different groups."""
        return self.part.astype(np.int64) * 8 + kind_family(self.kind).astype(np.int64)


@dataclass(frozen=True)
class NodeStars:
    """The elements at each node (topology.node_elements): node k's are
    element[start[k]:start[k + 1]]."""
    start: np.ndarray
    element: np.ndarray

    @classmethod
    def of(cls, el, n_nodes, rows=None):
        """topology.node_elements, sorted by radix; with `rows` (increasing element ids),
        of those elements only: the stars of the nodes they hold all of are whole."""
        ids = np.arange(len(el)) if rows is None else rows
        nodes = el[ids].ravel()
        ok = nodes >= 0
        rows, nodes = np.repeat(ids, 4)[ok], nodes[ok]
        start = np.zeros(n_nodes + 1, dtype=np.int64)
        np.cumsum(np.bincount(nodes, minlength=n_nodes), out=start[1:])
        return cls(start, rows[stable_argsort(nodes)])

    def rows(self, nodes, owner):
        """(owner, element) rows of the stars of nodes: every element at nodes[k], with
        owner[k]."""
        count = self.start[nodes + 1] - self.start[nodes]
        row_owner = np.repeat(owner, count)
        offset = np.arange(len(row_owner)) - np.repeat(np.cumsum(count) - count, count)
        return row_owner, self.element[np.repeat(self.start[nodes], count) + offset]


def corner_nodes(el):
    """Element nodes with a triangle's -1 replaced by its first node."""
    return np.where(el >= 0, el, el[:, :1])


def cyclic_nodes(el):
    """Element nodes as 4 columns with a triangle's third node repeated (cyclic order)."""
    out = el.copy()
    tri = out[:, 3] < 0
    out[tri, 3] = out[tri, 2]
    return out


def shrink_rows(el4):
    """Rows of 4 cyclic nodes with repeats -> (elements (k, 4) with -1 for triangles,
    keep mask).  Adjacent repeats collapse; a row with fewer than 3 distinct nodes, or
    with a node repeated across a diagonal, vanishes."""
    nxt = np.roll(el4, -1, axis=1)
    same_next = el4 == nxt
    distinct = 4 - same_next.sum(axis=1)
    diagonal = (el4[:, 0] == el4[:, 2]) | (el4[:, 1] == el4[:, 3])
    keep = (distinct >= 3) & ~(diagonal & (distinct == 4))
    keep &= ~((distinct == 3) & diagonal)
    out = np.full(el4.shape, -1, dtype=np.int64)
    quad = keep & (distinct == 4)
    out[quad] = el4[quad]
    tri = np.flatnonzero(keep & (distinct == 3))
    if len(tri):
        rows = el4[tri]
        mask = ~same_next[tri]
        out[tri, :3] = rows[mask].reshape(-1, 3)
    return out, keep


def touching(el, nodes):
    """Ids of the elements holding a node of the mask `nodes`, in increasing order."""
    # a triangle's -1 reads the False appended; four ors beat any(axis=1) on (m, 4)
    at = np.append(nodes, False)[el]
    return np.flatnonzero(at[:, 0] | at[:, 1] | at[:, 2] | at[:, 3])


def bad_elements(el, n_nodes, near=None):
    """Elements touching an edge that is not shared by exactly two elements in opposite
    directions.  With `near` (a node mask), only the edges at those nodes are judged,
    from the elements holding them: what a change within the stars of `near` can have
    broken in a mesh that was whole."""
    if near is not None:
        rows = touching(el, near)
        bad = np.zeros(len(el), dtype=bool)
        bad[rows[_bad_rows(el[rows], n_nodes, near)]] = True
        return bad
    return _bad_rows(el, n_nodes)


def _bad_rows(el, n_nodes, near=None):
    pairs, owner = directed_edges(el)
    lo, hi = np.minimum(pairs[:, 0], pairs[:, 1]), np.maximum(pairs[:, 0], pairs[:, 1])
    und = lo * np.int64(n_nodes) + hi
    # one sort: an edge is good when its run holds two half-edges running opposite ways
    order = stable_argsort(und)
    key = und[order]
    starts = np.flatnonzero(np.concatenate([[True], key[1:] != key[:-1]]))
    count = np.diff(np.append(starts, len(key)))
    run = np.repeat(np.arange(len(starts)), count)
    tail = pairs[order, 0]
    good_run = count == 2
    pair_start = starts[good_run]
    good_run[good_run] = tail[pair_start] != tail[pair_start + 1]
    wrong = ~good_run[run]
    if near is not None:        # an edge away from `near` may have users outside el
        wrong &= near[pairs[order, 0]] | near[pairs[order, 1]]
    bad = np.zeros(len(el), dtype=bool)
    bad[owner[order[wrong]]] = True
    return bad


def shared_sides(t, n_nodes):
    """Pairs of triangles (rows of t, (k, 3)) sharing a side: (ti, tj, p, q, o_i, o_j),
    ti running p -> q -> o_i and tj q -> p -> o_j; None where there are none."""
    sides = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    opposite = np.concatenate([t[:, 2], t[:, 0], t[:, 1]])
    owner = np.tile(np.arange(len(t)), 3)
    key = sides.min(axis=1) * np.int64(n_nodes) + sides.max(axis=1)
    order = stable_argsort(key)
    k = key[order]
    same = np.flatnonzero(k[1:] == k[:-1])
    if not len(same):
        return None
    i, j = order[same], order[same + 1]
    keep = owner[i] != owner[j]
    i, j = i[keep], j[keep]
    return owner[i], owner[j], sides[i, 0], sides[i, 1], opposite[i], opposite[j]
