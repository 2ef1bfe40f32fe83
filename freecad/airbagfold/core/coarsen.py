"""Coarsening of a folded bag's mesh: remove the refinement a fold leaves where it is not
needed (slivers next to the fold's conforming cut, dense nodes along bends) while keeping
geometry, fabric metric and topology.

The main operation is the merge of a node a into a neighbour b of one of its elements
(an edge or a quad diagonal): every element of a takes b instead, with b's position and
b's reference position.  Kept nodes keep their position and reference (but for the
relocated ones below), so the reference geometry stays exact.
Elements holding both a and b shrink: a triangle or a quad split along a-b vanishes, a
quad with a-b as a side becomes a triangle.  After the merges, pairs of triangles that
form a good planar quad are joined again, so a quad mesh stays quad-dominant: the result
has no more triangles than its input.

A merge is accepted only if its new elements
- keep the fabric metric: the star's area error against its reference area changes by at
  most 1e-4 of the star's reference area and no side strain grows (merges inside a flat
  layer and along a bend's chord lines change nothing, since a fold maps both
  isometrically; merges across chord lines would shorten the chord by 1 - cos of half
  the chord angle, 7.6 % at 4 rows per half turn, so bend rows are kept);
- stay within the geometric tolerance of the input surface (the removed node's distance to
  the new elements), keep their normals, turn no more than 180 / bend_rows degrees against
  each other where they meet at the kept node, and keep or improve the star's worst shape
  (characteristic length; aspect ratio, warpage and scaled Jacobian unless within good
  limits) with sides no longer than 1.5 x the target; in a bend, a merge along a chord
  line (every new element in the plane of the one it came from) may make elements up to
  BEND_ASPECT long, since a row 1.5-3 mm wide is meant to be long along the line, and a
  merge that raises a sliver star's least length by a quarter may trade aspect ratio (up
  to BEND_ASPECT) and scaled Jacobian (down to RESCUE_JACOBIAN) for it, and one that
  raises it STRONG_GAIN times (a speck that would set the time step) any aspect ratio, a
  Jacobian down to STRONG_JACOBIAN, warpage up to STRONG_WARPAGE and an area change of
  the tolerance squared;
- keep feature lines: a node where elements of different part or kind meet (the rim seam,
  the borders of bends; a transient patch counts with the fabric it lies in,
  layered_mesh.kind_family) only slides along its line to a node on the same line.
A flat element left strained (its star spanned a transient patch) becomes one.

Merges are worked in passes of independent sets (stars that share no node), chosen by
priority (shortest reference edge first) and vectorised over all candidates; the edges of
the changed elements are recounted after each pass and a merge that would leave an edge
open, over-shared or flipped is undone.  Only the neighbourhoods that changed are tested
again in the next pass.  Before the merges, strips of thin quads collapse whole
(strip_collapse), which single merges cannot do without making triangles; so does a rim
quad on a seam segment shorter than STRIP_FACTOR x the target (where a bend row line met
the seam beside a seam node, the re-mesh keeping the rim), along both seams, with the
panel sliver beside it (where that raises the least length a quarter, the area may change
by the tolerance times the segment and warpage grow by STRONG_WARPAGE).  Between
rounds of merges, nodes of sliver stars are relocated (relocate: the node moves within
its star's plane, crease or straight feature line and takes the exact reference of its
new material point), which frees further merges; this is the one way a node's position
and reference change.  A result that intersects itself is coarsened again with the
offending elements' nodes (and the ring around them) held.  OpenMesh's decimater
collapses edges one at a time through a heap and turns a collapsed quad side into a
triangle without a way back, and it knows nothing of reference positions or feature
lines; this numpy version keeps those rules and tests all candidates of a pass at once.

First (spec.remesh, the default), the planar facets that the folds refined are meshed
anew through Gmsh in the reference plane (facet_remesh): the same surface, the cut's
slivers and fans replaced by elements of the target size, bend rows that are four-sided
strips made one row of quads; the merges then work on the result.
"""
from dataclasses import dataclass

import numpy as np

from .errors import AirbagFoldError
from .facet_remesh import remesh_facets
from .fold import FLAT_STRAIN
from .geometry import (element_areas, element_normals, element_side_lengths,
                       element_side_strains)
from .intersect import closest_points_on_triangles, self_intersections
from .layered_mesh import (KIND_FLAT, KIND_RIM, KIND_TRANSIENT, PART_BOTTOM, PART_TOP,
                           LayeredMesh, is_bend, kind_family)
from .quality import aspect_ratio, characteristic_length, scaled_jacobian, warpage_deg
from .relocate import SourceMap, relocate
from .strip_collapse import ring_merges, strip_rings
from .topology import directed_edges, node_elements

