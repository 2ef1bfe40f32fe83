"""Transient-patch relaxation: the nodes of the strained fabric a fold leaves behind are
placed by constrained least squares so that the fabric's shape changes least.

After a fold every moving node lies on its layer's folded surface: the flat before the
line, the chords of the half turn, the mirrored flat, all cylinders about axes parallel to
the fold line.  A node may slide on that surface without leaving it: along the fold line
(v), and across it along its own segment of the cross-section (arc length a), as long as it
stays within that segment so that every element keeps lying on one chord or flat.  Those
bounds are the clearance constraints: layers stay on their own surfaces, which keep their
spacing.  Nodes on a segment's end line (a bend line of the conforming cut) keep their arc
length.

Objective, in the least-squares sense: the logarithmic strain s = ln(l / l_ref) of every
edge and quad diagonal of the elements touching the free nodes (stretch and shortening weigh
alike), as s sqrt(1 + (s / 0.1)^2) so that strains beyond 10 % weigh like their square and
a few badly distorted edges are not traded for many slightly better ones, the edges of the
rim strip five times (one gap high, it shears out of shape at the least offset); a penalty
on any triangle of a level layer that shrinks below a share of its reference area in the
developed (a, v) plane of its surface (so no element inverts); and the relative change of
the relaxed elements' total area.

Method: Levenberg-Marquardt with sparse direct solves (scipy), the bounds kept by
projection, the dense area row by Sherman-Morrison.  The problem is stiff (rim edges one
gap long beside panel edges of the element size) and its conditioning worsens with mesh
refinement, which is where gradient methods lose (nlopt's bound-constrained L-BFGS on the
same objective took three to five times as long: docs/benchmarks.md).
A relaxation that raises the worst strain of the edges it touches by more than a quarter
is dropped.
"""
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from .geometry import area_gradient, element_areas
from .topology import unique_edges

MIN_AREA_RATIO = 0.3        # a triangle of a level layer keeps this share of its area
INVERSION_PENALTY = 1e2     # weight of the area shortfall against the strain
ITERATIONS = 5              # Gauss-Newton steps at most
CONVERGED = 1e-4            # relative decrease of the objective that ends the iterations
WORST_STRAIN_GROWTH = 1.25  # a relaxation may raise the worst strain by this factor
STRAIN_SCALE = 0.1          # strains beyond this weigh like their square (see residuals)
JOINT_WEIGHT = 5.0          # weight of the edges of joints (rim strip) against panel edges
AREA_WEIGHT = 1e2           # weight of the relative area change of the relaxed fabric


def element_segments(elements, n_nodes):
    """Node pairs to keep at length: edges, and for quads both diagonals."""
    quads = elements[elements[:, 3] >= 0]
    edges, _ = unique_edges(elements, n_nodes)
    return np.concatenate([edges, quads[:, [0, 2]], quads[:, [1, 3]]])


def corner_triangles(elements):
    """Corner triangles of every element (a quad gives all four) and their element."""
    tri = np.flatnonzero(elements[:, 3] < 0)
    quad = np.flatnonzero(elements[:, 3] >= 0)
    q = elements[quad]
    corners = np.concatenate([elements[tri, :3], q[:, [0, 1, 2]], q[:, [0, 2, 3]],
                              q[:, [0, 1, 3]], q[:, [1, 2, 3]]])
    return corners, np.concatenate([tri] + [quad] * 4)


@dataclass
class SlideSurfaces:
    """Where the free nodes may slide: on their layers' surfaces, across the line by arc
    length within bounds and along it."""
    tangent: np.ndarray         # (n, 3) unit vector of increasing arc length at each node
    arc: np.ndarray             # (n,) developed coordinate across the line, mm
    arc_bounds: np.ndarray      # (n, 2) its limits (equal: the node keeps its arc length)
    along: np.ndarray           # (3,) unit vector of the fold line
    level: np.ndarray           # (m,) bool, elements of one layer (kept from inverting in
                                # the developed (a, v) plane)
    orientation: np.ndarray     # (m,) +1/-1, the sign their (a, v) area had before the fold
    max_shift: float            # mm, the farthest a node may slide


