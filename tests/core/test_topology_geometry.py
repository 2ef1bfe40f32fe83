import numpy as np
import pytest

from freecad.airbagfold.core import geometry, quality, topology
from meshes import grid


def box():
    """Unit cube as 6 outward quads."""
    p = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                  [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], dtype=float)
    e = np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6],
                  [3, 0, 4, 7]])
    return p, e


def test_closed_box_edges_orientation_volume():
    p, e = box()
    assert topology.edge_use_report(e, 8) == {"edges": 12, "boundary_edges": 0,
                                              "nonmanifold_edges": 0}
    assert topology.inconsistent_edge_count(e, 8) == 0
    assert geometry.enclosed_volume(p, e) == pytest.approx(1.0)
    assert geometry.element_areas(p, e).sum() == pytest.approx(6.0)


def test_flipping_one_face_is_detected_and_reverts_volume_sign():
    p, e = box()
    flipped = topology.flip_elements(e, np.arange(6) == 2)
    assert topology.inconsistent_edge_count(flipped, 8) == 4
    assert geometry.enclosed_volume(p, topology.flip_elements(e, np.ones(6, bool))) == \
        pytest.approx(-1.0)


def test_open_grid_has_one_boundary_loop_in_half_edge_order():
    p, e = grid(4, 3, 4.0, 3.0)
    loops = topology.boundary_loops(e, len(p))
    assert len(loops) == 1 and len(loops[0]) == 2 * (4 + 3)
    # grid elements run anticlockwise (normal +Z), so the loop encloses positive area
    from freecad.airbagfold.core.outline import signed_area
    assert signed_area(p[loops[0]]) == pytest.approx(12.0)


def test_triangles_and_mixed_elements():
    p = np.array([[0, 0, 0], [2, 0, 0], [0, 2, 0], [2, 2, 0]], dtype=float)
    e = np.array([[0, 1, 2, -1], [1, 3, 2, -1]])
    assert geometry.element_areas(p, e) == pytest.approx([2.0, 2.0])
    pairs, owner = topology.directed_edges(e)
    assert len(pairs) == 6 and sorted(owner.tolist()) == [0, 0, 0, 1, 1, 1]
    assert topology.edge_use_report(e, 4)["boundary_edges"] == 4


def test_duplicate_nodes_found():
    p = np.array([[0, 0, 0], [1, 0, 0], [1, 0, 1e-7], [5, 5, 5.0]])
    assert topology.duplicate_node_pairs(p, 1e-5).tolist() == [[1, 2]]


def test_quality_of_square_equilateral_sliver_and_warped_quad():
    p = np.array([[0, 0, 0], [10, 0, 0], [10, 10, 0], [0, 10, 0],
                  [20, 0, 0], [30, 0, 0], [25, 5 * np.sqrt(3), 0],
                  [0, 20, 0], [10, 20, 0], [10, 20.4, 0], [0, 20.4, 0],
                  [40, 0, 0], [50, 0, 0], [50, 10, 3], [40, 10, 0]])
    e = np.array([[0, 1, 2, 3], [4, 5, 6, -1], [7, 8, 9, 10], [11, 12, 13, 14]])
    cl = quality.characteristic_length(p, e)
    assert cl[:3] == pytest.approx([10.0, 5 * np.sqrt(3) / 2, 0.4 * 10 / 10])
    ar = quality.aspect_ratio(p, e)
    assert ar[:3] == pytest.approx([1.0, 1.0, 25.0])
    warp = quality.warpage_deg(p, e)
    assert warp[:3] == pytest.approx([0, 0, 0], abs=1e-9) and warp[3] > 10
    # dt = L / c with c = sqrt(E / (rho (1 - nu^2))): fabric c is about 605 m/s
    assert quality.wave_speed() == pytest.approx(605.5e3, rel=1e-3)
    assert quality.time_step(p, e)[0] == pytest.approx(10.0 / quality.wave_speed())
