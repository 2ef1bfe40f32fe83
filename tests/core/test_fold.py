"""The fold engine on synthetic bags: geometry, topology, area, refusals."""
import re

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from freecad.airbagfold.core import geometry, topology
from freecad.airbagfold.core.bag_assembly import assemble_bag
from freecad.airbagfold.core.errors import AirbagFoldError
from freecad.airbagfold.core.fold import FLAT_STRAIN, FoldSpec, fold
from freecad.airbagfold.core.fold.rate_field import outermost_rate
from freecad.airbagfold.core.layered_mesh import (KIND_BEND, KIND_TRANSIENT_BEND, PART_BOTTOM,
                                                  PART_RIM, is_bend)
from freecad.airbagfold.core.fidelity import fidelity_figures
from freecad.airbagfold.core.report import edge_strain, layer_count
from meshes import two_panels

GAP = 0.4


@pytest.fixture(scope="module")
def bag():
    pos, el = two_panels(30, 20, 300.0, 200.0, GAP)
    return assemble_bag(pos, el, gap=GAP, size=10.0)


def element_centres(points, elements):
    valid = elements >= 0
    return (points[np.maximum(elements, 0)] * valid[..., None]).sum(axis=1) / \
        valid.sum(axis=1)[:, None]


def area(mesh, which="positions"):
    return geometry.element_areas(getattr(mesh, which), mesh.elements).sum()


def assert_valid(mesh, before):
    from freecad.airbagfold.core.intersect import min_clearance, self_intersections
    assert len(self_intersections(mesh)) == 0
    assert min_clearance(mesh, 30.0)[0] >= 0.5 * GAP
    edges = topology.edge_use_report(mesh.elements, mesh.n_nodes)
    assert edges["boundary_edges"] == 0 and edges["nonmanifold_edges"] == 0
    assert topology.inconsistent_edge_count(mesh.elements, mesh.n_nodes) == 0
    assert geometry.enclosed_volume(mesh.positions, mesh.elements) > 0
    assert len(topology.duplicate_node_pairs(mesh.positions, 1e-6)) == 0
    # old nodes keep their reference positions; the reference area is the unfolded area
    assert np.array_equal(mesh.reference[:before.n_nodes], before.reference)
    assert area(mesh, "reference") == pytest.approx(area(before, "reference"), rel=1e-12)


@pytest.mark.parametrize("side, sense, over", [("right", "clockwise", True),
                                               ("left", "anticlockwise", True),
                                               ("right", "anticlockwise", False),
                                               ("left", "clockwise", False)])
def test_side_and_sense(bag, side, sense, over):
    spec = FoldSpec((50.0, 0.0), (0.0, 1.0), 4.0, side, sense)
    out = fold(bag, spec)
    assert_valid(out, bag)
    # N = Z x D = -X: 'left' moves x < 50, 'right' moves x > 50
    moved = out.reference[:, 0] > 50 + 1e-6 if side == "right" else \
        out.reference[:, 0] < 50 - 1e-6
    still = ~moved & (np.abs(out.reference[:, 0] - 50) > 1e-6)
    assert np.array_equal(out.positions[still], out.reference[still])
    z = out.positions[moved, 2]
    far = moved & (np.abs(out.reference[:, 0] - 50) > 20)
    if over:
        assert out.positions[far, 2].min() >= GAP + 4.0 - 1e-9
    else:
        assert out.positions[far, 2].max() <= -4.0 + 1e-9
    assert abs(z).max() <= GAP + 4.0 + 2 * GAP + 1e-9
    # the flap lands mirrored on the stationary side
    xs = out.positions[far, 0]
    assert (xs < 50).all() if side == "right" else (xs > 50).all()
    assert abs(area(out) / area(bag) - 1) < 1e-4
    assert layer_count(out) == 4


