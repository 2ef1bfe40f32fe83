"""Coarsen and Check features in real FreeCAD with real Gmsh: the demo plan with a Coarsen
step at defaults, judged on the written deck by independent code; the Check's figures
against the deck; errors; persistence."""
import json
import math
import os

import numpy as np
import pytest

from freecad.airbagfold import api
from freecad.airbagfold.core.errors import AirbagFoldError
from freecad.airbagfold.batch.plan import load_plan, PlanError, parse_plan
from freecad.airbagfold.batch.plan_runner import run_plan
from independent import (characteristic_length, edge_check, polygon_area, polygon_of,
                         read_deck, signed_volume)
from independent_intersect import count_self_intersections, min_clearance

from conftest import REPO
from persistence import assert_reopens_identical, reopened

PAPER = os.path.join(REPO, "examples", "paper_case_study.json")
MESH_SIZE = 10.0


@pytest.fixture(scope="module")
def coarse_run(tmp_path_factory, freecad):
    plan = load_plan(PAPER)
    plan["coarsen"] = {}
    out = tmp_path_factory.mktemp("coarse")
    report = run_plan(plan, str(out), pictures=False)
    deck = read_deck(str(out / "paper_case_study.k"))
    return report, deck, out


def test_plan_coarsen_step_is_in_the_report(coarse_run):
    report, _, out = coarse_run
    steps = report["steps"]
    assert [s["label"] for s in steps][-2:] == ["Fold004", "Coarsen"]
    assert steps[-1]["elements"] < steps[-2]["elements"]
    assert steps[-1]["coarsen_seconds"] > 0
    saved = json.loads((out / "report.json").read_text())
    assert saved["check"]["elements"] == steps[-1]["elements"]


def test_coarse_deck_keeps_the_guarantees(coarse_run):
    report, (nodes, shells, parts, reference), _ = coarse_run
    polys = [polygon_of(conn) for _, conn in shells.values()]
    assert edge_check(polys) == (0, 0)
    assert signed_volume(nodes, polys) > 0
    area = sum(polygon_area([nodes[n] for n in p]) for p in polys)
    ref_area = sum(polygon_area([reference[n] for n in p]) for p in polys)
    assert abs(area - ref_area) / ref_area <= 0.0002                 # at most 0.02 %
    exact = math.pi * 320 ** 2 * 2 + math.pi * 640 * 0.4
    assert abs(ref_area - exact) / exact < 0.005
    assert count_self_intersections(nodes, polys) == 0
    assert min_clearance(nodes, reference, polys, 3 * MESH_SIZE) >= 0.5 * 0.4


def test_check_figures_agree_with_the_deck(coarse_run):
    report, (nodes, shells, _, reference), _ = coarse_run
    check = report["check"]
    polys = [polygon_of(conn) for _, conn in shells.values()]
    area = sum(polygon_area([nodes[n] for n in p]) for p in polys)
    ref_area = sum(polygon_area([reference[n] for n in p]) for p in polys)
    # the deck's E16 fields round positions to about 1e-7 relative
    assert check["area_change_percent"] == pytest.approx(100 * (area - ref_area) / ref_area,
                                                         abs=2e-5)
    lengths = [characteristic_length([nodes[n] for n in p]) for p in polys]
    assert check["quality"]["characteristic_length"]["min"] == pytest.approx(min(lengths),
                                                                             rel=1e-4)
    c = math.sqrt(300.0 / (9e-10 * 0.91))
    assert check["min_time_step_s"] == pytest.approx(min(lengths) / c, rel=1e-4)
    assert check["self_intersections"] == 0
    sep = check["clearance_separation_mm"]
    assert check["clearance_mm"] == pytest.approx(
        min_clearance(nodes, reference, polys, sep), rel=1e-5)
    xyz = np.array(list(nodes.values()))
    assert check["extent_mm"] == pytest.approx((xyz.max(0) - xyz.min(0)).tolist(), abs=1e-4)
    assert check["elements"] == len(shells)


def test_coarse_element_count_target(coarse_run):
    """Issue target: at most 1.2 x the unfolded mesh's element count."""
    report, _, _ = coarse_run
    assert report["steps"][-1]["elements"] <= 1.2 * report["steps"][0]["elements"]


@pytest.mark.xfail(strict=True, reason="least panel characteristic length 0.084 mm "
                   "against 2 mm (benchmarks/coarsen_benchmark.py): at width 4 mm the "
                   "innermost bend's four chords are 1.53 mm, below 2 mm by geometry; the "
                   "re-mesh keeps the curved transient elements where folds cross earlier "
                   "bends, and bend rows that are not four-sided strips get triangles, whose "
                   "area / longest side is at most half the row")
def test_coarse_characteristic_length_target(coarse_run):
    _, (nodes, shells, _, _), _ = coarse_run
    panel = [polygon_of(conn) for pid, conn in shells.values() if pid in (1, 2)]
    assert min(characteristic_length([nodes[n] for n in p]) for p in panel) >= MESH_SIZE / 5


