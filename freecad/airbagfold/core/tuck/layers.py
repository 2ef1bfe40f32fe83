"""Which fabric an inner tuck moves: the layers beyond the line that cross it inside the
outer two (the flap of an earlier tuck), each sheet of fabric beyond the line taken whole,
as far as it reaches without passing through the rim strip."""
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ..layered_mesh import KIND_RIM
from ..topology import element_max


def inner_sheets(mesh, stack):
    """Per node: whether it lies on a sheet an inner tuck of `stack` moves (beyond the
    line).  The panel fabric reaching beyond the line (the rim strip left out) falls into
    sheets; a sheet moves when its nodes within an element size of the line lie between
    the outer layers there.  (Taken on both sides of the line, so that a node the cut adds
    on an edge of such a sheet belongs to it too.)"""
    x = mesh.positions
    t, v, z = stack.frame.across(x), stack.frame.along(x), x[:, 2]
    el = mesh.elements[(mesh.kind != KIND_RIM) & (element_max(t, mesh.elements) > stack.eps)]
    corners = [el[:, k] for k in range(4)]
    a = np.concatenate([corners[k] for k in range(4)])
    b = np.concatenate([np.where(corners[(k + 1) % 4] >= 0, corners[(k + 1) % 4],
                                 corners[0]) for k in range(4)])
    keep = (a >= 0) & (b >= 0)
    n = mesh.n_nodes
    graph = coo_matrix((np.ones(int(keep.sum())), (a[keep], b[keep])), shape=(n, n))
    _, sheet = connected_components(graph, directed=False)
    used = np.zeros(n, dtype=bool)
    used[el[el >= 0]] = True
    near = used & (np.abs(t) <= stack.element_size)
    low, high = stack.outer(v[near])
    tol = 1e-6 * max(float(np.ptp(z)), 1e-3)
    inside = ((z[near] > low + tol) & (z[near] < high - tol)).astype(float)
    votes = np.bincount(sheet[near], weights=inside, minlength=sheet.max() + 1)
    counts = np.bincount(sheet[near], minlength=sheet.max() + 1)
    inner_sheet = votes > 0.5 * np.maximum(counts, 1)
    return used & inner_sheet[sheet]
