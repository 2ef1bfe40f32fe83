"""Fold features in real FreeCAD: chains, recompute, errors, persistence, the demo plan."""
import json
import math
import os

import numpy as np
import pytest

from freecad.airbagfold import api
from freecad.airbagfold.core.errors import AirbagFoldError
from freecad.airbagfold.batch.plan_runner import run_plan
from independent import edge_check, polygon_area, polygon_of, read_deck, signed_volume
from independent_intersect import count_self_intersections, min_clearance

from conftest import REPO
from persistence import assert_reopens_identical


@pytest.fixture
def folded(doc):
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(400, doc=doc)), size=12)
    f1 = api.add_fold(mesh, (100, 0), (0, 1), width=4, side="right", sense="clockwise")
    f2 = api.add_fold(f1, (0, 90), (1, 0), width=4, side="left", sense="anticlockwise")
    doc.recompute()
    return mesh, f1, f2


def test_chain_recomputes_downstream(doc, folded, freecad):
    mesh, f1, f2 = folded
    assert "Invalid" not in f2.State and f2.LayerCount >= 8
    before = api.layered_mesh(f2).positions.copy()
    assert abs(f2.AreaChange) < 0.02
    f1.Width = 6
    f1.Side = "left"
    f1.Sense = "anticlockwise"
    f1.Point = freecad.Vector(-100, 0, 0)
    doc.recompute()
    after = api.layered_mesh(f2)
    assert after.positions.shape != before.shape or not np.allclose(after.positions, before)
    report = api.report(f2)
    assert report["closed"] and report["outward"] and report["inconsistent_edges"] == 0
    # the left part now lies folded over: everything sits at x >= -100 - bend
    assert report["bounding_box_mm"][0][0] > -100 - 2 * math.pi * 6
    assert abs(report["area_change_percent"]) < 0.02


def test_failing_fold_shows_the_reason_and_keeps_upstream(doc, folded, freecad):
    mesh, f1, f2 = folded
    good = api.layered_mesh(f1).positions.copy()
    f2.Point = freecad.Vector(0, 900, 0)
    doc.recompute()
    assert "Invalid" in f2.State
    assert "leaves nothing to move" in f2.getStatusString()
    assert "Invalid" not in f1.State and "Invalid" not in mesh.State
    assert np.array_equal(api.layered_mesh(f1).positions, good)
    with pytest.raises(AirbagFoldError, match="leaves nothing to move"):
        api.report(f2)


def test_add_fold_refuses_bad_arguments(doc, folded):
    mesh, f1, _ = folded
    count = len(doc.Objects)
    with pytest.raises(AirbagFoldError, match="side must be one of left, right, got 'up'"):
        api.add_fold(f1, (0, 0), (0, 1), side="up")
    with pytest.raises(AirbagFoldError,
                       match=r"direction must be two numbers, not both 0, got \(0, 0\)"):
        api.add_fold(f1, (0, 0), (0, 0))
    with pytest.raises(AirbagFoldError, match="width must be greater than 0 mm"):
        api.add_fold(f1, (0, 0), (0, 1), width=-2)
    with pytest.raises(AirbagFoldError, match="base must be a BagMesh or a Fold"):
        api.add_fold(doc.getObject("Bag"), (0, 0), (0, 1))
    with pytest.raises(AirbagFoldError, match="relax must be true or false, got 'no'"):
        api.add_fold(f1, (0, 0), (0, 1), relax="no")
    assert len(doc.Objects) == count


def test_relax_switches_the_relaxation_of_transient_patches(doc, folded):
    """The second fold crosses the first one's bend: relaxed, the worst strain of its
    transient patches is lower than as the rate field leaves it (the default); both keep
    the area."""
    _, _, f2 = folded
    assert not f2.Relax
    held = api.report(f2)["edge_strain"]["transient"]["max_percent"]
    f2.Relax = True
    doc.recompute()
    relaxed = api.report(f2)
    assert relaxed["closed"] and abs(relaxed["area_change_percent"]) < 0.02
    assert relaxed["edge_strain"]["transient"]["max_percent"] < 0.9 * held


def test_folds_reopen_identical_without_recompute(doc, folded, tmp_path, freecad):
    assert_reopens_identical(freecad, doc, folded[2], str(tmp_path / "folded.FCStd"))


