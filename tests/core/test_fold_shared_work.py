"""Work a fold's attempts share (the sparse ordering, the rate field's couplings) gives the
same results, to the bit, as each attempt alone."""
import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from freecad.airbagfold.core.bag_assembly import assemble_bag
from freecad.airbagfold.core.fold import FoldSpec, fold
from freecad.airbagfold.core.fold.axis import axis_base
from freecad.airbagfold.core.fold.mapping import Attempt, FoldTask, fold_cut
from freecad.airbagfold.core.fold.sparse_factor import spd_factor
from freecad.airbagfold.core.fold.spec import NESTED
from freecad.airbagfold.core.geometry import element_areas
from meshes import two_panels

GAP = 0.4


def grid_matrix(nx, ny, diag, seed):
    """A grid's graph Laplacian with random edge weights plus `diag` (n,): symmetric and
    diagonally dominant, like the rate field's couplings."""
    idx = np.arange(nx * ny).reshape(ny, nx)
    a = np.concatenate([idx[:, :-1].ravel(), idx[:-1, :].ravel()])
    b = np.concatenate([idx[:, 1:].ravel(), idx[1:, :].ravel()])
    w = np.random.default_rng(seed).uniform(0.5, 2.0, len(a))
    n = nx * ny
    degree = np.bincount(a, w, n) + np.bincount(b, w, n)
    return sp.csr_matrix((np.concatenate([diag + degree, -w, -w]),
                          (np.concatenate([np.arange(n), a, b]),
                           np.concatenate([np.arange(n), b, a]))), shape=(n, n)).tocsc()


def reference_solve(matrix, rhs):
    return splu(matrix, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                options={"SymmetricMode": True}).solve(rhs)


def test_a_reused_ordering_factors_to_the_bit():
    rng = np.random.default_rng(3)
    nx, ny = 37, 41                         # a size no other test factors
    first = grid_matrix(nx, ny, rng.uniform(0.0, 1.0, nx * ny), 1)
    again = grid_matrix(nx, ny, rng.uniform(0.0, 100.0, nx * ny), 1)   # same pattern
    rhs = rng.normal(size=nx * ny)
    fresh = spd_factor(first)
    assert fresh.order is None              # ordered by SuperLU itself
    reused = spd_factor(again)
    assert reused.order is not None         # the first one's ordering
    x = reused.solve(rhs)
    assert np.array_equal(x, reference_solve(again, rhs))
    assert np.abs(again @ x - rhs).max() < 1e-10 * np.abs(rhs).max()
    assert np.array_equal(fresh.solve(rhs), reference_solve(first, rhs))
    # another pattern is ordered anew
    other = grid_matrix(nx, ny + 1, np.ones(nx * (ny + 1)), 2)
    assert spd_factor(other).order is None


@pytest.fixture(scope="module")
def folded_once():
    pos, el = two_panels(30, 20, 300.0, 200.0, GAP)
    bag = assemble_bag(pos, el, gap=GAP, size=10.0)
    return fold(bag, FoldSpec((50.0, 0.0), (0.0, 1.0), 4.0, "right", "clockwise"))


@pytest.mark.parametrize("joined", [0, NESTED])
def test_attempts_sharing_the_couplings_fold_as_each_alone(folded_once, joined):
    # a second fold across the first one's bend: connectors (rim, the earlier bend) tied
    mesh = folded_once
    spec = FoldSpec((0.0, 30.0), (1.0, 0.0), 4.0, "left", "anticlockwise")
    h = float(np.sqrt(np.median(element_areas(mesh.positions, mesh.elements))))
    base = axis_base(mesh, spec, False)
    shared = FoldTask(mesh, spec, base, h)
    fold_cut(shared, Attempt(0.1, joined=joined))
    assert ("couplings", joined) in shared.memo
    for attempt in (Attempt(100.0, joined=joined, outermost=True),
                    Attempt(1.0, joined=joined)):
        alone = fold_cut(FoldTask(mesh, spec, base, h), attempt)
        together = fold_cut(shared, attempt)
        assert np.array_equal(together.rho, alone.rho)
        assert np.array_equal(together.positions, alone.positions)
        assert np.array_equal(together.mesh.elements, alone.mesh.elements)
