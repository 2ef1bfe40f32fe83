import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from freecad.airbagfold.core import geometry, topology
from freecad.airbagfold.core.bag_assembly import assemble_bag, split_quads
from freecad.airbagfold.core.cut import cut_mesh
from freecad.airbagfold.core.errors import AirbagFoldError
from freecad.airbagfold.core.layered_mesh import (KIND_BEND, KIND_FLAT, PART_BOTTOM,
                                                  LayeredMesh)
from meshes import grid, two_panels


def flat_mesh(pos, el, reference=None):
    m = len(el)
    return LayeredMesh(pos, pos if reference is None else reference, el,
                       np.full(m, PART_BOTTOM), np.where(np.arange(m) % 2, KIND_BEND, KIND_FLAT))


def line(pos, angle, offset):
    return np.cos(angle) * pos[:, 0] + np.sin(angle) * pos[:, 1] - offset


def area(mesh):
    return geometry.element_areas(mesh.positions, mesh.elements)


def perimeter(mesh):
    loops = topology.boundary_loops(mesh.elements, mesh.n_nodes)
    return len(loops), sum(np.linalg.norm(mesh.positions[lp] - mesh.positions[np.roll(lp, -1)],
                                          axis=1).sum() for lp in loops)


def max_edge_variation(mesh, f):
    edges, _ = topology.unique_edges(mesh.elements, mesh.n_nodes)
    return np.abs(f[edges[:, 0]] - f[edges[:, 1]]).max()


def check_cut(mesh, fields, snap=0.2, closed=False):
    """Cut and check the properties every cut must keep; returns (out, info)."""
    out, info = cut_mesh(mesh, fields, snap=snap)
    n = mesh.n_nodes
    assert np.array_equal(out.positions[:n], mesh.positions)       # old nodes stay put
    assert np.array_equal(out.reference[:n], mesh.reference)
    assert info["new_nodes"] == out.n_nodes - n
    assert area(out).sum() == pytest.approx(area(mesh).sum(), rel=1e-9)
    edges = topology.edge_use_report(out.elements, out.n_nodes)
    assert edges["nonmanifold_edges"] == 0
    assert topology.inconsistent_edge_count(out.elements, out.n_nodes) == 0
    if closed:
        assert edges["boundary_edges"] == 0
    else:
        n_loops, length = perimeter(out)
        assert (n_loops, length) == (1, pytest.approx(perimeter(mesh)[1], rel=1e-12))
    assert len(topology.duplicate_node_pairs(out.positions, 1e-6)) == 0
    assert topology.used_nodes_mask(out.elements, out.n_nodes).all()
    # every element lies on one side of every line; snapped nodes are off it by less than
    # snap times an edge's variation, and a later cut's edges (across an element) vary by
    # up to twice an input edge's
    for f_in, f_out in zip(fields, info["fields"]):
        assert np.array_equal(f_out[:n], f_in)
        tol = 2 * snap * max_edge_variation(mesh, f_in) + 1e-12
        v = f_out[np.where(out.elements < 0, out.elements[:, :1], out.elements)]
        assert ((v.min(axis=1) >= -tol) | (v.max(axis=1) <= tol)).all()
    # parents: pieces tile their parent and inherit part and kind
    parent = info["parent"]
    assert np.allclose(np.bincount(parent, area(out), minlength=mesh.n_elements), area(mesh),
                       rtol=1e-9, atol=1e-12)
    assert np.array_equal(out.part, mesh.part[parent])
    assert np.array_equal(out.kind, mesh.kind[parent])
    # uncut elements come first, unchanged and in order; then pieces grouped by parent
    uncut = np.bincount(parent, minlength=mesh.n_elements) == 1    # a cut gives 2+ pieces
    k = np.count_nonzero(uncut)
    assert np.array_equal(parent[:k], np.flatnonzero(uncut))
    assert np.array_equal(out.elements[:k], mesh.elements[uncut])
    assert (np.diff(parent[k:]) >= 0).all()
    # no degenerate or sliver pieces
    assert area(out).min() > 0.02 * area(mesh).min()
    return out, info


