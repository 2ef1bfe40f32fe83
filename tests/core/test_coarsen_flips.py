"""Flips of the coarsening (core/coarsen/flips.py) on a closed pyramid whose base is two
triangles, one of them a cap (its apex 0.1 mm from the base's diagonal): judged by the
elements and lengths worked out here."""
import numpy as np

from freecad.airbagfold.core.coarsen import CoarsenSpec
from freecad.airbagfold.core.coarsen.elements import WorkingMesh
from freecad.airbagfold.core.coarsen.flips import flip_pass
from freecad.airbagfold.core.layered_mesh import KIND_TRANSIENT_BEND, LayeredMesh

P, Q, OI, OJ, R = range(5)


def pyramid(oj_height=0.0):
    """Base p, o_j, q, o_i (facing down) split along p - q; the cap p, q, o_i."""
    pos = np.array([[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [5.0, -0.1, 0.0],
                    [5.0, 5.0, oj_height], [5.0, 0.0, 5.0]])
    el = np.array([[P, Q, OI, -1], [Q, P, OJ, -1], [OI, Q, R, -1], [P, OI, R, -1],
                   [OJ, P, R, -1], [Q, OJ, R, -1]])
    n = len(el)
    return LayeredMesh(pos, pos.copy(), el, np.ones(n, dtype=np.int64),
                       np.full(n, KIND_TRANSIENT_BEND, dtype=np.int64))


def least_length(pos, el):
    out = np.inf
    for row in el:
        a, b, c = pos[row[:3]]
        area = 0.5 * np.linalg.norm(np.cross(b - a, c - a))
        out = min(out, area / max(np.linalg.norm(b - a), np.linalg.norm(c - b),
                                  np.linalg.norm(a - c)))
    return out


def test_a_cap_on_a_plane_flips_its_diagonal():
    mesh = pyramid()
    out, count = flip_pass(WorkingMesh.of(mesh), CoarsenSpec(5.0),
                           np.zeros(mesh.n_nodes, dtype=bool))
    assert count == 1
    sides = {frozenset((int(r[k]), int(r[(k + 1) % 3]))) for r in out.elements for k in range(3)}
    assert frozenset((OI, OJ)) in sides and frozenset((P, Q)) not in sides
    base = [r for r in out.elements if R not in r]
    assert least_length(mesh.positions, mesh.elements[:2]) < 0.06
    assert least_length(out.positions, base) > 1.7


def test_a_cap_across_a_crease_keeps_its_diagonal():
    """With o_j 2 mm above the plane of the cap the new triangles would turn 22 deg
    from the cap, beyond a speck's 15."""
    mesh = pyramid(oj_height=2.0)
    out, count = flip_pass(WorkingMesh.of(mesh), CoarsenSpec(5.0),
                           np.zeros(mesh.n_nodes, dtype=bool))
    assert count == 0
    assert np.array_equal(out.elements, mesh.elements)
