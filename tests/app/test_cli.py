"""The command line as a user runs it: ./airbagfold run PLAN --out DIR."""
import json
import os
import re
import stat
import subprocess

import pytest

from conftest import REPO


def run_cli(args, tmp_path, timeout=300):
    """Run ./airbagfold with a PATH whose first python3 is a decoy that always fails."""
    decoy = tmp_path / "decoy-bin"
    decoy.mkdir(exist_ok=True)
    for name in ("python3", "python"):
        script = decoy / name
        script.write_text("#!/bin/sh\necho decoy python used >&2\nexit 97\n")
        script.chmod(script.stat().st_mode | stat.S_IEXEC)
    env = {"PATH": f"{decoy}:/usr/local/bin:/usr/bin:/bin", "HOME": os.environ["HOME"],
           "LANG": "C.UTF-8"}
    return subprocess.run([os.path.join(REPO, "airbagfold")] + args, cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=timeout)


def test_demo_plan_runs_and_writes_the_three_files(tmp_path):
    out = tmp_path / "out"
    result = run_cli(["run", os.path.join(REPO, "examples", "seed_disc.json"), "--out",
                      str(out)], tmp_path)
    assert result.returncode == 0, result.stderr
    assert "decoy" not in result.stderr
    assert sorted(os.listdir(out)) == ["report.json", "seed_disc.FCStd", "seed_disc.k",
                                       "seed_disc_step0.png"]
    report = json.loads((out / "report.json").read_text())
    assert report["closed"] and report["nodes"] > 5000
    assert "meshing the bag" in result.stderr          # progress is shown, step by step
    assert re.search(r"step 1 of 1, BagMesh: \d+ elements in [\d.]+ s", result.stderr)


def test_a_coarsen_step_shows_its_stages(tmp_path):
    """A Coarsen step (long at production size) tells a plan run what it is doing."""
    plan = {**BASE, "name": "coarse", "coarsen": {},
            "folds": [{"point": [60, 0], "direction": [0, 1], "width": 4, "side": "right",
                       "sense": "clockwise"}]}
    result = run_cli(["run", write_plan(tmp_path, plan), "--out", str(tmp_path / "out"),
                      "--no-pictures"], tmp_path)
    assert result.returncode == 0, result.stderr
    text = result.stdout + result.stderr
    for stage in (r"Coarsen: re-meshing \d+ refined facets through Gmsh, pass 1 \(0%\)",
                  r"Coarsen: merging nodes, round 1 of \d+", r"Coarsen: searching \d+ elements "
                  r"for self-intersections", r"Coarsen: coarsened \d+ to \d+ elements \(100%\)"):
        assert re.search(stage, text), (stage, text[-3000:])


def write_plan(tmp_path, plan):
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(plan))
    return str(path)


BASE = {"name": "bad", "bag": {"outline": {"disc": {"diameter": 300}}}, "mesh": {"size": 10}}


@pytest.mark.parametrize("change, message", [
    ({"meshing": {}}, "plan: unknown key 'meshing'"),
    ({"mesh": {"size": -5}}, "plan.mesh.size: must be greater than 0 mm, got -5"),
    ({"mesh": {"size": 400}}, "ElementSize 400 mm is larger than the bag (300 mm across)"),
    ({"mesh": {"size": 0.1}}, "BagMesh: ElementSize 0.1 mm gives about 16,"),
    ({"mesh": {"size": 0.1}}, "elements, above the limit of 2,000,000 (raise ElementLimit, "
                              "or the plan's mesh.max_elements"),
    ({"mesh": {"size": 10, "max_elements": 500}},
     "ElementSize 10 mm gives about 1,73"),
    ({"mesh": {"size": 10, "max_elements": -1}},
     "plan.mesh.max_elements: must be a whole number >= 0, got -1"),
    ({"bag": {"outline": {"disc": {"diameter": 300}}, "gap": 1e6}},
     "Bag: Gap 1e+06 mm is too large for the bag: at most 5 % of its smaller extent (300 mm), "
     "15 mm"),
    ({"bag": {"outline": {"disc": {"diameter": 1e12}}}},
     "a disc of diameter 1e+12 mm is 1e+12 mm across; an airbag outline is at most 10000 mm "
     "across"),
    ({"bag": {"outline": {"polygon": {"points": [[0, 0], [100, 0], [100, 0], [100, 80],
                                                 [0, 80]]}}}},
     "the polygon outline repeats a point: point 2 (100.0, 0.0) is point 1 (100.0, 0.0)"),
    ({"bag": {"outline": {"sketch": {"file": "missing.FCStd"}}}},
     "file 'missing.FCStd' not found"),
    ({"folds": [{"point": [500, 0], "direction": [0, 1], "width": 4, "side": "right",
                 "sense": "clockwise"}]}, "Fold001: the fold line leaves nothing to move"),
    ({"folds": [{"point": [0, 0], "direction": [0, 1], "width": 0.1, "side": "right",
                 "sense": "clockwise"}]}, "fold width 0.1 mm is below the clearance 0.2 mm"),
])
def test_bad_plans_exit_non_zero_and_leave_no_output(tmp_path, change, message):
    out = tmp_path / "out"
    result = run_cli(["run", write_plan(tmp_path, {**BASE, **change}), "--out", str(out)],
                     tmp_path)
    assert result.returncode == 1
    assert message in result.stderr
    assert not out.exists() or os.listdir(out) == []