def test_oblique_line_cuts_a_grid_conformingly():
    pos, el = grid(10, 8, 100.0, 80.0)
    mesh = flat_mesh(pos, el)
    f = line(pos, 0.6, 3.0)
    out, info = check_cut(mesh, [f])
    new = out.positions[mesh.n_nodes:]
    assert info["new_nodes"] >= 9
    assert np.allclose(line(new, 0.6, 3.0), 0.0, atol=1e-12)      # new nodes on the line
    assert np.array_equal(info["fields"][0][mesh.n_nodes:], np.zeros(info["new_nodes"]))
    assert len(np.unique(info["parent"])) < out.n_elements < 2 * mesh.n_elements


def test_parallel_lines_and_field_interpolation():
    pos, el = grid(12, 9, 120.0, 90.0)
    mesh = flat_mesh(pos, el)
    fields = [line(pos, 0.35, c) for c in (-40.0, -13.0, 7.0, 31.0)]
    out, info = check_cut(mesh, fields)
    # every field, including the later ones, is carried linearly onto all new nodes
    for c, f_out in zip((-40.0, -13.0, 7.0, 31.0), info["fields"]):
        assert np.allclose(f_out, line(out.positions, 0.35, c), atol=1e-9)
    assert info["new_nodes"] > 4 * 4


def test_carry_arrays_are_interpolated():
    pos, el = grid(8, 8, 80.0, 80.0)
    mesh = flat_mesh(pos, el)
    t, rho = pos[:, 0] * 0.1, np.stack([pos[:, 1], pos[:, 0] + 2 * pos[:, 1]], axis=1)
    out, info = cut_mesh(mesh, [t - 1.3, t + 2.1], carry=[t, rho])
    assert np.allclose(info["carry"][0], out.positions[:, 0] * 0.1)
    x, y = out.positions[:, 0], out.positions[:, 1]
    assert np.allclose(info["carry"][1], np.stack([y, x + 2 * y], axis=1))


def test_circle_cut():
    pos, el = grid(20, 20, 100.0, 100.0)
    mesh = flat_mesh(pos, el)
    f = np.linalg.norm(pos[:, :2] - [3.0, -2.0], axis=1) - 31.0
    out, info = check_cut(mesh, [f])
    new = out.positions[mesh.n_nodes:]
    r = np.linalg.norm(new[:, :2] - [3.0, -2.0], axis=1)
    assert np.all(np.abs(r - 31.0) < 0.5)                           # chords of the circle


def test_triangle_mesh():
    pos, el = grid(9, 7, 90.0, 70.0)
    mesh = flat_mesh(pos, split_quads(pos, el))
    out, info = check_cut(mesh, [line(pos, 1.1, 4.0)])
    # a triangle gives a triangle and a quad, or two triangles through a node
    parent, sizes = info["parent"], np.where(out.elements[:, 3] < 0, 3, 4)
    count = np.bincount(parent)
    cut = np.flatnonzero(count > 1)
    assert len(cut) > 5 and (count[cut] == 2).all()
    assert set(np.bincount(parent, sizes)[cut]) <= {6, 7}
    assert 7 in set(np.bincount(parent, sizes)[cut])
    # a mixed mesh (left half triangles) by three crossing lines
    left = pos[el].mean(axis=1)[:, 0] < 0
    mixed = flat_mesh(pos, np.concatenate([split_quads(pos, el[left]), el[~left]]))
    check_cut(mixed, [line(pos, 1.1, 4.0), line(pos, -0.4, -9.0), line(pos, 2.0, 20.0)])


def test_non_planar_positions_cut_by_a_reference_field():
    pos, el = two_panels(6, 4, 60.0, 40.0, 5.0)
    bag = assemble_bag(pos, el, gap=5.0, size=10.0)
    # bend the top panel upwards: non-planar positions, the cut uses edge values only
    p = bag.positions.copy()
    p[:, 2] += 0.002 * p[:, 0] ** 2 * (p[:, 2] > 1)
    mesh = LayeredMesh(p, bag.reference, bag.elements, bag.part, bag.kind)
    f = line(bag.reference, 0.8, 2.0)
    out, info = cut_mesh(mesh, [f])
    assert topology.edge_use_report(out.elements, out.n_nodes)["boundary_edges"] == 0
    assert topology.inconsistent_edge_count(out.elements, out.n_nodes) == 0
    assert np.allclose(line(out.reference[mesh.n_nodes:], 0.8, 2.0), 0.0, atol=1e-9)


