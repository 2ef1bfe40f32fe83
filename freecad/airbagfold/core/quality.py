"""Element quality: characteristic length, aspect ratio, quad warpage, scaled Jacobian,
explicit time step.

Units are mm, t, s: E in MPa, rho in t/mm^3, time in s.
"""
import numpy as np

from .geometry import element_areas, element_normals, element_side_lengths

# Fabric defaults (the Check's and the inflation's): E = 0.3 GPa, rho = 900 kg/m^3, nu = 0.3.
FABRIC_E = 300.0        # MPa
FABRIC_RHO = 9.0e-10    # t/mm^3
FABRIC_NU = 0.3


def characteristic_length(positions, elements):
    """Area divided by the longest side (mm): what an explicit solver's shell time step uses."""
    area = element_areas(positions, elements)
    return area / np.maximum(element_side_lengths(positions, elements).max(axis=1), 1e-300)


def aspect_ratio(positions, elements):
    """Longest side over shortest side for quads; longest side over the shortest altitude
    times 2/sqrt(3) for triangles, so that squares and equilateral triangles score 1."""
    sides = element_side_lengths(positions, elements)
    tri = elements[:, 3] < 0
    longest = sides.max(axis=1)
    open_sides = sides.copy()
    open_sides[tri, 3] = np.inf
    shortest = open_sides.min(axis=1)
    area = element_areas(positions, elements)
    tri_altitude = 2.0 * area / np.maximum(longest, 1e-300)
    quad_ratio = longest / np.maximum(shortest, 1e-300)
    tri_ratio = longest / np.maximum(tri_altitude * 2.0 / np.sqrt(3.0), 1e-300)
    return np.where(tri, tri_ratio, quad_ratio)


def warpage_deg(positions, elements):
    """Quad warpage: the larger angle between the normals of the two triangles of either
    diagonal split (degrees); 0 for triangles and planar quads."""
    p = positions
    out = np.zeros(len(elements))
    quad = elements[:, 3] >= 0
    if not quad.any():
        return out
    a, b, c, d = (p[elements[quad, k]] for k in range(4))

    def angle(n1, n2):
        n1 = n1 / np.maximum(np.linalg.norm(n1, axis=1), 1e-300)[:, None]
        n2 = n2 / np.maximum(np.linalg.norm(n2, axis=1), 1e-300)[:, None]
        return np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", n1, n2), -1.0, 1.0)))

    w1 = angle(np.cross(b - a, c - a), np.cross(c - a, d - a))
    w2 = angle(np.cross(b - a, d - a), np.cross(c - b, d - b))
    out[quad] = np.maximum(w1, w2)
    return out


def scaled_jacobian(positions, elements, normal=None):
    """Least scaled Jacobian over an element's corners: the corner's cross product of its
    two sides, along the element normal, over the sides' lengths.  1 for a square (a
    triangle's corners are scaled by sin 60 deg, so an equilateral one gives 1); 0 or less
    for a degenerate or inverted corner.  normal: the elements' normals, when the caller
    has them (element_normals).  Corners gathered once by np.take, cross products and
    norms written out by coordinate (np.cross and np.linalg.norm on (m, 3) rows took most
    of a Coarsen merge pass's metrics)."""
    el = elements
    tri = el[:, 3] < 0
    if normal is None:
        normal = element_normals(positions, el)
    corner = [np.take(positions, np.where(tri, el[:, 2], el[:, 3]) if k == 3 else el[:, k],
                      axis=0) for k in range(4)]
    out = np.full(len(el), np.inf)
    for k in range(4):
        prev, cur, nxt = corner[(k - 1) % 4], corner[k], corner[(k + 1) % 4]
        # a triangle's third node is repeated: its corner at node 2 closes to node 0, and
        # the fourth corner is that one again
        if k == 2:
            nxt = np.where(tri[:, None], corner[0], nxt)
        if k == 3:
            prev = np.where(tri[:, None], corner[1], prev)
            cur = np.where(tri[:, None], corner[2], cur)
            nxt = np.where(tri[:, None], corner[0], nxt)
        u, v = nxt - cur, prev - cur
        cu = [u[:, 0], u[:, 1], u[:, 2]]
        cv = [v[:, 0], v[:, 1], v[:, 2]]
        cross = np.stack([cu[1] * cv[2] - cu[2] * cv[1], cu[2] * cv[0] - cu[0] * cv[2],
                          cu[0] * cv[1] - cu[1] * cv[0]], axis=1)
        value = np.einsum("ij,ij->i", cross, normal) / np.maximum(
            np.sqrt(cu[0] * cu[0] + cu[1] * cu[1] + cu[2] * cu[2])
            * np.sqrt(cv[0] * cv[0] + cv[1] * cv[1] + cv[2] * cv[2]), 1e-300)
        value = np.where(tri, value / np.sin(np.pi / 3), value)
        out = np.minimum(out, value)
    return np.minimum(out, 1.0)


def wave_speed(E=FABRIC_E, rho=FABRIC_RHO, nu=FABRIC_NU):
    """Plane-stress wave speed sqrt(E / (rho (1 - nu^2))) in mm/s."""
    return float(np.sqrt(E / (rho * (1.0 - nu * nu))))


def time_step(positions, elements, E=FABRIC_E, rho=FABRIC_RHO, nu=FABRIC_NU):
    """Explicit shell time step per element, dt = L / c (s)."""
    return characteristic_length(positions, elements) / wave_speed(E, rho, nu)


def quality_summary(positions, elements, E=FABRIC_E, rho=FABRIC_RHO, nu=FABRIC_NU):
    """Figures for a group of elements (empty group gives None values)."""
    if len(elements) == 0:
        return {"elements": 0, "min_characteristic_length": None, "max_aspect_ratio": None,
                "max_warpage_deg": None, "min_time_step": None}
    cl = characteristic_length(positions, elements)
    return {
        "elements": int(len(elements)),
        "triangles": int(np.count_nonzero(elements[:, 3] < 0)),
        "min_characteristic_length": float(cl.min()),
        "p1_characteristic_length": float(np.percentile(cl, 1)),
        "median_characteristic_length": float(np.median(cl)),
        "max_aspect_ratio": float(aspect_ratio(positions, elements).max()),
        "max_warpage_deg": float(warpage_deg(positions, elements).max()),
        "min_time_step": float(cl.min() / wave_speed(E, rho, nu)),
    }