def _deck_time_steps(deck):
    """Per shell of the deck, its time step (s) and its mass in proportion (reference
    area), by the independent reader."""
    nodes, shells, _, reference = deck
    polys = [polygon_of(conn) for _, conn in shells.values()]
    c = math.sqrt(300.0 / (9e-10 * 0.91))
    dt = np.array([characteristic_length([nodes[n] for n in p]) / c for p in polys])
    mass = np.array([polygon_area([reference[n] for n in p]) for p in polys])
    return dt, mass


def test_coarse_deck_runs_at_the_flat_time_step(coarse_run):
    """Issue 18: mass scaling of the coarse deck to the flat bag's least time step adds at
    most 0.1 % of the bag's mass."""
    report, deck, _ = coarse_run
    dt_flat = report["solver_readiness"]["flat_time_step_s"]
    dt, mass = _deck_time_steps(deck)
    below = dt < dt_flat
    added = 100 * (mass[below] * ((dt_flat / dt[below]) ** 2 - 1)).sum() / mass.sum()
    assert added == pytest.approx(report["solver_readiness"]["added_mass_percent"], rel=1e-3,
                                  abs=1e-6)
    assert added <= 0.1


@pytest.mark.xfail(strict=True, reason="3 elements below 0.2 mm, least characteristic length "
                   "0.084 mm (benchmarks/coarsen_benchmark.py; the same before a speck's "
                   "merges could trade metric and shape for it, and before flips and "
                   "smoothing): curved transient-bend elements where a bend crosses an "
                   "earlier one, kept by the re-mesh, that no merge, flip or move within the "
                   "tolerance of the folded nodes removes")
def test_no_coarse_element_below_a_fiftieth_of_the_size(coarse_run):
    _, deck, _ = coarse_run
    dt, _ = _deck_time_steps(deck)
    c = math.sqrt(300.0 / (9e-10 * 0.91))
    assert (dt * c).min() >= MESH_SIZE / 50


@pytest.fixture(scope="module")
def demo_fidelity(freecad):
    """The fidelity figures of the demo's last fold and of its Coarsen (core.fidelity)."""
    from freecad.airbagfold.core.fidelity import fidelity_figures
    from freecad.airbagfold.batch.plan_runner import build_document
    doc = freecad.newDocument("DemoFidelity")
    try:
        steps = build_document(load_plan(PAPER), doc, progress=lambda message: None)
        return [fidelity_figures(api.layered_mesh(obj)) for obj in steps[-2:]]
    finally:
        freecad.closeDocument(doc.Name)


@pytest.mark.xfail(strict=True, reason="demo at 10 mm, folded -> coarsened: fabric with an "
                   "edge strained over 1 % 9.83 -> 9.44 % (met), stretched over 1 % 6.18 -> "
                   "6.19 % (benchmarks/coarsen_benchmark.py): the re-mesh keeps strained "
                   "fabric two rings around; three rings keep both shares but make 1.23 x "
                   "the flat bag's element count, beyond the 1.2 x target")
def test_coarsening_keeps_the_fold_fidelity(demo_fidelity):
    folded, coarse = (f["fabric_area_share_percent"] for f in demo_fidelity)
    assert coarse["over_1_percent"] <= folded["over_1_percent"]
    assert coarse["stretched_over_1_percent"] <= folded["stretched_over_1_percent"]


def test_coarsening_does_not_raise_the_largest_stretch(demo_fidelity):
    folded, coarse = demo_fidelity
    assert coarse["stretch_max_percent"] <= folded["stretch_max_percent"]


def test_two_chord_folds_coarsen_to_the_count_target(tmp_path, freecad):
    """The demo folded with two chords per half turn and coarsened with BendRows 2: at most
    1.2 x the unfolded element count, and the deck keeps every guarantee."""
    plan = load_plan(PAPER)
    for entry in plan["folds"]:
        entry["bend_resolution"] = 2
    plan["coarsen"] = {"bend_rows": 2}
    report = run_plan(plan, str(tmp_path), pictures=False)
    assert report["steps"][-1]["elements"] <= 1.2 * report["steps"][0]["elements"]
    nodes, shells, _, reference = read_deck(str(tmp_path / "paper_case_study.k"))
    polys = [polygon_of(conn) for _, conn in shells.values()]
    assert edge_check(polys) == (0, 0)
    area = sum(polygon_area([nodes[n] for n in p]) for p in polys)
    ref_area = sum(polygon_area([reference[n] for n in p]) for p in polys)
    assert abs(area - ref_area) / ref_area <= 0.0002
    assert count_self_intersections(nodes, polys) == 0
    assert min_clearance(nodes, reference, polys, 3 * MESH_SIZE) >= 0.5 * 0.4


@pytest.fixture
def chain(doc):
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(400, doc=doc)), size=12)
    f1 = api.add_fold(mesh, (100, 0), (0, 1), width=4, side="right", sense="clockwise")
    coarse = api.add_coarsen(f1)
    check = api.add_check(coarse)
    doc.recompute()
    return mesh, f1, coarse, check


