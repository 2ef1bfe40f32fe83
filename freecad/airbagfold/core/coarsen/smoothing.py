"""Smoothing, for specks on curved fabric (where a bend crosses an earlier one): a node
whose star holds an element shorter than SPECK_FACTOR x the target moves towards the
centroid of its star's other nodes, kept on its old star's surface (or on the feature
line it lies on) and then put on the input surface there, where that lowers the mass
mass scaling would add over the star by a tenth without shortening its least
characteristic length.  Relocation (core/relocate.py) moves nodes only where the
surface stays exactly what it was (planar stars, creases); here the new star may chord
across the old one's curve, with the node's input position and those its star held
within the tolerance of the new star (surface).  A moved node lies on an input element
and takes the exact reference of its point there, as a relocated one does.
"""
from dataclasses import replace

import numpy as np

from ..intersect import closest_points_on_triangles
from ..layered_mesh import KIND_RIM
from ..quality import characteristic_length
from .elements import NodeStars, corner_nodes, cyclic_nodes, touching
from .features import feature_lines
from .merge import scaling_mass
from .metrics import element_metrics, per_candidate
from .surface import held_points, nearness
from .spec import (METRIC_RTOL, MIN_JACOBIAN, NORMAL_COS, SLIVER_FACTOR, SPECK_FACTOR,
                   SPECK_NORMAL_COS, SPECK_STRAIN, SPECK_WARPAGE)

SMOOTH_PASSES = 4
TRIALS = (1.0, 0.6, 0.3)       # fractions of the way to the star's centroid
SMOOTH_CHEAPER = 0.9           # a move must lower the star's mass-scaling mass this much


def smooth_passes(work, spec, frozen, source):
    """Smoothing passes until none moves a node; returns the mesh and the moved nodes."""
    moved = np.zeros(work.n_nodes, dtype=bool)
    for _ in range(SMOOTH_PASSES):
        work, now = smooth_pass(work, spec, frozen, source)
        if not now.any():
            break
        moved |= now
    return work, moved


