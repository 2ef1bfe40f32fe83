"""Joining, the coarsening's last step: after the merges, pairs of triangles that form a
good planar quad are joined again, so that a quad mesh stays quad-dominant (the result
has no more triangles than its input).
"""
import numpy as np

from ..layered_mesh import is_bend, kind_family
from ..quality import aspect_ratio, warpage_deg
from .elements import shared_sides
from .surface import renumbered
from .spec import BEND_ASPECT, MAX_ASPECT, MAX_WARPAGE


def join_triangles(work, tolerance):
    """Join pairs of triangles sharing a side into a quad when both are of one part and
    kind, the quad is convex, planar within the tolerance, and its aspect ratio and warpage
    are good.  The shared side becomes the quad's 0-2 diagonal, which keeps the area as
    the two triangles had it."""
    pos, ref, el, part, kind = (work.positions, work.reference, work.elements, work.part,
                                work.kind)
    n_nodes = len(pos)
    tri = np.flatnonzero(el[:, 3] < 0)
    if len(tri) < 2:
        return work
    pairs = shared_sides(el[tri, :3], n_nodes)
    if pairs is None:
        return work
    ti, tj, p, q, oi, oj = pairs
    family = kind_family(kind)
    ok = (part[tri[ti]] == part[tri[tj]]) & (family[tri[ti]] == family[tri[tj]])
    # ti runs p -> q -> o_i and tj q -> p -> o_j: their outline is p, o_j, q, o_i
    quad = np.stack([p, oj, q, oi], axis=1)
    ar = aspect_ratio(pos, quad)
    warp = warpage_deg(pos, quad)
    warp_ref = warpage_deg(ref, quad)
    vec = np.cross(pos[quad[:, 2]] - pos[quad[:, 0]], pos[quad[:, 3]] - pos[quad[:, 1]])
    # convex: both diagonals split the quad into same-oriented triangles
    def oriented(a_, b_, c_):
        return np.einsum("ij,ij->i", np.cross(pos[b_] - pos[a_], pos[c_] - pos[a_]), vec) > 0
    convex = (oriented(quad[:, 0], quad[:, 1], quad[:, 2]) & oriented(quad[:, 0], quad[:, 2], quad[:, 3])
              & oriented(quad[:, 1], quad[:, 2], quad[:, 3]) & oriented(quad[:, 1], quad[:, 3], quad[:, 0]))
    limit = np.where(is_bend(kind[tri[ti]]), BEND_ASPECT, MAX_ASPECT)
    ok &= convex & (ar <= limit) & (warp <= MAX_WARPAGE) & (warp_ref <= MAX_WARPAGE)
    # a pair of triangles whose corners lie off the plane beyond the tolerance stays
    diag_gap = np.abs(np.einsum("ij,ij->i", pos[quad[:, 3]] - pos[quad[:, 0]],
                                vec / np.maximum(np.linalg.norm(vec, axis=1), 1e-300)[:, None]))
    ok &= diag_gap <= tolerance
    idx = np.flatnonzero(ok)
    if not len(idx):
        return work
    # each triangle joins once: the best (lowest aspect ratio) pair at both triangles
    score = ar[idx]
    order = np.argsort(score, kind="stable")
    idx = idx[order]
    rank = np.arange(len(idx))
    best = np.full(len(tri), np.iinfo(np.int64).max)
    np.minimum.at(best, ti[idx], rank)
    np.minimum.at(best, tj[idx], rank)
    win = idx[(best[ti[idx]] == rank) & (best[tj[idx]] == rank)]
    out = el.copy()
    out[tri[ti[win]]] = quad[win]
    kind = kind.copy()          # a bend quad joined from a transient bend is transient
    kind[tri[ti[win]]] = np.maximum(kind[tri[ti[win]]], kind[tri[tj[win]]])
    # the quad split along 0-2 is the two triangles: it holds what they held
    holder = work.holder.copy()
    into = np.arange(len(el))
    into[tri[tj[win]]] = tri[ti[win]]
    held = holder >= 0
    holder[held] = into[holder[held]]
    keep = np.ones(len(el), dtype=bool)
    keep[tri[tj[win]]] = False
    return work.with_elements(out[keep], part[keep], kind[keep], renumbered(holder, keep))