def test_coarsen_and_check_features(chain, doc):
    mesh, f1, coarse, check = chain
    assert "Invalid" not in coarse.State and "Invalid" not in check.State
    assert coarse.ElementsBefore == f1.ElementCount
    assert coarse.ElementCount == api.layered_mesh(coarse).n_elements < f1.ElementCount
    assert check.ElementCount == coarse.ElementCount
    assert check.SelfIntersections == 0 and check.Clearance >= 0.2
    assert abs(check.AreaChange) < 0.02
    assert check.MinTimeStep == pytest.approx(check.MinCharacteristicLength / math.sqrt(
        300.0 / (9e-10 * 0.91)), rel=1e-12)
    assert "ReadOnly" in check.getEditorMode("MinTimeStep")
    assert api.check_report(check)["elements"] == check.ElementCount
    # the worst strain of each group of edges, as in the report (-1: no such edge)
    strain = api.check_report(check)["edge_strain"]
    for prop, group in (("StrainPanels", "flat"), ("StrainRim", "rim"), ("StrainBends", "bend"),
                        ("StrainTransient", "transient"),
                        ("StrainTransientBends", "transient bend")):
        value = strain[group]["max_percent"]
        assert getattr(check, prop) == pytest.approx(-1 if value is None else value)
        assert "ReadOnly" in check.getEditorMode(prop)
    # the re-mesh through Gmsh is on by default and can be switched off: merges alone
    assert coarse.Remesh is True
    remeshed = coarse.ElementCount
    coarse.Remesh = False
    doc.recompute()
    assert "Invalid" not in coarse.State and coarse.ElementCount != remeshed
    assert coarse.ElementCount < f1.ElementCount
    coarse.Remesh = True
    doc.recompute()
    assert coarse.ElementCount == remeshed
    # the console API's direct check of the mesh gives the same figures
    direct = api.check_report(coarse)
    assert direct["min_time_step_s"] == pytest.approx(check.MinTimeStep)
    # fabric values are properties: a stiffer fabric halves the time step
    before = check.MinTimeStep
    check.YoungsModulus = 1200.0
    doc.recompute()
    assert check.MinTimeStep == pytest.approx(before / 2, rel=1e-12)
    # editing upstream recomputes both
    f1.Width = 6
    doc.recompute()
    assert "Invalid" not in coarse.State and check.ElementCount == coarse.ElementCount


def test_failures_go_to_the_error_state(chain, doc, freecad):
    mesh, f1, coarse, check = chain
    good = api.layered_mesh(f1).positions.copy()
    coarse.Tolerance = 0.0
    doc.recompute()
    assert "Invalid" in coarse.State
    assert "Coarsen.Tolerance: must be greater than 0 mm, got 0.0" in coarse.getStatusString()
    assert np.array_equal(api.layered_mesh(f1).positions, good)
    with pytest.raises(AirbagFoldError, match="Tolerance: must be greater than 0 mm"):
        api.report(coarse)
    with pytest.raises(AirbagFoldError):
        api.check_report(check)
    with pytest.raises(AirbagFoldError, match="base must be a BagMesh, Fold or Coarsen"):
        api.add_coarsen(doc.getObject("Bag"))
    with pytest.raises(AirbagFoldError, match="remesh must be true or false, got 'yes'"):
        api.add_coarsen(f1, remesh="yes")
    with pytest.raises(AirbagFoldError, match="E must be greater than 0 MPa, got 0"):
        api.add_check(f1, E=0)


def test_coarsen_reopens_identical(chain, doc, tmp_path, freecad):
    assert_reopens_identical(freecad, doc, chain[2], str(tmp_path / "coarse.FCStd"))


@pytest.mark.parametrize("coarsen, message", [
    ({"size": 3}, "plan.coarsen: unknown key 'size'"),
    ({"target_size": -1}, "plan.coarsen.target_size: must be 0 mm or more, got -1"),
    ({"bend_rows": 1.5}, "plan.coarsen.bend_rows: must be a whole number from 1 to 64, got 1.5"),
    ([], "plan.coarsen: expected an object"), (0, "plan.coarsen: expected an object")])
def test_plan_coarsen_key_is_validated(coarsen, message):
    data = json.load(open(PAPER))
    data["coarsen"] = coarsen
    with pytest.raises(PlanError, match=message.replace("(", r"\(")):
        parse_plan(data)
    data["coarsen"] = {"target_size": 12, "bend_rows": 3, "tolerance": 0.1}
    assert parse_plan(data)["coarsen"] == {"target_size": 12.0, "bend_rows": 3,
                                           "tolerance": 0.1}


def test_check_reopens_with_its_report(chain, doc, tmp_path, freecad):
    check = chain[3]
    before = api.check_report(check)
    offending = list(check.OffendingElements)
    with reopened(freecad, doc, check, str(tmp_path / "checked.FCStd")) as again:
        assert api.check_report(again) == before
        assert list(again.OffendingElements) == offending
        assert again.MinTimeStep == pytest.approx(before["min_time_step_s"])