def relax(positions, reference, elements, free, surfaces):
    """New positions with the `free` nodes relaxed on their `surfaces` (SlideSurfaces), and
    a summary.  positions, reference: (n, 3); elements: (m, 4), -1 for a triangle's fourth
    node; free: (n,) bool."""
    tangent, arc, arc_bounds, along = (surfaces.tangent, surfaces.arc, surfaces.arc_bounds,
                                       surfaces.along)
    level, orientation, max_shift = surfaces.level, surfaces.orientation, surfaces.max_shift
    n = len(positions)
    if not free.any():
        return positions, {"relaxed_nodes": 0}
    safe = np.maximum(elements, 0)
    touching = (free[safe] & (elements >= 0)).any(axis=1)
    touched = elements[touching]
    pairs = element_segments(touched, n)
    pairs = pairs[free[pairs[:, 0]] | free[pairs[:, 1]]]
    ref_sq = np.sum((reference[pairs[:, 0]] - reference[pairs[:, 1]]) ** 2, axis=1)
    pairs, ref_sq = pairs[ref_sq > 0], ref_sq[ref_sq > 0]
    i, j = pairs[:, 0], pairs[:, 1]
    # edges of joints between layers (the rim strip: one gap high) weigh more: the least
    # offset between its two layers shears it out of shape
    joint = elements[touching & ~level]
    joint_keys = np.unique(np.sort(element_segments(joint, n), axis=1) @ [n, 1]) \
        if len(joint) else np.zeros(0, dtype=np.int64)
    seg_weight = np.where(np.isin(np.sort(pairs, axis=1) @ [n, 1], joint_keys),
                          JOINT_WEIGHT, 1.0)
    chosen = np.flatnonzero(touching & level)
    tri, owner = corner_triangles(elements[chosen])
    tri_sign = orientation[chosen][owner]
    r = reference[tri]
    floor = MIN_AREA_RATIO * 0.5 * np.linalg.norm(np.cross(r[:, 1] - r[:, 0],
                                                           r[:, 2] - r[:, 0]), axis=1)
    keep = floor > 0
    tri, tri_sign, floor = tri[keep], tri_sign[keep], floor[keep]
    area_start = float(element_areas(positions, touched).sum())
    area_weight = AREA_WEIGHT * np.sqrt(len(i)) / area_start

    nodes = np.flatnonzero(free)
    slide_nodes = nodes[arc_bounds[nodes, 1] > arc_bounds[nodes, 0]]
    # variables: arc shifts of the sliding nodes, then shifts along the line of all free ones
    n_slide = len(slide_nodes)
    var_a = -np.ones(n, dtype=np.int64)
    var_a[slide_nodes] = np.arange(n_slide)
    var_v = -np.ones(n, dtype=np.int64)
    var_v[nodes] = n_slide + np.arange(len(nodes))
    k = n_slide + len(nodes)
    lower = np.concatenate([np.maximum(arc_bounds[slide_nodes, 0] - arc[slide_nodes],
                                       -max_shift), np.full(len(nodes), -max_shift)])
    upper = np.concatenate([np.minimum(arc_bounds[slide_nodes, 1] - arc[slide_nodes],
                                       max_shift), np.full(len(nodes), max_shift)])
    v0 = positions @ along
    penalty = np.sqrt(INVERSION_PENALTY)

    def place(x):
        da = np.zeros(n)
        dv = np.zeros(n)
        da[slide_nodes] = x[:n_slide]
        dv[nodes] = x[n_slide:]
        return positions + da[:, None] * tangent + dv[:, None] * along, arc + da, v0 + dv

    def residuals(x, jacobian=False):
        """Residual vector and, on request, its sparse Jacobian and the area row."""
        p, ua, uv = place(x)
        diff = p[i] - p[j]
        sq = np.maximum(np.sum(diff * diff, axis=1), 1e-300)
        log_strain = 0.5 * np.log(sq / ref_sq)
        # r^2 = s^2 + s^4 / s0^2: strains beyond STRAIN_SCALE weigh like their square, so a
        # few badly distorted edges cannot be bought with many slightly better ones
        grow = np.sqrt(1.0 + (log_strain / STRAIN_SCALE) ** 2)
        r_seg = seg_weight * log_strain * grow
        a0, a1, a2 = (ua[tri[:, c]] for c in range(3))
        b0, b1, b2 = (uv[tri[:, c]] for c in range(3))
        area = 0.5 * tri_sign * ((a1 - a0) * (b2 - b0) - (a2 - a0) * (b1 - b0))
        active = area < floor
        r_tri = penalty * np.where(active, (floor - area) / floor, 0.0)
        r_area = area_weight * (float(element_areas(p, touched).sum()) - area_start)
        res = np.concatenate([r_seg, r_tri])
        if not jacobian:
            return res, r_area, None, None
        rows, cols, vals = [], [], []

        def add(row, node, d_a, d_v):
            for var, value in ((var_a[node], d_a), (var_v[node], d_v)):
                ok = var >= 0
                rows.append(row[ok])
                cols.append(var[ok])
                vals.append(value[ok])

        g = (seg_weight * (grow + (log_strain / STRAIN_SCALE) ** 2 / grow) / sq)[:, None] * diff
        row = np.arange(len(i))
        add(row, i, np.sum(g * tangent[i], axis=1), g @ along)
        add(row, j, -np.sum(g * tangent[j], axis=1), -(g @ along))
        act = np.flatnonzero(active)
        c = -penalty * 0.5 * tri_sign[act] / floor[act]
        A0, A1, A2, B0, B1, B2 = a0[act], a1[act], a2[act], b0[act], b1[act], b2[act]
        row = len(i) + act
        add(row, tri[act, 0], c * (B1 - B2), c * (A2 - A1))
        add(row, tri[act, 1], c * (B2 - B0), c * (A0 - A2))
        add(row, tri[act, 2], c * (B0 - B1), c * (A1 - A0))
        jac = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows),
                                                    np.concatenate(cols))),
                            shape=(len(res), k))
        grad = area_weight * area_gradient(p, touched)
        area_row = np.concatenate([np.sum(grad[slide_nodes] * tangent[slide_nodes], axis=1),
                                   grad[nodes] @ along])
        return res, r_area, jac, area_row

    x0 = np.zeros(k)
    res, r_area, _, _ = residuals(x0)
    before = float(res @ res) + r_area ** 2
    x, energy, solves = _levenberg_marquardt(residuals, x0, lower, upper)
    out, _, _ = place(x)
    # least squares may buy many small strains with a few large ones: a relaxation that
    # raises the worst strain of the edges it touches markedly is not kept
    edges, _ = unique_edges(touched, n)
    p99_before, worst_before = _edge_strain_figures(positions, reference, edges)
    p99_after, worst_after = _edge_strain_figures(out, reference, edges)
    kept = worst_after <= WORST_STRAIN_GROWTH * worst_before
    return (out if kept else positions), {
        "relaxed_nodes": int(len(nodes)), "objective_before": before,
        "objective_after": energy, "evaluations": solves, "kept": bool(kept),
        "p99_strain": (p99_before, p99_after), "worst_strain": (worst_before, worst_after)}


