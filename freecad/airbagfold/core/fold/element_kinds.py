"""Element kinds after the fold: which elements are bends, transient patches, transient
bends (the paper's transient patches, section 4), and warped quads of the new bend split.

A half turn is a rotation: node order (orientation) stays, so only the kinds change.
"""
import numpy as np

from ..geometry import element_side_strains
from ..layered_mesh import (KIND_BEND, KIND_FLAT, KIND_RIM, KIND_TRANSIENT, KIND_TRANSIENT_BEND,
                            LayeredMesh, is_bend)
from ..topology import element_any, element_max, element_min
from .spec import FLAT_STRAIN, TRANSIENT_TOLERANCE, WARP_LIMIT


def folded_mesh(folded, joined):
    """The LayeredMesh of a FoldedCut: its elements with their new kinds, and with joined
    earlier bends (ACROSS, NESTED) the warped quads of the new bend split (_split_warped)."""
    cut, positions, rho, phase, moving, unbent, rolled = (
        folded.mesh, folded.positions, folded.rho, folded.phase, folded.moving,
        folded.unbent, folded.rolled)
    # Kinds: elements in the bend become bend connectors; moving panel fabric whose rho is
    # not its isometric value is a transient patch (strained to carry the stagger between
    # layers).
    kind = cut.kind.copy()
    el = cut.elements
    safe = np.maximum(el, 0)
    valid = el >= 0
    el_moving = element_any(moving, el)
    el_phase = np.where(valid, phase[safe], 0.0)
    count = valid.sum(axis=1)
    mid_phase = el_phase.sum(axis=1) / count
    in_bend_el = el_moving & (mid_phase < 1.0)
    iso = folded.axis.isometric(folded.radius)
    deviation = np.where(moving & ~unbent,
                         np.abs(rho / np.where(moving, iso, 1.0) - 1.0), 0.0)
    el_dev = element_max(deviation, el)
    panel = (kind == KIND_FLAT) | (kind == KIND_TRANSIENT)
    kind[panel & in_bend_el] = KIND_BEND
    kind[(kind == KIND_FLAT) & el_moving & (el_dev > TRANSIENT_TOLERANCE)] = KIND_TRANSIENT
    if rolled.any():
        # after rolling, fabric on a U's path is bend where it now lies on the U
        on_path = np.where(valid, rolled[safe], True).all(axis=1)
        flat_now = (np.where(valid, folded.rolled_onto_a[safe], True).all(axis=1)
                    | np.where(valid, folded.rolled_onto_b[safe], True).all(axis=1))
        was = kind[on_path]
        kind[on_path] = np.where(flat_now[on_path],
                                 np.where(is_bend(was), KIND_FLAT, was),
                                 np.where(was == KIND_RIM, KIND_RIM,
                                          np.where((was == KIND_TRANSIENT)
                                                   | (was == KIND_TRANSIENT_BEND),
                                                   KIND_TRANSIENT_BEND, KIND_BEND)))
    # whatever the bookkeeping, moved panel fabric that no longer lies level is in a bend
    # (a node taken onto a bend line by the cut's snapping tilts its element a little)
    tilted = el_moving & (element_max(positions[:, 2], el) - element_min(positions[:, 2], el)
                          > folded.tilt_tolerance)
    panel = (kind == KIND_FLAT) | (kind == KIND_TRANSIENT)
    kind[panel & tilted] = KIND_BEND
    # and moved flat fabric that is strained at all is a transient patch
    flat_moved = np.flatnonzero((kind == KIND_FLAT) & el_moving)
    if len(flat_moved):
        strained = (element_side_strains(positions, cut.reference, el[flat_moved])
                    > FLAT_STRAIN).any(axis=1)
        kind[flat_moved[strained]] = KIND_TRANSIENT
    # bend fabric off its isometric rate (within reach of a joint the bend crosses: the rim
    # strip, an earlier bend), and an earlier bend or transient patch the new bend takes
    # in, is the paper's transient patch, in the bend (the rim strip stays rim)
    crossed = (el_moving & (el_dev > TRANSIENT_TOLERANCE)) | \
        (in_bend_el & (is_bend(cut.kind) | (cut.kind == KIND_TRANSIENT)))
    kind[crossed & is_bend(kind)] = KIND_TRANSIENT_BEND
    elements, part = cut.elements, cut.part
    if joined:
        elements, part, kind = _split_warped(folded, kind, in_bend_el & ~element_any(unbent, el))
    return LayeredMesh(positions, cut.reference, elements, part, kind)


def _split_warped(folded, kind, candidates):
    """Quads of the new bend that the fold has warped, split into two triangles.

    A piece of fabric that climbs across the new bend's radii (a wall of an earlier bend,
    the rim) maps bilinearly: its corners leave the plane by about (R1 - R0) times the
    chord's turn / 4.  Nested walls a gap apart then sag across each other whenever their
    quads are split along opposite diagonals, so each is split along the diagonal on which
    the bend's phase and the radius grow together, the same for every layer.
    Returns the elements, parts and kinds of the cut mesh, the split quads' second
    triangles appended."""
    positions, phase, radius = folded.positions, folded.phase, folded.radius
    elements, part = folded.mesh.elements, folded.mesh.part
    quad = np.flatnonzero(candidates & (elements[:, 3] >= 0))
    if not len(quad):
        return elements, part, kind
    q = elements[quad]
    x = positions[q]
    twist = x[:, 0] - x[:, 1] + x[:, 2] - x[:, 3]
    normal = np.cross(x[:, 2] - x[:, 0], x[:, 3] - x[:, 1])
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300)
    size = np.maximum(np.linalg.norm(x[:, 2] - x[:, 0], axis=1),
                      np.linalg.norm(x[:, 3] - x[:, 1], axis=1))
    warped = np.abs(np.einsum("ij,ij->i", twist, normal)) > WARP_LIMIT * size
    if not warped.any():
        return elements, part, kind
    quad, q = quad[warped], q[warped]
    co02 = (phase[q[:, 2]] - phase[q[:, 0]]) * (radius[q[:, 2]] - radius[q[:, 0]])
    co13 = (phase[q[:, 3]] - phase[q[:, 1]]) * (radius[q[:, 3]] - radius[q[:, 1]])
    along02 = co02 >= co13
    first = np.where(along02[:, None], q[:, [0, 1, 2]], q[:, [1, 2, 3]])
    second = np.where(along02[:, None], q[:, [0, 2, 3]], q[:, [1, 3, 0]])
    elements = elements.copy()
    elements[quad, :3], elements[quad, 3] = first, -1
    extra = np.concatenate([second, -np.ones((len(quad), 1), dtype=elements.dtype)], axis=1)
    return (np.concatenate([elements, extra]), np.concatenate([part, part[quad]]),
            np.concatenate([kind, kind[quad]]))
