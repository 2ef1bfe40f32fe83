"""The Tuck feature in real FreeCAD: a tuck of a Gmsh disc judged on the written deck by
the independent readers; editing, errors, bad arguments, persistence, plans."""
import json
import os

import numpy as np
import pytest

from freecad.airbagfold import api
from freecad.airbagfold.batch.plan import PlanError, parse_plan
from freecad.airbagfold.batch.plan_runner import run_plan
from freecad.airbagfold.core.errors import AirbagFoldError
from independent import edge_check, polygon_area, polygon_of, read_deck, signed_volume
from independent_fidelity import deck_fidelity
from independent_intersect import count_self_intersections, min_clearance

from conftest import REPO
from persistence import assert_reopens_identical

GAP = 0.4


def sound_area_change(deck):
    """A deck read back, judged independently: closed, outward, no self-intersection,
    clearance kept; returns its area change."""
    nodes, shells, _, reference = deck
    polys = [polygon_of(conn) for _, conn in shells.values()]
    assert edge_check(polys) == (0, 0)
    assert signed_volume(nodes, polys) > 0
    assert count_self_intersections(nodes, polys) == 0
    assert min_clearance(nodes, reference, polys, 30.0) >= 0.5 * GAP
    area = sum(polygon_area([nodes[n] for n in p]) for p in polys)
    ref = sum(polygon_area([reference[n] for n in p]) for p in polys)
    return area / ref - 1


def judged(obj, path):
    """The deck of `obj` written to `path`, read back and judged independently (see
    sound_area_change); its area change and strain figures."""
    api.export_lsdyna(obj, path)
    deck = read_deck(path)
    return sound_area_change(deck), deck_fidelity(deck)


@pytest.fixture(scope="module")
def tucked(freecad, tmp_path_factory):
    """A 300 mm Gmsh disc at 10 mm, its part beyond x = 90 tucked in; judged on its deck."""
    doc = freecad.newDocument("T_tuck")
    out = tmp_path_factory.mktemp("tuck")
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(300, doc=doc), gap=GAP), size=10)
    tuck = api.add_tuck(mesh, point=(90, 0), direction=(0, 1))
    doc.recompute()
    assert api.error_of(tuck) is None, api.error_of(tuck)
    yield (tuck, mesh, *judged(tuck, str(out / "tuck.k")))
    freecad.closeDocument(doc.Name)


def test_the_tuck_is_sound_on_the_deck(tucked):
    tuck, mesh, change, fidelity = tucked
    assert abs(change) < 5e-4                             # issue 17: within 0.05 %
    x = api.layered_mesh(tuck).positions
    assert x[:, 0].max() <= 90.0 + 0.2 + 1e-6             # nothing beyond the line
    assert x[:, 2].max() == pytest.approx(GAP + 2 * 0.4)  # the top lifted by two widths
    assert tuck.LayerCount >= 4


def test_the_tuck_meets_the_fidelity_targets_on_the_deck(tucked):
    """Issue 17's targets, measured by tests/independent_fidelity.py."""
    fidelity = tucked[3]
    assert fidelity["stretch_max"] <= 10.0
    assert fidelity["rim_stretch_max"] <= 10.0
    assert fidelity["abs_p99"] <= 5.0
    assert fidelity["share_over_5"] <= 1.0
    assert fidelity["share_over_1"] <= 15.0


@pytest.fixture(scope="module")
def double(freecad, tmp_path_factory, tucked):
    """A tuck into the first tuck's flap (DBL_TUCK): its tip pushed back in from x = 50,
    its two layers only; judged on its deck."""
    tuck = tucked[0]
    into = api.add_tuck(tuck, point=(50, 0), direction=(0, 1), side="left", inner=True)
    tuck.Document.recompute()
    assert api.error_of(into) is None, api.error_of(into)
    out = tmp_path_factory.mktemp("double_tuck")
    yield (into, *judged(into, str(out / "double_tuck.k")))