def test_width_is_the_distance_between_innermost_layers(bag):
    out = fold(bag, FoldSpec((0.0, 0.0), (0.0, 1.0), 6.0, "right", "clockwise"))
    flap = (out.reference[:, 0] > 30)
    heights = np.unique(np.round(out.positions[flap & (out.part[0] > -1), 2], 9))
    assert heights.min() == pytest.approx(GAP + 6.0)           # top panel lands 6 mm above it
    assert heights.max() == pytest.approx(GAP + 6.0 + GAP)


def test_bend_is_chord_isometric_and_flats_rigid(bag):
    out = fold(bag, FoldSpec((0.0, 0.0), (0.0, 1.0), 4.0, "right", "clockwise",
                             bend_resolution=6))
    strain = edge_strain(out)
    assert strain["flat"]["max_percent"] < 1e-9
    assert (out.kind == KIND_BEND).sum() > 0
    # away from the rim the bend chords are as long as the fabric they carry: a chord's
    # strain is only what rho's pull toward the rim costs there (under 1 %)
    mid = np.abs(out.reference[:, 1]) < 40
    quads = (out.elements[:, 3] >= 0) & (out.kind == KIND_BEND)
    e = out.elements[quads & mid[np.maximum(out.elements, 0)].all(axis=1)]
    assert len(e) > 20
    a, b = e.ravel(), np.roll(e, -1, axis=1).ravel()
    across = np.abs(out.reference[a, 0] - out.reference[b, 0]) > \
        0.9 * np.linalg.norm(out.reference[a] - out.reference[b], axis=1)
    l = np.linalg.norm(out.positions[a] - out.positions[b], axis=1)[across]
    r = np.linalg.norm(out.reference[a] - out.reference[b], axis=1)[across]
    assert np.abs(l / r - 1).max() < 0.01


def test_bends_are_isometric_but_for_transient_bends_where_they_cross_joints(bag):
    """The paper's transient patch, in the bend: near a joint the bend crosses (the rim
    strip; an earlier bend), the bend's rate goes over to the joint's and its fabric is a
    transient bend; everywhere else the outer layer's bend takes its isometric rate
    exactly, and its edges keep their length, and the inner layer's bend is isometric too
    or (the tension-free attempt: the rim held on the outer layer's rate) a transient bend
    that takes the stagger as compression, never stretched.  An earlier bend (or transient
    patch) the new bend takes in is a transient bend too."""
    first = fold(bag, FoldSpec((60.0, 0.0), (0.0, 1.0), 4.0, "right", "clockwise"))
    reach = 40.0                               # mm from the rim
    centre = element_centres(first.reference, first.elements)
    patch = first.kind == KIND_TRANSIENT_BEND
    near_rim = np.abs(centre[:, 1]) > 100.0 - reach
    stretch = (geometry.element_side_lengths(first.positions, first.elements)
               / np.maximum(geometry.element_side_lengths(first.reference, first.elements),
                            1e-300) - 1.0).max(axis=1)
    assert patch.any() and (stretch[patch & ~near_rim] < 1e-9).all()
    middle = is_bend(first.kind) & ~near_rim
    outer = middle & (first.part == PART_BOTTOM)    # over the top: the bottom panel outside
    assert outer.any() and (first.kind[outer] == KIND_BEND).all()
    strain = edge_strain(first)
    assert strain["bend"]["max_percent"] < 1e-7 and strain["flat"]["max_percent"] < 1e-7
    u_el = first.elements[is_bend(first.kind)]
    second = fold(first, FoldSpec((0.0, 40.0), (1.0, 0.0), 4.0, "left", "anticlockwise"))
    assert_valid(second, first)
    # where the second bend takes in the first fold's U: transient bends (within the
    # fabric the inner U and the innermost layer of the second bend take)
    centre = element_centres(second.reference, second.elements)
    inner = 0.97 * np.pi * 2.0
    crossing = (centre[:, 0] > 60.0) & (centre[:, 0] < 60.0 + inner) & \
        (centre[:, 1] > 40.0) & (centre[:, 1] < 40.0 + inner) & (second.part != PART_RIM)
    assert crossing.any() and (second.kind[crossing] == KIND_TRANSIENT_BEND).all()
    # the U away from the second bend and from the rim keeps its kind
    u_nodes = np.unique(u_el[u_el >= 0])
    away = np.isin(second.elements, u_nodes).all(axis=1) & (second.part != PART_RIM) & \
        (centre[:, 1] < 0.0) & (centre[:, 1] > -100.0 + reach)
    assert away.any() and is_bend(second.kind[away]).all()
    assert (second.kind[away & (second.part == PART_BOTTOM)] == KIND_BEND).all()
    # (the cut takes a node within 1 % of a row onto a bend line: its edges strain a little)
    assert edge_strain(second)["bend"]["p99_percent"] < 1e-7
    assert edge_strain(second)["bend"]["max_percent"] < 0.3
    assert edge_strain(second)["transient bend"]["edges"] > 0


