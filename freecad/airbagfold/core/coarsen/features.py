"""Feature lines of the mesh being coarsened: where elements of different part or kind
meet (the rim seam, the borders of bends; a transient patch counts with the fabric it
lies in).  A merge or a strip's collapse may slide a node only along its line
(FeatureLines.allow), and relocation moves a node only off lines or along a straight one
(movable_nodes).
"""
from dataclasses import dataclass

import numpy as np

from ..layered_mesh import KIND_RIM
from ..topology import directed_edges, stable_argsort
from .elements import corner_nodes

LINE_SIN = 1e-9                # two feature edges this close to a line are one straight line


@dataclass(frozen=True)
class FeatureLines:
    degree: np.ndarray          # per node, the feature edges at it
    groups: np.ndarray          # per node, a bit set of the groups of its elements
    keys: np.ndarray            # the feature edges, lo * n_nodes + hi, sorted
    n_nodes: int

    def allow(self, removed, kept):
        """Which merges of node removed[i] into kept[i] keep the feature lines: the removed
        node is on none, or on one line that the edge to the kept node runs along, with
        groups the kept node has too."""
        key = np.minimum(removed, kept) * np.int64(self.n_nodes) + np.maximum(removed, kept)
        along = np.isin(key, self.keys)
        return (self.degree[removed] == 0) | (
            (self.degree[removed] == 2) & along
            & ((self.groups[removed] & ~self.groups[kept]) == 0))


def feature_lines(elements, group, n_nodes):
    """The feature lines of elements in groups: a feature edge separates elements of
    different groups (or is not shared by two)."""
    pairs, owner = directed_edges(elements)
    lo, hi = np.minimum(pairs[:, 0], pairs[:, 1]), np.maximum(pairs[:, 0], pairs[:, 1])
    key = lo * np.int64(n_nodes) + hi
    # one sort, then reductions over its runs (ufunc.at is far slower)
    order = stable_argsort(key)
    sorted_key, sorted_group = key[order], group[owner[order]]
    starts = np.flatnonzero(np.concatenate([[True], sorted_key[1:] != sorted_key[:-1]]))
    uniq = sorted_key[starts]
    counts = np.diff(np.append(starts, len(key)))
    feature = ((np.minimum.reduceat(sorted_group, starts)
                != np.maximum.reduceat(sorted_group, starts)) | (counts != 2))
    ea, eb = uniq // n_nodes, uniq % n_nodes
    degree = np.bincount(ea[feature], minlength=n_nodes) + np.bincount(eb[feature],
                                                                       minlength=n_nodes)
    # per node, the bit of every group among its elements
    valid = elements >= 0
    node = elements[valid]
    bit = np.broadcast_to((np.int64(1) << (group % 63))[:, None], elements.shape)[valid]
    by_node = stable_argsort(node)
    node, bit = node[by_node], bit[by_node]
    first = np.flatnonzero(np.concatenate([[True], node[1:] != node[:-1]]))
    bits = np.zeros(n_nodes, dtype=np.int64)
    if len(node):
        bits[node[first]] = np.bitwise_or.reduceat(bit, first)
    return FeatureLines(degree, bits, uniq[feature], n_nodes)


def movable_nodes(work, frozen):
    """Nodes that relocation may move and the unit direction of the feature line each
    must stay on (zero off feature lines): not held, on no rim element, and on no
    feature line or on one straight through it (two feature edges in line, now and in
    the reference)."""
    pos, ref, el = work.positions, work.reference, work.elements
    n = len(pos)
    lines = feature_lines(el, work.groups(), n)
    degree, keys = lines.degree, lines.keys
    rim = np.zeros(n, dtype=bool)
    rim[corner_nodes(el[work.kind == KIND_RIM]).ravel()] = True
    line = np.zeros((n, 3))
    ends = np.concatenate([np.stack([keys // n, keys % n], axis=1),
                           np.stack([keys % n, keys // n], axis=1)])
    ends = ends[degree[ends[:, 0]] == 2]
    ends = ends[stable_argsort(ends[:, 0])]
    a, u, w = ends[0::2, 0], ends[0::2, 1], ends[1::2, 1]

    def straight(x):
        du, dw = x[u] - x[a], x[w] - x[a]
        cross = np.linalg.norm(np.cross(du, dw), axis=1)
        return (cross <= LINE_SIN * np.linalg.norm(du, axis=1) * np.linalg.norm(dw, axis=1)) & (
            np.einsum("ij,ij->i", du, dw) < 0)

    good = straight(pos) & straight(ref)
    d = pos[w] - pos[u]
    line[a[good]] = d[good] / np.linalg.norm(d[good], axis=1)[:, None]
    movable = ~frozen & ~rim & ((degree == 0) | (np.linalg.norm(line, axis=1) > 0))
    return movable, line
