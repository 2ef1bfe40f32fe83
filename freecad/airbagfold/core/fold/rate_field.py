"""The rate field rho: the rate at which material runs through the new bend.

Each layer folds into a bend whose outer layers need more fabric than its inner ones (the
paper, section 4).  A point at distance t from the fold line lies at the share t / (pi rho)
of the half turn, and beyond t = pi rho on the folded flat; rho = R sinc(pi / 2N) bends a
layer at radius R isometrically.  Layers joined on the moving side (the rim strip, earlier
bends: the paper's inclined layers) cannot all take their own isometric rate, so rho is the
smoothest field between those values and one common rate across each joint: sparse least
squares (docs/method.md, "The rate field").
"""
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from ..geometry import element_areas
from ..layered_mesh import KIND_RIM, LayeredMesh, is_bend
from ..topology import edge_incidence, element_any
from .sparse_factor import spd_factor
from .spec import (ACROSS_FRACTION, ALONG_FRACTION, BEND_SLOPE, CONNECTOR_STIFFNESS, NESTED,
                   NESTED_REACH, OBLIQUE_FRACTION, PATCH_DEVIATION, REST_STEPS,
                   REST_TOLERANCE)


def node_areas(positions, elements, n_nodes, area):
    """Dual area of each node: a share of each element it belongs to."""
    count = np.where(elements[:, 3] < 0, 3, 4)
    valid = elements >= 0
    share = np.broadcast_to((area / count)[:, None], elements.shape)[valid]
    return np.bincount(elements[valid], share, n_nodes)


def rate_edges(positions, elements, kinds, radius_eff, along_t=None, joined=False):
    """The couplings of the rate field over `elements`: node pairs (a, b) and weights.

    Every edge weighs area / length^2, like a gradient term (a sliver's short edge is
    stiff); across connectors (rim strip, earlier bends) node pairs are tied much stiffer.
    joined: earlier bends also tied along their oblique pieces, and (NESTED) to the bends
    nested with them (docs/method.md, "The attempt ladder").
    Returns a, b, weight, the connector nodes (mask), the element areas and the tied node
    pairs (pa, pb; None without connectors)."""
    n = len(positions)
    a, b, owner, inverse = edge_incidence(elements, n)
    length = np.maximum(np.linalg.norm(positions[a] - positions[b], axis=1), 1e-300)
    area = element_areas(positions, elements)
    weight = np.bincount(inverse, 0.5 * area[owner], len(a)) / length ** 2
    connector_el = (kinds == KIND_RIM) | is_bend(kinds)
    conn_nodes = np.zeros(n, dtype=bool)
    ties = None
    if connector_el.any():
        # across a connector: any two nodes of one connector element between which the
        # height changes steeply (sides and diagonals, so that slivers tie up too)
        ce = elements[connector_el]
        conn_nodes[ce[ce >= 0]] = True
        i, j = np.triu_indices(4, 1)
        pa, pb = ce[:, i].ravel(), ce[:, j].ravel()
        ok = (pa >= 0) & (pb >= 0)
        if joined:
            # an earlier bend's pieces cut obliquely have no pair across it that is steep:
            # tie every pair that climbs nearly as steeply as the piece does (a bend row's
            # own strip, not along it to fabric at other heights)
            pa, pb = np.where(ok, pa, 0), np.where(ok, pb, 0)
        else:
            pa, pb = pa[ok], pb[ok]
        dist = np.linalg.norm(positions[pa] - positions[pb], axis=1)
        climb = np.abs(radius_eff[pa] - radius_eff[pb])
        steep = climb > ACROSS_FRACTION * dist
        if joined:
            slope = np.where(ok, climb / np.maximum(dist, 1e-300), 0.0).reshape(-1, 6)
            top = slope.max(axis=1, keepdims=True)
            steep |= (is_bend(kinds[connector_el])[:, None] & (top > BEND_SLOPE)
                      & (slope > OBLIQUE_FRACTION * top)).ravel()
            pa, pb, dist, steep = pa[ok], pb[ok], dist[ok], steep[ok]
        # and along t: a connector running across the fold line must not change its rate
        # from node to node, or its nodes would overtake each other on the folded flat
        if along_t is not None:
            steep |= np.abs(along_t[pa] - along_t[pb]) > ALONG_FRACTION * dist
        pa, pb, dist = pa[steep], pb[steep], dist[steep]
        # nested bends (the layers of one earlier fold) side by side: one rate, or the
        # new fold shifts one against the other and their walls cross
        if joined == NESTED:
            bend_nodes = np.unique(ce[is_bend(kinds[connector_el])[:, None] & (ce >= 0)])
            reach = NESTED_REACH * np.sqrt(np.median(area))
            near = cKDTree(positions[bend_nodes]).query_pairs(reach, output_type="ndarray")
            pa = np.concatenate([pa, bend_nodes[near[:, 0]]])
            pb = np.concatenate([pb, bend_nodes[near[:, 1]]])
        ties = (pa, pb)
        tie = CONNECTOR_STIFFNESS * np.median(weight) * np.ones(len(pa))
        a, b, weight = (np.concatenate([a, pa]), np.concatenate([b, pb]),
                        np.concatenate([weight, tie]))
    return a, b, weight, conn_nodes, area, ties


