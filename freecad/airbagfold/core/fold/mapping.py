"""One attempt's mapping: the mesh cut along the new bend's rows, every node placed.

Each layer crossing the fold line forks into a stationary layer, a bend and a folded layer
(the paper, section 4).  The mesh is cut (conforming, see cut.py) along the level sets
t = k pi rho / N, so that mesh lines follow the bend boundaries and every element lies
within one chord; a moving node then lies on its chord of the half turn at the share
t / (pi rho), and beyond t = pi rho on the folded flat, mirrored.  An earlier bend parallel
to the line, on the folded flat, may roll instead (rolling.py).
"""
from dataclasses import dataclass, field

import numpy as np

from ..cut import cut_region
from ..errors import AirbagFoldError
from ..layered_mesh import KIND_RIM, LayeredMesh
from ..rolling import corner_vertices, find_rolling_bends, zone_nodes
from ..topology import element_any, element_max, element_min
from .axis import BendAxis, mesh_scale
from .rate_field import RateProblem
from .spec import SNAP_ROWS, FoldSpec
from .unbent import solve_unbent, unbent_fabric, unfree


@dataclass(frozen=True)
class FoldTask:
    """The fold its attempts try: the mesh, the spec, where the axis lies."""
    mesh: LayeredMesh
    spec: FoldSpec
    axis_base: float            # the axis lies half the width beyond it (see axis.axis_base)
    element_size: float         # h, a typical element size of `mesh`
    # what the attempts share (the rate field's couplings); new with every task, replace()
    # included
    memo: dict = field(default_factory=dict, init=False, repr=False, compare=False)


@dataclass(frozen=True)
class Attempt:
    """How one attempt holds the fabric (see attempts.py for the order they are tried in)."""
    connector_pull: float       # pull of the connectors toward their own rate (solve_rho)
    roll: bool = False          # earlier bends parallel to the line roll (else are held)
    unbent_rigid: bool = True   # fabric that does not cross the line turns rigidly (else
                                # it is wrapped into the bend like the rest)
    joined: int = 0             # earlier bends joined: 0, ACROSS or NESTED (rate_edges)
    area_share: float = 1.0     # share of the area defect restored (area_correction.py)
    outermost: bool = False     # connectors held on their outermost layer's rate (rate_field)


@dataclass(frozen=True)
class FoldedCut:
    """One attempt's cut mesh and, per node of it, what the fold does there.  `mesh` keeps
    the positions before the fold, `positions` holds them after it."""
    mesh: LayeredMesh           # cut along the bend rows (and a rolling U's corner lines)
    axis: BendAxis
    across: np.ndarray          # t, distance across the line into the moving side
    along: np.ndarray           # v, coordinate along the line
    radius: np.ndarray          # R, distance from the axis at the node's height
    rho: np.ndarray             # the rate field (see rate_field.py)
    phase: np.ndarray           # t / (pi rho): 0..1 through the half turn, > 1 on the flat
    moving: np.ndarray          # on the moving side
    unbent: np.ndarray          # turns rigidly without bending (see unbent.py)
    rolled: np.ndarray          # placed by a rolling bend
    rolled_onto_a: np.ndarray   # rolled fabric that now lies on the U's flat a (z_a)
    rolled_onto_b: np.ndarray   # ... on its flat b
    positions: np.ndarray       # where the fold takes each node
    tilt_tolerance: float       # moved fabric whose height changes more than this is tilted
    found_unbent: bool          # some moving fabric was found not to cross the line


def _rolls_on_the_flat(bend, axis, margin):
    """Whether the bend and the fabric it will take in lie beyond the new bend, on the
    mirrored flat (a bend inside the new bend is held, not rolled)."""
    chord_factor = axis.chord_factor
    r_a, r_b = axis.radius(bend.z_a), axis.radius(bend.z_b)
    sigma = np.pi * abs(r_a - r_b) * chord_factor / 2.0
    bend_end = np.pi * max(r_a, r_b) * chord_factor
    nearest = bend.t_end - (sigma + margin) if bend.bulge > 0 else \
        bend.t_end - 0.5 * (bend.z_b - bend.z_a) - margin
    return nearest > bend_end


