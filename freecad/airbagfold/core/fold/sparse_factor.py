"""Sparse factors of the fold's symmetric, diagonally dominant systems (the rate field, the
area correction), with the fill-reducing ordering computed once per sparsity pattern.

A fold's attempts solve the rate field on one pattern (the moving nodes and their
couplings) with different holds of the connectors, which change only values on the
diagonal.  The minimum-degree ordering depends on the pattern alone and costs about a
quarter of a factorisation, so it is kept for the patterns seen last and the matrix is
factored in that order (docs/benchmarks.md, "Folding").
"""
import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

_KEPT = 4           # orderings kept (a fold's rate fields and area corrections)
_orderings = []     # (indptr, indices, rank) of the patterns factored last, newest first


class SpdFactor:
    """LU factors of the matrix with its unknowns taken in the order `order` (None: as
    they are); solve() takes and gives vectors in the matrix's own order."""

    def __init__(self, lu, order):
        self.lu, self.order = lu, order

    def solve(self, rhs):
        if self.order is None:
            return self.lu.solve(rhs)
        out = np.empty_like(rhs)
        out[self.order] = self.lu.solve(rhs[self.order])
        return out


def _factor(matrix, permc_spec):
    # symmetric mode, no pivoting: the matrix is diagonally dominant, and minimum degree
    # on A + A^T without symmetric mode is very slow
    return splu(matrix, permc_spec=permc_spec, diag_pivot_thresh=0.0,
                options={"SymmetricMode": True})


def _known_ordering(matrix):
    for indptr, indices, rank in _orderings:
        if len(indices) == matrix.nnz and np.array_equal(indptr, matrix.indptr) \
                and np.array_equal(indices, matrix.indices):
            return rank
    return None


def _in_order(matrix, rank):
    """The matrix with unknown i renumbered rank[i], as SuperLU holds it when it has found
    that ordering itself: columns moved, each column's rows left in their old order (so
    that the factorisation, its arithmetic included, is the same to the bit)."""
    moved = matrix[:, np.argsort(rank)]
    out = sp.csc_matrix((moved.data, rank[moved.indices], moved.indptr), shape=matrix.shape)
    out.has_canonical_format = True         # no duplicates; unsorted on purpose
    return out


def spd_factor(matrix):
    """LU factors (an SpdFactor) of a symmetric, diagonally dominant sparse matrix:
    SuperLU in symmetric mode, minimum degree ordering on A + A^T (a quarter faster here
    than its default), that ordering reused for a matrix of a pattern factored lately."""
    matrix = sp.csc_matrix(matrix)
    matrix.sort_indices()
    rank = _known_ordering(matrix)
    if rank is not None:
        return SpdFactor(_factor(_in_order(matrix, rank), "NATURAL"), np.argsort(rank))
    lu = _factor(matrix, "MMD_AT_PLUS_A")
    # SuperLU factors Pr A Pc, unknown i taken as perm_c[i]; symmetric mode without
    # pivoting makes Pr = Pc^T
    _orderings.insert(0, (matrix.indptr.copy(), matrix.indices.copy(), lu.perm_c.copy()))
    del _orderings[_KEPT:]
    return SpdFactor(lu, None)
