"""Flips, for the slivers merges leave: two triangles sharing a side swap it for the other
diagonal of the quad they make, where a sliver among them (a cap, whose longest side is
nearly the sum of the other two, which no merge along a short side clears) gets a
quarter longer or more.  Nodes, positions and references stay; the input nodes the two
triangles held must stay within the tolerance of the new two (surface).
"""
import numpy as np

from ..topology import directed_edges
from .elements import bad_elements, shared_sides
from .metrics import element_metrics
from .surface import HeldPoints, held_points, nearness
from .spec import (MAX_SIDE_FACTOR, METRIC_RTOL, NORMAL_COS, RESCUE_GAIN, SLIVER_FACTOR,
                   SPECK_NORMAL_COS, SPECK_STRAIN)

FLIP_PASSES = 4


def flip_passes(work, spec, frozen):
    """Flip passes until none flips; returns the mesh and the flips made."""
    total = 0
    for _ in range(FLIP_PASSES):
        work, count = flip_pass(work, spec, frozen)
        total += count
        if not count:
            break
    return work, total


def flip_pass(work, spec, frozen):
    """One pass of independent flips (each triangle in one at most); returns the mesh
    and the number of flips."""
    pos, ref, el = work.positions, work.reference, work.elements
    n_nodes = len(pos)
    tri = np.flatnonzero(el[:, 3] < 0)
    if len(tri) < 2:
        return work, 0
    pairs = shared_sides(el[tri, :3], n_nodes)
    if pairs is None:
        return work, 0
    ti, tj, p, q, oi, oj = pairs
    ok = (work.part[tri[ti]] == work.part[tri[tj]]) & (oi != oj)
    ok &= ~(frozen[p] | frozen[q])
    m_old_i = element_metrics(pos, ref, el[tri[ti]])
    m_old_j = element_metrics(pos, ref, el[tri[tj]])
    cl_old = np.minimum(m_old_i.length, m_old_j.length)
    ok &= cl_old < SLIVER_FACTOR * spec.target_size
    idx = np.flatnonzero(ok)
    if not len(idx):
        return work, 0
    ti, tj, p, q, oi, oj = (x[idx] for x in (ti, tj, p, q, oi, oj))
    m_old_i, m_old_j, cl_old = m_old_i.take(idx), m_old_j.take(idx), cl_old[idx]
    minus = -np.ones(len(idx), dtype=np.int64)
    # the outline p, o_j, q, o_i: the new diagonal o_j - o_i keeps its orientation
    new_a = np.stack([p, oj, oi, minus], axis=1)
    new_b = np.stack([oj, q, oi, minus], axis=1)
    m_a, m_b = element_metrics(pos, ref, new_a), element_metrics(pos, ref, new_b)
    cl_new = np.minimum(m_a.length, m_b.length)
    good = cl_new >= RESCUE_GAIN * cl_old
    # the fabric: area within what a surface within the tolerance can change, strain
    # grown only where strained already, as a speck's merge may
    err_old = m_old_i.area_error + m_old_j.area_error
    err_new = m_a.area_error + m_b.area_error
    ref_area = m_old_i.ref_area + m_old_j.ref_area
    longest = np.maximum(m_a.ref_side, m_b.ref_side)
    good &= np.abs(err_new - err_old) <= np.maximum(METRIC_RTOL * ref_area,
                                                    spec.tolerance * longest) + 1e-12
    worst_old = np.maximum(m_old_i.worst_strain, m_old_j.worst_strain)
    good &= (np.maximum(m_a.worst_strain, m_b.worst_strain)
             <= worst_old + METRIC_RTOL + np.where(worst_old >= 1e-2, SPECK_STRAIN, 0.0))
    good &= (np.minimum(m_a.jacobian, m_b.jacobian)
             >= np.minimum(m_old_i.jacobian, m_old_j.jacobian) - 1e-9)
    good &= longest <= MAX_SIDE_FACTOR * spec.target_size
    # normals: the new triangles face as the old ones, now (within a speck's turn) and
    # in the reference (where the quad is convex)
    for m_new in (m_a, m_b):
        for m_old in (m_old_i, m_old_j):
            good &= np.einsum("ij,ij->i", m_new.normal, m_old.normal) >= SPECK_NORMAL_COS
            good &= np.einsum("ij,ij->i", m_new.ref_normal, m_old.ref_normal) >= NORMAL_COS
    # the surface: the input nodes the two triangles held stay within the tolerance
    k = len(idx)
    flip = np.arange(k)
    held = held_points(work.holder, len(el), np.concatenate([tri[ti], tri[tj]]),
                       np.concatenate([flip, flip]), np.zeros(0, dtype=np.int64),
                       np.zeros(0, dtype=np.int64))
    near = nearness(pos, work.origin, np.concatenate([new_a, new_b]),
                    np.concatenate([flip, flip]), held, k)
    good &= near.worst <= spec.tolerance
    # and the surface between the nodes: the old diagonal's midpoint too
    mid = HeldPoints(np.arange(k), flip)
    good &= nearness(pos, 0.5 * (pos[p] + pos[q]), np.concatenate([new_a, new_b]),
                     np.concatenate([flip, flip]), mid, k).worst <= spec.tolerance
    # the new diagonal must not be a side already (it would be shared by four)
    good &= ~_is_side(el, n_nodes, oi, oj)
    sel = np.flatnonzero(good)
    if not len(sel):
        return work, 0
    # each triangle flips once: the best gain at both of its triangles
    order = sel[np.argsort(-(cl_new[sel] / np.maximum(cl_old[sel], 1e-300)), kind="stable")]
    rank = np.arange(len(order))
    best = np.full(len(tri), np.iinfo(np.int64).max)
    np.minimum.at(best, ti[order], rank)
    np.minimum.at(best, tj[order], rank)
    win = order[(best[ti[order]] == rank) & (best[tj[order]] == rank)]
    out, holder, kind = el.copy(), work.holder.copy(), work.kind.copy()
    rows_i, rows_j = tri[ti[win]], tri[tj[win]]
    out[rows_i], out[rows_j] = new_a[win], new_b[win]
    chosen = np.zeros(k, dtype=bool)
    chosen[win] = True
    take = chosen[held.candidate] & (near.row >= 0)
    row_element = np.concatenate([tri[ti], tri[tj]])
    holder[held.node[take]] = row_element[near.row[take]]
    kind[rows_i] = kind[rows_j] = np.maximum(kind[rows_i], kind[rows_j])
    touched = np.zeros(n_nodes, dtype=bool)
    touched[np.concatenate([p[win], q[win], oi[win], oj[win]])] = True
    if bad_elements(out, n_nodes, near=touched).any():
        return work, 0
    return work.with_elements(out, work.part, kind, holder), len(win)



def _is_side(el, n_nodes, a, b):
    """Whether a - b is a side of an element of el, per pair."""
    pairs, _ = directed_edges(el)
    keys = np.unique(pairs.min(axis=1) * np.int64(n_nodes) + pairs.max(axis=1))
    return np.isin(np.minimum(a, b) * np.int64(n_nodes) + np.maximum(a, b), keys)
