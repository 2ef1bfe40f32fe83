"""The facet re-mesh from end to end: the refined planar facets found (facets), each
panel's facet borders made a sheet (sheet) and cut into pieces (pieces), written as Gmsh
scripts (geo) that the caller's mesher meshes, read back (readback), mapped back onto
the bag (mapping) and checked (tiling); a facet whose new mesh fails is kept as it was
and the others meshed again.
"""
from dataclasses import dataclass, field

import numpy as np

from ..errors import AirbagFoldError
from ..layered_mesh import LayeredMesh
from ..fidelity import SHARE_LEVELS
from ..geometry import element_side_strains
from ..quality import characteristic_length
from .facets import PLANE_TOL, facet_borders, planar_facets, refined_regions, twin_half_edges
from .geo import facet_blocks
from .mapping import SheetJob, mapped_back
from .pieces import chain_pieces, settled_pieces
from .readback import FacetMeshes, joined_meshes
from .sheet import Sheet
from .tiling import checked

SCRIPT_ELEMENTS = 20000     # about this many new elements per Gmsh script (each run
                            # costs some 0.5 s to start; a later pass meshes anew only
                            # the facets whose boundary it changed)
SHORT_FACTOR = 0.5          # a facet with an element shorter than this x size is re-meshed
MAX_ATTEMPTS = 8            # re-mesh passes, each keeping the facets the last one got wrong


@dataclass(frozen=True)
class PassResult:
    mesh: LayeredMesh           # None where a facet failed
    failed: np.ndarray          # the facets whose new mesh is wrong
    info: dict


@dataclass
class FacetRemesh:
    """One re-mesh across its passes: the input, the target size, Gmsh's facet meshes
    so far and the chains' pieces (a chain cut in an earlier pass keeps its pieces, so
    that the facets a failure does not touch keep their boundary and their mesh), and
    what a later pass need not work out again: the input's twin half-edges, and (memo)
    what depends on a chain's or a facet's nodes alone (sheet.Sheet.memo, the mapped
    positions of mapping.mapped_back)."""
    mesh: LayeredMesh
    size: float
    meshes: FacetMeshes
    twins: tuple                # the mesh's facets.twin_half_edges
    free: set = field(default_factory=set)    # facets that failed as strips: meshed freely
    settled: dict = field(default_factory=dict)   # chain (its nodes) -> pieces
    memo: dict = field(default_factory=dict)      # the sheets' (sheet.Sheet.memo)

    def run_pass(self, facet):
        """One re-mesh of the facets (`facet`: the facet of each element, -1 kept)."""
        mesh = self.mesh
        borders = facet_borders(mesh, facet, self.twins)
        info = {"facets": borders.count, "strips": 0, "strip_facets": set()}
        fixed = np.zeros(mesh.n_nodes, dtype=bool)
        kept_rows = mesh.elements[borders.kept]
        fixed[kept_rows[kept_rows >= 0]] = True
        sheets = []
        for part in np.unique(mesh.part[~borders.kept]):
            in_part = (mesh.part == part) & ~borders.kept
            z = mesh.reference[mesh.elements[in_part][:, 0], 2]
            if np.ptp(z) > PLANE_TOL:
                raise AirbagFoldError(f"the reference of part {part} is not one plane")
            sel = borders.border & in_part[borders.half_owner]
            outer = {(min(a, b), max(a, b))
                     for a, b in borders.half_edges[sel & (borders.across < 0)].tolist()}
            sheet = Sheet(mesh.reference[:, :2], fixed, borders.half_edges[sel],
                          borders.facet_of_half[sel], outer, self.memo)
            if sheet.pinched:
                return PassResult(None, np.asarray(sheet.pinched), info)
            cut = chain_pieces(sheet, self.size, self.free, self.settled)
            info["strip_facets"].update(cut.strips)
            info["strips"] += len(cut.strips)
            sheets.append(SheetJob(float(z[0]), facet_blocks(sheet, self.size, cut)))
            self.settled.update(settled_pieces(sheet, cut))
        # the facets of both panels meshed side by side
        meshed = self.meshes([b for sh in sheets for b in sh.blocks.blocks.values()])
        joined, done = [], 0
        for sh in sheets:
            count = len(sh.blocks.blocks)
            joined.append(joined_meshes(meshed[done:done + count], list(sh.blocks.blocks),
                                        sh.blocks))
            done += count
        remeshed, failed = checked(mesh, borders,
                                   mapped_back(mesh, facet, sheets, joined, self.memo))
        if len(failed):
            return PassResult(None, failed, info)
        return PassResult(self._assembled(borders, remeshed, info), [], info)

    def _assembled(self, borders, remeshed, info):
        """The kept elements and the facets' new ones as one mesh of the used nodes; info
        hears of the kept elements and the input node of each node (-1: new)."""
        mesh, facet, kept = self.mesh, borders.label, borders.kept
        # a facet holding a transient patch (strained) is re-meshed as one
        facet_kind = np.zeros(borders.count, dtype=np.int8)
        np.maximum.at(facet_kind, facet[facet >= 0], mesh.kind[facet >= 0])
        facet_part = np.zeros(borders.count, dtype=np.int8)
        facet_part[facet[facet >= 0]] = mesh.part[facet >= 0]
        pos, ref, made = remeshed.positions, remeshed.reference, remeshed.elements
        out_el = np.vstack([mesh.elements[kept], made])
        out_part = np.concatenate([mesh.part[kept], facet_part[remeshed.facet]])
        out_kind = np.concatenate([mesh.kind[kept], facet_kind[remeshed.facet]])
        used = np.zeros(len(pos), dtype=bool)
        used[out_el[out_el >= 0]] = True
        new_index = -np.ones(len(pos), dtype=np.int64)
        new_index[used] = np.arange(used.sum())
        out_el = np.where(out_el >= 0, new_index[np.maximum(out_el, 0)], -1)
        info["kept_elements"] = int(kept.sum())
        source = np.flatnonzero(used)
        info["input_node"] = np.where(source < mesh.n_nodes, source, -1)
        return LayeredMesh(pos[used], ref[used], out_el, out_part, out_kind)