def test_a_tuck_into_a_tuck_is_sound_and_faithful_on_the_deck(double):
    into, change, fidelity = double
    assert abs(change) < 5e-4
    assert fidelity["stretch_max"] <= 10.0
    assert fidelity["rim_stretch_max"] <= 10.0
    assert fidelity["abs_p99"] <= 5.0
    assert fidelity["share_over_5"] <= 1.0
    x = api.layered_mesh(into).positions
    assert x[:, 2].max() == pytest.approx(GAP + 4 * 0.4)   # the outer top lifted twice
    assert x[:, 0].max() <= 90.0 + 0.2 + 1e-6


def test_editing_the_width_retucks_it_and_what_follows(doc):
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(300, doc=doc)), size=15)
    tuck = api.add_tuck(mesh, point=(90, 0), direction=(0, 1))
    after = api.add_fold(tuck, point=(0, 0), direction=(1, 0), side="left",
                         sense="anticlockwise")
    doc.recompute()
    assert api.error_of(after) is None, api.error_of(after)
    before = api.layered_mesh(after).positions.copy()
    tuck.Width = 0.6
    doc.recompute()
    assert api.layered_mesh(tuck).positions[:, 2].max() == pytest.approx(GAP + 1.2)
    again = api.layered_mesh(after).positions
    assert again.shape != before.shape or not np.allclose(again, before)
    assert api.report(after)["closed"]


def test_a_failing_tuck_names_the_reason_and_keeps_upstream(doc):
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(300, doc=doc)), size=15)
    tuck = api.add_tuck(mesh, point=(90, 0), direction=(0, 1), depth=30)
    doc.recompute()
    assert "Invalid" in tuck.State
    assert "deeper than the tuck depth 30 mm" in tuck.getStatusString()
    assert "Invalid" not in mesh.State
    with pytest.raises(AirbagFoldError, match="deeper than the tuck depth"):
        api.report(tuck)


def test_bad_arguments_are_refused_by_name(doc):
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(300, doc=doc)), size=15)
    count = len(doc.Objects)
    with pytest.raises(AirbagFoldError, match="ramp must be greater than 0 mm, got 0"):
        api.add_tuck(mesh, (90, 0), (0, 1), ramp=0)
    with pytest.raises(AirbagFoldError, match="side must be one of left, right, got 'up'"):
        api.add_tuck(mesh, (90, 0), (0, 1), side="up")
    with pytest.raises(AirbagFoldError, match="add_tuck needs a fold line"):
        api.add_tuck(mesh)
    assert len(doc.Objects) == count


def test_a_tuck_reopens_identical(doc, tmp_path, freecad):
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(300, doc=doc)), size=15)
    tuck = api.add_tuck(mesh, point=(90, 0), direction=(0, 1))
    doc.recompute()
    assert_reopens_identical(freecad, doc, tuck, str(tmp_path / "tuck.FCStd"))


PLAN = {"name": "tucked", "bag": {"outline": {"disc": {"diameter": 300}}},
        "mesh": {"size": 15},
        "folds": [{"point": [90, 0], "direction": [0, 1], "side": "right",
                   "tuck": {"width": 0.4, "ramp": 20}},
                  {"point": [-90, 0], "direction": [0, 1], "side": "left", "tuck": {}},
                  {"point": [50, 0], "direction": [0, 1], "side": "left",
                   "tuck": {"inner": True}}],
        "coarsen": False}


def test_a_plan_with_tucks(tmp_path, freecad):
    path = tmp_path / "tucked.json"
    path.write_text(json.dumps(PLAN))
    report = run_plan(str(path), str(tmp_path), pictures=False)
    assert [s["label"] for s in report["steps"]][1:] == ["Tuck001", "Tuck002", "Tuck003"]
    nodes, shells, _, reference = read_deck(str(tmp_path / "tucked.k"))
    polys = [polygon_of(conn) for _, conn in shells.values()]
    assert edge_check(polys) == (0, 0)
    assert count_self_intersections(nodes, polys) == 0
    xs = [p[0] for p in nodes.values()]
    assert max(xs) <= 90.2 + 1e-6 and min(xs) >= -90.2 - 1e-6


