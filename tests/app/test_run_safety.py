"""Plan runs a user can trust with their folder and their machine: real runs of
./airbagfold, real signals, the process table and the output folder looked at after."""
import json
import os
import re
import shutil
import signal
import subprocess
import tempfile
import time
from pathlib import Path

import pytest

from conftest import REPO
from test_cli import run_cli, write_plan

NOBODY = 65534
# Gmsh needs some seconds on this (a 640 mm disc at 2 mm): long enough to be caught at it.
SLOW = {"name": "slow", "bag": {"outline": {"disc": {"diameter": 640}}}, "mesh": {"size": 2}}
QUICK = {"name": "quick", "bag": {"outline": {"disc": {"diameter": 200}}}, "mesh": {"size": 20}}
FOLD = {"point": [40, 0], "direction": [0, 1], "width": 4, "side": "right",
        "sense": "clockwise"}


def start_cli(args, tmp_path):
    env = {"PATH": "/usr/local/bin:/usr/bin:/bin", "HOME": os.environ["HOME"],
           "LANG": "C.UTF-8"}
    log = open(tmp_path / f"run-{time.monotonic_ns()}.log", "w+")
    proc = subprocess.Popen([os.path.join(REPO, "airbagfold")] + args, cwd=tmp_path, env=env,
                            stdout=log, stderr=subprocess.STDOUT)
    proc.log = log
    return proc


def text_of(proc):
    proc.log.seek(0)
    return proc.log.read()


def descendants(pid):
    """Process ids of every living descendant of `pid` (from /proc)."""
    parents = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as handle:
                    fields = handle.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if fields[0] != "Z":
                parents[int(entry)] = int(fields[1])
    found, frontier = set(), {pid}
    while frontier:
        frontier = {p for p, parent in parents.items() if parent in frontier} - found
        found |= frontier
    return found


def alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as handle:
            return handle.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def gmsh_children(pid):
    """Descendants of `pid` that are Gmsh runs (the system binary or PyPI's through Python)."""
    out = []
    for child in descendants(pid):
        try:
            with open(f"/proc/{child}/cmdline", "rb") as handle:
                argv = handle.read().decode(errors="replace").split("\0")
        except OSError:
            continue
        if os.path.basename(argv[0]) == "gmsh" or any("import sys, gmsh" in a for a in argv):
            out.append(child)
    return out


