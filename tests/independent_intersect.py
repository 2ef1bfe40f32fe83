"""Self-intersections and clearance written apart from core/intersect.py, to check it.

Plain and slower: a KD-tree on triangle centroids (radius from the largest triangle), then
bounding spheres and boxes, as the broad phase, "an edge of one triangle crosses the other"
in both directions as the narrow phase, and coplanar pairs compared in their common plane.  Conventions shared with the
workbench: a quad n1-n2-n3-n4 is the triangles n1-n2-n3 and n1-n3-n4; polygons sharing a
node are neighbours and never count; touching counts as intersecting.
"""
import numpy as np
from scipy.spatial import cKDTree

EPS = 1e-9      # relative tolerance: barycentric slack and coplanarity against size


def _dot(a, b):
    return np.sum(a * b, axis=-1)


def _soup(nodes, polygons):
    ids = sorted(nodes)
    index = {nid: k for k, nid in enumerate(ids)}
    xyz = np.array([nodes[nid] for nid in ids], dtype=float)
    tris, owner = [], []
    for p, poly in enumerate(polygons):
        idx = [index[nid] for nid in poly]
        for k in range(1, len(idx) - 1):          # fan from the first node
            tris.append((idx[0], idx[k], idx[k + 1]))
            owner.append(p)
    return ids, xyz, np.array(tris, dtype=int).reshape(-1, 3), np.array(owner, dtype=int)


def _segment_crosses(p, q, a, b, c):
    """Segment p-q meets triangle abc (Moller-Trumbore); a segment parallel to the plane
    never does here, the coplanar test covers that."""
    d, e1, e2 = q - p, b - a, c - a
    h = np.cross(d, e2)
    det = _dot(e1, h)
    scale = np.linalg.norm(d, axis=-1) * np.linalg.norm(e1, axis=-1) * np.linalg.norm(e2, axis=-1)
    ok = np.abs(det) > 1e-12 * scale
    inv = 1.0 / np.where(ok, det, 1.0)
    s = p - a
    u = _dot(s, h) * inv
    qv = np.cross(s, e1)
    v = _dot(d, qv) * inv
    t = _dot(e2, qv) * inv
    return ok & (u >= -EPS) & (v >= -EPS) & (u + v <= 1 + EPS) & (t >= -EPS) & (t <= 1 + EPS)


def _cross2(o, a, b):
    return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - \
           (a[..., 1] - o[..., 1]) * (b[..., 0] - o[..., 0])


def _inside2(p, t, size):
    """Point p in closed 2D triangle t (either orientation)."""
    s = [_cross2(t[:, k], t[:, (k + 1) % 3], p) for k in range(3)]
    slack = EPS * size ** 2
    return (np.all([x >= -slack for x in s], axis=0) | np.all([x <= slack for x in s], axis=0))


def _coplanar_overlap(t1, t2, normal, size):
    """Both triangles in one plane: drop the normal's largest axis and compare in 2D."""
    drop = np.argmax(np.abs(normal), axis=1)
    keep = np.array([[1, 2], [0, 2], [0, 1]])[drop]
    rows = np.arange(len(t1))[:, None]
    a = np.stack([t1[:, k][rows, keep] for k in range(3)], axis=1)
    b = np.stack([t2[:, k][rows, keep] for k in range(3)], axis=1)
    hit = np.zeros(len(t1), dtype=bool)
    for k in range(3):
        hit |= _inside2(a[:, k], b, size) | _inside2(b[:, k], a, size)
        for m in range(3):
            p, q = a[:, k], a[:, (k + 1) % 3]
            r, s = b[:, m], b[:, (m + 1) % 3]
            hit |= ((_cross2(p, q, r) * _cross2(p, q, s) < 0) &
                    (_cross2(r, s, p) * _cross2(r, s, q) < 0))
    return hit


