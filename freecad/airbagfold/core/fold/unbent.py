"""Fabric on the moving side that need not bend, and the rate field that lets it turn.

The paper's folder determines which layers are to be folded (section 2).  Only fabric that
crosses the fold line has to bend: a layer wholly on the moving side (in a Z-fold, every
layer but the one crossing; it hangs on the rest only by earlier U-bends or its free edge)
is left out of the pulls toward isometry, so that it takes the rate of the fabric it hangs
on and turns rigidly with it, mirrored, U-bends and all; unless it is joined to fabric
inside the new bend, where it cannot follow.
"""
import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from ..layered_mesh import KIND_FLAT, KIND_RIM, KIND_TRANSIENT, is_bend
from ..topology import element_any
from .spec import SNAP_ROWS


def _components(elements, n):
    """Labels of the node components that `elements` join (unused nodes: their own)."""
    # the element-node incidence as a graph, built in CSR form directly (no sorting)
    valid = elements >= 0
    k = len(elements)
    indptr = np.concatenate([[0], np.cumsum(valid.sum(axis=1)), np.zeros(n, dtype=np.int64)])
    indptr[k + 1:] = indptr[k]
    graph = sp.csr_matrix((np.ones(indptr[k], dtype=np.int8), elements[valid] + k, indptr),
                          shape=(k + n, k + n))
    return connected_components(graph, directed=True, connection="weak")[1][k:]


def unbent_fabric(mesh, moving, exclude=None):
    """Moving fabric that does not cross the fold line, and the connectors to hold.

    A layer that lies wholly on the moving side (in a Z-fold, the layers joined to the
    crossing ones only through earlier U-bends) need not bend: it can turn rigidly with
    the fabric beneath it, at that fabric's rate, so it is left free of the pulls toward
    its own isometric rate (which would wrap it, and the U-bends at its ends, into the new
    bend).  Sheets are the components of the moving panel fabric; a sheet crosses the line
    when it reaches stationary nodes.  A connector is held (pulled to the mean of its
    layers' rates) unless it touches a free sheet and does not itself cross the line.
    Returns free (nodes) and held (connector nodes), or (None, None) when every sheet
    crosses."""
    el, kind, n = mesh.elements, mesh.kind, mesh.n_nodes
    # a sheet wholly on the moving side is closed off by earlier bends; with none of them
    # wholly moving there is nothing to find (quick exit: the usual case)
    be = el[is_bend(kind)]
    if not np.where(be >= 0, moving[np.maximum(be, 0)], True).all(axis=1).any():
        return None, None
    safe = np.maximum(el, 0)
    valid = el >= 0
    touching = element_any(moving, el)
    if exclude is not None:
        touching &= ~exclude
    panel = (kind == KIND_FLAT) | (kind == KIND_TRANSIENT)
    sheets = el[touching & panel]
    labels = _components(sheets, n)
    crossing = np.zeros(n, dtype=bool)
    crossing[labels[~moving]] = True
    in_sheet = np.zeros(n, dtype=bool)
    in_sheet[sheets[sheets >= 0]] = True
    crossing = in_sheet & crossing[labels]
    free = in_sheet & moving & ~crossing
    if not free.any():
        return None, None
    # earlier bends as units: one touching free fabric is released with it, unless it
    # crosses the line itself
    released = free.copy()
    bend_el = touching & is_bend(kind)
    held_el = bend_el.copy()
    if bend_el.any():
        labels = _components(el[bend_el], n)
        used = np.zeros(n, dtype=bool)
        be = el[bend_el]
        used[be[be >= 0]] = True
        release = np.zeros(n, dtype=bool)
        release[labels[free & used]] = True
        release[labels[~moving & used]] = False
        released |= used & release[labels] & ~crossing
        held_el[bend_el] = ~release[labels[be[:, 0]]]
    # rim strips element by element: those of crossing layers stay held
    rim_el = touching & (kind == KIND_RIM)
    rim_nodes = np.where(valid, safe, safe[:, :1])
    touches_free = released[rim_nodes].any(axis=1)
    straddles = (~moving[rim_nodes]).any(axis=1)
    held_el |= rim_el & ~(touches_free & ~straddles)
    held = np.zeros(n, dtype=bool)
    he = el[held_el]
    held[he[he >= 0]] = True
    held &= ~released
    free = released & moving
    return free, held


def solve_unbent(problem, free, held, n_rows):
    """The rate field (a RateProblem's) with the fabric that does not cross the line left
    free (it then turns rigidly, mirrored at its rate, wherever it lies), as long as every
    node joining it to bent fabric lies on that fabric's folded flat; a free part joined
    inside the bend cannot follow it rigidly and is pulled as before.  Returns rho and the
    free nodes."""
    mesh, t = problem.mesh, problem.across
    el = mesh.elements
    for _ in range(3):
        rho = problem.solve(free, held)
        if free is None:
            return rho, None
        any_free = element_any(free, el)
        joint = np.zeros(mesh.n_nodes, dtype=bool)
        je = el[any_free]
        joint[je[je >= 0]] = True
        joint &= ~free
        inside = joint & (t < np.pi * rho * (1.0 + SNAP_ROWS / n_rows))
        if not inside.any():
            return rho, free
        free, held = unfree(mesh, free, held, inside)
    return problem.solve(), None


def unfree(mesh, free, held, seeds):
    """free and held without the free parts next to `seeds` (their connectors held again);
    (None, None) when nothing free is left."""
    el = mesh.elements
    safe = np.maximum(el, 0)
    valid = el >= 0
    # free parts: components of the free nodes over the elements that have any
    on_free = element_any(free, el)
    sub = np.where(valid[on_free] & free[safe[on_free]], el[on_free], -1)
    sub = np.sort(sub, axis=1)[:, ::-1]             # valid nodes first, -1 last
    labels = _components(sub, mesh.n_nodes)
    touched = (seeds[safe] & valid)[on_free].any(axis=1)
    wrong_label = np.zeros(mesh.n_nodes, dtype=bool)
    wrong_label[labels[sub[touched, 0]]] = True
    wrong = free & wrong_label[labels]
    connector = (mesh.kind == KIND_RIM) | is_bend(mesh.kind)
    on_connector = np.zeros(mesh.n_nodes, dtype=bool)
    ce = el[connector]
    on_connector[ce[ce >= 0]] = True
    held = held | (wrong & on_connector)
    free = free & ~wrong
    return (free, held) if free.any() else (None, None)