def test_paper_case_study_plan(tmp_path, freecad):
    """The demo: the paper's bag folded four times, judged on the deck independently."""
    report = run_plan(os.path.join(REPO, "examples", "paper_case_study.json"), str(tmp_path),
                      pictures=True)
    deck = tmp_path / "paper_case_study.k"
    nodes, shells, parts, reference = read_deck(str(deck))
    polys = [polygon_of(conn) for _, conn in shells.values()]
    bad, flipped = edge_check(polys)
    assert bad == 0 and flipped == 0
    assert signed_volume(nodes, polys) > 0
    area = sum(polygon_area([nodes[n] for n in p]) for p in polys)
    ref_area = sum(polygon_area([reference[n] for n in p]) for p in polys)
    assert abs(area - ref_area) / ref_area < 0.0002                 # at most 0.02 %
    exact = math.pi * 320 ** 2 * 2 + math.pi * 640 * 0.4
    assert abs(ref_area - exact) / exact < 0.005
    coords = np.array(list(nodes.values()))
    assert len({tuple(np.round(c, 6)) for c in coords}) == len(coords)
    assert count_self_intersections(nodes, polys) == 0
    # fabric points more than 3 mesh sizes apart on the fabric keep at least half the gap
    assert min_clearance(nodes, reference, polys, 3 * 10.0) >= 0.5 * 0.4
    moved = sum(1 for i in nodes if math.dist(nodes[i], reference[i]) > 1.0)
    assert moved > 0.5 * len(nodes)
    # the package: four folds of a 640 mm disc at +-160 mm
    extent = coords.max(axis=0) - coords.min(axis=0)
    assert extent[0] < 340 and extent[1] < 340 and 8 < extent[2] < 20
    steps = report["steps"]
    assert [s["label"] for s in steps][1:] == ["Fold001", "Fold002", "Fold003", "Fold004",
                                               "Coarsen"]       # coarsened by default
    assert all(s["fold_seconds"] > 0 for s in steps[1:-1]) and steps[-1]["coarsen_seconds"] > 0
    strain = report["edge_strain"]
    assert strain["flat"]["p99_percent"] <= 0.1 and strain["flat"]["max_percent"] <= 2.0
    # a deck a solver can run at the flat bag's own time step: mass scaling adds <= 0.1 %
    assert report["solver_readiness"]["added_mass_percent"] <= 0.1
    assert report["elements"] <= 1.2 * steps[0]["elements"]
    for k in range(6):
        assert (tmp_path / f"paper_case_study_step{k}.png").stat().st_size > 20000
    saved = json.loads((tmp_path / "report.json").read_text())
    assert saved["steps"][-1]["area_change_percent"] == pytest.approx(
        100 * (area - ref_area) / ref_area, abs=1e-4)


@pytest.fixture(scope="module")
def plain_and_relaxed(freecad, tmp_path_factory):
    """The demo and the demo with "relax": true (examples/paper_case_study_relaxed.json)."""
    out = tmp_path_factory.mktemp("relaxed")
    plain = run_plan(os.path.join(REPO, "examples", "paper_case_study.json"),
                     str(out / "plain"), pictures=False)
    relaxed = run_plan(os.path.join(REPO, "examples", "paper_case_study_relaxed.json"),
                       str(out / "relaxed"), pictures=False)
    return plain, relaxed, read_deck(str(out / "relaxed" / "paper_case_study_relaxed.k"))


def test_relaxed_paper_case_study_keeps_the_guarantees(plain_and_relaxed):
    """The relaxed demo: the same guarantees on the deck, the transient patches' 99th
    percentile strain no higher than the plain demo's."""
    plain, relaxed, (nodes, shells, _, reference) = plain_and_relaxed
    polys = [polygon_of(conn) for _, conn in shells.values()]
    assert edge_check(polys) == (0, 0)
    assert count_self_intersections(nodes, polys) == 0
    area = sum(polygon_area([nodes[n] for n in p]) for p in polys)
    ref_area = sum(polygon_area([reference[n] for n in p]) for p in polys)
    assert abs(area - ref_area) / ref_area < 0.0002
    before, after = plain["edge_strain"]["transient"], relaxed["edge_strain"]["transient"]
    assert after["p99_percent"] < 1.1 * before["p99_percent"]


@pytest.mark.xfail(strict=True, reason="on PyPI Gmsh 4.15.2's demo mesh (the default since "
                   "2026-12-19) relaxation lowers the transient patches' worst strain only from "
                   "25.8 % to 23.9 % (0.93 x; 0.8 x on Debian's 4.8.4 mesh): issue 17")
def test_relaxed_paper_case_study_lowers_the_worst_patch_strain(plain_and_relaxed):
    plain, relaxed, _ = plain_and_relaxed
    before, after = plain["edge_strain"]["transient"], relaxed["edge_strain"]["transient"]
    assert after["max_percent"] < 0.8 * before["max_percent"]


def deck_area_change(deck):
    """Folded area over reference area, minus one, of a deck read by read_deck."""
    nodes, shells, _, reference = deck
    polys = [polygon_of(conn) for _, conn in shells.values()]
    area = sum(polygon_area([nodes[n] for n in p]) for p in polys)
    ref = sum(polygon_area([reference[n] for n in p]) for p in polys)
    return area / ref - 1


def assert_deck_guarantees(report, deck, least_layers):
    """Closed, outward, no self-intersection, clearance kept (nodes farther apart than 30
    mm on the fabric), flat panels unstrained, at least least_layers layers."""
    assert_deck_is_sound(report, deck, least_layers)
    assert_flat_unstrained(report)