DEFAULT_BEND_ROWS = 4          # rows per half turn kept in a bend (the fold's default)
DEFAULT_TOLERANCE = 0.05       # mm, distance of the coarse surface from the input
MAX_SIDE_FACTOR = 1.5          # longest side of a new element, in target sizes
CANDIDATE_FACTOR = 0.6         # merge only edges shorter than this many target sizes
METRIC_RTOL = 1e-4             # area change allowed per merge, of the star's reference area
NORMAL_COS = np.cos(np.radians(5.0))   # a new element keeps its normal within 5 degrees
MAX_ASPECT = 3.0               # a merge may make aspect ratios up to this, or keep the worst
MAX_WARPAGE = 1.0              # degrees, likewise for quad warpage
MIN_JACOBIAN = 0.15            # likewise for the scaled Jacobian (no corner near 180 deg)
BEND_ASPECT = 8.0              # bend rows are 1.5-3 mm wide: elements this many times longer
SLIVER_FACTOR = 0.2            # an element shorter than this x target is a sliver
RESCUE_GAIN = 1.25             # a merge raising a sliver star's least length this much ...
RESCUE_JACOBIAN = 0.05         # ... may leave a scaled Jacobian down to this
STRONG_GAIN = 4.0              # a merge raising it this much ...
STRONG_JACOBIAN = 0.01         # ... may leave any aspect ratio, a Jacobian down to this,
STRONG_WARPAGE = 10.0          # degrees, warpage up to this and a tolerance^2 of area change
MAX_PASSES = 60
TAIL_FRACTION = 0.002          # a round of merges before relocation ends at this few changes
STRIP_FACTOR = 0.3             # strips narrower than this many target sizes collapse
STRIP_PASSES = 4
RELOCATE_ROUNDS = 2            # rounds of sliver relocation, each followed by merges
LINE_SIN = 1e-9                # two feature edges this close to a line are one straight line
STAR_SHORT = 0.25              # a star with an element shorter than this x target is relocated
MAX_ATTEMPTS = 6               # coarsenings with more nodes held, after a penetration
REMESH_SHARE = 0.6             # of the progress reported: the re-mesh's (mostly Gmsh)


@dataclass(frozen=True)
class CoarsenSpec:
    target_size: float
    bend_rows: int = DEFAULT_BEND_ROWS
    tolerance: float = DEFAULT_TOLERANCE
    remesh: bool = True         # re-mesh the refined planar facets through Gmsh first

    def validate(self):
        if not np.isfinite(self.target_size) or self.target_size <= 0:
            raise AirbagFoldError(f"target element size must be greater than 0 mm, got "
                                  f"{self.target_size}")
        if not isinstance(self.bend_rows, (int, np.integer)) or not 1 <= self.bend_rows <= 64:
            raise AirbagFoldError(f"least element rows per bend must be a whole number from "
                                  f"1 to 64, got {self.bend_rows!r}")
        if not np.isfinite(self.tolerance) or self.tolerance <= 0:
            raise AirbagFoldError(f"geometric tolerance must be greater than 0 mm, got "
                                  f"{self.tolerance}")


def _nodes4(el):
    """Element nodes with a triangle's -1 replaced by its first node."""
    return np.where(el >= 0, el, el[:, :1])


def _cyclic(el):
    """Element nodes as 4 columns with a triangle's third node repeated (cyclic order)."""
    out = el.copy()
    tri = out[:, 3] < 0
    out[tri, 3] = out[tri, 2]
    return out


def _shrink(el4):
    """Rows of 4 cyclic nodes with repeats -> (elements (k, 4) with -1 for triangles,
    keep mask).  Adjacent repeats collapse; a row with fewer than 3 distinct nodes, or
    with a node repeated across a diagonal, vanishes."""
    nxt = np.roll(el4, -1, axis=1)
    same_next = el4 == nxt
    distinct = 4 - same_next.sum(axis=1)
    diagonal = (el4[:, 0] == el4[:, 2]) | (el4[:, 1] == el4[:, 3])
    keep = (distinct >= 3) & ~(diagonal & (distinct == 4))
    keep &= ~((distinct == 3) & diagonal)
    out = np.full(el4.shape, -1, dtype=np.int64)
    quad = keep & (distinct == 4)
    out[quad] = el4[quad]
    tri = np.flatnonzero(keep & (distinct == 3))
    if len(tri):
        rows = el4[tri]
        mask = ~same_next[tri]
        out[tri, :3] = rows[mask].reshape(-1, 3)
    return out, keep


def _node_features(elements, group, n_nodes):
    """Per node: feature degree (feature edges at it) and a bit set of its groups.  A
    feature edge separates elements of different groups (or is not shared by two)."""
    pairs, owner = directed_edges(elements)
    lo, hi = np.minimum(pairs[:, 0], pairs[:, 1]), np.maximum(pairs[:, 0], pairs[:, 1])
    key = lo * np.int64(n_nodes) + hi
    uniq, inverse, counts = np.unique(key, return_inverse=True, return_counts=True)
    gmin = np.full(len(uniq), np.iinfo(np.int64).max)
    gmax = np.full(len(uniq), -1)
    np.minimum.at(gmin, inverse, group[owner])
    np.maximum.at(gmax, inverse, group[owner])
    feature = (gmin != gmax) | (counts != 2)
    ea, eb = uniq // n_nodes, uniq % n_nodes
    degree = np.bincount(ea[feature], minlength=n_nodes) + np.bincount(eb[feature],
                                                                       minlength=n_nodes)
    bits = np.zeros(n_nodes, dtype=np.int64)
    valid = elements >= 0
    for col in range(4):
        ok = valid[:, col]
        np.bitwise_or.at(bits, elements[ok, col], np.int64(1) << (group[ok] % 63))
    return degree, bits, uniq[feature]