@pytest.mark.parametrize("entry, message", [
    ({"sense": "clockwise"}, "plan.folds[0]: unknown key 'sense'"),
    ({"tuck": {"pitch": 3}}, "plan.folds[0].tuck: unknown key 'pitch'"),
    ({"tuck": {"depth": -1}}, "plan.folds[0].tuck.depth: must be 0 mm or more, got -1"),
    ({"tuck": {"inner": 1}}, "plan.folds[0].tuck.inner: must be true or false, got 1"),
    ({"tuck": []}, "plan.folds[0].tuck: expected an object")])
def test_plan_tuck_keys_are_checked_by_name(entry, message):
    fold = {"point": [90, 0], "direction": [0, 1], "side": "right", "tuck": {}}
    fold.update(entry)
    with pytest.raises(PlanError, match=message.replace("[", r"\[").replace("]", r"\]")
                       .replace("(", r"\(").replace(")", r"\)")):
        parse_plan({**PLAN, "folds": [fold]})



@pytest.fixture(scope="module")
def passenger(freecad, tmp_path_factory):
    """examples/passenger_tucks.json (issue 19, deliverable 6): a 700 x 500 mm bag with cut
    corners, two tucks, a zigzag and a roll, coarsened; its report, deck and the deck's
    figures."""
    out = tmp_path_factory.mktemp("passenger")
    report = run_plan(os.path.join(REPO, "examples", "passenger_tucks.json"), str(out),
                      pictures=False)
    deck = read_deck(str(out / "passenger_tucks.k"))
    return report, deck, deck_fidelity(deck)


def test_the_passenger_bag_example_plan_is_sound_on_the_deck(passenger):
    report, deck, _ = passenger
    assert [s["label"] for s in report["steps"]][1:] == [
        "Tuck001", "Tuck002", "Zigzag003", "Roll004", "Coarsen"]
    assert abs(sound_area_change(deck)) < 5e-4
    nodes = deck[0]
    points = np.array(list(nodes.values()))
    extent = points.max(axis=0) - points.min(axis=0)
    assert extent[0] <= 205.0                             # tucks and zigzag: 700 -> 201
    assert extent[1] <= 140.0                             # the roll's four turns: 500 -> 132


@pytest.mark.xfail(strict=True, reason="the issue's package of about 200 x 100 mm: the "
                   "example's is 201 x 132 mm (the roll's four turns widen with the package, "
                   "70, 85, 104 and 135 mm, lines at y = 180, 95.4, -8.2, -143.2: a turn "
                   "must take the fabric its bend needs around the package, pi times its "
                   "radius, plus the margin; from y = 200, or from y = 175 at 2 mm width, the "
                   "fourth turn is refused; a short roll and a zigzag across y give 201 x "
                   "115 mm at a largest stretch of 289 %, benchmarks/"
                   "tuck_passenger_layouts.py)")
def test_the_passenger_bag_packs_to_about_200_by_100(passenger):
    nodes = passenger[1][0]
    points = np.array(list(nodes.values()))
    extent = points.max(axis=0) - points.min(axis=0)
    assert extent[1] <= 120.0


@pytest.mark.xfail(strict=True, reason="issue 17's largest stretch of 10 % on the passenger "
                   "example: 121 % (the roll's turns across the tucks' walls and the "
                   "zigzag's bends strain the fabric they move: 84 % of the fabric with an "
                   "edge beyond 1 %, 67 % beyond 5 %; one fold across the tucks alone strains "
                   "12 % beyond 1 %, a roll across them 68 %, benchmarks/"
                   "tuck_passenger_layouts.py)")
def test_the_passenger_bag_is_stretched_at_most_10_percent(passenger):
    assert passenger[2]["stretch_max"] <= 10.0