def outermost_rate(radius_eff, held, ties):
    """Each held connector node's target: the largest isometric rate among the held nodes
    tied to it (a connector's cross-section, and its run along t where it crosses the
    line), that of its outermost layer; every other node keeps its own.  Fabric is
    tension-only: held there, the outer layer bends isometrically and the inner ones take
    up the stagger as compression instead of stretching the outer one."""
    target = radius_eff.copy()
    if ties is None or not held.any():
        return target
    n = len(radius_eff)
    graph = sp.coo_matrix((np.ones(len(ties[0])), ties), shape=(n, n))
    labels = connected_components(graph, directed=False)[1]
    largest = np.full(labels.max() + 1, -np.inf)
    np.maximum.at(largest, labels[held], radius_eff[held])
    target[held] = largest[labels[held]]
    return target


def coupled(diag, ia, ib, weight):
    """The symmetric matrix (CSC) with `diag` on its diagonal and -weight at (ia, ib) and
    (ib, ia): the rate field's couplings between unknowns."""
    m = len(diag)
    return sp.csr_matrix((np.concatenate([diag, -weight, -weight]),
                          (np.concatenate([np.arange(m), ia, ib]),
                           np.concatenate([np.arange(m), ib, ia]))), shape=(m, m)).tocsc()


def solve_rho(problem, free=None, held=None):
    """The rate field rho (mm) on every node, for a RateProblem.

    Least squares over the moving part: rho's gradient along every edge (the shear and
    stretch it causes in the flats), rho's distance to the isometric value near the fold
    line (the strain it causes in the bend), and, much stiffer, rho's difference across each
    connector (rim strip, earlier bend): across a connector rho must not change, so that the
    connector turns through the bend as a rigid cross-section.  Along it rho may vary.
    free, held (see unbent.py): nodes without any pull, and the connector nodes
    pulled (by default all).  problem.joined (ACROSS, NESTED): earlier bends keep one rate
    across their rows and across the line, and with NESTED nested bends share it
    (docs/method.md, "The attempt ladder").  problem.outermost: connectors pulled to the
    rate of their outermost layer instead of their own (see outermost_rate).
    """
    radius_eff, moving, bend_zone = problem.isometric, problem.moving, problem.bend_zone
    rho = radius_eff.copy()
    if not moving.any():
        return rho
    c = _couplings(problem)
    # pull toward isometry near the fold line, weighted like strain energy (area / (pi R)^2)
    if free is not None:
        bend_zone = bend_zone & ~free
    pull = np.where(bend_zone, c.node_area / np.maximum(np.pi * radius_eff, 1e-12) ** 2,
                    0.0)[moving]
    pull = pull + 1e-9 * (1.0 + pull.max(initial=0.0))      # keeps isolated parts regular
    # A connector's nodes are pulled to their own isometric values; being stiff across, it
    # takes their mean: the value at its mid-height, the mean of the two layers it joins.
    # Every fibre of fabric along t then ends at a connector whose rho is the mean of the
    # fibres meeting there, and that is what makes the total area change vanish: a layer's
    # area changes by pi (R_iso - rho_at_fibre_end) per unit length of fold line.
    conn_nodes = c.conn_nodes if held is None else held
    pull = np.where(conn_nodes[moving], problem.connector_pull, pull)
    diag = pull + c.sum_a + c.sum_b
    target = outermost_rate(radius_eff, conn_nodes & moving, c.ties) if problem.outermost \
        else radius_eff
    rhs = pull * target[moving]
    matrix = c.matrix(diag)
    factor = spd_factor(matrix)
    values = factor.solve(rhs)
    # the bend, wherever this leaves it within PATCH_DEVIATION of its isometric rate,
    # takes that rate exactly and the fabric around takes up the difference: the bend's
    # own rows keep their length, the rest (near the joints it crosses) is its transient
    # patch.  The couplings are diagonally dominant, so no other rate moves by more than
    # the fixed ones do (a discrete maximum principle): a small change of the field.
    iso = radius_eff[moving]
    exact = (bend_zone & ~conn_nodes)[moving] & \
        (np.abs(values - iso) <= PATCH_DEVIATION * np.abs(iso))
    if exact.any():
        values[exact] = iso[exact]
        if not exact.all():
            values[~exact] = _solve_rest(matrix, factor, rhs, exact, iso[exact],
                                         values[~exact])
    rho[moving] = values
    if problem.joined:
        _extend_rho(rho, radius_eff, moving, *c.ring_edges, c.node_area)
    return rho