def _levenberg_marquardt(residuals, x, lower, upper):
    """Minimise |r(x)|^2 + r_area(x)^2 within the bounds; returns x, objective, solves."""
    res, r_area, jac, area_row = residuals(x, True)
    energy = float(res @ res) + r_area ** 2
    damping = 1e-3
    solves = 0
    for _ in range(ITERATIONS):
        normal = (jac.T @ jac).tocsc()
        diag = normal.diagonal()
        if not diag.max(initial=0.0) > 0:
            break                     # no residual depends on the free nodes: nothing to do
        rhs = -(jac.T @ res) - area_row * r_area
        trial_energy = energy
        while damping < 1e6:
            # (N + damping D + u u^T) step = rhs, the dense area row by Sherman-Morrison
            solves += 1
            try:
                lu = splu((normal + sp.diags(damping * (diag + 1e-12 * diag.max()))).tocsc())
            except RuntimeError:      # singular to working precision: damp harder
                damping *= 4.0
                continue
            y, w = lu.solve(rhs), lu.solve(area_row)
            step = y - w * (area_row @ y) / (1.0 + area_row @ w)
            # a factorisation costs more than a few residuals: shorten the step before
            # raising the damping
            for fraction in (1.0, 0.5, 0.25):
                trial = np.clip(x + fraction * step, lower, upper)
                trial_res, trial_area, _, _ = residuals(trial)
                trial_energy = float(trial_res @ trial_res) + trial_area ** 2
                if trial_energy < energy:
                    break
            if trial_energy < energy:
                if fraction == 1.0:
                    damping = max(damping / 3.0, 1e-7)
                break
            damping *= 4.0
        if not trial_energy < energy:
            break
        converged = energy - trial_energy < CONVERGED * energy
        x, energy = trial, trial_energy
        if converged:
            break
        res, r_area, jac, area_row = residuals(x, True)
    return x, energy, solves


def _edge_strain_figures(positions, reference, edges):
    """99th percentile and maximum of |l - l_ref| / l_ref over the edges."""
    i, j = edges[:, 0], edges[:, 1]
    ref = np.linalg.norm(reference[i] - reference[j], axis=1)
    strain = np.abs(np.linalg.norm(positions[i] - positions[j], axis=1) - ref) / ref
    return float(np.percentile(strain, 99)), float(strain.max())
