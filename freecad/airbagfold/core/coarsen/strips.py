"""Strips, the coarsening's first step: a strip of thin quads (strip_collapse) collapses
whole, which single merges cannot do without making triangles; so does a rim quad on a
seam segment shorter than STRIP_FACTOR x the target (where a bend row line met the seam
beside a seam node, the re-mesh keeping the rim), along both seams, with the panel sliver
beside it.  A collapse passes the same metric, shape and feature tests as a merge.
"""
from dataclasses import dataclass, replace
from functools import partial

import numpy as np

from ..layered_mesh import KIND_RIM, PART_BOTTOM, PART_TOP
from ..strip_collapse import ring_merges, strip_rings
from .elements import (NodeStars, bad_elements, corner_nodes, cyclic_nodes, shrink_rows,
                       touching)
from .features import feature_lines
from .metrics import element_metrics, length_and_aspect, per_candidate
from .surface import held_at, renumbered
from .spec import (MAX_ASPECT, MAX_SIDE_FACTOR, MAX_WARPAGE, METRIC_RTOL, MIN_JACOBIAN,
                   NORMAL_COS, RESCUE_GAIN, STRONG_WARPAGE)

STRIP_FACTOR = 0.3             # strips narrower than this many target sizes collapse


@dataclass(frozen=True)
class RingCollapses:
    """Each ring collapsed towards either side, a candidate each: the merges of all
    candidates (node removed[i] into kept[i]) in one flat list."""
    removed: np.ndarray
    kept: np.ndarray
    owner: np.ndarray           # per merge, its candidate
    ring: list                  # per candidate, the index of its ring


def strip_pass(work, spec, frozen, whole=False):
    """Collapse the strips of thin quads whose collapse passes the tests of a merge, all
    strips tested at once; returns the mesh and the number of strips collapsed.
    `whole`: the mesh is closed and consistently oriented (then only the edges the
    collapses change are judged)."""
    pos, ref, el = work.positions, work.reference, work.elements
    short = STRIP_FACTOR * spec.target_size
    cl, aspect = length_and_aspect(pos, el)
    quad = el[:, 3] >= 0
    sliver = quad & (aspect > MAX_ASPECT) & (cl < short)
    # the rim strip is one gap high: never collapsed across, only along its seams
    rim_side = _short_seam_sides(ref, el, work.part, work.kind, short)
    sliver = (sliver & (work.kind != KIND_RIM)) | (rim_side >= 0)
    if not sliver.any():
        return work, 0
    rings, c4 = strip_rings(pos, ref, el, short, sliver, frozen, start_side=rim_side)
    if not rings:
        return work, 0
    collapses = _ring_collapses(el, c4, rings)
    ok, ci, e = _passing(work, collapses, rings, rim_side, spec, frozen)
    target, done = _chosen(work, collapses, ok, ci, e)
    if not done:
        return work, 0
    new_el, keep = shrink_rows(target[cyclic_nodes(el)])
    new_el = new_el[keep]
    near = None
    if whole:                   # the nodes of the elements that change
        near = np.zeros(work.n_nodes, dtype=bool)
        moved = target != np.arange(work.n_nodes)
        near[corner_nodes(el[touching(el, moved)]).ravel()] = True
    if bad_elements(new_el, work.n_nodes, near).any():   # a strip that breaks the edges: none at all
        return work, 0
    # a removed node is held by an element at the node it went into (the collapse
    # keeps the fabric within NORMAL_COS of its plane; later changes keep it near)
    removed = np.flatnonzero(target != np.arange(work.n_nodes))
    out = work.with_elements(new_el, work.part[keep], work.kind[keep],
                             renumbered(work.holder, keep))
    return replace(out, holder=held_at(out, removed, target[removed])), done


def _ring_collapses(el, c4, rings):
    rems, kepts, owners, ring_of = [], [], [], []
    for r, (chain, k0) in enumerate(rings):
        for keep_side in (0, 1):
            merge = ring_merges(el, c4, chain, k0, keep_side)
            rems.append(np.fromiter(merge.keys(), dtype=np.int64, count=len(merge)))
            kepts.append(np.fromiter(merge.values(), dtype=np.int64, count=len(merge)))
            owners.append(np.full(len(merge), len(ring_of)))
            ring_of.append(r)
    return RingCollapses(np.concatenate(rems), np.concatenate(kepts), np.concatenate(owners),
                         ring_of)