def _element_metrics(pos, ref, el):
    """Area error (A - A_ref), worst side strain, characteristic length, aspect ratio,
    warpage and unit normals (current and reference) of elements."""
    area, ref_area = element_areas(pos, el), element_areas(ref, el)
    ref_sides = element_side_lengths(ref, el)
    strain = element_side_strains(pos, ref, el)
    return {"err": area - ref_area, "ref_area": ref_area, "strain": strain.max(axis=1),
            "cl": characteristic_length(pos, el), "ar": aspect_ratio(pos, el),
            "warp": _warpage(pos, el), "n": element_normals(pos, el),
            "n_ref": element_normals(ref, el), "ref_side": ref_sides.max(axis=1),
            "jac": scaled_jacobian(pos, el)}


def _warpage(pos, el):
    """Quad warpage (degrees), 0 where a split triangle is degenerate: a quad with three
    nodes in a line is a sliver the aspect-ratio and length tests judge, and its split
    normals are noise."""
    warp = warpage_deg(pos, el)
    quad = el[:, 3] >= 0
    if quad.any():
        q = el[quad]
        c = pos[q]
        areas = [np.linalg.norm(np.cross(c[:, (k + 1) % 4] - c[:, k], c[:, (k + 3) % 4] - c[:, k]),
                                axis=1) for k in range(4)]
        sides = np.linalg.norm(c - np.roll(c, -1, axis=1), axis=2).max(axis=1)
        flat = np.min(areas, axis=0) < 1e-3 * sides ** 2
        w = warp[quad]
        w[flat] = 0.0
        warp[quad] = w
    return warp


def _candidates(el, pos, ref, n_nodes, spec, frozen):
    """(a, b) merge candidates along the sides and quad diagonals of the elements that
    need it (shorter than half the target or of poor aspect ratio), shortest first."""
    el = el[(~frozen[_nodes4(el)]).any(axis=1)]      # only where a node may merge
    needy = ((characteristic_length(pos, el) < 0.5 * spec.target_size)
             | (aspect_ratio(pos, el) > MAX_ASPECT))
    el = el[needy]
    tri = el[:, 3] < 0
    c4 = _cyclic(el)
    pairs = [c4[:, [k, (k + 1) % 4]] for k in range(4)]
    quads = np.flatnonzero(~tri)
    pairs += [el[quads][:, [0, 2]], el[quads][:, [1, 3]]]
    ab = np.concatenate(pairs)
    ab = ab[ab[:, 0] != ab[:, 1]]
    ab = np.concatenate([ab, ab[:, ::-1]])
    length = np.linalg.norm(ref[ab[:, 0]] - ref[ab[:, 1]], axis=1)
    keep = (length < CANDIDATE_FACTOR * spec.target_size) & ~frozen[ab[:, 0]]
    ab, length = ab[keep], length[keep]
    key = ab[:, 0] * np.int64(n_nodes) + ab[:, 1]
    _, first = np.unique(key, return_index=True)
    ab, length = ab[first], length[first]
    order = np.argsort(length, kind="stable")
    return ab[order], length[order]