def test_chained_folds_zigzag_keep_area(bag):
    mesh = bag
    for k, x in enumerate((80.0, 40.0, 0.0)):
        sense = "clockwise" if k % 2 == 0 else "anticlockwise"
        mesh = fold(mesh, FoldSpec((x, 0.0), (0.0, 1.0), 4.0, "right", sense))
        assert_valid(mesh, bag)
    assert abs(area(mesh) / area(bag) - 1) < 2e-4


def test_four_fold_accordion():
    """A Z-fold of four 150 mm segments, senses alternating."""
    pos, el = two_panels(75, 20, 750.0, 200.0, GAP)
    flat = assemble_bag(pos, el, gap=GAP, size=10.0)
    mesh = flat
    for k in range(4):
        sense = "clockwise" if k % 2 == 0 else "anticlockwise"
        mesh = fold(mesh, FoldSpec((375.0 - 150.0 * (k + 1), 0.0), (0.0, 1.0), 6.0, "right",
                                   sense))
    assert_valid(mesh, flat)
    assert layer_count(mesh) == 10
    assert abs(area(mesh) / area(flat) - 1) < 2e-4
    # only the layer crossing each line bends; the stack on it turns rigidly, so the
    # earlier U-bends keep their shape (wrapped into the new bends they would strain by
    # hundreds of percent)
    strain = edge_strain(mesh)
    assert strain["bend"]["max_percent"] < 15.0
    assert strain["transient"]["max_percent"] < 10.0


def test_tight_zfold_from_the_left():
    """Three Z-folds 1 mm wide, moving the left part, the first under: the stack on the
    crossing layer turns rigidly (wrapped into each new bend, it would penetrate)."""
    pos, el = two_panels(75, 20, 750.0, 200.0, GAP)
    flat = assemble_bag(pos, el, gap=GAP, size=10.0)
    mesh = flat
    for k in range(3):
        sense = "clockwise" if k % 2 == 0 else "anticlockwise"
        mesh = fold(mesh, FoldSpec((-225.0 + 150.0 * k, 0.0), (0.0, 1.0), 1.0, "left", sense))
    assert_valid(mesh, flat)
    assert layer_count(mesh) == 8
    assert abs(area(mesh) / area(flat) - 1) < 2e-4
    # the stagger of the 1 mm bends goes into compression of the inner layers (harmless:
    # fabric wrinkles), never into stretch (a solver starts stretched fabric under tension)
    kinds = fidelity_figures(mesh)["by_kind"]
    assert kinds["transient"]["stretch_max_percent"] < 1.0
    assert kinds["transient"]["compression_max_percent"] > -15.0


def oblique_then_crossing(bag):
    mesh = fold(bag, FoldSpec((60.0, 0.0), (0.3, 1.0), 4.0, "right", "clockwise"))
    return fold(mesh, FoldSpec((0.0, 40.0), (1.0, -0.2), 4.0, "left", "anticlockwise"))


