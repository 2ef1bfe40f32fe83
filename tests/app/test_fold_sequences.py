"""Roll and Zigzag features in real FreeCAD: the issue's five-turn roll, a zigzag, both
judged on the written deck by the independent readers; editing, errors, expanding into
Folds (undoable), persistence, plans."""
import os

import numpy as np
import pytest

from freecad.airbagfold import api
from freecad.airbagfold.batch.plan_runner import run_plan
from freecad.airbagfold.core.errors import AirbagFoldError
from independent import edge_check, polygon_area, polygon_of, read_deck, signed_volume
from independent_fidelity import deck_fidelity
from independent_intersect import count_self_intersections, min_clearance

from conftest import REPO
from persistence import assert_reopens_identical

GAP = 0.4


def judged(obj, path):
    """The deck of `obj` written to `path`, read back and judged independently: closed,
    outward, no self-intersection, clearance kept (fabric more than 30 mm apart on the
    reference), and its area change and strain figures (deck_fidelity)."""
    api.export_lsdyna(obj, path)
    deck = read_deck(path)
    nodes, shells, _, reference = deck
    polys = [polygon_of(conn) for _, conn in shells.values()]
    assert edge_check(polys) == (0, 0)
    assert signed_volume(nodes, polys) > 0
    assert count_self_intersections(nodes, polys) == 0
    assert min_clearance(nodes, reference, polys, 30.0) >= 0.5 * GAP
    area = sum(polygon_area([nodes[n] for n in p]) for p in polys)
    ref = sum(polygon_area([reference[n] for n in p]) for p in polys)
    return area / ref - 1, deck_fidelity(deck), deck


@pytest.fixture(scope="module")
def disc(freecad, tmp_path_factory):
    """The paper's 640 mm disc at 10 mm, rolled from x = 260 in five turns (the issue's
    five folds 60 mm apart were refused at the fourth), and, apart, folded in a zigzag of
    four pleats 65 mm apart from x = -260; each judged on its deck."""
    doc = freecad.newDocument("T_fold_sequences")
    out = tmp_path_factory.mktemp("fold_sequences")
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(640, doc=doc), gap=GAP), size=10)
    roll = api.add_roll(mesh, point=(260, 0), direction=(0, 1), turns=5, width=4,
                        side="right", sense="clockwise")
    zigzag = api.add_zigzag(mesh, point=(-260, 0), direction=(0, 1), pitch=65, count=4,
                            width=4, side="left", sense="anticlockwise")
    doc.recompute()
    for obj in (roll, zigzag):
        assert api.error_of(obj) is None, api.error_of(obj)
    yield {"roll": (roll, *judged(roll, str(out / "roll.k"))),
           "zigzag": (zigzag, *judged(zigzag, str(out / "zigzag.k")))}
    freecad.closeDocument(doc.Name)


def test_the_issues_roll_folds_in_five_turns(disc):
    roll, change, fidelity, deck = disc["roll"]
    xs = [p.x for p in roll.FoldPoints]
    assert len(xs) == 5 and xs[0] == 260 and np.all(np.diff(xs) < -60)
    assert roll.FoldSenses == ["clockwise"] * 5
    assert roll.LayerCount == 2 + 2 * 5
    assert abs(change) < 0.0002
    # five turns the width apart: a package, not air
    z = np.array([xyz[2] for xyz in deck[0].values()])
    assert np.ptp(z) <= 5 * (4.0 + GAP) + GAP + 1e-3
    assert api.report(roll)["edge_strain"]["flat"]["max_percent"] < 1e-6


def test_a_zigzag_nests_without_penetration(disc):
    """Four pleats, over the top first: a Z, two layers and a width per fold."""
    zigzag, change, fidelity, deck = disc["zigzag"]
    assert [p.x for p in zigzag.FoldPoints] == pytest.approx([-260, -195, -130, -65])
    assert zigzag.FoldSenses == ["anticlockwise", "clockwise"] * 2
    assert zigzag.LayerCount == 2 + 2 * 4
    assert abs(change) < 0.0002
    z = np.array([xyz[2] for xyz in deck[0].values()])
    assert np.ptp(z) <= 4 * (4.0 + GAP) + GAP + 1e-3


