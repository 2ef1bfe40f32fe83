"""The coarsening from end to end: the refined planar facets re-meshed (facet_remesh),
then strips collapsed (strips), merges (merge) in rounds with slivers relocated and
specks smoothed between them (relocate, smoothing), slivers' triangle pairs flipped and
merged again (flips), triangles joined (joining), and the whole done again with nodes
held where the result intersects itself.  The input nodes the re-mesh removed are held
by its elements from the start (surface.input_holders).
"""
from dataclasses import dataclass, replace

import numpy as np

from ..errors import AirbagFoldError
from ..facet_remesh import remesh_facets
from ..fold import FLAT_STRAIN
from ..geometry import element_side_strains
from ..intersect import self_intersections
from ..layered_mesh import KIND_FLAT, KIND_TRANSIENT, LayeredMesh
from ..relocate import SourceMap, relocate
from .elements import WorkingMesh, bad_elements, corner_nodes, touching
from .features import movable_nodes
from .flips import flip_passes
from .smoothing import smooth_passes
from .surface import held_where_moved, input_holders
from .joining import join_triangles
from .merge import merge_passes
from .strips import strip_pass

STRIP_PASSES = 4
RELOCATE_ROUNDS = 2            # rounds of sliver relocation, each followed by merges
STAR_SHORT = 0.25              # a star with an element shorter than this x target is relocated
MAX_ATTEMPTS = 6               # coarsenings with more nodes held, after a penetration
REMESH_SHARE = 0.6             # of the progress reported: the re-mesh's (mostly Gmsh)


@dataclass(frozen=True)
class Attempt:
    """One coarsening of the re-meshed input, with some of its nodes held."""
    mesh: LayeredMesh
    input_node: np.ndarray      # per node of the result, its node in the re-meshed input
    strips: int                 # strips of quads collapsed
    passes: int                 # merge passes made
    moved: np.ndarray           # per node of the re-meshed input, True where relocated


def coarsen(mesh, spec, check_penetration=True, mesh_scripts=None, progress=None):
    """The coarsened LayeredMesh (a new object; `mesh` is not changed) and a dict of what
    was done.  Kept nodes keep their index order; removed nodes are merged into neighbours;
    relocated nodes (info["moved_nodes"]) moved along the surface and the re-mesh's new
    nodes (info["new_nodes"]) carry the exact reference of their place.
    With spec.remesh, mesh_scripts meshes the re-mesh's Gmsh scripts (see
    facet_remesh.remesh_facets; the caller brings Gmsh, core runs no process).
    With check_penetration, a result that intersects itself where its input did not is
    coarsened again with the nodes of the offending elements held, and refused if it still
    does.  progress(fraction, message), if given, hears of each stage (fractions rise
    from 0 to 1)."""
    report = progress or (lambda fraction, message: None)
    spec.validate()
    if spec.remesh and mesh_scripts is None:
        raise TypeError("coarsen with spec.remesh needs mesh_scripts, the mesher of the "
                        "re-mesh's Gmsh scripts")
    elements_before = mesh.n_elements
    if mesh.n_elements == 0:
        raise AirbagFoldError("the mesh to coarsen has no elements")
    if bad_elements(mesh.elements, mesh.n_nodes).any():
        raise AirbagFoldError("the mesh to coarsen is not closed and consistently oriented")
    original = mesh
    remeshed = {"facets": 0, "strips": 0, "input_node": np.arange(mesh.n_nodes)}
    if spec.remesh:
        # the same surface with the fold's slivers and fans replaced by target-size
        # elements; the merges below then work on what the re-mesh kept
        mesh, remeshed = remesh_facets(
            original, spec.target_size, mesh_scripts,
            progress=lambda fraction, message: report(REMESH_SHARE * fraction, message))
    # references of relocated nodes come from the input, where the map is known
    source = SourceMap(original.positions, original.reference, original.elements)
    # the input nodes the re-mesh removed: the coarse surface must stay near them too
    input_held = input_holders(original, mesh, remeshed["input_node"])
    frozen = np.zeros(mesh.n_nodes, dtype=bool)
    for attempt in range(MAX_ATTEMPTS):
        # each attempt after a penetration takes half the share left
        share = (1 - REMESH_SHARE) * 0.5 ** (attempt + 1)
        start = 1 - 2 * share
        if attempt:
            report(start, f"the result penetrates: merging again with {int(frozen.sum())} "
                          f"nodes held (attempt {attempt + 1} of {MAX_ATTEMPTS})")
        result = _coarsen_once(mesh, input_held, source, spec, frozen, lambda round_, message: report(
            start + share * round_ / (RELOCATE_ROUNDS + 2), message))
        out, nodes = result.mesh, result.input_node
        if not check_penetration:
            break
        report(start + share * (RELOCATE_ROUNDS + 1) / (RELOCATE_ROUNDS + 2),
               f"searching {out.n_elements} elements for self-intersections")
        pairs = self_intersections(out)
        if not len(pairs):
            break
        # hold the offending elements' nodes and the ring around them, in input numbering
        held = np.zeros(mesh.n_nodes, dtype=bool)
        hit = out.elements[np.unique(pairs)]
        held[nodes[hit[hit >= 0]]] = True
        ring = touching(mesh.elements, held)
        frozen[mesh.elements[ring][mesh.elements[ring] >= 0]] = True
    else:
        raise AirbagFoldError(f"coarsening leaves {len(pairs)} intersecting element pairs "
                              f"even with their nodes held; lower the target size")
    moved = result.moved
    info = {"remeshed_facets": remeshed["facets"], "strips_of_quads": remeshed["strips"],
            "merged_nodes": int(mesh.n_nodes - out.n_nodes), "passes": result.passes,
            "strips": result.strips, "held_nodes": int(frozen.sum()),
            "moved_nodes": int(moved[nodes].sum()),
            "new_nodes": int(((remeshed["input_node"][nodes] < 0) & ~moved[nodes]).sum()),
            "attempts": attempt + 1,
            "elements_before": elements_before, "elements_after": out.n_elements}
    report(1.0, f"coarsened {elements_before} to {out.n_elements} elements")
    return out, info