def _passing(work, collapses, rings, rim_side, spec, frozen):
    """Which candidates pass, and the rows (candidate, element) of the elements each
    changes (the stars of its removed nodes, once each, sorted by candidate)."""
    pos, ref, el, n = work.positions, work.reference, work.elements, work.n_nodes
    rem, kept, owner = collapses.removed, collapses.kept, collapses.owner
    n_cand = len(collapses.ring)
    bad = np.zeros(n_cand, dtype=bool)
    # stars and feature lines from the elements at the collapses' nodes: whole for those
    at = np.zeros(n, dtype=bool)
    at[rem], at[kept] = True, True
    near = touching(el, at)
    lines = feature_lines(el[near], work.groups()[near], n)
    np.logical_or.at(bad, owner, ~lines.allow(rem, kept) | frozen[rem])
    lookup = owner * np.int64(n) + rem
    chain_key = owner * np.int64(n) + kept
    order = np.argsort(lookup)
    lookup, kept_sorted = lookup[order], kept[order]
    np.logical_or.at(bad, owner, np.isin(chain_key, lookup))     # a kept node removed
    ci, e = NodeStars.of(el, n, near).rows(rem, owner)
    pair = np.unique(ci * np.int64(len(el)) + e)
    ci, e = pair // len(el), pair % len(el)
    old = cyclic_nodes(el[e])
    probe = ci[:, None] * np.int64(n) + old
    at = np.clip(np.searchsorted(lookup, probe), 0, len(lookup) - 1)
    hit = lookup[at] == probe
    new4 = np.where(hit, kept_sorted[at], old)
    new_el, alive = shrink_rows(new4)
    mo = element_metrics(pos, ref, el[e])
    mn = element_metrics(pos, ref, new_el[alive])
    nci = ci[alive]
    per = partial(per_candidate, n_candidates=n_cand)

    ok = ~bad & (per(np.ones(len(nci)), nci, np.add, 0.0) > 0)
    # a rim ring (a seam segment the cut left next to a seam node) that raises its star's
    # least length a quarter may change the area by the tolerance over the segments
    # and add warpage up to STRONG_WARPAGE to fabric already warped by the bend
    cl_new = per(mn.length, nci, np.minimum, np.inf)
    cl_old = per(mo.length, ci, np.minimum, np.inf)
    start_quad = np.array([rings[r][0][0] for r in collapses.ring], dtype=np.int64)
    seam_rescue = (rim_side[start_quad] >= 0) & (cl_new >= RESCUE_GAIN * cl_old)
    removed_length = np.bincount(owner, weights=np.linalg.norm(ref[rem] - ref[kept], axis=1),
                                 minlength=n_cand)
    area_slack = np.where(seam_rescue, spec.tolerance * removed_length,
                          METRIC_RTOL * per(mo.ref_area, ci, np.add, 0.0))
    ok &= (np.abs(per(mn.area_error, nci, np.add, 0.0) - per(mo.area_error, ci, np.add, 0.0))
           <= area_slack + 1e-12)
    ok &= (per(mn.worst_strain, nci, np.maximum, 0.0)
           <= per(mo.worst_strain, ci, np.maximum, 0.0) + METRIC_RTOL)
    ok &= cl_new >= cl_old * (1 - 1e-9)
    ok &= (per(mn.aspect, nci, np.maximum, 0.0)
           <= np.maximum(per(mo.aspect, ci, np.maximum, 0.0), MAX_ASPECT))
    ok &= (per(mn.jacobian, nci, np.minimum, np.inf)
           >= np.minimum(per(mo.jacobian, ci, np.minimum, np.inf), MIN_JACOBIAN) - 1e-9)
    ok &= (per(mn.warpage, nci, np.maximum, 0.0)
           <= np.maximum(per(mo.warpage, ci, np.maximum, 0.0), MAX_WARPAGE)
           + np.where(seam_rescue, STRONG_WARPAGE, 0.0) + 1e-9)
    ok &= per(mn.ref_side, nci, np.maximum, 0.0) <= MAX_SIDE_FACTOR * spec.target_size
    # every new element faces as the element it replaces did, now and in the reference
    turn = np.minimum(np.einsum("ij,ij->i", mn.normal, mo.normal[alive]),
                      np.einsum("ij,ij->i", mn.ref_normal, mo.ref_normal[alive]))
    ok &= per(turn, nci, np.minimum, 1.0) >= NORMAL_COS
    return ok, ci, e


def _chosen(work, collapses, ok, ci, e):
    """The node each node goes to under the chosen collapses (one side per ring, rings
    whose affected nodes are apart), and how many were chosen."""
    n, el = work.n_nodes, work.elements
    taken = np.zeros(n, dtype=bool)
    target = np.arange(n)
    done, last_ring = 0, -1
    starts = np.searchsorted(ci, np.arange(len(collapses.ring) + 1))
    for c in np.flatnonzero(ok):
        if collapses.ring[c] == last_ring:
            continue
        nodes = np.unique(corner_nodes(el[e[starts[c]:starts[c + 1]]]))
        if taken[nodes].any():
            continue
        sel = collapses.owner == c
        target[collapses.removed[sel]] = collapses.kept[sel]
        taken[nodes] = True
        last_ring = collapses.ring[c]
        done += 1
    return target, done


def _short_seam_sides(ref, el, part, kind, short):
    """Per element, for a rim quad whose sides along the seams (between two nodes of one
    panel) are shorter than `short`: the first such side (its collapse takes the rim quad
    and the panel elements across it away: where a cut line met the seam next to a seam
    node); else -1."""
    n = len(ref)
    side = np.full(len(el), -1, dtype=np.int64)
    rim = np.flatnonzero((kind == KIND_RIM) & (el[:, 3] >= 0))
    if not len(rim):
        return side
    on_panel = np.zeros((n, 2), dtype=bool)
    for col, which in enumerate((PART_BOTTOM, PART_TOP)):
        rows = el[part == which]
        on_panel[rows[rows >= 0], col] = True
    q = el[rim]
    nxt = np.roll(q, -1, axis=1)
    seam = (on_panel[q] & on_panel[nxt]).any(axis=2)
    length = np.linalg.norm(ref[nxt] - ref[q], axis=2)
    ok = seam & np.roll(seam, -2, axis=1) & (length < short)
    has = ok.any(axis=1)
    side[rim[has]] = np.argmax(ok[has], axis=1)
    return side
