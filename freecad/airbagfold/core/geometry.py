"""Element areas, normals, edge lengths and enclosed volume.

Node rows are gathered with np.take and the cross products and norms written out by
coordinate: several times faster than fancy indexing, np.cross and np.linalg.norm on
(m, 3) rows, with the same operations in the same order, so the same results to the bit.
"""
import numpy as np


def _rows(positions, nodes):
    return np.take(positions, nodes, axis=0)


def _cross(u, v):
    """Columns of the cross products of the rows of u and v."""
    return (u[:, 1] * v[:, 2] - u[:, 2] * v[:, 1], u[:, 2] * v[:, 0] - u[:, 0] * v[:, 2],
            u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])


def _norm(c):
    return np.sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2])


def element_vector_areas(positions, elements):
    """Area vector of each element (normal times area); quads use their diagonals.

    For a quad, half the cross product of the diagonals is exact when it is planar and the
    projected area otherwise.
    """
    elements = np.asarray(elements)
    tri = elements[:, 3] < 0
    a, b, c = elements[:, 0], elements[:, 1], elements[:, 2]
    # a triangle: (b - a) x (c - a); a quad: (c - a) x (d - b)
    u = _rows(positions, np.where(tri, b, c)) - _rows(positions, a)
    w = (_rows(positions, np.where(tri, c, elements[:, 3]))
         - _rows(positions, np.where(tri, a, b)))
    out = np.empty((len(elements), 3))
    for k, ck in enumerate(_cross(u, w)):
        out[:, k] = 0.5 * ck
    return out


def element_areas(positions, elements):
    """Area of each element: triangles exactly; quads as the two triangles of diagonal 0-2."""
    elements = np.asarray(elements)
    tri = elements[:, 3] < 0
    a = _rows(positions, elements[:, 0])
    u = _rows(positions, elements[:, 1]) - a
    w = _rows(positions, elements[:, 2]) - a
    first = 0.5 * _norm(_cross(u, w))
    second = 0.5 * _norm(_cross(w, _rows(positions, np.where(tri, elements[:, 0],
                                                             elements[:, 3])) - a))
    second[tri] = 0.0
    return first + second


def area_gradient(positions, elements):
    """Gradient of the total area (as element_areas measures it: a quad as the two
    triangles of its diagonal 0-2) with respect to every node's position, (n, 3)."""
    elements = np.asarray(elements)
    tri = elements[:, 3] < 0
    corners = np.concatenate([elements[:, :3], elements[~tri][:, [0, 2, 3]]])
    c0, c1, c2 = corners[:, 0], corners[:, 1], corners[:, 2]
    a = _rows(positions, c0)
    u, w = _rows(positions, c1) - a, _rows(positions, c2) - a
    cross = _cross(u, w)
    unit = np.stack(cross, axis=1) / np.maximum(_norm(cross), 1e-300)[:, None]
    grad_b = _cross(w, unit)
    grad_c = _cross(unit, u)
    n = len(positions)
    out = np.empty((n, 3))
    for axis in range(3):
        gb, gc = 0.5 * grad_b[axis], 0.5 * grad_c[axis]
        out[:, axis] = (np.bincount(c1, gb, n) + np.bincount(c2, gc, n)
                        - np.bincount(c0, gb + gc, n))
    return out


def element_normals(positions, elements):
    """Unit normals (right-hand rule over the node order)."""
    v = element_vector_areas(positions, elements)
    return v / np.maximum(_norm((v[:, 0], v[:, 1], v[:, 2])), 1e-300)[:, None]


def element_side_lengths(positions, elements):
    """(m, 4) side lengths; a triangle's fourth entry is 0."""
    elements = np.asarray(elements)
    tri = elements[:, 3] < 0
    last = np.where(tri, elements[:, 0], elements[:, 3])     # a triangle closes at node 0
    ring = [elements[:, 0], elements[:, 1], elements[:, 2], last, elements[:, 0]]
    corner = [_rows(positions, nodes) for nodes in ring[:4]]
    corner.append(corner[0])
    lengths = np.empty(elements.shape, dtype=np.float64)
    for k in range(4):
        d = corner[k + 1] - corner[k]
        lengths[:, k] = _norm((d[:, 0], d[:, 1], d[:, 2]))
    lengths[tri, 3] = 0.0
    return lengths


def element_side_strains(positions, reference, elements):
    """(m, 4) side strains |l - l_ref| / l_ref; a triangle's fourth entry is 0."""
    now = element_side_lengths(positions, elements)
    ref = element_side_lengths(reference, elements)
    return np.abs(now - ref) / np.maximum(ref, 1e-300)


def enclosed_volume(positions, elements):
    """Signed volume enclosed by a closed mesh; positive when normals point outwards."""
    p = positions
    a, b, c = p[elements[:, 0]], p[elements[:, 1]], p[elements[:, 2]]
    vol = np.einsum("ij,ij->i", a, np.cross(b, c))
    quad = elements[:, 3] >= 0
    q = elements[quad]
    vol[quad] += np.einsum("ij,ij->i", p[q[:, 0]], np.cross(p[q[:, 2]], p[q[:, 3]]))
    return float(vol.sum() / 6.0)