def test_relaxation_lowers_the_strain_of_the_transient_patches(bag):
    """The same two folds with and without relaxing the strained fabric on its surfaces:
    both valid and area-keeping; relaxed, the worst strain of the transient patches is no
    higher and their 99th percentile about the same, and every moved node stays on its
    layer (heights of level fabric unchanged)."""
    held = fold(bag, FoldSpec((60.0, 0.0), (0.3, 1.0), 4.0, "right", "clockwise"))
    plain = fold(held, FoldSpec((0.0, 40.0), (1.0, -0.2), 4.0, "left", "anticlockwise"))
    relaxed = fold(held, FoldSpec((0.0, 40.0), (1.0, -0.2), 4.0, "left", "anticlockwise",
                                  relax=True))
    for mesh in (plain, relaxed):
        assert_valid(mesh, held)
        assert abs(area(mesh) / area(bag) - 1) < 2e-4
    p99, worst = zip(*[(edge_strain(m)["transient"]["p99_percent"],
                        edge_strain(m)["transient"]["max_percent"]) for m in (plain, relaxed)])
    assert worst[1] <= worst[0] and p99[1] < 1.1 * p99[0]
    # relaxed nodes slide on their layers: level fabric keeps its heights
    assert relaxed.n_nodes == plain.n_nodes
    level = plain.elements[~is_bend(plain.kind) & (plain.part != PART_RIM)]
    level = level[level >= 0]
    assert np.array_equal(relaxed.positions[level, 2], plain.positions[level, 2])


def test_relax_must_be_a_switch(bag):
    with pytest.raises(AirbagFoldError, match="relax must be true or false, got 'yes'"):
        fold(bag, FoldSpec((60.0, 0.0), (0.0, 1.0), 4.0, relax="yes"))


def test_oblique_then_crossing_folds(bag):
    mesh = oblique_then_crossing(bag)
    assert_valid(mesh, bag)
    assert abs(area(mesh) / area(bag) - 1) < 2e-4
    assert edge_strain(mesh)["flat"]["max_percent"] < 1e-6


@pytest.mark.parametrize("spec, message", [
    (FoldSpec((500.0, 0.0), (0.0, 1.0), 4.0, "right", "clockwise"), "leaves nothing to move"),
    (FoldSpec((500.0, 0.0), (0.0, 1.0), 4.0, "left", "clockwise"), "misses the bag"),
    (FoldSpec((149.0, 0.0), (0.0, 1.0), 4.0, "right", "clockwise"), "too small to fold"),
    (FoldSpec((0.0, 0.0), (0.0, 1.0), 0.1, "right", "clockwise"),
     "width 0.1 mm is below the clearance 0.2 mm"),
    (FoldSpec((0.0, 0.0), (0.0, 0.0), 4.0, "right", "clockwise"), "direction must be a non-zero"),
    (FoldSpec((0.0, 0.0), (0.0, 1.0), 4.0, "up", "clockwise"), "side must be 'left' or 'right'"),
    (FoldSpec((0.0, 0.0), (0.0, 1.0), 4.0, "right", "cw"), "sense must be"),
    (FoldSpec((0.0, 0.0), (0.0, 1.0), 4.0, "right", "clockwise", bend_resolution=0),
     "bend resolution must be a whole number"),
])
def test_refusals(bag, spec, message):
    with pytest.raises(AirbagFoldError, match=message):
        fold(bag, spec)


@settings(max_examples=15, deadline=None, database=None, derandomize=True)
@given(angle=st.floats(0.0, np.pi), offset=st.floats(-60.0, 60.0),
       side=st.sampled_from(["left", "right"]),
       sense=st.sampled_from(["clockwise", "anticlockwise"]))
def test_random_fold_lines(bag, angle, offset, side, sense):
    d = (np.cos(angle), np.sin(angle))
    p = (-d[1] * offset, d[0] * offset)
    try:
        out = fold(bag, FoldSpec(p, d, 4.0, side, sense))
    except AirbagFoldError as exc:          # a corner too small to carry the bend
        assert "too small" in str(exc)
        return
    assert_valid(out, bag)
    assert abs(area(out) / area(bag) - 1) < 2e-4
    assert edge_strain(out)["flat"]["max_percent"] < 1e-6