def test_missing_plan_file_and_usage_errors(tmp_path):
    result = run_cli(["run", "nowhere.json", "--out", "o"], tmp_path)
    assert result.returncode == 1 and "plan file 'nowhere.json' not found" in result.stderr
    result = run_cli(["run", "nowhere.json"], tmp_path)
    assert result.returncode == 2 and "--out" in result.stderr


def test_existing_good_outputs_survive_a_failed_run(tmp_path):
    out = tmp_path / "out"
    good = {**BASE, "name": "bag"}
    assert run_cli(["run", write_plan(tmp_path, good), "--out", str(out)],
                   tmp_path).returncode == 0
    before = {name: (out / name).read_bytes() for name in os.listdir(out)}
    failing = {**good, "mesh": {"size": 1000}}
    assert run_cli(["run", write_plan(tmp_path, failing), "--out", str(out)],
                   tmp_path).returncode == 1
    assert {name: (out / name).read_bytes() for name in os.listdir(out)} == before


def test_freecad_unit_test_registration_runs_in_freecadcmd(tmp_path):
    """FreeCAD's own test runner finds the workbench's self-test through Init.py."""
    result = subprocess.run(["freecadcmd", "-t", "freecad.airbagfold.selftest"],
                            capture_output=True, text=True, timeout=300, cwd=tmp_path)
    text = result.stdout + result.stderr
    assert "Ran 2 tests" in text and "\nOK" in text, text[-2000:]      # the two cases


def test_paper_table_prints_the_comparison_and_refuses_bad_reports(tmp_path):
    report = {"steps": [{"label": "BagMesh", "area_mm2": 644000.0, "area_change_percent": 0.0,
                         "layers": 2, "extent_mm": [640, 640, 0.4]},
                        {"label": "Fold001", "area_mm2": 643900.0,
                         "area_change_percent": -0.0155, "layers": 4,
                         "extent_mm": [480, 640, 4.8]}]}
    good = tmp_path / "report.json"
    good.write_text(json.dumps(report))
    result = run_cli(["paper-table", str(good)], tmp_path)
    assert result.returncode == 0, result.stderr
    assert "Chawla et al. (paper)         0.638740      0.637995     -0.1166" in result.stdout
    assert "Airbag Fold (this run)        0.644000      0.643900     -0.0155" in result.stdout
    bad = tmp_path / "bad.json"
    bad.write_text('{"steps": ')
    result = run_cli(["paper-table", str(bad)], tmp_path)
    assert result.returncode == 1 and "cannot read" in result.stderr


@pytest.mark.parametrize("gmsh", ["pypi", "system"])
def test_the_same_plan_gives_byte_identical_decks(tmp_path, gmsh):
    """The demo plan run twice on this machine writes the same deck, byte for byte, with
    either Gmsh (one thread each; the seeds are Gmsh's fixed defaults)."""
    decks = []
    for k in range(2):
        out = tmp_path / f"out{k}"
        result = run_cli(["run", os.path.join(REPO, "examples", "paper_case_study.json"),
                          "--out", str(out), "--no-pictures", "--gmsh", gmsh], tmp_path)
        assert result.returncode == 0, result.stderr
        decks.append((out / "paper_case_study.k").read_bytes())
    assert decks[0] == decks[1]


def test_quality_limits_warn_and_strict_fails(tmp_path):
    """A result beyond a quality limit is written, with a warning per limit (what, how much,
    where) on the console and in report.json; --strict makes the run fail; a flat bag is
    within every limit."""
    out = tmp_path / "folded"
    result = run_cli(["run", os.path.join(REPO, "examples", "paper_case_study.json"),
                      "--out", str(out), "--no-pictures", "--strict"], tmp_path)
    assert result.returncode == 3, result.stderr
    assert re.search(r"warning: transient fabric stretched by [\d.]+ % \(limit 10 %\) at "
                     r"\(-?[\d.]+, -?[\d.]+, -?[\d.]+\) mm", result.stderr), result.stderr
    assert "quality limits exceeded (see the warnings above and report.json); failing " \
           "(--strict)" in result.stderr
    report = json.loads((out / "report.json").read_text())
    limits = {w["limit"] for w in report["warnings"]}
    assert {"strain_percent.transient", "strain_percent.transient bend"} <= limits
    assert all(abs(w["value"]) > abs(w["allowed"]) for w in report["warnings"])
    assert (out / "paper_case_study.k").is_file()
    flat = tmp_path / "flat"
    result = run_cli(["run", os.path.join(REPO, "examples", "seed_disc.json"), "--out",
                      str(flat), "--no-pictures", "--strict"], tmp_path)
    assert result.returncode == 0, result.stderr
    assert "warning" not in result.stderr
    assert json.loads((flat / "report.json").read_text())["warnings"] == []


def test_an_unknown_gmsh_is_named(tmp_path):
    result = run_cli(["run", write_plan(tmp_path, {**BASE, "name": "g"}), "--out",
                      str(tmp_path / "out"), "--gmsh", "newest"], tmp_path)
    assert result.returncode == 1
    assert "unknown Gmsh 'newest': choose one of pypi, system" in result.stderr
