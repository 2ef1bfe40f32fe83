"""The figures a coarsening judges its changes by (ElementMetrics: fabric metric, shape,
normals of elements) and their reduction over each candidate's star (per_candidate):
a merge and a strip's collapse each compare the star they make with the star they
replace.
"""
from dataclasses import dataclass, fields

import numpy as np

from ..geometry import element_areas, element_normals, element_side_lengths
from ..quality import scaled_jacobian


@dataclass(frozen=True)
class ElementMetrics:
    area_error: np.ndarray      # A - A_ref
    ref_area: np.ndarray
    worst_strain: np.ndarray    # the largest side strain against the reference
    length: np.ndarray          # characteristic length
    aspect: np.ndarray
    warpage: np.ndarray         # degrees
    normal: np.ndarray          # (m, 3) unit normals, now
    ref_normal: np.ndarray      # (m, 3) unit normals in the reference
    ref_side: np.ndarray        # the longest side in the reference
    jacobian: np.ndarray        # scaled Jacobian

    def take(self, rows):
        """The metrics of the elements at rows (an index array)."""
        return ElementMetrics(**{f.name: getattr(self, f.name)[rows] for f in fields(self)})


def element_metrics(pos, ref, el):
    """The ElementMetrics of elements `el`.  The figures are quality's and geometry's
    (characteristic_length, aspect_ratio, warpage_deg, scaled_jacobian, ...) to the bit,
    with the corners gathered and the sides, areas and normals worked out once for all
    of them (a merge pass asks for them twice over every candidate's star)."""
    el = np.asarray(el)
    tri = el[:, 3] < 0
    area, ref_area = element_areas(pos, el), element_areas(ref, el)
    sides, ref_sides = element_side_lengths(pos, el), element_side_lengths(ref, el)
    normal = element_normals(pos, el)
    longest = sides.max(axis=1)
    return ElementMetrics(
        area_error=area - ref_area, ref_area=ref_area,
        worst_strain=(np.abs(sides - ref_sides) / np.maximum(ref_sides, 1e-300)).max(axis=1),
        length=area / np.maximum(longest, 1e-300), aspect=_aspect(sides, longest, area, tri),
        warpage=_warpage(pos, el), normal=normal, ref_normal=element_normals(ref, el),
        ref_side=ref_sides.max(axis=1), jacobian=scaled_jacobian(pos, el, normal))


def length_and_aspect(pos, el):
    """quality.characteristic_length and quality.aspect_ratio of elements `el` to the
    bit, with the sides and areas worked out once for both."""
    el = np.asarray(el)
    area, sides = element_areas(pos, el), element_side_lengths(pos, el)
    longest = sides.max(axis=1)
    return (area / np.maximum(longest, 1e-300),
            _aspect(sides, longest, area, el[:, 3] < 0))


def _aspect(sides, longest, area, tri):
    """quality.aspect_ratio from the elements' sides, longest sides and areas."""
    open_sides = sides.copy()
    open_sides[tri, 3] = np.inf
    shortest = open_sides.min(axis=1)
    tri_altitude = 2.0 * area / np.maximum(longest, 1e-300)
    quad_ratio = longest / np.maximum(shortest, 1e-300)
    tri_ratio = longest / np.maximum(tri_altitude * 2.0 / np.sqrt(3.0), 1e-300)
    return np.where(tri, tri_ratio, quad_ratio)



def _warpage(pos, el):
    """Quad warpage (degrees; quality.warpage_deg to the bit, worked out by coordinate),
    0 where a split triangle is degenerate: a quad with three nodes in a line is a sliver
    the aspect-ratio and length tests judge, and its split normals are noise."""
    warp = np.zeros(len(el))
    quad = np.flatnonzero(el[:, 3] >= 0)
    if not len(quad):
        return warp
    q = el[quad]
    # corner k's coordinates, as columns
    c = [[np.take(pos[:, j], q[:, k]) for j in range(3)] for k in range(4)]

    def minus(u, v):
        return [u[0] - v[0], u[1] - v[1], u[2] - v[2]]

    def cross(u, v):
        return [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0]]

    def norm(u):
        return np.sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2])

    def angle(n1, n2):
        l1, l2 = np.maximum(norm(n1), 1e-300), np.maximum(norm(n2), 1e-300)
        # einsum's sum of three products, as warpage_deg takes it (not left to right)
        dot = np.einsum("ij,ij->i", np.stack([u / l1 for u in n1], axis=1),
                        np.stack([u / l2 for u in n2], axis=1))
        return np.degrees(np.arccos(np.clip(dot, -1.0, 1.0)))

    a, b, cc, d = c
    ba, ca, da = minus(b, a), minus(cc, a), minus(d, a)
    w = np.maximum(angle(cross(ba, ca), cross(ca, da)),
                   angle(cross(ba, da), cross(minus(cc, b), minus(d, b))))
    side = [minus(c[(k + 1) % 4], c[k]) for k in range(4)]
    corner_area = np.min([norm(cross(side[k], minus(c[(k + 3) % 4], c[k])))
                          for k in range(4)], axis=0)
    longest = np.max([norm(minus(c[k], c[(k + 1) % 4])) for k in range(4)], axis=0)
    w[corner_area < 1e-3 * longest ** 2] = 0.0
    warp[quad] = w
    return warp


def per_candidate(values, candidate, how, init, n_candidates):
    """values reduced over each candidate's rows (`candidate`: the candidate of each row,
    sorted), init for a candidate with none: reduceat over the non-empty segments, far
    faster than ufunc.at."""
    out = np.full(n_candidates, init, dtype=float)
    if len(candidate):
        starts = np.flatnonzero(np.concatenate([[True], candidate[1:] != candidate[:-1]]))
        out[candidate[starts]] = how.reduceat(np.asarray(values, dtype=float), starts)
    return out
