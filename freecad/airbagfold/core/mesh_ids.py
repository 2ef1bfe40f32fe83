"""The ids an imported bag mesh brings (node, element and part ids, part names), and how
they follow the mesh through folds and coarsening.

A mesh without ids is numbered by index (io/numbering.py).  A mesh with ids keeps them in
every export: a node keeps its id as long as it keeps its reference position (folds never
change a node's reference), an element as long as it keeps its nodes; a new node or
element gets an id above the largest ever given (`node_top`, `element_top`), and a new
element the part id of the nearest element of the same part code in the reference
geometry (the fabric it was cut from).
"""
from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial import cKDTree

from .errors import AirbagFoldError

# a node keeps its id when its reference position moved less than this (mm): kept nodes
# carry their reference as a copy, so any drift is far below it
SAME_NODE_MM = 1e-7


@dataclass(frozen=True, eq=False)
class MeshIds:
    node: np.ndarray       # (n,) int64 node id of each node
    element: np.ndarray    # (m,) int64 element id of each element
    part: np.ndarray       # (m,) int64 part id of each element
    part_names: tuple      # ((part id, name), ...) of every part id that may appear
    node_top: int          # the largest node id given so far (new nodes go above it)
    element_top: int       # the largest element id given so far
    # the deck's frame: 9 numbers of a rotation R (rows) and a shift s, the folding frame's
    # point p being the deck's (p + s) @ R; None when the two frames are one
    frame: tuple = None

    def __post_init__(self):
        for name in ("node", "element", "part"):
            object.__setattr__(self, name, np.ascontiguousarray(getattr(self, name),
                                                                dtype=np.int64))
        object.__setattr__(self, "part_names",
                           tuple((int(pid), str(name)) for pid, name in self.part_names))
        if self.frame is not None:
            object.__setattr__(self, "frame", tuple(float(v) for v in self.frame))
        object.__setattr__(self, "node_top", int(self.node_top))
        object.__setattr__(self, "element_top", int(self.element_top))

    def check(self, n_nodes, n_elements):
        """Raise unless the arrays fit a mesh of n_nodes and n_elements, and ids are unique
        positive numbers."""
        if self.node.shape != (n_nodes,) or self.element.shape != (n_elements,) \
                or self.part.shape != (n_elements,):
            raise AirbagFoldError("mesh ids need one node id per node and one element and "
                                  "part id per element")
        for values, what in ((self.node, "node"), (self.element, "element")):
            if len(values) and values.min() < 1:
                raise AirbagFoldError(f"{what} id {values.min()} is not positive")
            if len(np.unique(values)) != len(values):
                raise AirbagFoldError(f"{what} ids are not unique")
        if len(self.part) and self.part.min() < 1:
            raise AirbagFoldError(f"part id {self.part.min()} is not positive")

    def to_deck_frame(self, points):
        """Points of the folding frame in the frame of the deck the mesh came from."""
        if self.frame is None:
            return points
        rotation = np.asarray(self.frame[:9]).reshape(3, 3)
        return (np.asarray(points) + np.asarray(self.frame[9:])) @ rotation

    def name_of(self, pid):
        return dict(self.part_names).get(int(pid), f"part {pid}")

    def arrays(self):
        """The ids as arrays for an .npz (names prefixed ids_)."""
        names = np.array([f"{pid}\t{name}" for pid, name in self.part_names], dtype=str)
        out = {"ids_node": self.node, "ids_element": self.element, "ids_part": self.part,
               "ids_part_names": names,
               "ids_top": np.array([self.node_top, self.element_top], dtype=np.int64)}
        if self.frame is not None:
            out["ids_frame"] = np.array(self.frame, dtype=np.float64)
        return out

    @classmethod
    def from_arrays(cls, data):
        """The ids stored by arrays(), or None if `data` holds none."""
        if "ids_node" not in data:
            return None
        names = [str(item).split("\t", 1) for item in data["ids_part_names"]]
        top = data["ids_top"]
        frame = tuple(data["ids_frame"].tolist()) if "ids_frame" in data else None
        return cls(data["ids_node"], data["ids_element"], data["ids_part"],
                   tuple((int(pid), name) for pid, name in names), int(top[0]), int(top[1]),
                   frame)


