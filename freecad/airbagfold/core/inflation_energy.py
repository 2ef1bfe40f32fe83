"""The energy of an inflated bag, E(x) = sum_e k_e / 2 (l_e - L_e)^2 - p V(x), with its
gradient and its sparse 3n x 3n Hessian, and the linear algebra of the Newton steps that
minimise it (inflation.py).

The springs are the mesh's unique edges, tension-only: a slack edge (l < L) keeps
SLACK_SHARE of the stiffness, so that the wrinkling modes of slack fabric are not left
without any. V is the volume the closed surface encloses, its quads split as
geometry.enclosed_volume splits them. The Hessian's pattern (which node pairs couple:
the edges, the quads' diagonals through the volume, each node with itself) never changes:
it is found once, in a fill-reducing order found once too, and every Newton step only sums
its values into a fixed CSC data array.
"""
import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from .errors import AirbagFoldError

SLACK_SHARE = 0.01        # a slack edge's stiffness, of a taut one's
MIN_SHIFT = 1e-10         # the least relative shift: rigid motions make the Hessian singular
MAX_SHIFT = 1e6           # beyond it the Hessian is not a number (a degenerate mesh)

# The six off-diagonal entries (r, s) of a 3 x 3 block, the component t of the third
# corner in each and its sign: d2V / dx_i,r dx_j,s = eps_rst x_k,t / 6 for each cyclic
# corner triple (i, j, k) of a triangle (V = sum a . (b x c) / 6).
_OFF_R = np.array([0, 0, 1, 1, 2, 2])
_OFF_S = np.array([1, 2, 0, 2, 0, 1])
_OFF_T = 3 - _OFF_R - _OFF_S
_OFF_SIGN = np.array([1.0, -1.0, -1.0, 1.0, 1.0, -1.0])
_CYCLIC = np.array([[0, 1, 2], [1, 2, 0], [2, 0, 1]])
_SPLU_SYMMETRIC = dict(permc_spec="NATURAL", diag_pivot_thresh=0.0,
                       options={"SymmetricMode": True})


def surface_triangles(elements):
    """The closed surface as triangles: each quad split along its 0-2 diagonal."""
    quad = elements[:, 3] >= 0
    return np.concatenate([elements[:, :3], elements[quad][:, [0, 2, 3]]])


def _block_dofs(rows, cols, r, s):
    """Scalar (row, col) of entry (r, s) of the 3 x 3 blocks coupling nodes rows, cols."""
    return 3 * rows[..., None] + r, 3 * cols[..., None] + s