def assert_deck_is_sound(report, deck, least_layers):
    nodes, shells, _, reference = deck
    polys = [polygon_of(conn) for _, conn in shells.values()]
    assert edge_check(polys) == (0, 0)
    assert signed_volume(nodes, polys) > 0
    assert count_self_intersections(nodes, polys) == 0
    assert min_clearance(nodes, reference, polys, 30.0) >= 0.2
    assert report["layers"] >= least_layers


def assert_flat_unstrained(report):
    assert report["edge_strain"]["flat"]["max_percent"] < 1e-6


L_OBLIQUE = {
    "name": "l_oblique",
    "bag": {"outline": {"polygon": {"points": [[0, 0], [400, 0], [400, 180], [180, 180],
                                               [180, 360], [0, 360]]}}},
    "mesh": {"size": 10},
    "folds": [
        {"point": [300, 0], "direction": [0.3, 1], "width": 4, "side": "right",
         "sense": "anticlockwise"},                                     # under the bottom
        {"point": [0, 260], "direction": [1, -0.2], "width": 4, "side": "left",
         "sense": "clockwise"},                                         # under, oblique
        {"point": [90, 0], "direction": [0, 1], "width": 6, "side": "left",
         "sense": "anticlockwise"},                                     # over, 8+ layers
    ]}


@pytest.fixture(scope="module")
def l_oblique_deck(tmp_path_factory, freecad):
    out = tmp_path_factory.mktemp("l_oblique")
    report = run_plan(L_OBLIQUE, str(out), pictures=False)
    return report, read_deck(str(out / "l_oblique.k"))


def test_unseen_plan_keeps_the_guarantees(l_oblique_deck):
    """An L-shaped bag, oblique folds under the bottom, then over: judged on the deck."""
    report, deck = l_oblique_deck
    assert_deck_guarantees(report, deck, 8)
    assert abs(deck_area_change(deck)) < 0.005


def test_unseen_plan_meets_the_area_target(l_oblique_deck):
    assert abs(deck_area_change(l_oblique_deck[1])) < 0.0002


@pytest.fixture(scope="module")
def driver_roll(freecad, tmp_path_factory):
    out = tmp_path_factory.mktemp("driver_roll")
    report = run_plan(os.path.join(REPO, "examples", "driver_roll.json"), str(out),
                      pictures=False)
    return report, read_deck(str(out / "driver_roll.k"))


def test_driver_roll_plan_keeps_the_guarantees(driver_roll):
    """examples/driver_roll.json: the paper's disc rolled three times from each side, each
    package turned onto the fabric beside the next line; judged on the deck."""
    report, deck = driver_roll
    assert_deck_guarantees(report, deck, 8)
    assert report["layers"] == 8
    assert abs(deck_area_change(deck)) < 0.0002
    # each roll is three packages the width apart, not piled up with air between them
    z = np.array([xyz[2] for xyz in deck[0].values()])
    assert np.ptp(z) <= 3 * (4.0 + 0.4) + 0.4 + 1e-3


DISC_HALVES = {
    "name": "disc_halves",
    "bag": {"outline": {"disc": {"diameter": 640}}, "gap": 0.4},
    "mesh": {"size": 10},
    "folds": [
        {"point": [0, 0], "direction": [0, 1], "width": 4, "side": "right",
         "sense": "clockwise"},
        {"point": [0, 0], "direction": [1, 0], "width": 4, "side": "left",
         "sense": "anticlockwise"},
        {"point": [-80, 0], "direction": [0, 1], "width": 4, "side": "left",
         "sense": "anticlockwise"},
        {"point": [0, -80], "direction": [1, 0], "width": 4, "side": "right",
         "sense": "clockwise"},
    ]}


def halves(outline, quarter, width):
    """DISC_HALVES with another outline, quarter line and width."""
    folds = [dict(f, width=width) for f in DISC_HALVES["folds"]]
    folds[2]["point"], folds[3]["point"] = [-quarter, 0], [0, -quarter]
    return {**DISC_HALVES, "bag": {**DISC_HALVES["bag"], "outline": outline}, "folds": folds}


@pytest.mark.parametrize("plan", [
    DISC_HALVES,
    halves({"disc": {"diameter": 640}}, 80, 2.0),
    halves({"rectangle": {"width": 800, "height": 800}}, 100, 2.0)],
    ids=["disc, 4 mm", "disc, 2 mm", "800 mm square, 2 mm"])
def test_disc_folded_in_half_four_times_keeps_the_guarantees(plan, tmp_path, freecad):
    """Each fold doubles the stack: 32 layers where all four overlap.  The fourth bend's
    innermost layer lies 31 mm above the bottom, joined to layers far below it; the
    connectors must hold softly there or that layer folds over itself.  Discs and squares,
    widths from 2 mm (the issue's square at 2 mm was refused at the fourth fold)."""
    report = run_plan(plan, str(tmp_path), pictures=False)
    deck = read_deck(str(tmp_path / "disc_halves.k"))
    assert_deck_guarantees(report, deck, 16)
    assert abs(deck_area_change(deck)) < 0.0002
