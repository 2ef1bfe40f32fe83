"""Fold fidelity on the demo's deck (issue 17's figures; coarsened, as plans end by default), judged by tests/independent_fidelity.py
on the written LS-DYNA deck; the product's own report.json and Check give the same figures.
Targets not met yet are strict expected failures with the measured figure."""
import json
import os

import pytest

from conftest import REPO
from freecad.airbagfold import api
from freecad.airbagfold.batch.plan_runner import run_plan
from independent import read_deck
from independent_fidelity import deck_fidelity


@pytest.fixture(scope="module")
def demo(freecad, tmp_path_factory):
    out = tmp_path_factory.mktemp("demo")
    report = run_plan(os.path.join(REPO, "examples", "paper_case_study.json"), str(out),
                      pictures=False)
    return report, deck_fidelity(read_deck(str(out / "paper_case_study.k")))


@pytest.fixture(scope="module")
def demo_fine(freecad, tmp_path_factory):
    """The demo's plan at 4.4 mm (38,504 elements), judged on its deck."""
    with open(os.path.join(REPO, "examples", "paper_case_study.json")) as plan_file:
        plan = json.load(plan_file)
    plan["name"], plan["mesh"]["size"] = "paper_case_study_fine", 4.4
    out = tmp_path_factory.mktemp("demo_fine")
    path = out / "plan.json"
    path.write_text(json.dumps(plan))
    report = run_plan(str(path), str(out / "out"), pictures=False)
    return report, deck_fidelity(read_deck(str(out / "out" / "paper_case_study_fine.k")))


def test_at_4_4_mm_most_fabric_strained_under_1_percent(demo_fine):
    """The issue's targets hold at 4.4 mm too where they hold at 10 mm: the tension-free
    attempt's soft hold where its firm one penetrates at a flap tip (20.4 % before it)."""
    report, deck = demo_fine
    assert abs(report["area_change_percent"]) <= 0.05
    assert deck["share_over_1"] <= 15.0


def test_the_report_gives_the_figures_the_deck_gives(demo):
    report, deck = demo
    mine = report["fidelity"]
    shares = mine["fabric_area_share_percent"]
    pairs = [(mine["stretch_max_percent"], deck["stretch_max"]),
             (mine["abs_p99_percent"], deck["abs_p99"]),
             (shares["over_1_percent"], deck["share_over_1"]),
             (shares["over_5_percent"], deck["share_over_5"]),
             (shares["stretched_over_1_percent"], deck["stretched_share_over_1"]),
             (mine["element_area_change_p99_percent"], deck["area_change_p99"])]
    for ours, theirs in pairs:               # the deck's fields round to ~1e-7 mm
        assert ours == pytest.approx(theirs, abs=0.02), pairs
    kinds = mine["by_kind"]
    assert all(k["compression_max_percent"] <= 0 <= k["stretch_max_percent"]
               for k in kinds.values())
    assert max(k["stretch_max_percent"] for k in kinds.values()) == pytest.approx(
        mine["stretch_max_percent"])


def test_the_demo_keeps_its_total_area(demo):
    report, _ = demo
    assert abs(report["area_change_percent"]) <= 0.05


def _target(figure, limit, measured):
    return pytest.mark.xfail(strict=True, reason=f"issue 17: {figure} <= {limit}; the demo's "
                             f"deck (coarsened; PyPI Gmsh mesh) measures {measured}")


@_target("fabric with an edge |e| > 5 %", "1 % of the area", "6.9 %")
def test_little_fabric_strained_over_5_percent(demo):
    assert demo[1]["share_over_5"] <= 1.0


def test_most_fabric_strained_under_1_percent(demo):
    """The area correction stretches the folded flats uniformly where that strains less
    fabric than the least-shear correction (17.6 % before it, 9.5 % with it)."""
    assert demo[1]["share_over_1"] <= 15.0


@_target("largest stretch anywhere", "30 %", "128.5 % (a transient patch at a flap tip)")
def test_no_edge_stretched_over_30_percent(demo):
    assert demo[1]["stretch_max"] <= 30.0


def test_earlier_bends_crossed_by_a_new_one_stretched_at_most_30_percent(demo):
    """Where a new bend crosses an earlier one (transient bends), the fabric may stretch up
    to 30 %: the tension-free attempt holds the crossed U on its outermost layer's rate."""
    assert demo[0]["fidelity"]["by_kind"]["transient bend"]["stretch_max_percent"] <= 30.0