def smooth_pass(work, spec, frozen, source):
    """One pass of independent moves (no two moved nodes share an element); source: the
    input's relocate.SourceMap."""
    pos, ref, el = work.positions, work.reference, work.elements
    n = work.n_nodes
    none = np.zeros(n, dtype=bool)
    cl = characteristic_length(pos, el)
    speck = cl < SPECK_FACTOR * spec.target_size
    if not speck.any():
        return work, none
    needy = np.zeros(n, dtype=bool)
    needy[corner_nodes(el[speck]).ravel()] = True
    # stars and feature lines from the elements at the needy nodes (whole for those)
    near = touching(el, needy)
    lines = feature_lines(el[near], work.groups()[near], n)
    # nodes off the rim, not held, off feature lines or on one (then they move along it)
    held = frozen | ((lines.degree != 0) & (lines.degree != 2))
    held[corner_nodes(el[near][work.kind[near] == KIND_RIM]).ravel()] = True
    cand = np.flatnonzero(needy & ~held)
    if not len(cand):
        return work, none
    stars = NodeStars.of(el, n, near)
    ci, e = stars.rows(cand, np.arange(len(cand)))
    k = len(cand)
    cl_old = per_candidate(cl[e], ci, np.minimum, np.inf, k)
    # independent: the neediest candidate at every element of its star wins
    rank = np.empty(k, dtype=np.int64)
    rank[np.lexsort((cand, cl_old))] = np.arange(k)
    best = np.full(len(el), np.iinfo(np.int64).max)
    np.minimum.at(best, e, rank[ci])
    lost = per_candidate((best[e] != rank[ci]).astype(float), ci, np.maximum, 0.0, k) > 0
    win = np.flatnonzero(~lost)
    rows = ~lost[ci]
    ci, e = np.searchsorted(win, ci[rows]), e[rows]
    cand, cl_old, k = cand[win], cl_old[win], len(win)
    old = cyclic_nodes(el[e])
    a = cand
    m_old = element_metrics(pos, ref, el[e])
    other = old != a[ci][:, None]
    total = np.zeros((k, 3))
    np.add.at(total, ci, (pos[old] * other[:, :, None]).sum(axis=1))
    centroid = total / np.maximum(np.bincount(ci, other.sum(axis=1), minlength=k), 1)[:, None]
    held = held_points(work.holder, len(el), e, ci, a, np.arange(k))
    line_ends = _line_ends(lines, a, n)
    sliver_length = SLIVER_FACTOR * spec.target_size
    # the star's mass-scaling mass (merge.scaling_mass) is what a move must lower
    best_mass = SMOOTH_CHEAPER * per_candidate(scaling_mass(m_old, sliver_length), ci,
                                               np.add, 0.0, k)
    best_pos, best_ref = np.full((k, 3), np.nan), np.zeros((k, 3))
    best_row = np.full(len(held.node), -1, dtype=np.int64)
    trial_pos, trial_ref = pos.copy(), ref.copy()
    for t in TRIALS:
        target = pos[a] + t * (centroid - pos[a])
        x, x_ref = _on_star(pos, ref, el[e], ci, target, k)
        on_line = line_ends[:, 0] >= 0
        if on_line.any():
            x[on_line], x_ref[on_line] = _on_line(pos, ref, a[on_line], line_ends[on_line],
                                                  target[on_line])
        # the point of the input surface there: its exact material point
        x, x_ref, found = _on_input(source, x, x_ref, spec.tolerance)
        trial_pos[a], trial_ref[a] = x, x_ref
        m_new = element_metrics(trial_pos, trial_ref, el[e])
        good = _keeps_the_fabric(m_old, m_new, ci, k, spec) & found
        good &= per_candidate(m_new.length, ci, np.minimum, np.inf, k) >= cl_old
        mass = per_candidate(scaling_mass(m_new, sliver_length), ci, np.add, 0.0, k)
        better = good & (mass < best_mass)
        if better.any():
            near = nearness(trial_pos, work.origin, el[e], ci, held, k)
            better &= near.worst <= spec.tolerance
            best_mass = np.where(better, mass, best_mass)
            best_pos[better], best_ref[better] = x[better], x_ref[better]
            best_row = np.where(better[held.candidate], near.row, best_row)
    go = np.flatnonzero(~np.isnan(best_pos[:, 0]))
    if not len(go):
        return work, none
    pos, ref, holder = pos.copy(), ref.copy(), work.holder.copy()
    pos[a[go]], ref[a[go]] = best_pos[go], best_ref[go]
    take = best_row >= 0
    holder[held.node[take]] = e[best_row[take]]
    moved = none.copy()
    moved[a[go]] = True
    return replace(work, positions=pos, reference=ref, holder=holder), moved


def _keeps_the_fabric(m_old, m_new, ci, k, spec):
    """Per candidate, whether the moved star passes a speck merge's limits: area within
    the tolerance times its longest side, strain grown only where strained already,
    normals turned up to SPECK_NORMAL_COS (NORMAL_COS in the reference), the Jacobian and
    warpage as a speck's merge may leave them."""
    def per(values, how, init):
        return per_candidate(values, ci, how, init, k)
    longest = per(m_new.ref_side, np.maximum, 0.0)
    good = (np.abs(per(m_new.area_error, np.add, 0.0) - per(m_old.area_error, np.add, 0.0))
            <= np.maximum(METRIC_RTOL * per(m_old.ref_area, np.add, 0.0),
                          spec.tolerance * longest) + 1e-12)
    worst_old = per(m_old.worst_strain, np.maximum, 0.0)
    good &= (per(m_new.worst_strain, np.maximum, 0.0)
             <= worst_old + METRIC_RTOL + np.where(worst_old >= 1e-2, SPECK_STRAIN, 0.0))
    good &= (per(m_new.jacobian, np.minimum, np.inf)
             >= np.minimum(per(m_old.jacobian, np.minimum, np.inf), MIN_JACOBIAN) - 1e-9)
    good &= (per(m_new.warpage, np.maximum, 0.0)
             <= np.maximum(per(m_old.warpage, np.maximum, 0.0), SPECK_WARPAGE) + 1e-9)
    turn = np.einsum("ij,ij->i", m_new.normal, m_old.normal)
    turn_ref = np.einsum("ij,ij->i", m_new.ref_normal, m_old.ref_normal)
    bad = (turn < SPECK_NORMAL_COS) | (turn_ref < NORMAL_COS)
    return good & (per(bad.astype(float), np.maximum, 0.0) == 0)


