"""tuck(): one tuck of a layered mesh, with the fold's guarantees (closed and oriented,
reference kept, no penetration, the area kept) or a refusal naming the reason
(docs/method.md, "Tucks").
"""
import numpy as np

from ..cut import cut_region
from ..errors import AirbagFoldError
from ..fold import FLAT_STRAIN, penetrating_pairs
from ..fold.area_correction import signed_area_change
from ..fold.spec import SNAP_ROWS
from ..geometry import element_side_strains
from ..layered_mesh import KIND_BEND, KIND_FLAT, KIND_RIM, KIND_TRANSIENT, LayeredMesh
from ..topology import element_any, element_max, element_min
from .layers import inner_sheets
from .placement import place, row_rates
from .spec import MAX_TUCK_AREA_CHANGE
from .stack import TuckStack


def tuck(mesh, spec, check_penetration=True):
    """Tuck `mesh` (a LayeredMesh) by `spec` (a TuckSpec); returns the new LayeredMesh.

    The mesh is cut along the two half turns' rows, every node placed (placement.py), the
    elements of the half turns made bends, moved fabric strained in its plane transient.
    Refused with the reason when the flaps find no room, the lift reaches the rim, the
    area changes or the result penetrates itself."""
    spec.validate()
    stack = TuckStack.of(mesh, spec)
    moves = None
    if spec.inner:
        moves = inner_sheets(mesh, stack)
        beyond = stack.frame.across(mesh.positions) > stack.eps
        if not (moves & beyond).any():
            raise AirbagFoldError(
                f"the tuck line through {tuple(spec.point)} has no flap beyond it between "
                "the outer layers: an inner tuck pushes in the flap of an earlier tuck")
        stack = stack.reaching(float(stack.frame.across(mesh.positions)[moves & beyond].max()),
                               spec)
    rows, cf = int(spec.bend_resolution), spec.chord_factor
    cut, moves = _cut_rows(mesh, stack, rows, cf, moves)
    placed = place(stack, cut.positions, cf, rows, moves)
    _check_room(cut, stack, spec, placed)
    out = LayeredMesh(placed.positions, cut.reference, cut.elements, cut.part,
                      _kinds(cut, placed))
    change = float(signed_area_change(out))
    if abs(change) > MAX_TUCK_AREA_CHANGE:
        raise AirbagFoldError(
            f"the tuck would change the fabric area by {100 * change:+.3f} % (more than "
            f"{100 * MAX_TUCK_AREA_CHANGE:g} %); try a longer ramp or a smaller width")
    if check_penetration:
        pairs = penetrating_pairs(out, mesh)
        if len(pairs):
            where = out.positions[out.elements[pairs[0, 0], :3]].mean(axis=0)
            raise AirbagFoldError(
                f"the tuck would make the fabric penetrate itself ({len(pairs)} element "
                f"pairs intersect, the first near ({where[0]:.1f}, {where[1]:.1f}, "
                f"{where[2]:.1f}) mm); try another line, a larger width or a longer ramp")
    return out


def _cut_rows(mesh, stack, rows, chord_factor, moves):
    """The mesh cut conformingly along the line and the half turns' rows
    t = k pi rho / rows (k = 0..rows), rho at full width; and `moves` (None, or the nodes
    on the sheets an inner tuck moves) on the cut mesh's nodes."""
    x = mesh.positions
    t = stack.frame.across(x)
    rho = row_rates(stack, stack.frame.along(x), x[:, 2], chord_factor)
    fields = [t - (k / rows) * np.pi * rho for k in range(rows + 1)]
    el = mesh.elements
    band = (element_min(fields[-1], el) < 0) & (element_max(fields[0], el) > 0)
    spacing = np.pi * float(np.min(rho[t > stack.eps])) / rows
    if moves is not None:
        band &= element_max(moves.astype(float), el) > 0.0     # only the inner sheets bend
    carry = [] if moves is None else [moves.astype(float)]
    cut, info = cut_region(mesh, fields, band, carry=carry, snap_limit=SNAP_ROWS * spacing)
    return cut, None if moves is None else info["carry"][0] > 0.5


def _check_room(cut, stack, spec, placed):
    """Refuse a tuck whose flaps find no room between the parted layers (where the width
    has faded toward an end of the line but the part beyond reaches far), or whose lift
    reaches the stationary rim (the stationary side is too short for the depth)."""
    x = cut.positions
    t, v = stack.frame.across(x), stack.frame.along(x)
    cramped = placed.moving & (stack.width_at(v) < spec.clearance) & (t > spec.ramp)
    if cramped.any():
        i = np.flatnonzero(cramped)[np.argmax(t[cramped])]
        raise AirbagFoldError(
            f"the part beyond the tuck line reaches {t[i]:.1f} mm beyond it near "
            f"({x[i, 0]:.1f}, {x[i, 1]:.1f}) mm, where the line meets the rim: the tucked "
            f"flap finds no room there (the layers part only {spec.ramp:g} mm, the ramp, "
            "inside the ends of the line); a tuck needs the part beyond the line to narrow "
            "toward the ends of the line")
    rim = np.zeros(cut.n_nodes, dtype=bool)
    rim_el = cut.elements[cut.kind == KIND_RIM]
    rim[rim_el[rim_el >= 0]] = True
    lifted = rim & ~placed.moving & (placed.positions[:, 2] - x[:, 2] > spec.clearance)
    if lifted.any():
        i = np.flatnonzero(lifted)[np.argmax(placed.positions[lifted, 2] - x[lifted, 2])]
        raise AirbagFoldError(
            f"the tuck parts the stationary layers over {-stack.full_lift_until + spec.ramp:.1f}"
            f" mm beyond the line, which reaches the rim near ({x[i, 0]:.1f}, "
            f"{x[i, 1]:.1f}) mm: the stationary side is too short for a tuck "
            f"{stack.depth:.1f} mm deep; move the line toward the edge or shorten the ramp"
            + ("; to tuck into the flap of an earlier tuck, tuck only its inner layers "
               "(inner)" if stack.thicknesses.max() > 0 and not stack.inner else ""))


def _kinds(cut, placed):
    """Element kinds after the tuck: moved panel fabric in a half turn is bend, moved flat
    fabric strained in its plane is transient."""
    kind = cut.kind.copy()
    el = cut.elements
    safe, valid = np.maximum(el, 0), el >= 0
    moved = (placed.positions != cut.positions).any(axis=1)
    el_moved = element_any(moved, el)
    el_moving = element_any(placed.moving, el)
    mid_phase = np.where(valid, placed.phase[safe], 0.0).sum(axis=1) / valid.sum(axis=1)
    panel = (kind == KIND_FLAT) | (kind == KIND_TRANSIENT)
    kind[panel & el_moving & (mid_phase < 1.0)] = KIND_BEND
    flat_moved = np.flatnonzero((kind == KIND_FLAT) & el_moved)
    if len(flat_moved):
        strained = (np.abs(element_side_strains(placed.positions, cut.reference,
                                                el[flat_moved])) > FLAT_STRAIN).any(axis=1)
        kind[flat_moved[strained]] = KIND_TRANSIENT
    return kind

