"""The tuck (core/tuck) on synthetic bags: where the layers go, the fold's guarantees
(closed, oriented, reference kept, no penetration, area kept), the fidelity figures, the
refusals."""
import re

import numpy as np
import pytest

from freecad.airbagfold.core import geometry, topology
from freecad.airbagfold.core.bag_assembly import assemble_bag
from freecad.airbagfold.core.errors import AirbagFoldError
from freecad.airbagfold.core.fidelity import fidelity_figures
from freecad.airbagfold.core.intersect import min_clearance, self_intersections
from freecad.airbagfold.core.layered_mesh import KIND_BEND, PART_BOTTOM, PART_TOP
from freecad.airbagfold.core.tuck import TuckSpec, tuck
from meshes import disc_panels, two_panels

GAP = 0.4
Y = (0.0, 1.0)


@pytest.fixture(scope="module")
def disc():
    """A 300 mm disc, about 15 mm quads."""
    pos, el = disc_panels(20, 150.0, GAP)
    return assemble_bag(pos, el, gap=GAP, size=15.0)


@pytest.fixture(scope="module")
def tucked(disc):
    return tuck(disc, TuckSpec((90.0, 0.0), Y))


def assert_sound(mesh, before):
    assert len(self_intersections(mesh)) == 0
    assert min_clearance(mesh, 30.0)[0] >= 0.5 * GAP
    edges = topology.edge_use_report(mesh.elements, mesh.n_nodes)
    assert edges["boundary_edges"] == 0 and edges["nonmanifold_edges"] == 0
    assert topology.inconsistent_edge_count(mesh.elements, mesh.n_nodes) == 0
    assert geometry.enclosed_volume(mesh.positions, mesh.elements) > 0
    assert len(topology.duplicate_node_pairs(mesh.positions, 1e-6)) == 0
    assert np.array_equal(mesh.reference[:before.n_nodes], before.reference)
    area = geometry.element_areas(mesh.positions, mesh.elements).sum()
    ref = geometry.element_areas(mesh.reference, mesh.elements).sum()
    assert abs(area / ref - 1) < 5e-4           # issue 17: within 0.05 %


def test_a_tuck_pushes_the_part_beyond_the_line_in_between_the_layers(disc, tucked):
    assert_sound(tucked, disc)
    x, ref = tucked.positions, tucked.reference
    moved = ref[:, 0] > 90.0 + 1.0              # beyond the line and its bend
    # nothing sticks out beyond the line: the edge of the bag is now the line
    assert x[:, 0].max() <= 90.0 + 0.5 * 0.4 + 1e-9
    # the tucked fabric lies mirrored, between the stationary bottom (z = 0) and the lifted
    # top (z = gap + 2 width), the bottom panel the width above the bottom, the top panel
    # the width below the top
    deep = moved & (np.abs(ref[:, 1]) < 60.0)
    node_part = np.zeros(tucked.n_nodes, dtype=np.int8)
    for code in (PART_BOTTOM, PART_TOP):
        el = tucked.elements[tucked.part == code]
        node_part[el[el >= 0]] = code
    assert np.allclose(x[deep & (node_part == PART_BOTTOM), 2], 0.4)
    assert np.allclose(x[deep & (node_part == PART_TOP), 2], 0.8)
    # mirrored about the line, less the fabric of the bend (one chord the width high); the
    # top panel also slides the length its slope took, 1.2 lift^2 / (2 ramp)
    mirrored = 90.0 - (ref[:, 0] - 90.0) + 0.4
    slide = 1.2 * 0.8 ** 2 / (2 * 20.0)
    low, high = deep & (node_part == PART_BOTTOM), deep & (node_part == PART_TOP)
    assert np.allclose(x[low, 0], mirrored[low], atol=1e-9)
    assert np.allclose(x[high, 0], mirrored[high] - slide, atol=1e-9)
    # over the tucked fabric the stationary top is lifted by twice the width ...
    over = (ref[:, 0] < 80.0) & (ref[:, 0] > 40.0) & (np.abs(ref[:, 1]) < 60.0) \
        & (node_part == PART_TOP) & ~moved
    assert np.allclose(x[over, 2], GAP + 0.8)
    # ... and comes down to its place beyond the depth and the ramp
    far = (ref[:, 0] < 90.0 - 60.0 - 15.0 - 20.0 - 1e-6)
    assert np.array_equal(x[far], ref[far])


def test_the_tuck_keeps_the_fabric_unstretched(tucked):
    """Issue 17's targets, met by the tuck on its own."""
    figures = fidelity_figures(tucked)
    assert figures["stretch_max_percent"] <= 10.0
    assert figures["by_kind"]["rim"]["stretch_max_percent"] <= 10.0
    assert figures["abs_p99_percent"] <= 5.0
    shares = figures["fabric_area_share_percent"]
    assert shares["over_5_percent"] <= 1.0 and shares["over_1_percent"] <= 15.0
    assert np.any(tucked.kind == KIND_BEND)


@pytest.mark.parametrize("spec", [TuckSpec((-90.0, 0.0), Y, side="left"),
                                  TuckSpec((-60.0, -60.0), (1.0, -1.0), side="right"),
                                  TuckSpec((90.0, 0.0), Y, width=0.8, bend_resolution=2),
                                  TuckSpec((90.0, 0.0), Y, depth=80.0, ramp=10.0)])
def test_other_sides_lines_and_widths(disc, spec):
    out = tuck(disc, spec)
    assert_sound(out, disc)
    assert fidelity_figures(out)["stretch_max_percent"] <= 10.0