def _check(pos, ref, el, cand, start, star, degree, bits, feature_keys, n_nodes, spec,
           in_bend):
    """Which candidate merges pass the metric, geometry, shape and feature tests (a dict
    of boolean arrays, one per test), and the star of each (for the independent-set
    choice and for applying the winners)."""
    a, b = cand[:, 0], cand[:, 1]
    count = start[a + 1] - start[a]
    ci = np.repeat(np.arange(len(cand)), count)
    offset = np.arange(len(ci)) - np.repeat(np.cumsum(count) - count, count)
    e = star[start[a][ci] + offset]
    old = _cyclic(el[e])
    new4 = np.where(old == a[ci][:, None], b[ci][:, None], old)
    new_el, alive = _shrink(new4)
    tests = {}

    # feature lines: a node on a feature line slides along it to a node on it
    key = np.minimum(a, b) * np.int64(n_nodes) + np.maximum(a, b)
    along = np.isin(key, feature_keys)
    tests["feature"] = (degree[a] == 0) | (
        (degree[a] == 2) & along & ((bits[a] & ~bits[b]) == 0))

    live = np.flatnonzero(alive)
    ne, nci = new_el[live], ci[live]
    m_new = _element_metrics(pos, ref, ne)
    star_el, star_of = np.unique(e, return_inverse=True)     # the old stars' elements once
    metrics = _element_metrics(pos, ref, el[star_el])
    m_old = {k: v[star_of] for k, v in metrics.items()}

    def per_cand(values, where, how, init):
        """Reduce values over each candidate's rows (where is sorted): reduceat over the
        non-empty segments, far faster than ufunc.at."""
        out = np.full(len(cand), init, dtype=float)
        if len(where):
            starts = np.flatnonzero(np.concatenate([[True], where[1:] != where[:-1]]))
            out[where[starts]] = how.reduceat(np.asarray(values, dtype=float), starts)
        return out

    err_old = per_cand(m_old["err"], ci, np.add, 0.0)
    err_new = per_cand(m_new["err"], nci, np.add, 0.0)
    ref_old = per_cand(m_old["ref_area"], ci, np.add, 0.0)
    # shape: the star's worst element does not get worse, no side beyond the limit
    cl_new = per_cand(m_new["cl"], nci, np.minimum, np.inf)
    cl_old = per_cand(m_old["cl"], ci, np.minimum, np.inf)
    # a merge that multiplies a sliver star's least length (a speck a few hundredths of a
    # millimetre across, which would set the time step) may change the area by what a
    # surface within the tolerance can, and leave any shape short of an inverted corner
    strong = (cl_old < SLIVER_FACTOR * spec.target_size) & (cl_new >= STRONG_GAIN * cl_old)
    tests["area"] = np.abs(err_new - err_old) <= np.where(
        strong, np.maximum(METRIC_RTOL * ref_old, spec.tolerance ** 2),
        METRIC_RTOL * ref_old) + 1e-12
    tests["strain"] = (per_cand(m_new["strain"], nci, np.maximum, 0.0)
                       <= per_cand(m_old["strain"], ci, np.maximum, 0.0) + METRIC_RTOL)
    tests["length"] = cl_new >= cl_old * (1 - 1e-9)
    # a merge that eases a sliver (the star's least length grows by a quarter) may trade
    # some shape for it: the time step is what a sliver costs
    rescue = (cl_old < SLIVER_FACTOR * spec.target_size) & (cl_new >= RESCUE_GAIN * cl_old)
    # a bend's elements are long along its rows by nature: where the whole star is bend
    # and every new element stays in the plane of the element it came from (the merge
    # runs along a chord line), they may grow up to BEND_ASPECT; so may a sliver's rescue
    turn_all = np.minimum(np.einsum("ij,ij->i", m_new["n"], m_old["n"][live]),
                          np.einsum("ij,ij->i", m_new["n_ref"], m_old["n_ref"][live]))
    on_chord = ((per_cand(turn_all, nci, np.minimum, 1.0) >= 1 - 1e-9)
                & (per_cand(~in_bend[e], ci, np.maximum, 0.0) == 0))
    limit = np.where(strong, np.inf, np.where(on_chord | rescue, BEND_ASPECT, MAX_ASPECT))
    tests["aspect"] = (per_cand(m_new["ar"], nci, np.maximum, 0.0)
                       <= np.maximum(per_cand(m_old["ar"], ci, np.maximum, 0.0), limit))
    tests["warpage"] = (per_cand(m_new["warp"], nci, np.maximum, 0.0)
                        <= np.maximum(per_cand(m_old["warp"], ci, np.maximum, 0.0),
                                      np.where(strong, STRONG_WARPAGE, MAX_WARPAGE)) + 1e-9)
    tests["jacobian"] = (per_cand(m_new["jac"], nci, np.minimum, np.inf)
                         >= np.minimum(per_cand(m_old["jac"], ci, np.minimum, np.inf),
                                       np.where(strong, STRONG_JACOBIAN,
                                                np.where(rescue, RESCUE_JACOBIAN,
                                                         MIN_JACOBIAN))) - 1e-9)
    tests["side"] = (per_cand(m_new["ref_side"], nci, np.maximum, 0.0)
                     <= MAX_SIDE_FACTOR * spec.target_size)
    # normals kept (current and reference): no element folds over or turns
    turn = np.einsum("ij,ij->i", m_new["n"], m_old["n"][live])
    turn_ref = np.einsum("ij,ij->i", m_new["n_ref"], m_old["n_ref"][live])
    bad = (turn < NORMAL_COS) | (turn_ref < NORMAL_COS)
    tests["normal"] = per_cand(bad.astype(float), nci, np.maximum, 0.0) == 0
    # the new elements of a star turn no more than a bend row does
    tests["rows"] = _star_turn_ok(m_new["n"], nci, len(cand), np.pi / spec.bend_rows)
    # geometric tolerance: the removed node lies on the new surface
    tests["tolerance"] = _distance_to_star(pos, ne, nci, a, len(cand)) <= spec.tolerance
    nodes_of_star = np.where(old >= 0, old, old[:, :1])
    return tests, ci, nodes_of_star, e, new_el, alive


def _star_turn_ok(normals, nci, n_cand, limit):
    """The largest angle between any two new elements of one star is below limit x 2 (a
    star spans at most two rows of a bend)."""
    if len(nci) == 0:
        return np.ones(n_cand, dtype=bool)
    mean = np.zeros((n_cand, 3))
    np.add.at(mean, nci, normals)
    mean /= np.maximum(np.linalg.norm(mean, axis=1), 1e-300)[:, None]
    cos = np.einsum("ij,ij->i", normals, mean[nci])
    worst = np.ones(n_cand)
    np.minimum.at(worst, nci, cos)
    return worst >= np.cos(limit) - 1e-9


def _distance_to_star(pos, new_el, nci, a, n_cand):
    """Least distance from each candidate's removed node to its new elements."""
    out = np.full(n_cand, np.inf)
    if len(new_el) == 0:
        return out
    quad = new_el[:, 3] >= 0
    tris = np.concatenate([new_el[:, :3], new_el[quad][:, [0, 2, 3]]])
    owner = np.concatenate([nci, nci[quad]])
    x = pos[a[owner]].T
    v = pos[tris].transpose(1, 2, 0)
    q, _ = closest_points_on_triangles(x, v)
    d = np.linalg.norm(q - x, axis=0)
    np.minimum.at(out, owner, d)
    return out


def _independent(ok, ci, nodes_of_star, n_nodes):
    """Winners among the passing candidates: each has the best priority (lowest index) at
    every node of its star, so winners' stars share no node."""
    idx = np.flatnonzero(ok)
    if not len(idx):
        return idx
    rows = ok[ci]
    owner = ci[rows]
    nodes = nodes_of_star[rows]
    best = np.full(n_nodes, np.iinfo(np.int64).max)
    np.minimum.at(best, nodes.ravel(), np.repeat(owner, 4))
    lost = np.zeros(len(ok), dtype=bool)
    np.logical_or.at(lost, owner, (best[nodes] != owner[:, None]).any(axis=1))
    return idx[~lost[idx]]