def _on_star(pos, ref, star_el, ci, points, k):
    """Per candidate, the point of its star's elements (quads split along 0-2) nearest
    to points[k], and its reference (interpolated in the triangle it lies in)."""
    quad = star_el[:, 3] >= 0
    tris = np.concatenate([star_el[:, :3], star_el[quad][:, [0, 2, 3]]])
    owner = np.concatenate([ci, ci[quad]])
    x = points[owner].T
    q, w = closest_points_on_triangles(x, pos[tris].transpose(1, 2, 0))
    dist = np.linalg.norm(q - x, axis=0)
    order = np.lexsort((dist, owner))
    head = order[np.flatnonzero(np.concatenate([[True], owner[order][1:]
                                                != owner[order][:-1]]))]
    out, out_ref = np.array(points, dtype=float), np.zeros((k, 3))
    out[owner[head]] = q[:, head].T
    out_ref[owner[head]] = np.einsum("ij,jik->jk", w[:, head], ref[tris[head]])
    return out, out_ref


def _line_ends(lines, nodes, n):
    """Per node, its two neighbours along the feature line it lies on ((-1, -1) off
    lines)."""
    keys = lines.keys
    ends = np.concatenate([np.stack([keys // n, keys % n], axis=1),
                           np.stack([keys % n, keys // n], axis=1)])
    ends = ends[lines.degree[ends[:, 0]] == 2]
    ends = ends[np.argsort(ends[:, 0], kind="stable")]
    out = np.full((len(nodes), 2), -1, dtype=np.int64)
    at = np.searchsorted(ends[:, 0], nodes)
    has = (at < len(ends)) & (ends[np.minimum(at, len(ends) - 1), 0] == nodes)
    out[has, 0] = ends[at[has], 1]
    out[has, 1] = ends[at[has] + 1, 1]
    return out


def _on_line(pos, ref, nodes, ends, points):
    """The point of the two feature edges at each node nearest to points, and its
    reference (interpolated along the edge)."""
    best, best_ref = pos[nodes].copy(), ref[nodes].copy()
    least = np.linalg.norm(points - best, axis=1)
    for side in (0, 1):
        u = ends[:, side]
        d = pos[u] - pos[nodes]
        s = np.clip(np.einsum("ij,ij->i", points - pos[nodes], d)
                    / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300), 0.0, 0.95)
        x = pos[nodes] + s[:, None] * d
        dist = np.linalg.norm(points - x, axis=1)
        closer = dist < least
        least = np.where(closer, dist, least)
        best[closer] = x[closer]
        best_ref[closer] = (ref[nodes] + s[:, None] * (ref[u] - ref[nodes]))[closer]
    return best, best_ref


def _on_input(source, points, approx_ref, tolerance):
    """(points, references, found): per point, the nearest point of the input surface
    (source: relocate.SourceMap) among those within the tolerance of it, the one whose
    exact reference lies nearest to approx_ref (the layers folded over one another lie a
    gap apart in space, and far apart or a gap apart in the reference)."""
    out, out_ref = points.copy(), approx_ref.copy()
    found = np.zeros(len(points), dtype=bool)
    near = source.tree.query_ball_point(points, source.radius + tolerance)
    count = np.fromiter((len(x) for x in near), dtype=np.int64, count=len(points))
    if not count.sum():
        return out, out_ref, found
    owner = np.repeat(np.arange(len(points)), count)
    tris = source.corners[np.concatenate([np.asarray(x, dtype=np.int64) for x in near])]
    x = points[owner].T
    q, w = closest_points_on_triangles(x, source.pos[tris].transpose(1, 2, 0))
    ref_at = np.einsum("ij,jik->jk", w, source.ref[tris])
    miss = np.linalg.norm(ref_at - approx_ref[owner], axis=1)
    ok = np.linalg.norm(q - x, axis=0) <= tolerance
    miss[~ok] = np.inf
    order = np.lexsort((miss, owner))
    head = order[np.flatnonzero(np.concatenate([[True], owner[order][1:]
                                                != owner[order][:-1]]))]
    head = head[np.isfinite(miss[head])]
    out[owner[head]], out_ref[owner[head]] = q[:, head].T, ref_at[head]
    found[owner[head]] = True
    return out, out_ref, found
