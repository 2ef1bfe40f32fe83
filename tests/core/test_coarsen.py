"""Coarsening on synthetic bags: a sliver-cut flat bag and a folded one.  Judged by
figures computed here from the arrays (areas by the shoelace-free triangle fan, edges by
counting), not by the coarsening's own tests."""

import numpy as np
import pytest

from freecad.airbagfold.core.bag_assembly import assemble_bag
from freecad.airbagfold.core.coarsen import CoarsenSpec, coarsen
from freecad.airbagfold.core.errors import AirbagFoldError
from freecad.airbagfold.core.fold import FoldSpec, fold
from freecad.airbagfold.core.intersect import min_clearance, self_intersections
from freecad.airbagfold.core.layered_mesh import KIND_RIM
from freecad.airbagfold.meshing.script_mesher import script_mesher
from independent import edge_check
from meshes import two_panels

GAP = 0.4
MESH_SCRIPTS = script_mesher()      # the re-mesh's Gmsh, the default one


def polygons(mesh):
    return [[int(n) for n in row if n >= 0] for row in mesh.elements]


def fan_area(points, polys):
    total = 0.0
    for poly in polys:
        p0 = points[poly[0]]
        for a, b in zip(poly[1:-1], poly[2:]):
            total += 0.5 * np.linalg.norm(np.cross(points[a] - p0, points[b] - p0))
    return total


def min_char_length(points, polys):
    out = np.inf
    for poly in polys:
        sides = [np.linalg.norm(points[a] - points[b]) for a, b in zip(poly, poly[1:] + poly[:1])]
        out = min(out, fan_area(points, [poly]) / max(sides))
    return out


@pytest.fixture(scope="module")
def folded_bag():
    pos, el = two_panels(30, 20, 300.0, 200.0, GAP)
    bag = assemble_bag(pos, el, gap=GAP, size=10.0)
    one = fold(bag, FoldSpec((47.0, 0.0), (0.0, 1.0), 4.0, "right", "clockwise"))
    return fold(one, FoldSpec((0.0, 33.0), (1.0, 0.0), 4.0, "left", "anticlockwise"))


@pytest.fixture(scope="module")
def coarse(folded_bag):
    return coarsen(folded_bag, CoarsenSpec(10.0), mesh_scripts=MESH_SCRIPTS)


def test_coarsening_removes_elements_and_keeps_the_fabric(folded_bag, coarse):
    out, info = coarse
    assert out.n_elements < folded_bag.n_elements
    assert info["elements_after"] == out.n_elements
    polys = polygons(out)
    assert edge_check(polys) == (0, 0)
    before = fan_area(folded_bag.positions, polygons(folded_bag))
    before_ref = fan_area(folded_bag.reference, polygons(folded_bag))
    after = fan_area(out.positions, polys)
    after_ref = fan_area(out.reference, polys)
    # the reference area stays the unfolded area; the folded area keeps its ratio to it
    assert after_ref == pytest.approx(before_ref, rel=1e-9)
    assert abs(after / after_ref - before / before_ref) < 2e-5


def reference_at(mesh, point):
    """The reference of the material point at `point` on the mesh's surface, by brute
    force: barycentric interpolation in every triangle (quads split along 0-2) that
    contains it; None if none does."""
    found = []
    for row in mesh.elements:
        poly = [int(n) for n in row if n >= 0]
        for tri in ([poly[0], poly[1], poly[2]],) + (([poly[0], poly[2], poly[3]],)
                                                      if len(poly) == 4 else ()):
            a, b, c = (mesh.positions[k] for k in tri)
            normal = np.cross(b - a, c - a)
            area2 = np.linalg.norm(normal)
            if area2 < 1e-12 or abs(np.dot(point - a, normal / area2)) > 1e-7:
                continue
            wa = np.dot(np.cross(c - b, point - b), normal) / area2 ** 2
            wb = np.dot(np.cross(a - c, point - c), normal) / area2 ** 2
            wc = 1.0 - wa - wb
            if min(wa, wb, wc) >= -1e-9:
                found.append(wa * mesh.reference[tri[0]] + wb * mesh.reference[tri[1]]
                             + wc * mesh.reference[tri[2]])
    return found