def wait_for(condition, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(0.05)
    pytest.fail(f"timed out after {timeout} s waiting for {what}")


def start_meshing(tmp_path, out):
    proc = start_cli(["run", write_plan(tmp_path, SLOW), "--out", str(out)], tmp_path)
    gmsh = wait_for(lambda: gmsh_children(proc.pid) or (proc.poll() is not None and ["done"]),
                    120, "the run to start Gmsh")
    assert proc.poll() is None, text_of(proc)
    return proc, gmsh


@pytest.mark.parametrize("sig, code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_ends_gmsh_with_the_run_and_leaves_nothing(tmp_path, sig, code):
    out = tmp_path / "out"
    proc, gmsh = start_meshing(tmp_path, out)
    proc.send_signal(sig)
    assert proc.wait(timeout=60) == code, text_of(proc)
    text = text_of(proc)
    assert "Traceback" not in text, text
    assert re.search(rf"interrupted by {sig.name}; the run's unfinished results were removed",
                     text), text
    wait_for(lambda: not any(alive(p) for p in gmsh), 10, "Gmsh to end with the run")
    assert os.listdir(out) == []                 # no staging folder, no partial file


def test_a_killed_run_leaves_no_gmsh_and_the_next_run_clears_its_staging(tmp_path):
    out = tmp_path / "out"
    proc, gmsh = start_meshing(tmp_path, out)
    assert [p for p in os.listdir(out) if p.startswith(".slow.")]    # staging while it runs
    proc.kill()
    proc.wait(timeout=30)
    wait_for(lambda: not any(alive(p) for p in gmsh), 10, "Gmsh to die with its parent")
    assert os.listdir(out) == [".slow.staging"]    # what SIGKILL leaves: nobody to clean up
    result = run_cli(["run", write_plan(tmp_path, QUICK), "--out", str(out), "--no-pictures"],
                     tmp_path)
    assert result.returncode == 0, result.stderr
    assert sorted(os.listdir(out)) == ["quick.FCStd", "quick.k", "report.json"]


def test_a_second_run_into_a_busy_folder_is_refused(tmp_path):
    out = tmp_path / "out"
    proc, _ = start_meshing(tmp_path, out)
    try:
        started = time.monotonic()
        second = run_cli(["run", write_plan(tmp_path, QUICK), "--out", str(out)], tmp_path)
        assert second.returncode == 1
        assert f"is in use by another airbagfold run (process {proc.pid})" in second.stderr
        assert "meshing" not in second.stderr and time.monotonic() - started < 30
        assert proc.poll() is None
    finally:
        proc.terminate()
        proc.wait(timeout=60)


def test_a_read_only_output_folder_fails_before_any_work(tmp_path):
    base = Path(tempfile.mkdtemp(prefix="airbagfold-readonly-"))
    try:
        out = base / "out"
        out.mkdir()
        plan = base / "plan.json"
        plan.write_text(json.dumps(QUICK))
        home = base / "home"
        home.mkdir()
        command = [os.path.join(REPO, "airbagfold"), "run", str(plan), "--out", str(out)]
        if os.geteuid() == 0:                    # root writes anywhere: run as a user
            os.chown(home, NOBODY, NOBODY)
            command = ["setpriv", f"--reuid={NOBODY}", f"--regid={NOBODY}",
                       "--clear-groups"] + command
        out.chmod(0o555)
        base.chmod(0o755)
        result = subprocess.run(command, capture_output=True, text=True, timeout=120,
                                env={"PATH": "/usr/bin:/bin", "HOME": str(home),
                                     "LANG": "C.UTF-8"}, cwd=base)
        assert result.returncode == 1, result.stderr
        assert f"output folder '{out}' is not writable: Permission denied" in result.stderr
        assert "meshing" not in result.stderr and "Traceback" not in result.stderr
        assert os.listdir(out) == []
    finally:
        (base / "out").chmod(0o755)
        shutil.rmtree(base, ignore_errors=True)


def test_a_rerun_with_fewer_steps_leaves_only_its_own_results(tmp_path):
    out = tmp_path / "out"
    other = out / "notes.txt"                     # the user's file: not the plan's
    out.mkdir()
    other.write_text("mine")
    two = {**QUICK, "folds": [FOLD, {**FOLD, "point": [-40, 0], "side": "left",
                                     "sense": "anticlockwise"}], "export": ["k", "inp"],
           "coarsen": False}
    assert run_cli(["run", write_plan(tmp_path, two), "--out", str(out)],
                   tmp_path).returncode == 0
    assert "quick_step2.png" in os.listdir(out) and "quick.inp" in os.listdir(out)
    shutil.copytree(out, tmp_path / "first")
    one = {**QUICK, "folds": [FOLD], "coarsen": False}
    result = run_cli(["run", write_plan(tmp_path, one), "--out", str(out)], tmp_path)
    assert result.returncode == 0, result.stderr
    assert "quick_step2_strain.png" in os.listdir(tmp_path / "first")
    assert sorted(os.listdir(out)) == ["notes.txt", "quick.FCStd", "quick.k", "quick_step0.png",
                                       "quick_step1.png", "quick_step1_strain.png",
                                       "report.json"]
    assert other.read_text() == "mine"


def test_a_dead_runs_complete_set_is_finished_not_mixed(tmp_path):
    """A run killed while moving its results in (its set complete, its manifest written)
    leaves a mix of old and new files; the next run into the folder finishes the move."""
    from freecad.airbagfold.batch.output_folder import OutputFolder, plan_results
    out = tmp_path / "out"
    out.mkdir()
    for name in ("quick.k", "quick_step3.png", "report.json"):
        (out / name).write_text("old")
    owns = plan_results("quick", ["k"])
    folder = OutputFolder(str(out), "quick", owns)
    with folder:
        for name in ("quick.k", "report.json"):
            (out / ".quick.staging" / name).write_text("new")
        # what commit() does up to the moves, then the first move alone: the "kill"
        manifest = {"files": ["quick.k", "report.json"], "owned": ["quick_step3.png"]}
        (out / ".quick.staging" / "COMMIT").write_text(json.dumps(manifest))
        os.replace(out / ".quick.staging" / "quick.k", out / "quick.k")
        staged = sorted(os.listdir(out / ".quick.staging"))
        # the folder's lock dies with the run: copy the state aside as a dead run leaves it
        shutil.copytree(out / ".quick.staging", tmp_path / "dead")
    assert staged == ["COMMIT", "RUN", "report.json"]
    shutil.copytree(tmp_path / "dead", out / ".quick.staging")
    assert (out / "report.json").read_text() == "old"      # the mix a kill leaves
    with OutputFolder(str(out), "other", plan_results("other", ["k"])):
        pass
    assert sorted(os.listdir(out)) == ["quick.k", "report.json"]
    assert all((out / n).read_text() == "new" for n in os.listdir(out))