@pytest.fixture(scope="module")
def sixteen_layers():
    pos, el = two_panels(60, 20, 600.0, 200.0, GAP)
    flat = assemble_bag(pos, el, gap=GAP, size=10.0)
    mesh = flat
    for x in (150.0, 75.0, 37.5):                 # a roll: each fold doubles the stack
        mesh = fold(mesh, FoldSpec((x, 0.0), (0.0, 1.0), 4.0, "right", "clockwise"))
    return flat, mesh


def test_sixteen_layer_roll_is_valid(sixteen_layers):
    flat, mesh = sixteen_layers
    assert_valid(mesh, flat)
    assert layer_count(mesh) == 16
    assert edge_strain(mesh)["flat"]["max_percent"] < 1e-6


def test_sixteen_layer_roll_keeps_area(sixteen_layers):
    flat, mesh = sixteen_layers
    assert abs(area(mesh) / area(flat) - 1) < 2e-4


def test_tight_sixteen_layer_roll_rolls_its_bends_and_keeps_area():
    """A roll with width 1 mm: each fold rolls the earlier bends through its flat."""
    pos, el = two_panels(60, 20, 600.0, 200.0, GAP)
    flat = assemble_bag(pos, el, gap=GAP, size=10.0)
    mesh = flat
    for x in (150.0, 75.0, 37.5):
        mesh = fold(mesh, FoldSpec((x, 0.0), (0.0, 1.0), 1.0, "right", "clockwise"))
    assert_valid(mesh, flat)
    assert layer_count(mesh) == 16
    assert abs(area(mesh) / area(flat) - 1) < 2e-4
    assert edge_strain(mesh)["transient"]["p99_percent"] < 15.0   # held bends: about 31 %


@pytest.mark.parametrize("sense", ["clockwise", "anticlockwise"])
def test_roll_lands_each_package_the_width_beside_the_line(sense):
    """A roll (over the top, or under the bottom): each fold turns the package that the last
    one made, lying 20-35 mm beyond the new line, onto the two layers beside it.  The
    package lands the width (4 mm) from them, so the roll grows by the width and a layer
    pair per fold; with the axis above the package's own top it doubled (4.8, 13.6, 31.2
    mm, then penetrated)."""
    pos, el = two_panels(60, 20, 600.0, 200.0, GAP)
    flat = assemble_bag(pos, el, gap=GAP, size=10.0)
    mesh = flat
    lines = (250.0, 175.0, 85.0, -20.0, -135.0)
    for x in lines:
        mesh = fold(mesh, FoldSpec((x, 0.0), (0.0, 1.0), 4.0, "right", sense))
    assert_valid(mesh, flat)
    assert abs(area(mesh) / area(flat) - 1) < 2e-4
    # flat edges keep their length (fabric on a rolled U's flats to FLAT_STRAIN, 1e-6)
    assert edge_strain(mesh)["flat"]["max_percent"] < 100 * FLAT_STRAIN
    height = np.ptp(mesh.positions[:, 2])
    assert height <= len(lines) * (4.0 + GAP) + GAP + 1e-6
    assert mesh.positions[:, 0].max() < -120.0        # rolled up to the last line


def test_line_at_the_edge_of_a_package_folds_or_refuses_cleanly():
    """A line 1.7 mm from the package two folds made: some attempts relax fabric on which
    no residual depends (its Levenberg-Marquardt matrix is all zeros, which SuperLU
    refused with a RuntimeError); the fold must come out valid or be refused."""
    pos, el = two_panels(60, 20, 600.0, 200.0, GAP)
    flat = assemble_bag(pos, el, gap=GAP, size=10.0)
    mesh = flat
    for x in (250.0, 201.7):
        mesh = fold(mesh, FoldSpec((x, 0.0), (0.0, 1.0), 4.0, "right", "clockwise",
                                   bend_resolution=4))
    try:
        out = fold(mesh, FoldSpec((200.0, 0.0), (0.0, 1.0), 4.0, "right", "clockwise"))
    except AirbagFoldError as exc:
        assert re.search(r"penetrate|stretch|too small", str(exc))
        return
    assert_valid(out, flat)


