"""Closed planar outlines as polygons: repeated points, signed area and self-intersection."""
import numpy as np

def repeated_points(points, tolerance=1e-9):
    """Index pairs (i, j), i < j, of polygon points that coincide (to tolerance x extent)."""
    p = np.asarray(points, dtype=np.float64)[:, :2]
    scale = max(float(np.ptp(p, axis=0).max()), 1e-12)
    order = np.lexsort((p[:, 1], p[:, 0]))
    q = p[order]
    same = np.all(np.abs(np.diff(q, axis=0)) <= tolerance * scale, axis=1)
    return sorted((int(min(order[k], order[k + 1])), int(max(order[k], order[k + 1])))
                  for k in np.nonzero(same)[0])


def signed_area(points):
    """Shoelace area of a closed polygon (positive when anticlockwise)."""
    p = np.asarray(points, dtype=np.float64)[:, :2]
    q = np.roll(p, -1, axis=0)
    return 0.5 * float(np.sum(p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]))


def self_intersections(points, tolerance=1e-9):
    """Index pairs (i, j) of non-adjacent edges of the closed polygon that cross or touch.

    Edge i runs from point i to point i + 1.  All pairs are tested at once (vectorised,
    O(n^2) memory in blocks), which suits sketch outlines of a few thousand points.
    """
    p = np.asarray(points, dtype=np.float64)[:, :2]
    n = len(p)
    a, b = p, np.roll(p, -1, axis=0)
    found = []
    block = 512
    scale = max(float(np.ptp(p, axis=0).max()), 1e-12)
    eps = tolerance * scale
    for start in range(0, n, block):
        i = np.arange(start, min(start + block, n))[:, None]
        j = np.arange(n)[None, :]
        candidate = (j > i + 1) & ~((i == 0) & (j == n - 1))
        if not candidate.any():
            continue
        ai, bi, aj, bj = a[i[:, 0]][:, None], b[i[:, 0]][:, None], a[None], b[None]

        def orient(u, v, w):
            return ((v[..., 0] - u[..., 0]) * (w[..., 1] - u[..., 1])
                    - (v[..., 1] - u[..., 1]) * (w[..., 0] - u[..., 0]))

        d1, d2 = orient(aj, bj, ai), orient(aj, bj, bi)
        d3, d4 = orient(ai, bi, aj), orient(ai, bi, bj)
        tol = eps * scale
        proper = (((d1 > tol) & (d2 < -tol)) | ((d1 < -tol) & (d2 > tol))) & \
                 (((d3 > tol) & (d4 < -tol)) | ((d3 < -tol) & (d4 > tol)))
        # touching: an end point lies on the other segment
        def on_segment(u, v, w, d):
            return (np.abs(d) <= tol) & \
                (np.minimum(u[..., 0], v[..., 0]) - eps <= w[..., 0]) & \
                (w[..., 0] <= np.maximum(u[..., 0], v[..., 0]) + eps) & \
                (np.minimum(u[..., 1], v[..., 1]) - eps <= w[..., 1]) & \
                (w[..., 1] <= np.maximum(u[..., 1], v[..., 1]) + eps)
        touch = on_segment(aj, bj, ai, d1) | on_segment(aj, bj, bi, d2) | \
            on_segment(ai, bi, aj, d3) | on_segment(ai, bi, bj, d4)
        hit = candidate & (proper | touch)
        ii, jj = np.nonzero(hit)
        found.extend(zip((ii + start).tolist(), jj.tolist()))
    return found