@pytest.mark.parametrize("lines", [[(0.5, 3.0)], [(0.3, -11.0), (0.3, 0.0), (0.3, 17.0)],
                                   [(0.2, 5.0), (1.9, -8.0)]])
def test_closed_bag_stays_closed(lines):
    pos, el = two_panels(10, 6, 100.0, 60.0, 0.4)
    bag = assemble_bag(pos, el, gap=0.4, size=10.0)
    fields = [line(bag.positions, a, c) for a, c in lines]
    out, info = check_cut(bag, fields, closed=True)
    assert geometry.enclosed_volume(out.positions, out.elements) == pytest.approx(
        geometry.enclosed_volume(bag.positions, bag.elements), rel=1e-9)
    assert set(out.part) == {1, 2, 3}


def test_reference_is_interpolated_exactly():
    pos, el = grid(10, 10, 100.0, 100.0)
    A = np.array([[0.9, 0.2, 0.0], [-0.3, 1.1, 0.1], [0.05, 0.0, 1.0]])
    ref = pos @ A.T + [5.0, -7.0, 1.0]
    mesh = flat_mesh(pos, el, reference=ref)
    fields = [line(pos, 0.7, 6.0), np.linalg.norm(pos[:, :2], axis=1) - 33.0]
    out, _ = check_cut(mesh, fields)
    assert np.allclose(out.reference, out.positions @ A.T + [5.0, -7.0, 1.0], atol=1e-10)


def test_line_next_to_a_node_snaps_instead_of_slivering():
    pos, el = grid(10, 10, 100.0, 100.0)
    mesh = flat_mesh(pos, el)
    # passes 1e-6 from node (10, 10), obliquely
    f = line(pos - [10.0, 10.0, 0.0], 0.45, 1e-6)
    out, info = check_cut(mesh, [f])
    assert area(out).min() > 0.05 * area(mesh).min()
    # without snapping the same line leaves slivers (what the snap is for)
    raw, _ = cut_mesh(mesh, [f], snap=0.0)
    assert area(raw).min() < 1e-4 * area(mesh).min()


def single_quad(corners):
    pos = np.c_[np.asarray(corners, float), np.zeros(4)]
    return flat_mesh(pos, np.array([[0, 1, 2, 3]]))


UNIT = [(0, 0), (1, 0), (1, 1), (0, 1)]


@pytest.mark.parametrize("values, sizes", [
    ((1, 1, -1, -1), [4, 4]),             # across opposite sides: two quads
    ((1, 0, -1, 0), [3, 3]),              # through opposite nodes: two triangles
    ((1, 0, -1, -1), [3, 4]),             # through a node and a side
    ((1, -1, 1, -1), [3, 3, 3, 3, 4]),    # saddle: corner triangles round a quad
])
def test_quad_split_cases(values, sizes):
    mesh = single_quad(UNIT)
    out, info = check_cut(mesh, [np.array(values, float)])
    assert sorted(np.where(out.elements[:, 3] < 0, 3, 4)) == sorted(sizes)


def test_corner_cut_splits_the_pentagon_well():
    # cuts 0.3 off corner 3 on both sides: triangle + pentagon, the pentagon into the
    # triangle 0-1-2 and a trapezoid (45 degree angles), not a 35 degree wedge
    mesh = single_quad(UNIT)
    f = mesh.positions[:, 1] - mesh.positions[:, 0] - 0.7
    out, _ = check_cut(mesh, [f])
    assert sorted(np.where(out.elements[:, 3] < 0, 3, 4)) == [3, 3, 4]
    assert min_angle(out) == pytest.approx(45.0)


def min_angle(mesh):
    worst = 180.0
    for e in mesh.elements:
        p = mesh.positions[e[e >= 0]]
        for i in range(len(p)):
            u, v = p[i - 1] - p[i], p[(i + 1) % len(p)] - p[i]
            cos = u @ v / np.linalg.norm(u) / np.linalg.norm(v)
            worst = min(worst, np.degrees(np.arccos(cos)))
    return worst