def _element_keys(elements, node_ids, ranks):
    """Each element's nodes as ranks in `ranks` (sorted node ids), sorted, a triangle
    padded with -1 first: (m, 4)."""
    dense = np.searchsorted(ranks, node_ids)
    rows = np.where(elements >= 0, dense[np.maximum(elements, 0)], -1)
    return np.sort(rows, axis=1)


def _same_elements(base_rows, rows):
    """For each row of `rows`, the first row of `base_rows` with the same nodes, or -1:
    the first three sorted nodes packed in one int64 (21 bits each), the last compared."""
    def packed(r):
        r = r.astype(np.int64) + 1
        return (r[:, 1] << 42) | (r[:, 2] << 21) | r[:, 3]

    base_key, key = packed(base_rows), packed(rows)
    order = np.argsort(base_key, kind="stable")
    sorted_key = base_key[order]
    at = np.minimum(np.searchsorted(sorted_key, key), max(len(order) - 1, 0))
    if not len(order):
        return -np.ones(len(rows), dtype=np.int64)
    found = order[at]
    same = (sorted_key[at] == key) & (base_rows[found, 0] == rows[:, 0])
    return np.where(same, found, -1)


def _reference_centroids(mesh):
    el = mesh.elements
    corners = np.where(el >= 0, el, el[:, :1])
    count = np.where(el[:, 3] >= 0, 4.0, 3.0)
    pts = mesh.reference[corners]
    pts[:, 3] *= (el[:, 3] >= 0)[:, None]
    return pts.sum(axis=1) / count[:, None]


def carry_ids(mesh, base):
    """The ids of `mesh` (made from `base` by a fold or a coarsening) from those of `base`;
    None when `base` has none."""
    ids = base.ids
    if ids is None:
        return None
    # nodes: the same reference position is the same material point
    dist, match = cKDTree(base.reference).query(mesh.reference,
                                                distance_upper_bound=SAME_NODE_MM)
    found = np.isfinite(dist)
    node = np.zeros(mesh.n_nodes, dtype=np.int64)
    node[found] = ids.node[match[found]]
    # two nodes on one base node (a split seam): the first keeps the id
    _, first = np.unique(node[found], return_index=True)
    keep = np.zeros(np.count_nonzero(found), dtype=bool)
    keep[first] = True
    node[np.flatnonzero(found)[~keep]] = 0
    new = node == 0
    node[new] = ids.node_top + 1 + np.arange(np.count_nonzero(new))
    node_top = max(ids.node_top, int(node.max()) if len(node) else 0)

    # elements: the same nodes are the same element
    ranks = np.union1d(ids.node, node)
    if len(ranks) >= 1 << 21:
        raise AirbagFoldError(f"{len(ranks)} nodes: too many to carry ids through")
    match = _same_elements(_element_keys(base.elements, ids.node, ranks),
                           _element_keys(mesh.elements, node, ranks))
    element = np.where(match >= 0, ids.element[np.maximum(match, 0)], 0)
    part = np.where(match >= 0, ids.part[np.maximum(match, 0)], 0)
    _, first = np.unique(np.where(element > 0, element, -np.arange(1, len(element) + 1)),
                         return_index=True)
    repeated = np.ones(len(element), dtype=bool)
    repeated[first] = False
    element[repeated] = 0
    new = element == 0
    element[new] = ids.element_top + 1 + np.arange(np.count_nonzero(new))
    element_top = max(ids.element_top, int(element.max()) if len(element) else 0)

    # a new element's part: that of the nearest base element of its part code
    unset = np.flatnonzero(part == 0)
    if len(unset):
        base_centroids, centroids = _reference_centroids(base), _reference_centroids(mesh)
        for code in np.unique(mesh.part[unset]):
            mine = unset[mesh.part[unset] == code]
            donors = np.flatnonzero(base.part == code)
            if not len(donors):
                donors = np.arange(base.n_elements)
            _, nearest = cKDTree(base_centroids[donors]).query(centroids[mine])
            part[mine] = ids.part[donors[nearest]]
    return replace(ids, node=node, element=element, part=part, node_top=node_top,
                   element_top=element_top)
