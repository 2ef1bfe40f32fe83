"""A layered mesh numbered for a solver deck: ids, connectivity by id, parts, units.

Node i of the mesh gets id i + 1 + node_offset, element j id j + 1 + element_offset and
part code p id p + part_offset, in every format, so that decks of one bag written for
different solvers agree.  A mesh that carries the ids of an imported mesh (mesh.ids,
core/mesh_ids.py) is written with those ids instead, the offsets added to them, and in
the frame of the deck it came from unless options.frame is "folding".
"""
from dataclasses import dataclass

import numpy as np

from ..core.layered_mesh import PART_NAMES
from .fields import check_finite, check_ids


@dataclass
class NumberedMesh:
    node_ids: np.ndarray     # (n,)
    positions: np.ndarray    # (n, 3) in the deck's length unit
    reference: np.ndarray    # (n, 3) in the deck's length unit
    element_ids: np.ndarray  # (m,)
    connectivity: np.ndarray  # (m, 4) node ids; a triangle repeats n3 in column 3
    is_triangle: np.ndarray  # (m,) bool
    part_ids: np.ndarray     # (m,) part id of each element
    parts: list              # [(part id, name)] of the parts that have elements, by id
    options: object          # the ExportOptions
    local: np.ndarray = None  # (m, 4) node indices of `connectivity` (n3 repeated alike)

    @property
    def n_nodes(self):
        return len(self.node_ids)

    @property
    def n_elements(self):
        return len(self.element_ids)

    @property
    def material_id(self):
        """Id of the deck's one material (and of its section or property)."""
        return self.options.part_offset + 1

    def summary(self, elements="shells"):
        """The deck's comment line on the mesh: its size and units."""
        return "Airbag Fold mesh: %d nodes, %d %s; units %s" % (
            self.n_nodes, self.n_elements, elements, ", ".join(self.options.units))

    def check_ids(self, width, solver, parts="part", material=True):
        """Raise AirbagFoldError unless the node and element ids, the part ids (called
        `parts` in the messages; None: not checked) and, if `material`, the material id
        fit `width`-character fields."""
        checked = [(self.node_ids, "node"), (self.element_ids, "element")]
        if parts is not None:
            checked.append(([pid for pid, _ in self.parts], parts))
        if material:
            checked.append(([self.material_id], "material"))
        for values, what in checked:
            check_ids(values, width, what, solver)

    def shell_groups(self):
        """(part id, corners, element ids, connectivity of those corners) of each part's
        quads (4 corners) then its triangles (3), parts by id, empty groups left out."""
        for pid, _ in self.parts:
            mine = self.part_ids == pid
            for corners, sel in ((4, mine & ~self.is_triangle), (3, mine & self.is_triangle)):
                if sel.any():
                    yield pid, corners, self.element_ids[sel], self.connectivity[sel, :corners]

    def nodes_of_part(self, pid):
        """Indices of the nodes used by the elements of part `pid` (ascending)."""
        return np.unique(self.local[self.part_ids == pid])


def number(mesh, options):
    """The NumberedMesh of `mesh` (a LayeredMesh) under `options` (an ExportOptions)."""
    check_finite(mesh.positions, "a node position")
    check_finite(mesh.reference, "a node reference position")
    n, m = mesh.n_nodes, mesh.n_elements
    tri = mesh.is_triangle
    local = mesh.elements.copy()
    local[tri, 3] = local[tri, 2]
    if mesh.ids is None:
        node_ids = np.arange(1, n + 1, dtype=np.int64) + options.node_offset
        element_ids = np.arange(1, m + 1, dtype=np.int64) + options.element_offset
        codes = mesh.part.astype(np.int64)
        part_ids = codes + options.part_offset
        parts = [(int(code) + options.part_offset, PART_NAMES.get(int(code), f"part {code}"))
                 for code in np.unique(codes)]
    else:
        ids = mesh.ids
        node_ids = ids.node + options.node_offset
        element_ids = ids.element + options.element_offset
        part_ids = ids.part + options.part_offset
        parts = [(int(pid) + options.part_offset, ids.name_of(pid))
                 for pid in np.unique(ids.part)]
    conn = node_ids[local]
    positions, reference = mesh.positions, mesh.reference
    if mesh.ids is not None and options.frame == "deck":
        positions = mesh.ids.to_deck_frame(positions)
        reference = mesh.ids.to_deck_frame(reference)
    scale = options.length_factor
    return NumberedMesh(node_ids, positions * scale, reference * scale,
                        element_ids, conn, tri.copy(), part_ids, parts, options, local)