def remesh_facets(mesh, size, mesh_scripts, short=SHORT_FACTOR, progress=None):
    """The mesh with its refined planar facets (those holding an element whose
    characteristic length is below `short` x `size`) meshed anew at `size` mm, and a dict
    of what was done.  Other elements keep their nodes; new nodes carry the reference of
    their place.  mesh_scripts(scripts) meshes Gmsh .geo scripts (texts), as many as it is
    given, and returns a readback.PlanarMesh of each (the caller brings Gmsh: core runs
    no process).  A facet whose new mesh does not tile it (Gmsh can miss a boundary edge
    where a facet is much thinner than the size) is kept as it was, and the others meshed
    again.  progress(fraction, message), if given, hears of each pass."""
    if not np.isfinite(size) or size <= 0:
        raise AirbagFoldError(f"target element size must be greater than 0 mm, got {size}")
    length = characteristic_length(mesh.positions, mesh.elements)
    strain = np.abs(element_side_strains(mesh.positions, mesh.reference, mesh.elements))
    twins = twin_half_edges(mesh.elements, mesh.n_nodes)      # the same for every pass
    facet = refined_regions(mesh, planar_facets(mesh, twins), length < short * size,
                            strain.max(axis=1) > 0.01 * SHARE_LEVELS[0], size, twins)
    if not (facet >= 0).any():
        return mesh.copy(), {"facets": 0, "strips": 0, "attempts": 0,
                             "input_node": np.arange(mesh.n_nodes),
                             "elements_before": mesh.n_elements,
                             "elements_after": mesh.n_elements}
    member = facet >= 0
    facet[member] = np.unique(facet[member], return_inverse=True)[1]
    remesh = FacetRemesh(mesh, size, FacetMeshes(mesh_scripts, SCRIPT_ELEMENTS), twins)
    n_facets = int(facet.max()) + 1
    for attempt in range(1, MAX_ATTEMPTS + 1):
        if progress:
            # the first pass meshes everything, later ones what changed: half the rest each
            progress(1 - 0.5 ** (attempt - 1), f"re-meshing {n_facets} refined facets "
                     f"through Gmsh, pass {attempt}")
        result = remesh.run_pass(facet)
        out, bad, info = result.mesh, result.failed, result.info
        if not len(bad):
            break
        retry = [f for f in bad.tolist() if f in info["strip_facets"] and f not in remesh.free]
        remesh.free.update(retry)
        facet = np.where(np.isin(facet, np.setdiff1d(bad, retry)), -1, facet)
        if not (facet >= 0).any():
            break
    if out is None:                # every facet failed, or kept failing: the mesh as it was
        out, info = mesh.copy(), {"facets": 0, "strips": 0,
                                  "input_node": np.arange(mesh.n_nodes)}
    info.update(attempts=attempt, elements_before=mesh.n_elements,
                elements_after=out.n_elements)
    return out, info