def fold_cut(task, attempt):
    """The mesh cut and mapped for one attempt at the fold: the connectors held as
    `attempt` says (see solve_rho), earlier bends parallel to the line rolling (see
    rolling.py) or held, fabric that does not cross the line turning rigidly or wrapped
    into the bend.  Returns a FoldedCut, or None when the attempt rolls and no bend can
    roll (holding is then the same fold)."""
    mesh, spec, h = task.mesh, task.spec, task.element_size
    x = mesh.positions
    scale = mesh_scale(x)
    eps = 1e-9 * scale
    axis = BendAxis.at(spec, task.axis_base)
    frame, n_rows = axis.frame, axis.rows
    t = frame.across(x)
    moving = t > eps
    if not moving.any():
        raise AirbagFoldError("the fold line leaves nothing to move: the whole bag lies on the "
                              f"stationary side of the line through {tuple(spec.point)}")
    if moving.all() or not (t < -eps).any():
        raise AirbagFoldError("the fold line misses the bag: the whole bag would move "
                              f"(line through {tuple(spec.point)})")
    reach = float(t.max())
    z = x[:, 2]
    radius_eff = axis.isometric(axis.radius(z))
    innermost = 0.5 * spec.width * axis.chord_factor
    if reach < np.pi * innermost:
        raise AirbagFoldError(
            f"the part beyond the fold line is only {reach:.3g} mm wide, less than the "
            f"{np.pi * innermost:.3g} mm the bend needs: too small to fold with width "
            f"{spec.width:g} mm")
    bend_zone = moving & (t <= np.pi * radius_eff + h)
    v = frame.along(x)
    tol = 1e-6 * scale
    bends = []
    margin = 1.5 * h
    if attempt.roll:
        found = find_rolling_bends(mesh, t, v, 0.0, tol)
        if attempt.unbent_rigid and found:
            # a bend in fabric that turns rigidly keeps its shape without rolling
            rigid, _ = unbent_fabric(mesh, moving)
            if rigid is not None:
                found = [b for b in found if not rigid[b.nodes].any()]
        # concentric bends (the layers of one earlier fold) roll together or not at all
        groups = {}
        for b in found:
            key = (round(b.t_end / (1e3 * tol)), b.bulge, round(b.z_mid / (1e3 * tol)))
            groups.setdefault(key, []).append(b)
        bends = [b for group in groups.values()
                 if all(_rolls_on_the_flat(b, axis, 0.5 * h) for b in group) for b in group]
        if not bends:
            return None
    rolling_el = np.zeros(mesh.n_elements, dtype=bool)
    for bend in bends:
        rolling_el[bend.elements] = True
    if bends:
        # rim strips closing the rolling bends' ends roll with them
        el0 = mesh.elements
        in_bend_nodes = np.zeros(mesh.n_nodes, dtype=bool)
        for bend in bends:
            in_bend_nodes[bend.nodes] = True
        rolling_el |= (mesh.kind == KIND_RIM) & np.where(el0 >= 0, in_bend_nodes[
            np.maximum(el0, 0)], True).all(axis=1)
    exclude = rolling_el if bends else None
    free, held = unbent_fabric(mesh, moving, exclude) if attempt.unbent_rigid else (None, None)
    found_unbent = free is not None
    if free is not None and bends:
        # fabric riding a rolling bend's path is mapped by the bend
        free, held = unfree(mesh, free, held, in_bend_nodes)
    problem = RateProblem(mesh, radius_eff, moving, bend_zone, t, attempt.connector_pull,
                          exclude, attempt.joined, attempt.outermost, task.memo)
    rho, free = solve_unbent(problem, free, held, n_rows)
    for bend in bends:
        bend.set_rho(v, z, rho, tol)

    # cut along t = k pi rho / N (k = 0..N); rho rides along as a field that is never zero
    fields = [t - (k / n_rows) * np.pi * rho for k in range(n_rows + 1)]
    row_spacing = np.pi * float(np.min(rho[moving])) / n_rows
    # only elements reaching into the bend band can be cut
    el = mesh.elements
    safe = np.maximum(el, 0)
    valid = el >= 0
    lo = element_min(fields[-1], el)     # t - pi rho
    hi = element_max(fields[0], el)      # t
    band = (lo < 0) & (hi > 0)
    if free is not None:
        band &= ~element_any(free, el)       # turns rigidly: never cut
    limits = [SNAP_ROWS * row_spacing] * len(fields)
    for bend in bends:
        # the material lines that will lie on the U's corners once it has rolled
        zone = zone_nodes(bend, t, v, z, margin, tol)
        band |= np.where(valid, zone[safe], False).any(axis=1)
        s_path = bend.path_parameter(t, z)
        corners = corner_vertices(bend)
        chord = float(np.min(np.diff(bend.vertex_s[corners])))
        sigma = bend.sigma(v)
        for j in corners:
            fields.append(s_path - (bend.vertex_s[j] - sigma))
            limits.append(SNAP_ROWS * chord)
    cut, info = cut_region(mesh, fields, band, carry=[rho], snap_limit=np.array(limits))
    rho = info["carry"][0]
    x = cut.positions
    t = frame.across(x)
    v = frame.along(x)
    z = x[:, 2]
    radius = axis.radius(z)
    moving = t > eps
    unbent = np.zeros(cut.n_nodes, dtype=bool)
    if free is not None:
        unbent[:mesh.n_nodes] = free                   # the cut adds no node to it

    # map moving nodes: chords of the half turn, then the mirrored flat
    phase = np.where(moving, t / (np.pi * rho), 0.0)           # 0..1 in the bend, >1 beyond
    phase = np.where(unbent, np.maximum(phase, 1.0 + 1e-6), phase)     # on the flat
    in_bend = moving & (phase < 1.0)
    k = np.clip(np.floor(phase * n_rows + 1e-9), 0, n_rows - 1)
    frac = np.clip(phase * n_rows - k, 0.0, 1.0)
    a0 = k * np.pi / n_rows
    a1 = (k + 1) * np.pi / n_rows
    u0, w0 = np.sin(a0), -np.cos(a0)
    u1, w1 = np.sin(a1), -np.cos(a1)
    bend_t = radius * (u0 + (u1 - u0) * frac)
    bend_z = radius * (w0 + (w1 - w0) * frac)
    flat_t = -(t - np.pi * rho)
    new_t = np.where(in_bend, bend_t, flat_t)
    lift = np.where(in_bend, bend_z, radius)                  # along +z for over folds
    z_c = axis.height
    new_z = z_c + lift if axis.over else z_c - lift
    new_t = np.where(moving, new_t, t)
    new_z = np.where(moving, new_z, z)
    rolled_onto_a = np.zeros(cut.n_nodes, dtype=bool)
    rolled_onto_b = np.zeros(cut.n_nodes, dtype=bool)
    rolled = np.zeros(cut.n_nodes, dtype=bool)
    for bend in bends:
        # a rolling bend's fabric runs along its path by sigma, then mirrors with rho_mid
        zone = zone_nodes(bend, t, v, z, margin, tol) & moving & (phase >= 1.0)
        target = bend.path_parameter(t[zone], z[zone]) + bend.sigma(v[zone])
        tp, zp = bend.path_point(target)
        new_t[zone] = np.pi * bend.rho_mid(v[zone]) - tp
        new_z[zone] = 2 * z_c - zp
        rolled[zone] = True
        rolled_onto_a[zone] = target <= 1e-9
        rolled_onto_b[zone] = target >= bend.length - 1e-9
    positions = frame.point + v[:, None] * frame.direction \
        + (frame.sign * new_t)[:, None] * frame.normal
    positions[:, 2] = new_z
    positions[~moving] = x[~moving]
    return FoldedCut(cut, axis, t, v, radius, rho, phase, moving, unbent, rolled,
                     rolled_onto_a, rolled_onto_b, positions, tol, found_unbent)
