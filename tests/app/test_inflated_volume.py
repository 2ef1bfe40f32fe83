"""The paper's inflated-volume measure where a user meets it: a plan's "inflated_volume" (in
report.json and the paper table, with its progress) and the Check's MeasureInflation (its
properties and error state). The solver itself: tests/core/test_inflation.py."""
import json

import pytest

from freecad.airbagfold import api
from freecad.airbagfold.batch.plan import PlanError, parse_plan
from test_cli import run_cli, write_plan

FOLD = {"point": [160, 0], "direction": [0, 1], "width": 4, "side": "right",
        "sense": "clockwise"}
PLAN = {"name": "inflated", "bag": {"outline": {"disc": {"diameter": 640}}, "gap": 0.4},
        "mesh": {"size": 40}, "folds": [FOLD], "inflated_volume": True}


def test_a_plan_reports_the_inflated_volume_and_the_paper_table_prints_it(tmp_path):
    out = tmp_path / "out"
    result = run_cli(["run", write_plan(tmp_path, PLAN), "--out", str(out), "--no-pictures"],
                     tmp_path)
    assert result.returncode == 0, result.stderr
    # the long solve shows its progress
    assert "inflating the bag" in result.stderr and "Newton step 5, residual" in result.stderr
    measured = json.loads((out / "report.json").read_text())["inflated_volume"]
    assert measured["converged"] and max(measured["residuals"]) <= measured["tolerance"]
    assert measured["pressure_MPa"] == 0.0225
    # one fold of 640 mm disc, area kept: the folded fabric holds about the same volume
    assert 40 < measured["reference_litres"] < 60
    assert measured["ratio"] == pytest.approx(measured["folded_litres"]
                                              / measured["reference_litres"])
    assert 0.98 < measured["ratio"] < 1.02
    table = run_cli(["paper-table", str(out / "report.json")], tmp_path)
    assert table.returncode == 0, table.stderr
    section = table.stdout.split("\ninflated volume", 1)[1].splitlines()
    ours = next(line for line in section if line.startswith("Airbag Fold (this run)"))
    assert [float(v) for v in ours.split()[-3:]] == pytest.approx(
        [measured["reference_litres"], measured["folded_litres"], measured["ratio"]],
        abs=6e-3)
    assert "48.80         48.10      0.9857" in table.stdout       # the paper's folder
    assert "converged)" in table.stdout


def test_without_the_key_a_plan_does_not_inflate(tmp_path):
    plan = dict(PLAN, folds=[], name="plain")
    del plan["inflated_volume"]
    result = run_cli(["run", write_plan(tmp_path, plan), "--out", str(tmp_path / "out"),
                      "--no-pictures"], tmp_path)
    assert result.returncode == 0, result.stderr
    assert "inflating" not in result.stderr
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert "inflated_volume" not in report
    table = run_cli(["paper-table", str(tmp_path / "out" / "report.json")], tmp_path)
    assert table.stdout.count("Airbag Fold (this run)") == 1      # the area row only


@pytest.mark.parametrize("value, message", [
    (1, "plan.inflated_volume: expected true, false or an object, got 1"),
    ({"pressure": 0}, "plan.inflated_volume.pressure: must be greater than 0 MPa, got 0"),
    ({"presure": 0.02}, "plan.inflated_volume: unknown key 'presure' (allowed: pressure)"),
])
def test_bad_inflated_volume_keys_are_named(value, message):
    with pytest.raises(PlanError) as caught:
        parse_plan(dict(PLAN, inflated_volume=value))
    assert message in str(caught.value)


def test_the_plan_key_takes_a_pressure():
    assert parse_plan(dict(PLAN, inflated_volume={"pressure": 0.01}))["inflated_volume"] == \
        {"pressure": 0.01}
    assert parse_plan(dict(PLAN, inflated_volume=False))["inflated_volume"] is None


@pytest.fixture
def folded(doc):
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(640, doc=doc), gap=0.4), size=40)
    return api.add_fold(mesh, (160, 0), (0, 1), width=4, side="right", sense="clockwise")


def test_the_check_measures_the_inflated_volume_when_asked(doc, folded):
    plain = api.add_check(folded)
    check = api.add_check(folded, measure_inflation=True, name="Inflated")
    doc.recompute()
    assert plain.InflatedVolumeRatio == -1 and plain.InflatedVolume == -1
    assert "inflated_volume" not in api.check_report(plain)
    # the same mesh, the same solves: the figures of api.inflated_volume exactly
    measured = api.inflated_volume(folded)
    assert check.MeasureInflation and check.InflationPressure == 0.0225
    assert check.InflatedVolume == pytest.approx(measured["folded_litres"], rel=1e-12)
    assert check.InflatedVolumeReference == pytest.approx(measured["reference_litres"],
                                                          rel=1e-12)
    assert check.InflatedVolumeRatio == pytest.approx(measured["ratio"], rel=1e-12)
    assert check.InflationResidual == pytest.approx(max(measured["residuals"]))
    assert 0 < check.InflationResidual <= measured["tolerance"]
    assert api.check_report(check)["inflated_volume"]["steps"] == measured["steps"]
    # a lower pressure inflates the same fabric less
    check.InflationPressure = 0.005
    doc.recompute()
    assert check.InflatedVolumeReference < measured["reference_litres"]


def test_a_bad_inflation_pressure_puts_the_check_in_error(doc, folded):
    check = api.add_check(folded, measure_inflation=True)
    doc.recompute()
    check.InflationPressure = -1.0
    doc.recompute()
    message = api.error_of(check)
    assert message and "Check.InflationPressure: must be greater than 0 MPa, got -1" in message
    assert api.error_of(folded) is None
    count = len(doc.Objects)
    with pytest.raises(api.AirbagFoldError, match="must be greater than 0 MPa"):
        api.add_check(folded, measure_inflation=True, pressure=0)
    with pytest.raises(api.AirbagFoldError, match="measure_inflation must be true or false"):
        api.add_check(folded, measure_inflation="yes")
    assert len(doc.Objects) == count            # nothing made of a refused value