def test_roll_too_close_to_the_package_is_refused_with_the_distance_it_needs():
    """The third line (width 1 mm) 5 mm from the package the second fold made: the package
    turns rigidly and the bend would take 21.7 mm of fabric under it, which stretches
    instead (or penetrates); the refusal says how far to move the line, and a line that
    far away folds."""
    pos, el = two_panels(60, 20, 600.0, 200.0, GAP)
    mesh = assemble_bag(pos, el, gap=GAP, size=10.0)
    for x in (250.0, 201.7):
        mesh = fold(mesh, FoldSpec((x, 0.0), (0.0, 1.0), 4.0, "right", "clockwise"))
    with pytest.raises(AirbagFoldError, match=r"lies 5\.0 mm beyond it, inside the 21\.7 mm "
                       r"the bend takes there.*move the line about 16\.7 mm") as refused:
        fold(mesh, FoldSpec((159.5, 0.0), (0.0, 1.0), 1.0, "right", "clockwise"))
    assert re.search(r"penetrate|stretch the fabric by \d+ % \(more than 300 %\)",
                     str(refused.value))
    fold(mesh, FoldSpec((159.5 - 16.7, 0.0), (0.0, 1.0), 1.0, "right", "clockwise"))


@settings(max_examples=8, deadline=None, database=None, derandomize=True)
@given(lines=st.lists(st.tuples(st.floats(0.0, np.pi), st.floats(-50.0, 50.0),
                                st.sampled_from(["left", "right"]),
                                st.sampled_from(["clockwise", "anticlockwise"])),
                      min_size=2, max_size=2))
def test_two_random_folds_are_valid_or_refused(bag, lines):
    """Whatever two lines: a valid folded mesh, or a clear refusal; never a broken mesh."""
    mesh = bag
    try:
        for angle, offset, side, sense in lines:
            d = (np.cos(angle), np.sin(angle))
            mesh = fold(mesh, FoldSpec((-d[1] * offset, d[0] * offset), d, 4.0, side, sense))
    except AirbagFoldError as exc:
        assert any(word in str(exc) for word in ("penetrate", "misses", "nothing to move",
                                                  "too small"))
        return
    assert_valid(mesh, bag)
    flat = edge_strain(mesh)["flat"]["max_percent"]
    assert flat is None or flat < 1e-6           # None: no fabric left lying as it was
    assert abs(area(mesh) / area(bag) - 1) < 2e-4


def assert_folds_keep_area(bag, lines):
    """Fold `bag` along lines given as (degrees, offset mm, width, side, sense): valid, and
    the area kept to 0.02 %."""
    mesh = bag
    for degrees, offset, width, side, sense in lines:
        d = (np.cos(np.radians(degrees)), np.sin(np.radians(degrees)))
        mesh = fold(mesh, FoldSpec((-d[1] * offset, d[0] * offset), d, width, side, sense))
    assert_valid(mesh, bag)
    assert abs(area(mesh) / area(bag) - 1) <= 2e-4


# Second folds crossing the first fold's bend at 28-72 deg (and two at 14-15 deg): the
# nested bends of the first fold must take one rate (a smooth rate field, or stationary ends
# keeping their own values, shifts one wall across the other) and the bend walls' quads
# warped by the new bend must split alike on every layer, or the walls cross.
# (degrees, offset mm, width, side, sense) per fold.
@pytest.mark.parametrize("lines", [
    [(121.356, -12.927, 4.0, "left", "clockwise"),
     (136.343, -30.916, 4.0, "left", "clockwise")],
    [(122.666, 23.568, 2.0, "left", "clockwise"),
     (136.174, -33.416, 2.0, "left", "anticlockwise")],
    [(74.073, 26.403, 4.0, "right", "anticlockwise"),
     (20.377, 41.335, 4.0, "right", "anticlockwise")],
    [(163.151, -23.076, 4.0, "left", "anticlockwise"),
     (111.586, -31.286, 4.0, "left", "clockwise")],
    [(159.106, -12.463, 2.0, "right", "clockwise"),
     (130.918, 27.647, 2.0, "right", "anticlockwise")],
    [(20.374, 47.96, 4.0, "right", "clockwise"),
     (174.583, -29.218, 2.0, "right", "anticlockwise")],
])
def test_second_fold_across_the_first_bend(bag, lines):
    assert_folds_keep_area(bag, lines)