@pytest.mark.parametrize("values, sizes", [((1, 1, -1), [3, 4]), ((0, 1, -1), [3, 3])])
def test_triangle_split_cases(values, sizes):
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    mesh = flat_mesh(pos, np.array([[0, 1, 2, -1]]))
    out, _ = check_cut(mesh, [np.array(values, float)])
    assert sorted(np.where(out.elements[:, 3] < 0, 3, 4)) == sizes


def test_uncut_and_touching_fields_change_nothing():
    pos, el = grid(4, 4, 40.0, 40.0)
    mesh = flat_mesh(pos, el)
    for f in (pos[:, 0] + 100.0, pos[:, 0] - 10.0):               # away, along a grid line
        out, info = cut_mesh(mesh, [f])
        assert info["new_nodes"] == 0 and np.array_equal(out.elements, mesh.elements)
        assert np.array_equal(info["parent"], np.arange(mesh.n_elements))


def test_bad_field_shape_is_refused():
    pos, el = grid(2, 2, 10.0, 10.0)
    with pytest.raises(AirbagFoldError):
        cut_mesh(flat_mesh(pos, el), [np.zeros(3)])


def jittered_grid(nx, ny, seed):
    pos, el = grid(nx, ny, 10.0 * nx, 10.0 * ny)
    rng = np.random.default_rng(seed)
    inner = (np.abs(pos[:, 0]) < 5.0 * nx - 1e-9) & (np.abs(pos[:, 1]) < 5.0 * ny - 1e-9)
    pos[inner, :2] += rng.uniform(-2.4, 2.4, (inner.sum(), 2))     # quads stay convex
    return pos, el


@settings(max_examples=60, deadline=None, database=None, derandomize=True)     # no .hypothesis/ in the repo
@given(nx=st.integers(1, 12), ny=st.integers(1, 12), seed=st.integers(0, 2 ** 16),
       lines=st.lists(st.tuples(st.floats(0, np.pi), st.floats(-0.6, 0.6)),
                      min_size=1, max_size=4),
       snap=st.sampled_from([0.0, 0.1, 0.2, 0.3]), triangles=st.booleans())
def test_random_oblique_lines_keep_area_and_topology(nx, ny, seed, lines, snap, triangles):
    pos, el = jittered_grid(nx, ny, seed)
    if triangles:
        el = split_quads(pos, el)
    mesh = flat_mesh(pos, el)
    r = 5.0 * np.hypot(nx, ny)
    fields = [line(pos, a, c * r) for a, c in lines]
    out, info = cut_mesh(mesh, fields, snap=snap)
    assert area(out).sum() == pytest.approx(area(mesh).sum(), rel=1e-9)
    assert area(out).min() > 0.0
    edges = topology.edge_use_report(out.elements, out.n_nodes)
    assert edges["nonmanifold_edges"] == 0
    assert topology.inconsistent_edge_count(out.elements, out.n_nodes) == 0
    n_loops, length = perimeter(out)
    assert n_loops == 1 and length == pytest.approx(perimeter(mesh)[1], rel=1e-12)


@settings(max_examples=25, deadline=None, database=None, derandomize=True)
@given(seed=st.integers(0, 2 ** 16),
       lines=st.lists(st.tuples(st.floats(0, np.pi), st.floats(-40.0, 40.0)),
                      min_size=1, max_size=3))
def test_random_lines_keep_a_bag_closed(seed, lines):
    pos, el = two_panels(8, 5, 80.0, 50.0, 0.5)
    inner = (np.abs(pos[:, 0]) < 40.0 - 1e-9) & (np.abs(pos[:, 1]) < 25.0 - 1e-9)
    pos[inner, :2] += np.random.default_rng(seed).uniform(-2.4, 2.4, (inner.sum(), 2))
    bag = assemble_bag(pos, el, gap=0.5, size=10.0)
    out, _ = cut_mesh(bag, [line(bag.positions, a, c) for a, c in lines])
    assert topology.edge_use_report(out.elements, out.n_nodes)["boundary_edges"] == 0
    assert topology.inconsistent_edge_count(out.elements, out.n_nodes) == 0
    assert area(out).sum() == pytest.approx(area(bag).sum(), rel=1e-9)