# issue 17's fidelity targets on the decks (un-coarsened), the measured figure where one
# is not met
def _target(figure, limit, measured):
    return pytest.mark.xfail(strict=True, reason=f"issue 17: {figure} <= {limit}; the deck "
                             f"measures {measured}")


BOTH = ("roll", "zigzag")


@pytest.mark.parametrize("kind", BOTH)
def test_little_fabric_strained_over_5_percent(disc, kind):
    assert disc[kind][2]["share_over_5"] <= 1.0            # roll 0.12 %, zigzag 0.18 %


@pytest.mark.parametrize("kind", BOTH)
def test_no_edge_stretched_over_30_percent(disc, kind):
    assert disc[kind][2]["stretch_max"] <= 30.0            # roll 12.8 %, zigzag 13.3 %


@pytest.mark.parametrize("kind", BOTH)
def test_strain_p99_at_most_5_percent(disc, kind):
    assert disc[kind][2]["abs_p99"] <= 5.0                 # roll 2.7 %, zigzag 2.9 %


@pytest.mark.parametrize("kind", BOTH)                   # roll 14.6 % (margin 0.5;
def test_most_fabric_strained_under_1_percent(disc, kind):  # 0: 15.9 %), zigzag 12.6 %
    assert disc[kind][2]["share_over_1"] <= 15.0


@pytest.mark.parametrize("kind", [
    "roll",                                                # 7.7 % (margin 0.5; 2: 11.6 %)
    pytest.param("zigzag", marks=_target("stretch of the rim part's edges", "10 %",
                                         "12.4 % where the pleats' bends cross the rim"))])
def test_rim_stretched_at_most_10_percent(disc, kind):
    assert disc[kind][2]["rim_stretch_max"] <= 10.0


def test_editing_the_turns_refolds_it_and_what_follows(doc):
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(300, doc=doc)), size=15)
    roll = api.add_roll(mesh, point=(100, 0), direction=(0, 1), turns=2)
    after = api.add_fold(roll, point=(0, 60), direction=(1, 0), side="left",
                         sense="anticlockwise")
    doc.recompute()
    assert api.error_of(after) is None and len(roll.FoldPoints) == 2
    before = api.layered_mesh(after).positions.copy()
    roll.Turns = 1
    doc.recompute()
    assert len(roll.FoldPoints) == 1 and roll.LayerCount == 4
    again = api.layered_mesh(after).positions
    assert again.shape != before.shape or not np.allclose(again, before)
    assert api.report(after)["closed"]


def test_a_roll_follows_a_sketch_line_or_the_first_width(doc, freecad):
    import Part
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(300, doc=doc)), size=15)
    lines = doc.addObject("Sketcher::SketchObject", "Lines")
    lines.addGeometry(Part.LineSegment(freecad.Vector(100, -200, 0),
                                       freecad.Vector(100, 200, 0)))
    doc.recompute()
    roll = api.add_roll(mesh, line=(lines, "Edge1"), turns=2)
    inside = api.add_roll(mesh, direction=(0, 1), first_width=40, turns=1)
    doc.recompute()
    assert roll.FoldPoints[0].x == pytest.approx(100) and len(roll.FoldPoints) == 2
    assert inside.FoldPoints[0].x == pytest.approx(150 - 40, abs=0.5)   # the disc's edge
    lines.movePoint(0, 1, freecad.Vector(110, -200, 0))
    lines.movePoint(0, 2, freecad.Vector(110, 200, 0))
    doc.recompute()
    assert roll.FoldPoints[0].x == pytest.approx(110)


def test_a_failing_turn_names_itself_and_keeps_upstream(doc):
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(300, doc=doc)), size=15)
    zigzag = api.add_zigzag(mesh, point=(100, 0), direction=(0, 1), pitch=300, count=2)
    doc.recompute()
    assert "Invalid" in zigzag.State
    assert "Zigzag: turn 2 at (-200.0, 0.0) mm: " in zigzag.getStatusString()
    assert "Invalid" not in mesh.State
    with pytest.raises(AirbagFoldError, match="turn 2"):
        api.report(zigzag)


