"""Small synthetic meshes for the core tests (structured grids, boxes)."""
import numpy as np


def grid(nx, ny, width, height, z=0.0):
    """Structured quad grid centred on the origin: positions (n, 3), elements (m, 4)."""
    xs = np.linspace(-width / 2, width / 2, nx + 1)
    ys = np.linspace(-height / 2, height / 2, ny + 1)
    x, y = np.meshgrid(xs, ys, indexing="ij")
    pos = np.stack([x.ravel(), y.ravel(), np.full(x.size, z)], axis=1)
    idx = np.arange(x.size).reshape(nx + 1, ny + 1)
    el = np.stack([idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(),
                   idx[:-1, 1:].ravel()], axis=1)
    return pos, el


def two_panels(nx, ny, width, height, gap, top=None):
    """Bottom and top panel grids as a mesher would hand them over (no rim)."""
    p1, e1 = grid(nx, ny, width, height, 0.0)
    p2, e2 = grid(*(top or (nx, ny, width, height)), z=gap)
    return np.concatenate([p1, p2]), np.concatenate([e1, e2 + len(p1)])


def shared_seam_panels(nx, ny, width, height):
    """Two coincident grids sharing their boundary nodes (the usual imported layout):
    positions (n, 3), elements (m, 4) and the panel of each element (0 the one facing +Z
    first, 1 the other, reversed)."""
    p, e = grid(nx, ny, width, height)
    n = len(p)
    inner = np.flatnonzero((np.abs(p[:, 0]) < width / 2 - 1e-9)
                           & (np.abs(p[:, 1]) < height / 2 - 1e-9))
    other = np.arange(n)
    other[inner] = n + np.arange(len(inner))
    positions = np.concatenate([p, p[inner]])
    elements = np.concatenate([e, other[e][:, ::-1]])
    return positions, elements, np.repeat([0, 1], len(e))


def disc_panels(n, radius, gap):
    """Bottom and top panels of a disc, an n x n quad grid mapped onto it (the square's
    boundary onto the circle)."""
    p, e = grid(n, n, 2.0, 2.0)
    x, y = p[:, 0], p[:, 1]
    disc = np.stack([radius * x * np.sqrt(1 - y * y / 2), radius * y * np.sqrt(1 - x * x / 2),
                     np.zeros(len(p))], axis=1)
    top = disc.copy()
    top[:, 2] = gap
    return np.concatenate([disc, top]), np.concatenate([e, e + len(p)])
