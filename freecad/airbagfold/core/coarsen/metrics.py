"""The figures a coarsening judges its changes by (ElementMetrics: fabric metric, shape,
normals of elements) and their reduction over each candidate's star (per_candidate):
a merge and a strip's collapse each compare the star they make with the star they
replace.
"""
from dataclasses import dataclass, fields

import numpy as np

from ..geometry import element_areas, element_normals, element_side_lengths, element_side_strains
from ..quality import aspect_ratio, characteristic_length, scaled_jacobian, warpage_deg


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
    area, ref_area = element_areas(pos, el), element_areas(ref, el)
    ref_sides = element_side_lengths(ref, el)
    strain = element_side_strains(pos, ref, el)
    return ElementMetrics(
        area_error=area - ref_area, ref_area=ref_area, worst_strain=strain.max(axis=1),
        length=characteristic_length(pos, el), aspect=aspect_ratio(pos, el),
        warpage=_warpage(pos, el), normal=element_normals(pos, el),
        ref_normal=element_normals(ref, el), ref_side=ref_sides.max(axis=1),
        jacobian=scaled_jacobian(pos, el))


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


def per_candidate(values, candidate, how, init, n_candidates):
    """values reduced over each candidate's rows (`candidate`: the candidate of each row,
    sorted), init for a candidate with none: reduceat over the non-empty segments, far
    faster than ufunc.at."""
    out = np.full(n_candidates, init, dtype=float)
    if len(candidate):
        starts = np.flatnonzero(np.concatenate([[True], candidate[1:] != candidate[:-1]]))
        out[candidate[starts]] = how.reduceat(np.asarray(values, dtype=float), starts)
    return out