def test_bad_arguments_are_refused_by_name(doc):
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(300, doc=doc)), size=15)
    count = len(doc.Objects)
    with pytest.raises(AirbagFoldError, match="turns must be a whole number from 1 to 32, "
                                              "got 0"):
        api.add_roll(mesh, (0, 0), (0, 1), turns=0)
    with pytest.raises(AirbagFoldError, match="pitch must be greater than 0 mm, got 0"):
        api.add_zigzag(mesh, (0, 0), (0, 1), pitch=0)
    with pytest.raises(AirbagFoldError, match="add_roll needs a fold line"):
        api.add_roll(mesh)
    with pytest.raises(AirbagFoldError, match="only a Roll or a Zigzag expands"):
        api.expand(mesh)
    assert len(doc.Objects) == count


def test_expand_replaces_a_roll_by_its_folds_and_undo_brings_it_back(doc, freecad):
    doc.UndoMode = 1
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(300, doc=doc)), size=15)
    roll = api.add_roll(mesh, point=(100, 0), direction=(0, 1), turns=2, width=3)
    after = api.add_coarsen(roll)
    doc.recompute()
    rolled = api.layered_mesh(roll).positions.copy()
    points, name = list(roll.FoldPoints), roll.Name
    doc.openTransaction("Expand")
    folds = api.expand(roll)
    doc.commitTransaction()
    assert doc.getObject(name) is None
    assert [f.Base for f in folds] == [mesh, folds[0]] and after.Base is folds[1]
    assert [f.Point for f in folds] == points and all(f.Width == 3 for f in folds)
    doc.recompute()
    assert np.allclose(api.layered_mesh(folds[-1]).positions, rolled)
    assert api.error_of(after) is None
    doc.undo()
    restored = doc.getObject(name)
    assert restored is not None and after.Base is restored
    assert all(doc.getObject(f) is None for f in (name + "Fold001", name + "Fold002"))


def test_a_roll_reopens_identical(doc, tmp_path, freecad):
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(300, doc=doc)), size=15)
    roll = api.add_roll(mesh, point=(100, 0), direction=(0, 1), turns=2)
    doc.recompute()
    assert_reopens_identical(freecad, doc, roll, str(tmp_path / "roll.FCStd"))


def test_the_roll_and_zigzag_example_plan(tmp_path, freecad):
    """examples/roll_and_zigzag.json: a Roll and a Zigzag, coarsened; judged on the deck."""
    report = run_plan(os.path.join(REPO, "examples", "roll_and_zigzag.json"),
                      str(tmp_path), pictures=False)
    assert [s["label"] for s in report["steps"]][1:] == ["Roll001", "Zigzag002", "Coarsen"]
    deck = read_deck(str(tmp_path / "roll_and_zigzag.k"))
    nodes, shells, _, reference = deck
    polys = [polygon_of(conn) for _, conn in shells.values()]
    assert edge_check(polys) == (0, 0)
    assert count_self_intersections(nodes, polys) == 0
    assert min_clearance(nodes, reference, polys, 30.0) >= 0.5 * GAP
    area = sum(polygon_area([nodes[n] for n in p]) for p in polys)
    ref = sum(polygon_area([reference[n] for n in p]) for p in polys)
    assert abs(area / ref - 1) < 0.0002
    assert report["layers"] >= 8


def test_the_five_turn_roll_example_plan(tmp_path, freecad):
    """examples/roll_five_turns.json: the issue's refused sequence as one Roll, coarsened;
    judged on the deck."""
    report = run_plan(os.path.join(REPO, "examples", "roll_five_turns.json"),
                      str(tmp_path), pictures=False)
    assert [s["label"] for s in report["steps"]][1:] == ["Roll001", "Coarsen"]
    nodes, shells, _, reference = read_deck(str(tmp_path / "roll_five_turns.k"))
    polys = [polygon_of(conn) for _, conn in shells.values()]
    assert edge_check(polys) == (0, 0)
    assert count_self_intersections(nodes, polys) == 0
    area = sum(polygon_area([nodes[n] for n in p]) for p in polys)
    ref = sum(polygon_area([reference[n] for n in p]) for p in polys)
    assert abs(area / ref - 1) < 0.0002
    assert report["layers"] == 12
