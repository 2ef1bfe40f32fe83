"""Node relocation: a node whose star holds a sliver moves to where the star's worst
element is best, without changing the surface, and takes as reference the exact reference
of the material point it now sits on.

A node moves only where moving it keeps the surface and the outline of its star: within
the plane of a planar star; along the crease where its star spans two planes (two chords
of a bend, a flat and a bend's first chord); along the straight feature line it lies on
(a patch border), never off it; never on the rim strip, and never where the reference
star is not planar.  So the star's area, folded and reference, stays what it was, and no
new penetration can appear.  The new reference is the input mesh's map from position to
reference (piecewise linear on its triangles, quads split along 0-2 as the area is
measured) at the new position: the fabric's material point there, whatever merges and
moves happened around it since.  Moves are made in passes of independent nodes (no two
share an element), all candidates of a pass vectorised.
"""
import numpy as np
from scipy.spatial import cKDTree

from .geometry import element_normals
from .quality import characteristic_length, scaled_jacobian, warpage_deg
from .topology import stable_argsort

PLANAR_COS = 1.0 - 1e-10       # the star's elements share one plane (to ~1e-5 rad)
FLAT_WARPAGE = 1e-3            # degrees: a quad this warped counts as planar
TRIALS = (1.0, 0.7, 0.45, 0.25, 0.1)   # fractions of the way to the neighbours' centroid
GAIN = 1.02                    # a move must raise the star's least length by 2 %
MIN_JACOBIAN = 0.15            # a move keeps the star's scaled Jacobian above this, or its worst
INSIDE_TOL = 1e-9              # least barycentric weight of a point inside a triangle
PLANE_TOL = 1e-7               # mm, a point this close to a triangle's plane lies on it


def _rows(start, star, nodes):
    """(candidate index, element) rows of the stars of nodes."""
    count = start[nodes + 1] - start[nodes]
    ci = np.repeat(np.arange(len(nodes)), count)
    offset = np.arange(len(ci)) - np.repeat(np.cumsum(count) - count, count)
    return ci, star[start[nodes][ci] + offset]


def _node_elements(el, n):
    """topology.node_elements, sorted by radix."""
    rows = np.repeat(np.arange(len(el)), 4)
    nodes = el.ravel()
    ok = nodes >= 0
    rows, nodes = rows[ok], nodes[ok]
    start = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(nodes, minlength=n), out=start[1:])
    return start, rows[stable_argsort(nodes)]


def _reduce(values, where, n, how, init):
    """values reduced per candidate over its rows (where is sorted), init where none."""
    out = np.full(n, init, dtype=float)
    if len(where):
        starts = np.flatnonzero(np.concatenate([[True], where[1:] != where[:-1]]))
        out[where[starts]] = how.reduceat(np.asarray(values, dtype=float), starts)
    return out


class SourceMap:
    """The input mesh's map from position to reference, piecewise linear on its triangles
    (quads split along 0-2, as the area is measured): reference_at(points) interpolates
    in the input triangle that contains each point."""

    def __init__(self, pos, ref, el):
        tri = el[:, 3] < 0
        self.corners = np.concatenate([el[:, :3], el[~tri][:, [0, 2, 3]]])
        self.pos, self.ref = pos, ref
        c = pos[self.corners]
        centre = c.mean(axis=1)
        self.radius = float(np.linalg.norm(c - centre[:, None], axis=2).max())
        self.tree = cKDTree(centre)

    def reference_at(self, points):
        """(reference, found): found is False where no input triangle holds the point."""
        near = self.tree.query_ball_point(points, self.radius * (1 + 1e-9))
        count = np.fromiter((len(x) for x in near), dtype=np.int64, count=len(points))
        out = np.zeros((len(points), 3))
        found = np.zeros(len(points), dtype=bool)
        if not count.sum():
            return out, found
        owner = np.repeat(np.arange(len(points)), count)
        t = self.corners[np.concatenate([np.asarray(x, dtype=np.int64) for x in near])]
        a, b, c = (self.pos[t[:, k]] for k in range(3))
        w, score, dist = _barycentric(a, b, c, points[owner])
        good = (score >= -INSIDE_TOL) & (dist <= PLANE_TOL)
        owner, t, w, score = owner[good], t[good], w[good], score[good]
        order = np.lexsort((-score, owner))
        owner, t, w = owner[order], t[order], w[order]
        head = np.flatnonzero(np.concatenate([[True], owner[1:] != owner[:-1]])) if len(
            owner) else np.zeros(0, dtype=np.int64)
        out[owner[head]] = np.einsum("ij,ijk->ik", w[head], self.ref[t[head]])
        found[owner[head]] = True
        return out, found


