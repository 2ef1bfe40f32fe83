"""Penetration checks: whether a fold result intersects itself where the fold moved it.

The paper's folder avoids mesh self-penetrations (section 4): a solver run dies or explodes
on them.  Every attempt is checked (attempts.py); the stationary part was free of
intersections before the fold.
"""
import numpy as np

from ..intersect import self_intersections
from ..topology import element_any, element_max
from .spec import FoldFrame


def penetrates(folded, before, spec, h, count=1):
    """How many element pairs of the fold result intersect, counted up to `count` (one
    pair is enough to know that it does)."""
    return len(penetrating_pairs(folded, before, max_pairs=count,
                                 stationary_candidates=near_line(folded, spec, h)))


def penetrating_pairs(folded, before, max_pairs=None, stationary_candidates=None):
    """Intersecting element pairs of `folded` that involve fabric the fold moved (the
    stationary part was free of intersections before).

    stationary_candidates: elements of `folded` that did not move but may meet moved ones;
    by default all whose box meets the moved fabric's box.  (A fold lands its flats above
    everything in its footprint, so only fabric next to the fold line can be met.)"""
    n_old = before.n_nodes
    moved = np.ones(folded.n_nodes, dtype=bool)
    moved[:n_old] = np.any(folded.positions[:n_old] != before.positions, axis=1)
    el = folded.elements
    safe = np.maximum(el, 0)
    valid = el >= 0
    moved_el = element_any(moved, el)
    if not moved_el.any():
        return np.zeros((0, 2), dtype=np.int64)
    if stationary_candidates is None:
        corners = folded.positions[safe]
        lo = np.where(valid[..., None], corners, np.inf).min(axis=1)
        hi = np.where(valid[..., None], corners, -np.inf).max(axis=1)
        box_lo, box_hi = lo[moved_el].min(axis=0), hi[moved_el].max(axis=0)
        stationary_candidates = np.all((hi >= box_lo) & (lo <= box_hi), axis=1)
    near = moved_el | stationary_candidates
    index = np.flatnonzero(near)
    sub, _ = folded.submesh(near)
    pairs = index[self_intersections(sub, max_pairs=max_pairs)].reshape(-1, 2)
    return pairs[moved_el[pairs[:, 0]] | moved_el[pairs[:, 1]]]


def near_line(folded, spec, h):
    """Elements within two element sizes of the fold line, on its stationary side."""
    t = FoldFrame.of(spec).across(folded.positions)
    el = folded.elements
    reach = element_max(t, el)
    return reach > -2.0 * h