def _bad_elements(el, n_nodes):
    """Elements touching an edge that is not shared by exactly two elements in opposite
    directions."""
    pairs, owner = directed_edges(el)
    lo, hi = np.minimum(pairs[:, 0], pairs[:, 1]), np.maximum(pairs[:, 0], pairs[:, 1])
    und = lo * np.int64(n_nodes) + hi
    _, inv_u, cnt_u = np.unique(und, return_inverse=True, return_counts=True)
    _, inv_d, cnt_d = np.unique(pairs[:, 0] * np.int64(n_nodes) + pairs[:, 1],
                                return_inverse=True, return_counts=True)
    bad_half = (cnt_u[inv_u] != 2) | (cnt_d[inv_d] > 1)
    bad = np.zeros(len(el), dtype=bool)
    bad[owner[bad_half]] = True
    return bad


def _merge_pass(pos, ref, el, part, kind, spec, skip):
    """One pass of independent merges of the nodes not in skip; returns the new elements,
    parts, kinds and the nodes whose neighbourhood changed."""
    n_nodes = len(pos)
    none = np.zeros(n_nodes, dtype=bool)
    group = part.astype(np.int64) * 8 + kind_family(kind).astype(np.int64)
    cand, _ = _candidates(el, pos, ref, n_nodes, spec, skip)
    if not len(cand):
        return el, part, kind, none
    degree, bits, feature_keys = _node_features(el, group, n_nodes)
    start, star = node_elements(el, n_nodes)
    tests, ci, nodes_of_star, e, new_el, alive = _check(
        pos, ref, el, cand, start, star, degree, bits, feature_keys, n_nodes, spec,
        is_bend(kind))
    ok = np.logical_and.reduce(list(tests.values()))
    win = _independent(ok, ci, nodes_of_star, n_nodes)
    for _ in range(4):          # undo merges that break the edge structure, then retry
        if not len(win):
            return el, part, kind, none
        chosen = np.zeros(len(cand), dtype=bool)
        chosen[win] = True
        rows = chosen[ci]
        out = el.copy()
        keep = np.ones(len(el), dtype=bool)
        changed = e[rows]
        keep[changed[~alive[rows]]] = False
        out[changed[alive[rows]]] = new_el[rows & alive]
        out = out[keep]
        bad = _bad_elements(out, n_nodes)
        if not bad.any():
            touched = np.zeros(n_nodes, dtype=bool)
            touched[nodes_of_star[rows].ravel()] = True
            return out, part[keep], kind[keep], touched
        bad_nodes = np.zeros(n_nodes, dtype=bool)
        corners = out[bad]
        bad_nodes[corners[corners >= 0]] = True
        star_bad = np.zeros(len(cand), dtype=bool)
        np.logical_or.at(star_bad, ci, bad_nodes[nodes_of_star].any(axis=1))
        win = win[~star_bad[win]]
    return el, part, kind, none


def _join_triangles(pos, ref, el, part, kind, tolerance):
    """Join pairs of triangles sharing a side into a quad when both are of one part and
    kind, the quad is convex, planar within the tolerance, and its aspect ratio and warpage
    are good.  The shared side becomes the quad's 0-2 diagonal, which keeps the area as
    the two triangles had it."""
    n_nodes = len(pos)
    tri = np.flatnonzero(el[:, 3] < 0)
    if len(tri) < 2:
        return el, part, kind
    t = el[tri, :3]
    sides = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    opposite = np.concatenate([t[:, 2], t[:, 0], t[:, 1]])
    owner = np.tile(np.arange(len(tri)), 3)
    lo, hi = sides.min(axis=1), sides.max(axis=1)
    key = lo * np.int64(n_nodes) + hi
    order = np.argsort(key, kind="stable")
    k = key[order]
    same = np.flatnonzero(k[1:] == k[:-1])
    if not len(same):
        return el, part, kind
    i, j = order[same], order[same + 1]
    ti, tj = owner[i], owner[j]
    family = kind_family(kind)
    ok = (part[tri[ti]] == part[tri[tj]]) & (family[tri[ti]] == family[tri[tj]]) & (ti != tj)
    # ti runs p -> q -> o_i and tj q -> p -> o_j: their outline is p, o_j, q, o_i
    p, q = sides[i, 0], sides[i, 1]
    quad = np.stack([p, opposite[j], q, opposite[i]], axis=1)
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
    ok &= convex & (ar <= limit) & (warp <= 1.0) & (warp_ref <= 1.0)
    # a pair of triangles whose corners lie off the plane beyond the tolerance stays
    diag_gap = np.abs(np.einsum("ij,ij->i", pos[quad[:, 3]] - pos[quad[:, 0]],
                                vec / np.maximum(np.linalg.norm(vec, axis=1), 1e-300)[:, None]))
    ok &= diag_gap <= tolerance
    idx = np.flatnonzero(ok)
    if not len(idx):
        return el, part, kind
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
    keep = np.ones(len(el), dtype=bool)
    keep[tri[tj[win]]] = False
    return out[keep], part[keep], kind[keep]