def _barycentric(a, b, c, p):
    """Barycentric weights (k, 3) of p in triangles abc, their least weight and p's
    distance from the triangle's plane."""
    v0, v1, v2 = b - a, c - a, p - a
    d00 = np.einsum("ij,ij->i", v0, v0)
    d01 = np.einsum("ij,ij->i", v0, v1)
    d11 = np.einsum("ij,ij->i", v1, v1)
    d20 = np.einsum("ij,ij->i", v2, v0)
    d21 = np.einsum("ij,ij->i", v2, v1)
    den = np.maximum(d00 * d11 - d01 * d01, 1e-300)
    lb = (d11 * d20 - d01 * d21) / den
    lc = (d00 * d21 - d01 * d20) / den
    w = np.stack([1.0 - lb - lc, lb, lc], axis=1)
    normal = np.cross(v0, v1)
    normal /= np.maximum(np.linalg.norm(normal, axis=1), 1e-300)[:, None]
    return w, w.min(axis=1), np.abs(np.einsum("ij,ij->i", v2, normal))


def relocate(pos, ref, el, movable, line, short, source, passes=6):
    """New (positions, reference) arrays and the mask of moved nodes.  movable: nodes
    allowed to move (not held, on no rim element, on no feature line or on a straight
    one); line: (n, 3) unit direction of the feature line a node must stay on, zero for
    a node off feature lines; short: a star whose least characteristic length is below
    this is worth improving; source: the SourceMap of the input mesh, which gives a moved
    node its reference."""
    n = len(pos)
    pos, ref = pos.copy(), ref.copy()
    moved = np.zeros(n, dtype=bool)
    start, star = _node_elements(el, n)
    el4 = np.where(el >= 0, el, el[:, :1])
    cl = characteristic_length(pos, el)
    for _ in range(passes):
        needy = np.zeros(n, dtype=bool)
        needy[el4[cl < short].ravel()] = True
        cand = np.flatnonzero(needy & movable)
        if not len(cand):
            break
        ci, e = _rows(start, star, cand)
        k = len(cand)
        first = np.searchsorted(ci, np.arange(k))
        normal, normal_ref = element_normals(pos, el[e]), element_normals(ref, el[e])
        # the star lies in one plane, or in two (chords of a bend, or a flat and the
        # bend's first chord) meeting in a line through the node
        n1 = normal[first]
        in1 = np.einsum("ij,ij->i", normal, n1[ci]) >= PLANAR_COS
        rest = np.flatnonzero(~in1)
        n2 = np.zeros((k, 3))
        if len(rest):
            owner = ci[rest]
            head = np.flatnonzero(np.concatenate([[True], owner[1:] != owner[:-1]]))
            n2[owner[head]] = normal[rest[head]]
        two = np.linalg.norm(n2, axis=1) > 0
        in2 = np.einsum("ij,ij->i", normal, n2[ci]) >= PLANAR_COS
        crease = np.cross(n1, n2)
        crease_len = np.linalg.norm(crease, axis=1)
        crease /= np.maximum(crease_len, 1e-300)[:, None]
        mean_ref = np.zeros((k, 3))
        np.add.at(mean_ref, ci, normal_ref)
        mean_ref /= np.maximum(np.linalg.norm(mean_ref, axis=1), 1e-300)[:, None]
        planar = (in1 | in2) & (np.einsum("ij,ij->i", normal_ref, mean_ref[ci]) >= PLANAR_COS)
        planar &= (warpage_deg(pos, el[e]) <= FLAT_WARPAGE) & (
            warpage_deg(ref, el[e]) <= FLAT_WARPAGE)
        ok = _reduce(~planar, ci, k, np.maximum, 0.0) == 0
        ok &= ~two | (crease_len > 0.05)        # planes 3 deg apart or more
        # the line to move along: the crease, or the feature line (which a crease must
        # follow); none for a node inside one plane
        feat = line[cand]
        on_line = np.linalg.norm(feat, axis=1) > 0
        ok &= ~(two & on_line) | (np.abs(np.einsum("ij,ij->i", crease, feat)) >= PLANAR_COS)
        direction = np.where(two[:, None], crease, feat)
        along = two | on_line
        old_cl = _reduce(cl[e], ci, k, np.minimum, np.inf)
        # independent: the neediest candidate (least star length) of every element wins
        prio = np.full(n, np.inf)
        rank = np.empty(k)
        rank[np.lexsort((cand, old_cl))] = np.arange(k)
        prio[cand[ok]] = rank[ok]
        el_min = prio[el4[e]].min(axis=1)
        win = ok & (_reduce(el_min != prio[cand][ci], ci, k, np.maximum, 0.0) == 0)
        if not win.any():
            break
        # the centroid of the star's other nodes, pulled into the plane or onto the line
        nodes = el4[e]
        other = nodes != cand[ci][:, None]
        total = np.zeros((k, 3))
        np.add.at(total, ci, (pos[nodes] * other[:, :, None]).sum(axis=1))
        cnt = np.bincount(ci, other.sum(axis=1), minlength=k)
        centroid = total / np.maximum(cnt, 1)[:, None]
        step = centroid - pos[cand]
        step = np.where(along[:, None],
                        np.einsum("ij,ij->i", step, direction)[:, None] * direction,
                        step - np.einsum("ij,ij->i", step, n1)[:, None] * n1)
        centroid = pos[cand] + step
        # trials on the winners' stars only
        wr = win[ci]
        wci, new = ci[wr], el[e[wr]]
        old_jac = _reduce(scaled_jacobian(pos, new), wci, k, np.minimum, np.inf)
        best_cl, best_t = old_cl * GAIN, np.full(k, np.nan)
        trial_pos = pos.copy()
        for t in TRIALS:
            target = pos[cand] + t * (centroid - pos[cand])
            trial_pos[cand[win]] = target[win]
            keeps = np.einsum("ij,ij->i", element_normals(trial_pos, new),
                              normal[wr]) >= PLANAR_COS
            good = (_reduce(~keeps, wci, k, np.maximum, 0.0) == 0)
            good &= (_reduce(scaled_jacobian(trial_pos, new), wci, k, np.minimum, np.inf)
                     >= np.minimum(old_jac, MIN_JACOBIAN))
            new_cl = _reduce(characteristic_length(trial_pos, new), wci, k, np.minimum,
                             np.inf)
            better = win & good & (new_cl > best_cl)
            best_cl = np.where(better, new_cl, best_cl)
            best_t = np.where(better, t, best_t)
        go = np.flatnonzero(~np.isnan(best_t))
        if not len(go):
            break
        target = pos[cand] + np.nan_to_num(best_t)[:, None] * (centroid - pos[cand])
        new_ref, found = source.reference_at(target[go])
        go, new_ref = go[found], new_ref[found]
        # the star must not fold over in the reference either
        trial_ref = ref.copy()
        trial_ref[cand[go]] = new_ref
        sel = np.isin(ci, go)
        flips = np.einsum("ij,ij->i", element_normals(trial_ref, el[e[sel]]),
                          normal_ref[sel]) < PLANAR_COS
        bad = np.zeros(k, dtype=bool)
        bad[ci[sel][flips]] = True
        keep = ~bad[go]
        go, new_ref = go[keep], new_ref[keep]
        pos[cand[go]] = target[go]
        ref[cand[go]] = new_ref
        moved[cand[go]] = True
        # only the stars of the moved nodes change their lengths
        now = np.unique(e[np.isin(ci, go)])
        cl[now] = characteristic_length(pos, el[now])
    return pos, ref, moved