@pytest.fixture(scope="module")
def oblique_bag():
    """One fold oblique to the grid: its cut leaves slivers in the flats beside it."""
    pos, el = two_panels(30, 20, 300.0, 200.0, GAP)
    bag = assemble_bag(pos, el, gap=GAP, size=10.0)
    return fold(bag, FoldSpec((47.0, 0.0), (0.2, 1.0), 4.0, "right", "clockwise"))


@pytest.mark.parametrize("which", ["folded", "oblique"])
def test_nodes_keep_or_take_their_exact_reference(which, folded_bag, coarse, oblique_bag):
    folded_bag, (out, info) = ((folded_bag, coarse) if which == "folded"
                               else (oblique_bag, coarsen(oblique_bag, CoarsenSpec(10.0),
                                                          mesh_scripts=MESH_SCRIPTS)))
    # an output node is an input node, position and reference together, or a node moved
    # within the fabric or made by the facet re-mesh whose reference is that of the
    # material point it lies on
    key = {tuple(np.round(np.concatenate([p, r]), 9)) for p, r in
           zip(folded_bag.positions, folded_bag.reference)}
    moved = [i for i, (p, r) in enumerate(zip(out.positions, out.reference))
             if tuple(np.round(np.concatenate([p, r]), 9)) not in key]
    # (a new node may fall on an input node)
    assert info["moved_nodes"] <= len(moved) <= info["moved_nodes"] + info["new_nodes"]
    if which == "oblique":
        assert len(moved) > 0          # slivers beside the oblique cut were relocated
    # moving along the surface keeps the area, folded and reference
    before = fan_area(folded_bag.positions, polygons(folded_bag))
    before_ref = fan_area(folded_bag.reference, polygons(folded_bag))
    assert fan_area(out.reference, polygons(out)) == pytest.approx(before_ref, rel=1e-9)
    assert fan_area(out.positions, polygons(out)) == pytest.approx(before, rel=2e-5)
    for i in moved[:: max(1, len(moved) // 60)]:     # (a brute-force search: a sample)
        found = reference_at(folded_bag, out.positions[i])
        assert found, f"moved node {i} lies on no input element"
        for r in found:
            assert np.allclose(r, out.reference[i], atol=1e-9, rtol=0)


def test_coarsening_removes_the_worst_slivers_without_new_triangles(folded_bag, coarse):
    out, _ = coarse
    assert np.count_nonzero(out.elements[:, 3] < 0) <= np.count_nonzero(
        folded_bag.elements[:, 3] < 0)
    before = min_char_length(folded_bag.positions, polygons(folded_bag))
    after = min_char_length(out.positions, polygons(out))
    assert after >= before


def test_coarse_bag_does_not_penetrate_and_keeps_clearance(folded_bag, coarse):
    out, _ = coarse
    assert len(self_intersections(out)) == 0
    assert min_clearance(out, 30.0)[0] >= min_clearance(folded_bag, 30.0)[0] - 1e-12


def test_a_regular_mesh_is_left_alone():
    pos, el = two_panels(12, 8, 120.0, 80.0, GAP)
    bag = assemble_bag(pos, el, gap=GAP, size=10.0)
    out, _ = coarsen(bag, CoarsenSpec(10.0), mesh_scripts=MESH_SCRIPTS)
    assert out.n_elements == bag.n_elements
    assert np.array_equal(out.elements, bag.elements)


def test_quads_stay_quads_on_a_quad_bag_with_slivers():
    """A sliver column in both panels: x lines at 0 and 0.25 mm."""
    pos, el = two_panels(24, 8, 240.0, 80.0, GAP)
    xs = np.unique(np.round(pos[:, 0], 9))
    near = np.isclose(pos[:, 0], xs[12])
    pos = pos.copy()
    pos[near, 0] = xs[11] + 0.25            # column 11..12 becomes 0.25 mm wide
    bag = assemble_bag(pos, el, gap=GAP, size=10.0)
    out, _ = coarsen(bag, CoarsenSpec(10.0), mesh_scripts=MESH_SCRIPTS)
    assert np.all(out.elements[:, 3] >= 0)              # quads only, as the input
    assert out.n_elements < bag.n_elements
    assert edge_check(polygons(out)) == (0, 0)
    panels = out.kind == 0
    cl_after = min_char_length(out.positions, [p for p, k in zip(polygons(out), panels) if k])
    assert cl_after > 1.0                                # the 0.25 mm slivers are gone


@pytest.mark.parametrize("kwargs, message", [
    ({"target_size": 0.0}, "target element size must be greater than 0 mm, got 0.0"),
    ({"target_size": 10.0, "bend_rows": 0}, "least element rows per bend"),
    ({"target_size": 10.0, "tolerance": -1.0}, "geometric tolerance must be greater"),
])
def test_bad_values_are_refused(folded_bag, kwargs, message):
    with pytest.raises(AirbagFoldError, match=message):
        coarsen(folded_bag, CoarsenSpec(**kwargs), mesh_scripts=MESH_SCRIPTS)


def test_a_remesh_without_a_mesher_is_refused(folded_bag):
    with pytest.raises(TypeError, match="needs mesh_scripts"):
        coarsen(folded_bag, CoarsenSpec(10.0))


def zigzag(bag):
    mesh = bag
    for k, x in enumerate((80.0, 40.0, 0.0)):
        sense = "clockwise" if k % 2 == 0 else "anticlockwise"
        mesh = fold(mesh, FoldSpec((x, 0.0), (0.0, 1.0), 4.0, "right", sense))
    return mesh


def oblique_then_crossing(bag):
    mesh = fold(bag, FoldSpec((60.0, 0.0), (0.3, 1.0), 4.0, "right", "clockwise"))
    return fold(mesh, FoldSpec((0.0, 40.0), (1.0, -0.2), 4.0, "left", "anticlockwise"))


@pytest.mark.parametrize("folds", [zigzag, oblique_then_crossing])
def test_other_fold_sequences_coarsen_safely(folds):
    """Rolls of parallel bends and oblique folds crossing a bend: judged independently
    (edge counts, fan areas, the independent intersection and clearance search)."""
    from independent_intersect import count_self_intersections
    from independent_intersect import min_clearance as independent_clearance
    pos, el = two_panels(30, 20, 300.0, 200.0, GAP)
    folded = folds(assemble_bag(pos, el, gap=GAP, size=10.0))
    out, _ = coarsen(folded, CoarsenSpec(10.0), mesh_scripts=MESH_SCRIPTS)
    polys = polygons(out)
    assert edge_check(polys) == (0, 0)
    assert out.n_elements <= folded.n_elements
    ratio_before = (fan_area(folded.positions, polygons(folded))
                    / fan_area(folded.reference, polygons(folded)))
    ratio_after = fan_area(out.positions, polys) / fan_area(out.reference, polys)
    assert abs(ratio_after - ratio_before) < 2e-5
    nodes = {i: tuple(p) for i, p in enumerate(out.positions)}
    ref = {i: tuple(p) for i, p in enumerate(out.reference)}
    assert count_self_intersections(nodes, polys) == 0
    assert independent_clearance(nodes, ref, polys, 30.0) >= 0.5 * GAP


def test_no_speck_sets_the_time_step():
    """Two folds (2 mm wide) crossing at 64 deg: with the shape limits of a sliver's rescue
    (a quarter's gain) a triangle 0.03 mm across was left, whose characteristic length
    (0.0085 mm) would set the explicit time step; a merge that multiplies the star's least
    length may take any shape short of an inverted corner."""
    pos, el = two_panels(30, 20, 300.0, 200.0, GAP)
    mesh = assemble_bag(pos, el, gap=GAP, size=10.0)
    for degrees, offset, side, sense in ((28.838, 11.254, "left", "clockwise"),
                                         (92.68, -3.379, "right", "anticlockwise")):
        d = (np.cos(np.radians(degrees)), np.sin(np.radians(degrees)))
        mesh = fold(mesh, FoldSpec((-d[1] * offset, d[0] * offset), d, 2.0, side, sense))
    out, _ = coarsen(mesh, CoarsenSpec(10.0), mesh_scripts=MESH_SCRIPTS)
    assert edge_check(polygons(out)) == (0, 0)
    assert len(self_intersections(out)) == 0
    assert min_char_length(out.positions, polygons(out)) > 0.05


@pytest.mark.xfail(strict=True, reason="issue 18 deliverable 3: the tension-free fold "
                   "(inner layer's bend compressed) leaves a sliver triangle 0.17 mm wide in "
                   "its transient bend at the rim, characteristic length 0.21 mm, that no "
                   "merge removes (0.5 mm was met by the ladder's fold)")
def test_no_sliver_left_where_the_bend_meets_the_rim():
    pos, el = two_panels(30, 20, 300.0, 200.0, GAP)
    folded = fold(assemble_bag(pos, el, gap=GAP, size=10.0),
                  FoldSpec((45.0, 0.0), (0.0, 1.0), 4.0, "right", "clockwise"))
    out, _ = coarsen(folded, CoarsenSpec(10.0), mesh_scripts=MESH_SCRIPTS)
    panels = [p for p, kind in zip(polygons(out), out.kind) if kind != KIND_RIM]
    assert min_char_length(out.positions, panels) > 0.5


def test_a_seam_segment_beside_a_seam_node_goes():
    """A bend row line that meets the rim 0.04 mm from a node of the seam leaves a seam
    segment that short, and a sliver panel triangle on it (characteristic length 0.02 mm,
    which the re-mesh keeps, the rim being kept): the rim quad on that segment collapses
    along the seams, with the sliver, where that shortens nothing and changes the area by
    at most the tolerance along the segment."""
    pos, el = two_panels(30, 20, 300.0, 200.0, GAP)
    folded = fold(assemble_bag(pos, el, gap=GAP, size=10.0),
                  FoldSpec((45.0, 0.0), (0.0, 1.0), 4.0, "right", "clockwise"))
    out, _ = coarsen(folded, CoarsenSpec(10.0), mesh_scripts=MESH_SCRIPTS)
    polys = polygons(out)
    assert edge_check(polys) == (0, 0)
    assert len(self_intersections(out)) == 0
    panels = [p for p, kind in zip(polys, out.kind) if kind != KIND_RIM]
    # issue 18: no element below a fiftieth of the size (a sliver in the inner layer's
    # transient bend, 0.21 mm, since the tension-free fold wins here: see the next test)
    assert min_char_length(out.positions, panels) > 10.0 / 50
    ratio_before = (fan_area(folded.positions, polygons(folded))
                    / fan_area(folded.reference, polygons(folded)))
    assert abs(fan_area(out.positions, polys) / fan_area(out.reference, polys)
               - ratio_before) < 2e-5


def test_progress_hears_of_every_stage(folded_bag, coarse):
    """progress(fraction, message) hears of the re-mesh and the merges, fractions rising
    from 0 to 1, and the result is the same as without it."""
    heard = []
    out, _ = coarsen(folded_bag, CoarsenSpec(10.0), mesh_scripts=MESH_SCRIPTS,
                     progress=lambda fraction, message: heard.append((fraction, message)))
    fractions = [f for f, _ in heard]
    assert fractions[0] == 0.0 and fractions[-1] == 1.0
    assert all(b >= a for a, b in zip(fractions, fractions[1:]))
    messages = " | ".join(m for _, m in heard)
    assert "through Gmsh" in messages and "merging nodes" in messages
    assert "self-intersections" in messages
    assert np.array_equal(out.elements, coarse[0].elements)


# draws of benchmarks/random_fold_pairs.py (seed 7): per fold (degrees, offset mm, width
# mm, side, sense) of the fold line through the point `offset` from the bag's centre
RANDOM_PAIRS = {
    3: ((28.838, 11.254, 2.0, "left", "clockwise"), (92.68, -3.379, 2.0, "right", "anticlockwise")),
    5: ((36.109, -13.046, 2.0, "left", "anticlockwise"),
        (27.803, -23.24, 4.0, "right", "anticlockwise")),
    27: ((44.743, -31.25, 4.0, "right", "clockwise"),
         (106.27, -33.399, 2.0, "left", "anticlockwise")),
}


@pytest.fixture(scope="module")
def random_pairs():
    """The flat bag's least time step and, per pair, the coarsened fold pair."""
    from freecad.airbagfold.core.quality_limits import flat_time_step
    pos, el = two_panels(30, 20, 300.0, 200.0, GAP)
    bag = assemble_bag(pos, el, gap=GAP, size=10.0)
    coarse, folded = {}, {}
    for k, folds in RANDOM_PAIRS.items():
        mesh = bag
        for degrees, offset, width, side, sense in folds:
            d = (np.cos(np.radians(degrees)), np.sin(np.radians(degrees)))
            mesh = fold(mesh, FoldSpec((-d[1] * offset, d[0] * offset), d, width, side, sense))
        folded[k] = mesh
        coarse[k], _ = coarsen(mesh, CoarsenSpec(10.0), mesh_scripts=MESH_SCRIPTS)
    return flat_time_step(bag), coarse, folded


@pytest.mark.parametrize("pair", [3, 27, pytest.param(5, marks=pytest.mark.xfail(
    strict=True, reason="added mass 0.147 % (0.158 % with a merge's tolerance per merge; "
    "benchmarks/random_fold_pairs.py --coarsen --pairs 30, pair 5: 0.126 %; beyond 0.1 % in "
    "4 of 28 valid pairs, largest 0.471 %, pair 11, two bends 4 deg apart): long needles "
    "and compressed transient-bend elements where the second bend crosses the first, "
    "which no merge, flip or move within the tolerance of the folded nodes removes"))])
def test_random_fold_pairs_run_at_the_flat_time_step(random_pairs, pair):
    """Issue 18: mass scaling of a coarsened random fold pair to the flat bag's least time
    step adds at most 0.1 % of its mass (pair 27 needed 0.423 % before a speck's merges
    could trade metric and shape for it)."""
    from freecad.airbagfold.core.quality_limits import solver_readiness
    dt_flat, coarse, _ = random_pairs
    assert solver_readiness(coarse[pair], dt_flat)["added_mass_percent"] <= 0.1


@pytest.mark.xfail(strict=True, reason="1 element below 0.2 mm on pair 3 (6 before the speck "
                   "merges), least 0.186 mm (0.075 mm before; benchmarks/random_fold_pairs.py "
                   "--coarsen --pairs 30: below 0.2 mm in 27 of 28 valid pairs): where the "
                   "bends cross")
def test_no_element_of_a_random_pair_below_a_fiftieth_of_the_size(random_pairs):
    _, coarse, _ = random_pairs
    mesh = coarse[3]
    assert min_char_length(mesh.positions, polygons(mesh)) >= 10.0 / 50


def largest_node_distance(coarse, folded):
    """The largest distance of a folded node from the coarse surface (quads split along
    0-2), each node against the coarse triangles whose reference lies near its own (the
    layers a gap apart are near in space, not on the fabric)."""
    from scipy.spatial import cKDTree
    from freecad.airbagfold.core.intersect import closest_points_on_triangles
    el = coarse.elements
    quad = el[:, 3] >= 0
    tris = np.concatenate([el[:, :3], el[quad][:, [0, 2, 3]]])
    centre = coarse.reference[tris].mean(axis=1)
    radius = np.linalg.norm(coarse.reference[tris] - centre[:, None], axis=2).max()
    worst = 0.0
    for node, near in enumerate(cKDTree(centre).query_ball_point(folded.reference, radius)):
        x = np.repeat(folded.positions[node][:, None], len(near), axis=1)
        q, _ = closest_points_on_triangles(x, coarse.positions[tris[near]].transpose(1, 2, 0))
        worst = max(worst, float(np.linalg.norm(q - x, axis=0).min()))
    return worst


@pytest.mark.parametrize("pair", [3, 5, 27])
def test_random_pairs_keep_their_surface_within_the_tolerance(random_pairs, pair):
    """Every folded node lies within the tolerance (0.05 mm) of the coarse surface, however
    many merges, flips and moves followed one another around it (pair 5's node lay
    0.063 mm off when each merge kept only its own removed node within the tolerance)."""
    _, coarse, folded = random_pairs
    assert largest_node_distance(coarse[pair], folded[pair]) <= 0.05 + 1e-9