def _strip_pass(pos, ref, el, part, kind, spec, frozen):
    """Collapse the strips of thin quads (strip_collapse) whose collapse passes the same
    metric, shape and feature tests as a single merge, all strips tested at once; returns
    elements, parts, kinds and the number of strips collapsed."""
    n = len(pos)
    cl = characteristic_length(pos, el)
    quad = el[:, 3] >= 0
    sliver = quad & (aspect_ratio(pos, el) > MAX_ASPECT) & (cl < STRIP_FACTOR * spec.target_size)
    # the rim strip is one gap high: never collapsed across, only along its seams
    rim_side = _short_seam_sides(ref, el, part, kind, STRIP_FACTOR * spec.target_size)
    sliver = (sliver & (kind != KIND_RIM)) | (rim_side >= 0)
    if not sliver.any():
        return el, part, kind, 0
    rings, c4 = strip_rings(pos, ref, el, STRIP_FACTOR * spec.target_size, sliver, frozen,
                            start_side=rim_side)
    if not rings:
        return el, part, kind, 0
    group = part.astype(np.int64) * 8 + kind_family(kind).astype(np.int64)
    degree, bits, feature_keys = _node_features(el, group, n)
    start, star = node_elements(el, n)
    # candidates: each ring collapsed towards either side
    rems, kepts, owners, ring_of = [], [], [], []
    for r, (chain, k0) in enumerate(rings):
        for keep_side in (0, 1):
            merge = ring_merges(el, c4, chain, k0, keep_side)
            rems.append(np.fromiter(merge.keys(), dtype=np.int64, count=len(merge)))
            kepts.append(np.fromiter(merge.values(), dtype=np.int64, count=len(merge)))
            owners.append(np.full(len(merge), len(ring_of)))
            ring_of.append(r)
    rem, kept, owner = np.concatenate(rems), np.concatenate(kepts), np.concatenate(owners)
    n_cand = len(ring_of)
    bad = np.zeros(n_cand, dtype=bool)
    key = np.minimum(rem, kept) * np.int64(n) + np.maximum(rem, kept)
    feature_ok = (degree[rem] == 0) | ((degree[rem] == 2) & np.isin(key, feature_keys)
                                       & ((bits[rem] & ~bits[kept]) == 0))
    np.logical_or.at(bad, owner, ~feature_ok | frozen[rem])
    lookup = owner * np.int64(n) + rem
    chain_key = owner * np.int64(n) + kept
    order = np.argsort(lookup)
    lookup, kept_sorted = lookup[order], kept[order]
    np.logical_or.at(bad, owner, np.isin(chain_key, lookup))     # a kept node removed
    # the affected elements of each candidate (the stars of its removed nodes), once each
    count = start[rem + 1] - start[rem]
    ci = np.repeat(owner, count)
    offset = np.arange(len(ci)) - np.repeat(np.cumsum(count) - count, count)
    e = star[np.repeat(start[rem], count) + offset]
    pair = np.unique(ci * np.int64(len(el)) + e)
    ci, e = pair // len(el), pair % len(el)
    old = _cyclic(el[e])
    probe = ci[:, None] * np.int64(n) + old
    at = np.clip(np.searchsorted(lookup, probe), 0, len(lookup) - 1)
    hit = lookup[at] == probe
    new4 = np.where(hit, kept_sorted[at], old)
    new_el, alive = _shrink(new4)
    mo = _element_metrics(pos, ref, el[e])
    mn = _element_metrics(pos, ref, new_el[alive])
    nci = ci[alive]

    def per(values, where, how, init):
        out = np.full(n_cand, init, dtype=float)
        if len(where):
            starts = np.flatnonzero(np.concatenate([[True], where[1:] != where[:-1]]))
            out[where[starts]] = how.reduceat(np.asarray(values, dtype=float), starts)
        return out

    ok = ~bad & (per(np.ones(len(nci)), nci, np.add, 0.0) > 0)
    # a rim ring (a seam segment the cut left next to a seam node) that raises its star's
    # least length a quarter may change the area by the tolerance over the segments
    # and add warpage up to STRONG_WARPAGE to fabric already warped by the bend
    cl_new = per(mn["cl"], nci, np.minimum, np.inf)
    cl_old = per(mo["cl"], ci, np.minimum, np.inf)
    start_quad = np.array([rings[r][0][0] for r in ring_of], dtype=np.int64)
    seam_rescue = (rim_side[start_quad] >= 0) & (cl_new >= RESCUE_GAIN * cl_old)
    removed_length = np.bincount(owner, weights=np.linalg.norm(ref[rem] - ref[kept], axis=1),
                                 minlength=n_cand)
    area_slack = np.where(seam_rescue, spec.tolerance * removed_length,
                          METRIC_RTOL * per(mo["ref_area"], ci, np.add, 0.0))
    ok &= (np.abs(per(mn["err"], nci, np.add, 0.0) - per(mo["err"], ci, np.add, 0.0))
           <= area_slack + 1e-12)
    ok &= per(mn["strain"], nci, np.maximum, 0.0) <= per(mo["strain"], ci, np.maximum, 0.0) + METRIC_RTOL
    ok &= cl_new >= cl_old * (1 - 1e-9)
    ok &= per(mn["ar"], nci, np.maximum, 0.0) <= np.maximum(per(mo["ar"], ci, np.maximum, 0.0), MAX_ASPECT)
    ok &= (per(mn["jac"], nci, np.minimum, np.inf)
           >= np.minimum(per(mo["jac"], ci, np.minimum, np.inf), MIN_JACOBIAN) - 1e-9)
    ok &= (per(mn["warp"], nci, np.maximum, 0.0)
           <= np.maximum(per(mo["warp"], ci, np.maximum, 0.0), MAX_WARPAGE)
           + np.where(seam_rescue, STRONG_WARPAGE, 0.0) + 1e-9)
    ok &= per(mn["ref_side"], nci, np.maximum, 0.0) <= MAX_SIDE_FACTOR * spec.target_size
    # every new element faces as the element it replaces did, now and in the reference
    turn = np.minimum(np.einsum("ij,ij->i", mn["n"], mo["n"][alive]),
                      np.einsum("ij,ij->i", mn["n_ref"], mo["n_ref"][alive]))
    ok &= per(turn, nci, np.minimum, 1.0) >= NORMAL_COS
    # one side per ring, rings whose affected nodes are apart
    taken = np.zeros(n, dtype=bool)
    target = np.arange(n)
    done, last_ring = 0, -1
    starts = np.searchsorted(ci, np.arange(n_cand + 1))
    for c in np.flatnonzero(ok):
        if ring_of[c] == last_ring:
            continue
        nodes = np.unique(_nodes4(el[e[starts[c]:starts[c + 1]]]))
        if taken[nodes].any():
            continue
        sel = owner == c
        target[rem[sel]] = kept[sel]
        taken[nodes] = True
        last_ring = ring_of[c]
        done += 1
    if not done:
        return el, part, kind, 0
    new_el, keep = _shrink(target[_cyclic(el)])
    new_el, new_part, new_kind = new_el[keep], part[keep], kind[keep]
    if _bad_elements(new_el, n).any():        # a strip that breaks the edges: none at all
        return el, part, kind, 0
    return new_el, new_part, new_kind, done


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