def _coarsen_once(mesh, input_held, source, spec, frozen, report):
    """Strips, rounds of merges and relocation, joins: one attempt on mesh with the
    frozen nodes held (input_held: surface.input_holders' holder and origin).  report(round,
    message) hears of each round of merges."""
    work = WorkingMesh.of(mesh, *input_held)
    strips = 0
    # strips and merges keep a whole mesh whole: each then judges only the edges it changes
    whole = not bad_elements(work.elements, work.n_nodes).any()
    for _ in range(STRIP_PASSES):
        work, count = strip_pass(work, spec, frozen, whole)
        strips += count
        if not count:
            break
    # merges, then slivers relocated within their plane, which frees further merges
    dirty = np.ones(mesh.n_nodes, dtype=bool)
    passes, moved = 0, np.zeros(mesh.n_nodes, dtype=bool)
    for round_ in range(RELOCATE_ROUNDS + 1):
        report(round_, f"merging nodes, round {round_ + 1} of {RELOCATE_ROUNDS + 1}")
        work, count, dirty = merge_passes(work, spec, frozen, dirty, round_ == RELOCATE_ROUNDS,
                                          whole)
        passes += count
        if round_ == RELOCATE_ROUNDS:
            break
        movable, line = movable_nodes(work, frozen)
        pos, ref, now = relocate(work.positions, work.reference, work.elements, movable, line,
                                 STAR_SHORT * spec.target_size, source)
        # relocation slides nodes within their surface: an element of its star holds
        # a moved node's input position
        work = replace(work, positions=pos, reference=ref)
        work = replace(work, holder=held_where_moved(work, now))
        # and specks on curved fabric, within the tolerance
        work, curved = smooth_passes(work, spec, frozen, source)
        now |= curved
        moved |= now
        ring = touching(work.elements, now)
        dirty[corner_nodes(work.elements[ring]).ravel()] = True
    # slivers no merge clears: their triangles' sides flipped, then merges again there
    work, flips = flip_passes(work, spec, frozen)
    if flips:
        work, count, _ = merge_passes(work, spec, frozen, np.ones(work.n_nodes, dtype=bool),
                                      True, whole)
        passes += count
    work = join_triangles(work, spec.tolerance)
    kind = _strained_flats_transient(work)
    pos, ref, el, nodes = _compact(work.positions, work.reference, work.elements)
    return Attempt(LayeredMesh(pos, ref, el, work.part, kind), nodes, strips, passes, moved)


def _strained_flats_transient(work):
    """Kinds with every flat element that is strained (a merge or a facet's re-mesh
    spanning a transient patch and the flat fabric beside it) made a transient patch."""
    kind = work.kind
    flat = np.flatnonzero(kind == KIND_FLAT)
    if not len(flat):
        return kind
    strained = (element_side_strains(work.positions, work.reference, work.elements[flat])
                > FLAT_STRAIN).any(axis=1)
    kind = kind.copy()
    kind[flat[strained]] = KIND_TRANSIENT
    return kind


def _compact(pos, ref, el):
    """The used nodes only: their positions, references, the elements renumbered, and
    the old index of each."""
    used = np.zeros(len(pos), dtype=bool)
    used[el[el >= 0]] = True
    new = -np.ones(len(pos), dtype=np.int64)
    new[used] = np.arange(used.sum())
    return pos[used], ref[used], np.where(el >= 0, new[np.maximum(el, 0)], -1), np.flatnonzero(used)