class InflationEnergy:
    """E, its gradient and Hessian for springs on `edges` (e, 2) with rest lengths `rest`
    and stiffness `stiffness` (N/mm) under `pressure` (MPa) on the closed `elements`.
    Vectors of the linear algebra (Hessians, right-hand sides, steps) are 3n long, in the
    pattern's fill-reducing order: to_pattern_order / from_pattern_order convert."""

    def __init__(self, elements, n_nodes, edges, rest, stiffness, pressure):
        self.a, self.b = edges[:, 0], edges[:, 1]
        self.rest = np.asarray(rest, dtype=float)
        self.stiffness = stiffness
        self.pressure = pressure
        self.triangles = surface_triangles(elements)
        self.n_nodes = n_nodes
        self._pattern()

    def _stretch(self, x):
        d = x[self.b] - x[self.a]
        length = np.sqrt(np.einsum("ij,ij->i", d, d))
        stretch = length - self.rest
        k = np.where(stretch > 0, self.stiffness, SLACK_SHARE * self.stiffness)
        return d, length, stretch, k

    def volume(self, x):
        t = self.triangles
        return float(np.einsum("ij,ij->i", x[t[:, 0]], np.cross(x[t[:, 1]], x[t[:, 2]])).sum()
                     / 6.0)

    def energy(self, x):
        _, _, stretch, k = self._stretch(x)
        return 0.5 * float(np.dot(k * stretch, stretch)) - self.pressure * self.volume(x)

    def _nodal_sum(self, nodes, values):
        """Sum of (m, 3) values onto the nodes they belong to: (n, 3)."""
        return np.stack([np.bincount(nodes, values[:, axis], self.n_nodes)
                         for axis in range(3)], axis=1)

    def derivatives(self, x):
        """(energy, gradient (n, 3), dV/dx (n, 3), the Hessian's data, the data of the
        Hessian with every spring's block made positive semi-definite): the data for
        hessian()."""
        d, length, stretch, k = self._stretch(x)
        u = d / np.maximum(length, 1e-300)[:, None]
        force = (k * stretch)[:, None] * u
        t = self.triangles
        corners = [x[t[:, i]] for i in range(3)]
        volume_grad = sum(self._nodal_sum(t[:, i], np.cross(corners[j], corners[k_]))
                          for i, j, k_ in _CYCLIC) / 6.0
        grad = self._nodal_sum(self.b, force) - self._nodal_sum(self.a, force)
        grad -= self.pressure * volume_grad
        energy = 0.5 * float(np.dot(k * stretch, stretch)) - self.pressure * self.volume(x)
        # a spring's block k (u u^T + (l - L) / l (I - u u^T)); negative across a slack
        # edge (a compressed edge buckles sideways), so the matrix to factor takes
        # |l - L| / l there instead
        ratio = stretch / np.maximum(length, 1e-300)
        across = np.eye(3)[None] - u[:, :, None] * u[:, None, :]
        block = (k[:, None, None] * (np.eye(3)[None] - across + ratio[:, None, None] * across)
                 ).reshape(-1, 9)
        # the volume's blocks, -p d2V: entry (r, s) of the block (i, j) and (s, r) of (j, i)
        third = x[t[:, _CYCLIC[:, 2]]]                                 # (t, 3 pairs, 3)
        volume_values = (-self.pressure / 6.0) * _OFF_SIGN * third[:, :, _OFF_T]
        data = np.bincount(self._slot, np.concatenate(
            [block.ravel(), block.ravel(), -block.ravel(), -block.ravel(),
             volume_values.ravel(), volume_values.ravel()]), self._nnz)
        slack = np.flatnonzero(stretch <= 0)
        positive = ((-2.0 * k[slack] * ratio[slack])[:, None, None] * across[slack]).ravel()
        slots = self._slot[:4 * 9 * len(self.a)].reshape(4, -1, 9)[:, slack].ravel()
        projected = data + np.bincount(
            slots, np.concatenate([positive, positive, -positive, -positive]), self._nnz)
        return energy, grad, volume_grad, data, projected

    def _pattern(self):
        """Scalar (row, col) of every Hessian term in the order derivatives() lists its
        values, their slots in one CSC matrix with rows and columns in a fill-reducing
        order, and where each diagonal entry lies."""
        a, b = self.a, self.b
        every = np.arange(3)
        er, es = np.repeat(every, 3), np.tile(every, 3)
        edge_terms = [_block_dofs(p, q, er, es) for p, q in ((a, a), (b, b), (a, b), (b, a))]
        t = self.triangles
        i, j = t[:, _CYCLIC[:, 0]], t[:, _CYCLIC[:, 1]]
        volume_terms = [_block_dofs(i, j, _OFF_R, _OFF_S), _block_dofs(j, i, _OFF_S, _OFF_R)]
        size = 3 * self.n_nodes
        self._order = self._fill_reducing_order()
        position = np.empty(size, dtype=np.int64)
        position[self._order] = np.arange(size)
        rows = np.concatenate([position[r.ravel()] for r, _ in edge_terms + volume_terms]
                              + [np.arange(size)])
        cols = np.concatenate([position[c.ravel()] for _, c in edge_terms + volume_terms]
                              + [np.arange(size)])
        keys, slot = np.unique(cols * size + rows, return_inverse=True)
        self._slot = slot[:-size]
        self._diagonal_slot = slot[-size:]
        self._nnz = len(keys)
        self._indices = keys % size
        self._indptr = np.searchsorted(keys // size, np.arange(size + 1))

    def _fill_reducing_order(self):
        """Dofs in the order SuperLU's minimum degree gives the node graph (a Laplacian
        plus identity on it: positive definite), a node's three dofs together."""
        n = self.n_nodes
        t = self.triangles
        pairs = np.concatenate([np.stack([self.a, self.b], axis=1), t[:, [0, 2]]])
        coupled = sp.csr_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
        coupled = ((coupled + coupled.T) > 0).astype(float)
        degree = np.asarray(coupled.sum(axis=0)).ravel()
        laplacian = (sp.diags(degree + 1.0) - coupled).tocsc()
        nodes = splu(laplacian, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                     options={"SymmetricMode": True}).perm_c
        return (3 * np.argsort(nodes)[:, None] + np.arange(3)).ravel()

    def to_pattern_order(self, v):
        return np.ravel(v)[self._order]

    def from_pattern_order(self, v):
        out = np.empty(3 * self.n_nodes)
        out[self._order] = v
        return out.reshape(-1, 3)

    def hessian(self, data, shift):
        """The CSC matrix of derivatives()' data plus diag(shift)."""
        data = data.copy()
        data[self._diagonal_slot] += shift
        size = 3 * self.n_nodes
        return sp.csc_matrix((data, self._indices, self._indptr), shape=(size, size))

    def diagonal_scale(self, data):
        """|diagonal| of the data's matrix, floored: what a Marquardt shift multiplies."""
        diagonal = np.abs(data[self._diagonal_slot])
        return np.maximum(diagonal, 1e-12 * max(float(diagonal.max()), 1e-300))


class PositiveFactor:
    """A symmetric (LDL^T-like) factorisation of `matrix_of(shift)`, positive definite:
    the shift, `relative_shift` (at least MIN_SHIFT) x `scale`, grown tenfold until every
    pivot is positive."""

    def __init__(self, matrix_of, scale, relative_shift):
        self.relative_shift = max(relative_shift, MIN_SHIFT)
        while True:
            self.shift = self.relative_shift * scale
            try:
                self.lu = splu(matrix_of(self.shift), **_SPLU_SYMMETRIC)
                if (np.array_equal(self.lu.perm_r, self.lu.perm_c)
                        and self.lu.U.diagonal().min() > 0):
                    return
            except RuntimeError:                       # an exactly zero pivot
                pass
            self.relative_shift *= 10.0
            if self.relative_shift > MAX_SHIFT:
                raise AirbagFoldError("the inflation's Hessian has no positive-definite "
                                      "shift: is the mesh degenerate?")

    def solve(self, v):
        return self.lu.solve(v)


def truncated_cg(matrix, rhs, precondition, tolerance, max_iterations):
    """Conjugate gradients on matrix d = rhs from d = 0, preconditioned by the positive
    definite `precondition`; stopped once |residual| <= tolerance |rhs|, after
    max_iterations, or at a direction of negative curvature (Dembo-Steihaug: the iterate so
    far, or the preconditioned right-hand side if there is none), so that d is a descent
    direction of the quadratic model: (d, iterations, converged)."""
    d = np.zeros_like(rhs)
    r = rhs.copy()
    z = precondition(r)
    p = z.copy()
    rz = float(np.dot(r, z))
    target = tolerance * float(np.linalg.norm(rhs))
    for iteration in range(1, max_iterations + 1):
        hp = matrix @ p
        curvature = float(np.dot(p, hp))
        if curvature <= 0:
            return (d if iteration > 1 else z), iteration, False
        alpha = rz / curvature
        d += alpha * p
        r -= alpha * hp
        if np.linalg.norm(r) <= target:
            return d, iteration, True
        z = precondition(r)
        rz, previous = float(np.dot(r, z)), rz
        p = z + (rz / previous) * p
    return d, max_iterations, False