@dataclass(frozen=True)
class Couplings:
    """What solve_rho assembles before the pulls, the same for every attempt of a fold
    with the same earlier bends joined and none rolling: the couplings between the moving
    nodes (unknowns ia, ib, weight), their sums per unknown, the connector nodes and ties
    (see rate_edges), the edges to the stationary ring (joined only) and the node areas."""
    ia: np.ndarray
    ib: np.ndarray
    weight: np.ndarray
    sum_a: np.ndarray
    sum_b: np.ndarray
    conn_nodes: np.ndarray
    ties: tuple
    ring_edges: tuple
    node_area: np.ndarray
    template: object            # the matrix with the couplings, or None (see matrix())
    diagonal: np.ndarray        # where template.data holds the diagonal

    def matrix(self, diag):
        """coupled(diag, ia, ib, weight), from the template when there is one: the same
        matrix to the bit (no coupling lies on the diagonal)."""
        if self.template is None:
            return coupled(diag, self.ia, self.ib, self.weight)
        out = self.template.copy()
        out.data[self.diagonal] = diag
        return out


def _couplings(problem):
    """The Couplings of a RateProblem, from problem.memo when an attempt of the same fold
    built them (the key: how earlier bends are joined; none rolling)."""
    key = ("couplings", problem.joined)
    memo = problem.memo if problem.exclude is None else None
    if memo is not None and key in memo:
        return memo[key]
    mesh, moving = problem.mesh, problem.moving
    n = mesh.n_nodes
    # only elements touching the moving part matter
    el_all = mesh.elements
    touching = element_any(moving, el_all)
    if problem.exclude is not None:
        touching &= ~problem.exclude      # rolling bends: their layers keep their own rho
    elements = el_all[touching]
    a, b, weight, conn_nodes, area, ties = rate_edges(mesh.positions, elements,
                                                       mesh.kind[touching], problem.isometric,
                                                       problem.across, problem.joined)
    keep = moving[a] & moving[b]
    ring_edges = (a[~keep], b[~keep], weight[~keep]) if problem.joined else None
    a, b, weight = a[keep], b[keep], weight[keep]
    index = -np.ones(n, dtype=np.int64)
    index[moving] = np.arange(np.count_nonzero(moving))
    m = np.count_nonzero(moving)
    ia, ib = index[a], index[b]
    template = diagonal = None
    if memo is not None and not (ia == ib).any():
        template = coupled(np.ones(m), ia, ib, weight)
        rows = np.repeat(np.arange(m), np.diff(template.indptr))     # CSC: column of each
        diagonal = np.flatnonzero(template.indices == rows)
    c = Couplings(ia, ib, weight, np.bincount(ia, weight, m), np.bincount(ib, weight, m),
                  conn_nodes, ties, ring_edges, node_areas(mesh.positions, elements, n, area),
                  template, diagonal)
    if memo is not None:
        memo[key] = c
    return c