@_target("largest stretch outside transient bends", "10 %", "128.5 % (a transient patch at a flap tip)")
def test_no_edge_but_transient_bends_stretched_over_10_percent(demo):
    kinds = demo[0]["fidelity"]["by_kind"]
    assert max(v["stretch_max_percent"] for k, v in kinds.items()
               if k != "transient bend") <= 10.0


@_target("stretch of the rim part's edges", "10 %", "42.5 %")
def test_rim_stretched_at_most_10_percent(demo):
    assert demo[1]["rim_stretch_max"] <= 10.0


@_target("99th percentile of |e| over all edges", "5 %", "31.9 %")
def test_strain_p99_at_most_5_percent(demo):
    assert demo[1]["abs_p99"] <= 5.0


def test_check_shows_the_fidelity_figures(doc):
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(300, doc=doc)), size=15)
    fold = api.add_fold(mesh, (60, 0), (0, 1), width=4, side="right", sense="clockwise")
    check = api.add_check(fold)
    doc.recompute()
    figures = api.report(fold)["fidelity"]
    shares = figures["fabric_area_share_percent"]
    assert check.MaxStretch == pytest.approx(figures["stretch_max_percent"])
    assert check.StrainP99 == pytest.approx(figures["abs_p99_percent"])
    assert check.StrainedShare1 == pytest.approx(shares["over_1_percent"])
    assert check.StrainedShare5 == pytest.approx(shares["over_5_percent"])
    assert check.StretchedShare1 == pytest.approx(shares["stretched_over_1_percent"])
    assert 0 < check.StrainedShare1 < 100 and check.MaxStretch > 0
    ready = api.solver_readiness(fold)
    assert check.FlatTimeStep == pytest.approx(ready["flat_time_step_s"]) and \
        check.FlatTimeStep > 0
    assert check.ElementsBelowFlatTimeStep == ready["elements_below_flat"]
    assert check.AddedMass == pytest.approx(ready["added_mass_percent"])


HINT_SCRIPT = '''
import FreeCAD
from freecad.airbagfold import api
doc = FreeCAD.newDocument("Hint")
last = api.add_bag_mesh(api.add_bag(api.disc_outline(640, doc=doc)), size=10)
for p, d, side, sense in (((160, 0), (0, 1), "right", "clockwise"),
                          ((-160, 0), (0, 1), "left", "anticlockwise"),
                          ((0, 160), (1, 0), "left", "anticlockwise"),
                          ((0, -160), (1, 0), "right", "clockwise")):
    last = api.add_fold(last, p, d, width=4, side=side, sense=sense, name="Demo")
check = api.add_check(last, name="FoldedCheck")
check2 = api.add_check(api.add_coarsen(last), name="CoarseCheck")
doc.recompute()
print("ADDED", check.AddedMass, check2.AddedMass)
'''


def test_the_check_names_the_coarsen_where_it_would_help(tmp_path):
    """In FreeCAD itself (freecadcmd, its console output): the Check of the un-coarsened
    demo warns that mass scaling would add 0.215 % and that a Coarsen would help; the
    Check of the coarsened one is within the limit and says nothing of it."""
    import subprocess
    script = tmp_path / "hint.py"
    script.write_text(HINT_SCRIPT)
    result = subprocess.run(["freecadcmd", str(script)], capture_output=True, text=True,
                            timeout=300, cwd=tmp_path)
    text = result.stdout + result.stderr
    added = [line for line in text.splitlines() if "ADDED" in line]
    assert added, text[-2000:]
    folded, coarse = (float(v) for v in added[0].split("ADDED", 1)[1].split())
    assert folded > 0.1 >= coarse
    assert ("FoldedCheck: mass scaling to the flat bag's time step" in text and
            "a Coarsen after Demo003 removes most of the short elements" in text), text[-2000:]
    assert "CoarseCheck: mass scaling" not in text


def test_bad_values_of_the_new_calls_are_named_and_change_nothing(doc):
    bag = api.add_bag(api.disc_outline(300, doc=doc))
    before = [o.Name for o in doc.Objects]
    with pytest.raises(api.AirbagFoldError, match="max_elements must be a whole number >= 0, "
                                                  "got -1"):
        api.add_bag_mesh(bag, size=15, max_elements=-1)
    assert [o.Name for o in doc.Objects] == before
    mesh = api.add_bag_mesh(bag, size=15)
    doc.recompute()
    with pytest.raises(api.AirbagFoldError, match="pressure must be greater than 0 MPa, got 0"):
        api.inflated_volume(mesh, pressure=0)
    with pytest.raises(api.AirbagFoldError, match="no BagMesh or ImportedBag upstream"):
        api.flat_bag(bag)