def _movable(pos, ref, el, part, kind, frozen):
    """Nodes that relocation may move and the unit direction of the feature line each
    must stay on (zero off feature lines): not held, on no rim element, and on no
    feature line or on one straight through it (two feature edges in line, now and in
    the reference)."""
    n = len(pos)
    group = part.astype(np.int64) * 8 + kind_family(kind).astype(np.int64)
    degree, _, keys = _node_features(el, group, n)
    rim = np.zeros(n, dtype=bool)
    rim[_nodes4(el[kind == KIND_RIM]).ravel()] = True
    line = np.zeros((n, 3))
    ends = np.concatenate([np.stack([keys // n, keys % n], axis=1),
                           np.stack([keys % n, keys // n], axis=1)])
    ends = ends[degree[ends[:, 0]] == 2]
    ends = ends[np.argsort(ends[:, 0], kind="stable")]
    a, u, w = ends[0::2, 0], ends[0::2, 1], ends[1::2, 1]

    def straight(x):
        du, dw = x[u] - x[a], x[w] - x[a]
        cross = np.linalg.norm(np.cross(du, dw), axis=1)
        return (cross <= LINE_SIN * np.linalg.norm(du, axis=1) * np.linalg.norm(dw, axis=1)) & (
            np.einsum("ij,ij->i", du, dw) < 0)

    good = straight(pos) & straight(ref)
    d = pos[w] - pos[u]
    line[a[good]] = d[good] / np.linalg.norm(d[good], axis=1)[:, None]
    movable = ~frozen & ~rim & ((degree == 0) | (np.linalg.norm(line, axis=1) > 0))
    return movable, line


def _merge_passes(pos, ref, el, part, kind, spec, frozen, dirty, settle):
    """Merge passes until none merges, or (settle False) until a pass changes fewer than
    TAIL_FRACTION of the nodes; a candidate is tested again only when its neighbourhood
    changed (the nodes of the changed stars and the ring around them).  Returns the
    elements, parts, kinds, passes made and the nodes still to test."""
    tail = max(20, TAIL_FRACTION * len(pos))
    for passes in range(1, MAX_PASSES + 1):
        el, part, kind, touched = _merge_pass(pos, ref, el, part, kind, spec,
                                              frozen | ~dirty)
        if not touched.any():
            return el, part, kind, passes, touched
        ring = touched[_nodes4(el)].any(axis=1)
        dirty = np.zeros(len(pos), dtype=bool)
        dirty[_nodes4(el[ring]).ravel()] = True
        if not settle and touched.sum() < tail:
            break
    return el, part, kind, passes, dirty


def _strained_flats_transient(pos, ref, el, kind):
    """Kinds with every flat element that is strained (a merge or a facet's re-mesh
    spanning a transient patch and the flat fabric beside it) made a transient patch."""
    flat = np.flatnonzero(kind == KIND_FLAT)
    if not len(flat):
        return kind
    strained = (element_side_strains(pos, ref, el[flat]) > FLAT_STRAIN).any(axis=1)
    kind = kind.copy()
    kind[flat[strained]] = KIND_TRANSIENT
    return kind


def _compact(pos, ref, el):
    used = np.zeros(len(pos), dtype=bool)
    used[el[el >= 0]] = True
    new = -np.ones(len(pos), dtype=np.int64)
    new[used] = np.arange(used.sum())
    return pos[used], ref[used], np.where(el >= 0, new[np.maximum(el, 0)], -1), np.flatnonzero(used)


def coarsen(mesh, spec, check_penetration=True, mesh_scripts=None, progress=None):
    """The coarsened LayeredMesh (a new object; `mesh` is not changed) and a dict of what
    was done.  Kept nodes keep their index order; removed nodes are merged into neighbours;
    relocated nodes (info["moved_nodes"]) moved along the surface and the re-mesh's new
    nodes (info["new_nodes"]) carry the exact reference of their place.
    With spec.remesh, mesh_scripts meshes the re-mesh's Gmsh scripts (see
    facet_remesh.remesh_facets; the caller brings Gmsh, core runs no process).
    With check_penetration, a result that intersects itself where its input did not is
    coarsened again with the nodes of the offending elements held, and refused if it still
    does.  progress(fraction, message), if given, hears of each stage (fractions rise
    from 0 to 1)."""
    report = progress or (lambda fraction, message: None)
    spec.validate()
    if spec.remesh and mesh_scripts is None:
        raise TypeError("coarsen with spec.remesh needs mesh_scripts, the mesher of the "
                        "re-mesh's Gmsh scripts")
    elements_before = mesh.n_elements
    if mesh.n_elements == 0:
        raise AirbagFoldError("the mesh to coarsen has no elements")
    if _bad_elements(mesh.elements, mesh.n_nodes).any():
        raise AirbagFoldError("the mesh to coarsen is not closed and consistently oriented")
    original = mesh
    remeshed = {"facets": 0, "strips": 0, "input_node": np.arange(mesh.n_nodes)}
    if spec.remesh:
        # the same surface with the fold's slivers and fans replaced by target-size
        # elements; the merges below then work on what the re-mesh kept
        mesh, remeshed = remesh_facets(
            original, spec.target_size, mesh_scripts,
            progress=lambda fraction, message: report(REMESH_SHARE * fraction, message))
    frozen = np.zeros(mesh.n_nodes, dtype=bool)
    for attempt in range(MAX_ATTEMPTS):
        # each attempt after a penetration takes half the share left
        share = (1 - REMESH_SHARE) * 0.5 ** (attempt + 1)
        start = 1 - 2 * share
        if attempt:
            report(start, f"the result penetrates: merging again with {int(frozen.sum())} "
                          f"nodes held (attempt {attempt + 1} of {MAX_ATTEMPTS})")
        el, part, kind = mesh.elements.copy(), mesh.part.copy(), mesh.kind.copy()
        pos, ref = mesh.positions, mesh.reference
        strips = 0
        for _ in range(STRIP_PASSES):
            el, part, kind, count = _strip_pass(pos, ref, el, part, kind, spec, frozen)
            strips += count
            if not count:
                break
        # merges, then slivers relocated within their plane, which frees further merges
        dirty = np.ones(mesh.n_nodes, dtype=bool)
        passes, moved = 0, np.zeros(mesh.n_nodes, dtype=bool)
        # references of relocated nodes come from the input, where the map is known
        source = SourceMap(original.positions, original.reference, original.elements)
        for round_ in range(RELOCATE_ROUNDS + 1):
            report(start + share * round_ / (RELOCATE_ROUNDS + 2),
                   f"merging nodes, round {round_ + 1} of {RELOCATE_ROUNDS + 1}")
            el, part, kind, count, dirty = _merge_passes(
                pos, ref, el, part, kind, spec, frozen, dirty, round_ == RELOCATE_ROUNDS)
            passes += count
            if round_ == RELOCATE_ROUNDS:
                break
            movable, line = _movable(pos, ref, el, part, kind, frozen)
            pos, ref, now = relocate(pos, ref, el, movable, line,
                                    STAR_SHORT * spec.target_size, source)
            moved |= now
            ring = now[_nodes4(el)].any(axis=1)
            dirty[_nodes4(el[ring]).ravel()] = True
        el, part, kind = _join_triangles(pos, ref, el, part, kind, spec.tolerance)
        kind = _strained_flats_transient(pos, ref, el, kind)
        pos, ref, el, nodes = _compact(pos, ref, el)
        out = LayeredMesh(pos, ref, el, part, kind)
        if not check_penetration:
            break
        report(start + share * (RELOCATE_ROUNDS + 1) / (RELOCATE_ROUNDS + 2),
               f"searching {out.n_elements} elements for self-intersections")
        pairs = self_intersections(out)
        if not len(pairs):
            break
        # hold the offending elements' nodes and the ring around them, in input numbering
        held = np.zeros(mesh.n_nodes, dtype=bool)
        hit = out.elements[np.unique(pairs)]
        held[nodes[hit[hit >= 0]]] = True
        ring = held[_nodes4(mesh.elements)].any(axis=1)
        frozen[mesh.elements[ring][mesh.elements[ring] >= 0]] = True
    else:
        raise AirbagFoldError(f"coarsening leaves {len(pairs)} intersecting element pairs "
                              f"even with their nodes held; lower the target size")
    info = {"remeshed_facets": remeshed["facets"], "strips_of_quads": remeshed["strips"],
            "merged_nodes": int(mesh.n_nodes - out.n_nodes), "passes": passes,
            "strips": strips, "held_nodes": int(frozen.sum()),
            "moved_nodes": int(moved[nodes].sum()),
            "new_nodes": int(((remeshed["input_node"][nodes] < 0) & ~moved[nodes]).sum()),
            "attempts": attempt + 1,
            "elements_before": elements_before, "elements_after": out.n_elements}
    report(1.0, f"coarsened {elements_before} to {out.n_elements} elements")
    return out, info