def _pairs_intersect(t1, t2):
    n2 = np.cross(t2[:, 1] - t2[:, 0], t2[:, 2] - t2[:, 0])
    n2 /= np.linalg.norm(n2, axis=1)[:, None]
    size = np.maximum(np.linalg.norm(t1[:, 1] - t1[:, 0], axis=1),
                      np.linalg.norm(t2[:, 1] - t2[:, 0], axis=1))
    dist = np.abs(np.einsum("pvi,pi->pv", t1 - t2[:, :1], n2))
    coplanar = np.all(dist <= EPS * size[:, None], axis=1)
    hit = np.zeros(len(t1), dtype=bool)
    for k in range(3):
        hit |= _segment_crosses(t1[:, k], t1[:, (k + 1) % 3], t2[:, 0], t2[:, 1], t2[:, 2])
        hit |= _segment_crosses(t2[:, k], t2[:, (k + 1) % 3], t1[:, 0], t1[:, 1], t1[:, 2])
    if coplanar.any():
        hit[coplanar] = _coplanar_overlap(t1[coplanar], t2[coplanar], n2[coplanar],
                                          size[coplanar])
    return hit


def intersecting_polygon_pairs(nodes, polygons, chunk=1 << 20):
    """Set of (i, j), i < j, indices into polygons of intersecting non-neighbours.

    Candidates: centroids closer than the largest triangle's diameter (KD-tree), then
    bounding spheres and axis-aligned boxes that meet; taken in chunks, so that tall stacks
    (every triangle beside dozens of others) stay within memory."""
    _, xyz, tris, owner = _soup(nodes, polygons)
    if len(tris) < 2:
        return set()
    corners = xyz[tris]
    centroid = corners.mean(axis=1)
    own_radius = np.linalg.norm(corners - centroid[:, None], axis=2).max(axis=1)
    lo, hi = corners.min(axis=1), corners.max(axis=1)
    slack = 1e-9 * max(float(np.ptp(xyz)), 1e-12)
    cand_all = cKDTree(centroid).query_pairs(2 * own_radius.max() * (1 + 1e-9),
                                             output_type="ndarray")
    ids, valid = np.zeros((len(polygons), 4), dtype=np.int64), np.zeros((len(polygons), 4), bool)
    for p, poly in enumerate(polygons):
        ids[p, :len(poly)], valid[p, :len(poly)] = poly, True
    found = set()
    for start in range(0, len(cand_all), chunk):
        cand = cand_all[start:start + chunk]
        i, j = cand[:, 0], cand[:, 1]
        near = (np.linalg.norm(centroid[i] - centroid[j], axis=1)
                <= (own_radius[i] + own_radius[j]) * (1 + 1e-9))
        near &= np.all((lo[i] <= hi[j] + slack) & (lo[j] <= hi[i] + slack), axis=1)
        cand = cand[near]
        a, b = owner[cand[:, 0]], owner[cand[:, 1]]
        shared = ((ids[a][:, :, None] == ids[b][:, None, :])
                  & valid[a][:, :, None] & valid[b][:, None, :])
        cand = cand[~shared.any(axis=(1, 2))]
        if not len(cand):
            continue
        hit = _pairs_intersect(corners[cand[:, 0]], corners[cand[:, 1]])
        found |= {tuple(sorted((int(owner[i]), int(owner[j])))) for i, j in cand[hit]}
    return found


def count_self_intersections(nodes, polygons):
    """Number of pairs of non-neighbouring polygons whose surfaces intersect.

    nodes: {id: (x, y, z)}; polygons: lists of 3 or 4 node ids."""
    return len(intersecting_polygon_pairs(nodes, polygons))


def min_clearance(nodes, reference, polygons, separation):
    """Least distance between two polygon nodes whose reference positions are more than
    separation apart (inf when there is no such pair).  Radius doubling: once a pair is
    found within a radius, every closer pair has been looked at."""
    used = sorted({nid for poly in polygons for nid in poly})
    xyz = np.array([nodes[nid] for nid in used], dtype=float)
    ref = np.array([reference[nid] for nid in used], dtype=float)
    if len(used) < 2:
        return np.inf
    diagonal = np.linalg.norm(xyz.max(axis=0) - xyz.min(axis=0))
    tree = cKDTree(xyz)
    r = max(1e-3 * diagonal, 1e-12)
    while True:
        pairs = tree.query_pairs(r, output_type="ndarray")
        if len(pairs):
            far = np.linalg.norm(ref[pairs[:, 0]] - ref[pairs[:, 1]], axis=1) > separation
            if far.any():
                return float(np.linalg.norm(xyz[pairs[far, 0]] - xyz[pairs[far, 1]], axis=1).min())
        if r > diagonal:
            return np.inf
        r *= 2
