import numpy as np
import pytest

from freecad.airbagfold.core import geometry, topology
from freecad.airbagfold.core.bag_assembly import assemble_bag
from freecad.airbagfold.core.errors import AirbagFoldError
from freecad.airbagfold.core.layered_mesh import (KIND_FLAT, KIND_RIM, PART_BOTTOM,
                                                  PART_RIM, PART_TOP, LayeredMesh)
from meshes import grid, two_panels


def assert_closed_outward(mesh):
    assert topology.edge_use_report(mesh.elements, mesh.n_nodes)["boundary_edges"] == 0
    assert topology.inconsistent_edge_count(mesh.elements, mesh.n_nodes) == 0
    assert geometry.enclosed_volume(mesh.positions, mesh.elements) > 0


def test_identical_panels_give_one_row_of_rim_quads():
    pos, el = two_panels(10, 6, 100.0, 60.0, 0.4)
    mesh = assemble_bag(pos, el, gap=0.4, size=10.0)
    assert_closed_outward(mesh)
    rim = mesh.part == PART_RIM
    assert rim.sum() == 2 * (10 + 6) and not mesh.is_triangle[rim].any()
    area = geometry.element_areas(mesh.positions, mesh.elements).sum()
    assert area == pytest.approx(2 * 100 * 60 + 2 * (100 + 60) * 0.4)
    assert geometry.enclosed_volume(mesh.positions, mesh.elements) == pytest.approx(100 * 60 * 0.4)
    assert np.array_equal(mesh.positions, mesh.reference)
    assert set(mesh.kind[rim]) == {KIND_RIM} and set(mesh.kind[~rim]) == {KIND_FLAT}
    nz = geometry.element_normals(mesh.positions, mesh.elements)[:, 2]
    assert (nz[mesh.part == PART_BOTTOM] < -0.999).all() and (nz[mesh.part == PART_TOP] > 0.999).all()


def test_panels_given_with_any_orientation_come_out_outward():
    pos, el = two_panels(4, 4, 40.0, 40.0, 0.4)
    el = topology.flip_elements(el, np.arange(len(el)) % 3 == 0)
    assert_closed_outward(assemble_bag(pos, el, gap=0.4, size=10.0))


def test_differing_panels_zip_with_triangles_and_rows():
    pos, el = two_panels(10, 6, 100.0, 60.0, 0.4, top=(12, 8, 120.0, 80.0))
    mesh = assemble_bag(pos, el, gap=0.4, size=4.0)
    assert_closed_outward(mesh)
    rim = mesh.part == PART_RIM
    assert mesh.is_triangle[rim].any()
    # the rim is about 10 mm wide: rows of at most the element size across it
    rim_nodes = np.unique(mesh.elements[rim][mesh.elements[rim] >= 0])
    assert (np.abs(mesh.positions[rim_nodes, 2] - 0.2) < 0.2).any()


def test_triangles_only_splits_the_rim():
    pos, el = two_panels(4, 4, 40.0, 40.0, 0.4)
    tri_el = np.concatenate([el[:, [0, 1, 2]], el[:, [0, 2, 3]]])
    tri_el = np.c_[tri_el, -np.ones(len(tri_el), int)]
    mesh = assemble_bag(pos, tri_el, gap=0.4, size=10.0, triangles_only=True)
    assert mesh.is_triangle.all()
    assert_closed_outward(mesh)


def test_panel_with_opening_is_refused():
    pos, el = grid(6, 6, 60.0, 60.0)
    keep = np.ones(len(el), bool)
    keep[[14, 15, 20, 21]] = False           # a hole in the middle
    p2 = pos.copy()
    p2[:, 2] = 0.4
    all_pos = np.concatenate([pos, p2])
    all_el = np.concatenate([el[keep], el[keep] + len(pos)])
    with pytest.raises(AirbagFoldError, match="2 boundary loops"):
        assemble_bag(all_pos, all_el, gap=0.4, size=10.0)


def test_save_and_load_round_trip(tmp_path):
    pos, el = two_panels(3, 3, 30.0, 30.0, 0.4)
    mesh = assemble_bag(pos, el, gap=0.4, size=10.0)
    mesh.positions[:, 2] += 1.0
    mesh.save(tmp_path / "m.npz")
    back = LayeredMesh.load(tmp_path / "m.npz")
    for name in ("positions", "reference", "elements", "part", "kind"):
        assert np.array_equal(getattr(back, name), getattr(mesh, name))


def test_bad_arrays_are_refused():
    with pytest.raises(AirbagFoldError, match="out of range"):
        LayeredMesh(np.zeros((3, 3)), np.zeros((3, 3)), [[0, 1, 5, -1]], [1], [0])