# Second lines 4, 19 and 27 deg from the first, crossing its U-bend where the U lies inside
# the new bend of its outer layers: every hold penetrates with the area fully restored (the
# correction pushes fabric into the old U), uncorrected they lose 0.09-0.74 %; the largest
# share of the correction that does not penetrate keeps the area.
# (degrees, offset mm, width, side, sense) per fold.
@pytest.mark.parametrize("lines", [
    [(162.705, 6.972, 2.0, "left", "anticlockwise"),
     (167.023, 5.233, 2.0, "left", "clockwise")],
    [(50.013, 41.268, 2.0, "right", "anticlockwise"),
     (31.389, -1.48, 2.0, "right", "clockwise")],
    [(7.598, 19.959, 4.0, "left", "clockwise"),
     (160.476, -25.659, 2.0, "right", "clockwise")],
])
def test_shallow_crossing_keeps_the_share_of_area_it_can(bag, lines):
    assert_folds_keep_area(bag, lines)


# Second lines 31 and 28 deg from the first, crossing its bend where every hold leaves a
# few elements overlapping (refused before): relaxing the strained fabric on its surfaces
# undoes the overlap, so fold() tries all holds again relaxed before it gives up.
@pytest.mark.parametrize("lines", [
    [(61.958, 9.029, 2.0, "right", "anticlockwise"),
     (93.438, 26.525, 2.0, "right", "anticlockwise")],
    [(157.984, 2.33, 4.0, "right", "clockwise"),
     (5.452, -47.978, 2.0, "left", "clockwise")],
])
def test_overlap_at_an_oblique_crossing_is_relaxed_away(bag, lines):
    assert_folds_keep_area(bag, lines)


# Two lines 10 deg apart, the second crossing the first's bend (+1.11 % area) and three
# folds whose third crosses two earlier bends (-2.11 %): no hold keeps the area there, and
# a fold that would change it by more than 1 % is refused with the figure, not delivered.
@pytest.mark.parametrize("lines", [
    [(124.71, 17.095, 4.0, "right", "clockwise"),
     (115.028, 42.162, 4.0, "right", "anticlockwise")],
    [(141.501, -48.207, 4.0, "left", "anticlockwise"),
     (40.723, -43.273, 4.0, "right", "clockwise"),
     (67.454, -16.286, 4.0, "right", "anticlockwise")],
])
def test_a_fold_that_cannot_keep_the_area_is_refused(bag, lines):
    mesh = bag
    try:
        for degrees, offset, width, side, sense in lines:
            d = (np.cos(np.radians(degrees)), np.sin(np.radians(degrees)))
            mesh = fold(mesh, FoldSpec((-d[1] * offset, d[0] * offset), d, width, side, sense))
    except AirbagFoldError as exc:
        assert re.search(r"would change the fabric area by [+-]\d+\.\d\d % \(more than 1 %\)",
                         str(exc)), str(exc)
        return
    assert_valid(mesh, bag)
    assert abs(area(mesh) / area(bag) - 1) <= 0.01


def test_outermost_rate_holds_each_joint_on_its_outer_layer():
    """A joint's nodes (those tied to one another) all take the largest isometric rate
    among them, that of the joint's outermost layer; nodes not held keep their own."""
    radius = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0])
    held = np.array([True, True, True, True, True, False, True])
    ties = (np.array([0, 1, 3]), np.array([1, 2, 4]))
    assert outermost_rate(radius, held, ties).tolist() == [3.0, 3.0, 3.0, 5.0, 5.0, 6.0, 7.0]
    assert outermost_rate(radius, held, None).tolist() == radius.tolist()
