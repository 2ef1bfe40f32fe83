"""Element areas, normals, edge lengths and enclosed volume."""
import numpy as np


def element_vector_areas(positions, elements):
    """Area vector of each element (normal times area); quads use their diagonals.

    For a quad, half the cross product of the diagonals is exact when it is planar and the
    projected area otherwise.
    """
    p = positions
    a, b, c = p[elements[:, 0]], p[elements[:, 1]], p[elements[:, 2]]
    tri = elements[:, 3] < 0
    d = p[np.where(tri, elements[:, 0], elements[:, 3])]
    quad_vec = 0.5 * np.cross(c - a, d - b)
    tri_vec = 0.5 * np.cross(b - a, c - a)
    return np.where(tri[:, None], tri_vec, quad_vec)


def element_areas(positions, elements):
    """Area of each element: triangles exactly; quads as the two triangles of diagonal 0-2."""
    p = positions
    a, b, c = p[elements[:, 0]], p[elements[:, 1]], p[elements[:, 2]]
    first = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    tri = elements[:, 3] < 0
    d = p[np.where(tri, elements[:, 0], elements[:, 3])]
    second = 0.5 * np.linalg.norm(np.cross(c - a, d - a), axis=1)
    return first + np.where(tri, 0.0, second)


def area_gradient(positions, elements):
    """Gradient of the total area (as element_areas measures it: a quad as the two
    triangles of its diagonal 0-2) with respect to every node's position, (n, 3)."""
    tri = elements[:, 3] < 0
    corners = np.concatenate([elements[:, :3], elements[~tri][:, [0, 2, 3]]])
    a, b, c = (positions[corners[:, k]] for k in range(3))
    u, w = b - a, c - a
    cross = np.cross(u, w)
    unit = cross / np.maximum(np.linalg.norm(cross, axis=1), 1e-300)[:, None]
    grad_b = 0.5 * np.cross(w, unit)
    grad_c = 0.5 * np.cross(unit, u)
    n = len(positions)
    out = np.empty((n, 3))
    for axis in range(3):
        out[:, axis] = (np.bincount(corners[:, 1], grad_b[:, axis], n)
                        + np.bincount(corners[:, 2], grad_c[:, axis], n)
                        - np.bincount(corners[:, 0], grad_b[:, axis] + grad_c[:, axis], n))
    return out

def element_normals(positions, elements):
    """Unit normals (right-hand rule over the node order)."""
    v = element_vector_areas(positions, elements)
    return v / np.maximum(np.linalg.norm(v, axis=1), 1e-300)[:, None]


def element_side_lengths(positions, elements):
    """(m, 4) side lengths; a triangle's fourth entry is 0."""
    p = positions
    nxt = np.roll(elements, -1, axis=1)
    tri = elements[:, 3] < 0
    nxt[tri, 2] = elements[tri, 0]
    cur = np.where(elements < 0, elements[:, :1], elements)
    nxt = np.where(nxt < 0, elements[:, :1], nxt)
    lengths = np.linalg.norm(p[nxt] - p[cur], axis=2)
    lengths[tri, 3] = 0.0
    return lengths


def enclosed_volume(positions, elements):
    """Signed volume enclosed by a closed mesh; positive when normals point outwards."""
    p = positions
    a, b, c = p[elements[:, 0]], p[elements[:, 1]], p[elements[:, 2]]
    vol = np.einsum("ij,ij->i", a, np.cross(b, c))
    quad = elements[:, 3] >= 0
    q = elements[quad]
    vol[quad] += np.einsum("ij,ij->i", p[q[:, 0]], np.cross(p[q[:, 2]], p[q[:, 3]]))
    return float(vol.sum() / 6.0)