def test_tucks_on_both_sides(disc, tucked):
    out = tuck(tucked, TuckSpec((-90.0, 0.0), Y, side="left"))
    assert_sound(out, disc)
    assert out.positions[:, 0].min() >= -90.0 - 0.2 - 1e-9


@pytest.mark.parametrize("x", [50.0, 40.0])
def test_a_tuck_into_a_tuck(disc, tucked, x):
    """DBL_TUCK: the first tuck's flap (x = 30 to 90) tucked again into itself from its tip,
    its two layers only (inner): the outer layers stay, the top one lifted over the new
    bends, and the fold's guarantees and the fidelity targets hold."""
    out = tuck(tucked, TuckSpec((x, 0.0), Y, side="left", inner=True))
    assert_sound(out, disc)
    figures = fidelity_figures(out)
    assert figures["stretch_max_percent"] <= 10.0
    assert figures["by_kind"]["rim"]["stretch_max_percent"] <= 10.0
    assert figures["fabric_area_share_percent"]["over_5_percent"] <= 1.0
    before, after = tucked.positions, out.positions[:tucked.n_nodes]
    # the outer bottom layer stays; the outer top rises over the new bends by 2 widths
    outer_bottom = before[:, 2] == 0.0
    assert np.array_equal(after[outer_bottom], before[outer_bottom])
    assert out.positions[:, 2].max() == pytest.approx(1.2 + 0.8)
    # the flap's tip now lies between the flap's layers, beyond the new line
    tip = (tucked.reference[:, 0] > 148.0) & (np.abs(tucked.reference[:, 1]) < 20)
    assert (after[tip, 0] > x).all() and (after[tip, 2] > 0.4).all() \
        and (after[tip, 2] < 1.6).all()


def test_a_plain_tuck_through_the_first_flap_is_refused_with_the_way_out(tucked):
    """Without inner, the second tuck moves everything beyond its line and parts the stack
    between the flap's layers, where the flap's rim joins them."""
    with pytest.raises(AirbagFoldError, match=r"the stationary side is too short .* tuck "
                                              r"only its inner layers \(inner\)"):
        tuck(tucked, TuckSpec((80.0, 0.0), Y))


@pytest.mark.parametrize("spec, message", [
    (TuckSpec((200.0, 0.0), Y), "leaves nothing to push in"),
    (TuckSpec((-200.0, 0.0), Y), "misses the bag"),
    (TuckSpec((90.0, 0.0), Y, depth=30.0), "reaches 60.0 mm beyond it, deeper than the tuck "
                                           "depth 30 mm"),
    (TuckSpec((90.0, 0.0), Y, depth=200.0), "the stationary side is too short"),
    (TuckSpec((90.0, 0.0), Y, width=0.1), "tuck width 0.1 mm is below the clearance"),
    (TuckSpec((90.0, 0.0), Y, side="up"), "tuck side must be 'left' or 'right'"),
    (TuckSpec((90.0, 0.0), Y, ramp=0.0), "tuck ramp must be greater than 0 mm"),
    (TuckSpec((90.0, 0.0), (0.0, 0.0)), "tuck direction must be a non-zero"),
    (TuckSpec((90.0, 0.0), Y, inner=True), "crosses no layers inside the outer two"),
    (TuckSpec((90.0, 0.0), Y, inner=1), "inner must be true or false")])
def test_refusals_name_the_reason(disc, spec, message):
    with pytest.raises(AirbagFoldError, match=message.replace("(", r"\(").replace(")", r"\)")):
        tuck(disc, spec)


def test_a_straight_rim_across_the_line_is_refused_with_the_reason():
    """Where the rim runs across the line at a right angle, the flap's sides would land on
    the stationary rim: no room between layers that are sewn together there."""
    pos, el = two_panels(30, 20, 300.0, 200.0, GAP)
    bag = assemble_bag(pos, el, gap=GAP, size=10.0)
    with pytest.raises(AirbagFoldError, match="finds no room there"):
        tuck(bag, TuckSpec((100.0, 0.0), Y))


def test_a_single_layer_is_refused():
    from freecad.airbagfold.core.tuck.stack import TuckStack
    pos, el = two_panels(30, 20, 300.0, 200.0, GAP)
    bag = assemble_bag(pos, el, gap=GAP, size=10.0)
    sub, _ = bag.submesh(bag.part == PART_BOTTOM)
    with pytest.raises(AirbagFoldError, match="crosses a single layer"):
        TuckStack.of(sub, TuckSpec((100.0, 0.0), Y))


def random_lines(count, seed=7):
    """Lines at random angles, 40 to 140 mm from the disc's centre, the part beyond them
    (away from the centre) moving."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        a, off = rng.uniform(0, np.pi), rng.uniform(40, 140)
        d = (np.cos(a), np.sin(a))
        yield TuckSpec((-off * d[1], off * d[0]), d, side="left")


@pytest.mark.parametrize("spec", list(random_lines(16)))
def test_random_lines_tuck_soundly_or_are_refused_with_a_reason(disc, spec):
    """Measured: of 30 such lines 24 tuck (largest stretch 6.5 %), 6 are refused: the flap
    finds no room or the parting reaches the rim (lines near the middle), one penetrates."""
    try:
        out = tuck(disc, spec)
    except AirbagFoldError as refused:
        assert re.search("finds no room|stationary side is too short|penetrate itself",
                         str(refused))
        return
    assert_sound(out, disc)
    assert fidelity_figures(out)["stretch_max_percent"] <= 10.0
