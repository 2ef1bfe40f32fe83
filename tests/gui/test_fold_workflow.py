"""The fold workflow in the real FreeCAD GUI (under Xvfb): Fold command and task panel,
fold lines from a sketch, picked points and typed values, live preview, Cancel, editing the
first fold, undo / redo, delete, save / reopen node for node, and a document whose fold
fails. fold_workflow_session.py does the work inside FreeCAD; this test judges the result
file and the screenshots it leaves in tests/artifacts/gui/fold_workflow/."""
import pytest

from freecad_gui import ARTIFACTS, assert_all_checks_passed, run_session, session_log

OUT = ARTIFACTS / "gui" / "fold_workflow"
TIMEOUT = 300  # s; a run takes about 30 s on two shared cores
STEPS = ["gui_01_meshed", "gui_02_fold1_panel", "gui_03_fold2_picked", "gui_04_fold3_panel",
         "gui_05_three_folds", "gui_06_edit_first_fold", "gui_07_undo", "gui_08_redo",
         "gui_09_reopened", "gui_10_failing_fold", "gui_11_failing_fold_panel"]


@pytest.fixture(scope="module")
def session():
    return run_session("fold_workflow_session.py", OUT, TIMEOUT)


def test_session_ran_without_error(session):
    assert session["error"] is None, session["error"]


def test_no_python_errors_in_log(session):
    # Errors inside view providers, panels or commands are printed, not raised. FreeCAD
    # also prints the traceback of a fold that fails on recompute (the session makes some
    # fail on purpose): those end in the workbench's AirbagFoldError and are allowed.
    # (Counted, not paired: FreeCAD's stdout and stderr interleave in the log.)
    log = session_log(OUT)
    tracebacks = log.count("Traceback (most recent call last):")
    fold_errors = log.count("core.errors.AirbagFoldError'>: ")
    assert tracebacks == fold_errors, log[log.index("Traceback"):][:4000]
    assert "gui check freecad_alive: ok" in log


def test_all_checks_passed(session):
    assert_all_checks_passed(session, 50)


@pytest.mark.parametrize("step", STEPS)
def test_every_step_has_a_screenshot(session, step):
    shots = {s["file"]: s for s in session["screenshots"]}
    assert f"{step}.png" in shots, sorted(shots)
    path = OUT / f"{step}.png"
    assert path.stat().st_size > 20_000, path.stat().st_size
    # the 3D view shows the bag, not an empty background
    assert shots[f"{step}.png"]["drawn"] > 0.02, shots[f"{step}.png"]