def _solve_rest(matrix, factor, rhs, fixed, fixed_values, start):
    """The unknowns of matrix x = rhs that are not `fixed`, the fixed ones taking
    `fixed_values`: conjugate gradients from `start`, preconditioned by the factors of the
    whole matrix (restricted to the rest, they differ from its inverse by a term of the
    rank of the fixed nodes, so some twenty steps do, where factoring the rest anew costs
    as much as the first solve); factored anew should they not converge."""
    rest = ~fixed
    rows = matrix.tocsr()[rest]
    reduced = rows[:, rest].tocsr()
    b = rhs[rest] - rows[:, fixed] @ fixed_values
    padded = np.zeros(len(rhs))

    def precondition(r):
        padded[rest] = r
        return factor.solve(padded)[rest]

    x = start.copy()
    r = b - reduced @ x
    z = precondition(r)
    p = z.copy()
    rz = float(r @ z)
    stop = REST_TOLERANCE * float(np.linalg.norm(b))
    for _ in range(REST_STEPS):
        if float(np.linalg.norm(r)) <= stop:
            return x
        q = reduced @ p
        alpha = rz / float(p @ q)
        x += alpha * p
        r -= alpha * q
        z = precondition(r)
        rz, rz_old = float(r @ z), rz
        p = z + (rz / rz_old) * p
    if float(np.linalg.norm(r)) <= stop:
        return x
    return spd_factor(reduced).solve(b)


def _extend_rho(rho, radius_eff, moving, a, b, weight, node_area):
    """rho on the stationary nodes of the elements reaching across the line, in place: the
    smoothest extension of the moving part's field (same couplings, connectors tied), each
    node pulled to its isometric value.  The cut interpolates rho along the edges that
    cross the line; a connector straddling it (an earlier bend, the rim) must carry one
    rate across its layers there too, or its nested walls get different bend rows."""
    ring = np.zeros(len(rho), dtype=bool)
    ring[a[~moving[a]]] = True
    ring[b[~moving[b]]] = True
    if not ring.any():
        return
    m = int(np.count_nonzero(ring))
    index = -np.ones(len(rho), dtype=np.int64)
    index[ring] = np.arange(m)
    ia, ib = index[a], index[b]
    pull = node_area[ring] / np.maximum(np.pi * radius_eff[ring], 1e-12) ** 2
    pull = pull + 1e-9 * (1.0 + pull.max(initial=0.0))
    diag = pull + np.bincount(ia[ia >= 0], weight[ia >= 0], m) \
        + np.bincount(ib[ib >= 0], weight[ib >= 0], m)
    rhs = pull * radius_eff[ring]
    # pairs with one moving end: its value is given
    fa, fb = (ia >= 0) & (ib < 0), (ib >= 0) & (ia < 0)
    rhs += np.bincount(ia[fa], weight[fa] * rho[b[fa]], m) \
        + np.bincount(ib[fb], weight[fb] * rho[a[fb]], m)
    both = (ia >= 0) & (ib >= 0)
    rho[ring] = spd_factor(coupled(diag, ia[both], ib[both], weight[both])).solve(rhs)


@dataclass(frozen=True)
class RateProblem:
    """What one attempt solves the rate field on (see solve_rho), but for the fabric it
    leaves free (see unbent.py)."""
    mesh: LayeredMesh
    isometric: np.ndarray       # each node's isometric rate (BendAxis.isometric)
    moving: np.ndarray          # nodes on the moving side
    bend_zone: np.ndarray       # moving nodes pulled toward their isometric rate
    across: np.ndarray          # t, each node's distance across the line
    connector_pull: float       # pull of the connectors toward their own rate
    exclude: np.ndarray         # elements left out (rolling bends), or None
    joined: int                 # earlier bends joined: 0, ACROSS or NESTED
    outermost: bool = False     # connectors held on their outermost layer's rate
    memo: dict = None           # the fold's store for what its attempts share (Couplings)

    def solve(self, free=None, held=None):
        return solve_rho(self, free, held)
