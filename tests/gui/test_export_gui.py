"""The "Export for solver" command in the real FreeCAD GUI (under Xvfb): its file dialog
answered as a user would, the decks it writes read back, and File > Export.
export_gui_session.py does the work inside FreeCAD; this test runs it and judges the
result file it writes."""
import json
import os
import shutil
import signal
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
OUT = REPO / "tests" / "artifacts" / "gui_export"
TIMEOUT = 240  # s; a run takes about 10 s
MOD_LINK = Path.home() / ".local/share/FreeCAD/Mod/AirbagFold"


@pytest.fixture(scope="module")
def session():
    if not (shutil.which("freecad") and shutil.which("xvfb-run")):
        pytest.skip("needs the FreeCAD GUI (freecad) and xvfb-run")
    if not (MOD_LINK / "InitGui.py").is_file() or MOD_LINK.resolve() != REPO:
        pytest.fail(f"the workbench is not installed as {MOD_LINK}: run tools/setup.sh")
    shutil.rmtree(OUT, ignore_errors=True)
    OUT.mkdir(parents=True)
    env = dict(os.environ, QTWEBENGINE_DISABLE_SANDBOX="1", AIRBAGFOLD_GUI_OUT=str(OUT))
    command = ["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", "freecad",
               str(REPO / "tests" / "gui" / "export_gui_session.py")]
    with open(OUT / "freecad.log", "wb") as log:
        proc = subprocess.Popen(command, cwd=REPO, env=env, stdout=log,
                                stderr=subprocess.STDOUT, start_new_session=True)
        try:
            proc.wait(timeout=TIMEOUT)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            pytest.fail(f"FreeCAD GUI session timed out after {TIMEOUT} s; see {log.name}")
    result = OUT / "result.json"
    assert result.is_file(), f"no result file (exit code {proc.returncode}); see {log.name}"
    return json.loads(result.read_text())


def test_session_ran_without_error(session):
    assert session["error"] is None, session["error"]


def test_no_python_errors_in_log(session):
    log = (OUT / "freecad.log").read_text(errors="replace")
    assert "Traceback" not in log, log[log.index("Traceback"):][:2000]


def test_all_checks_passed(session):
    failed = {name: c["detail"] for name, c in session["checks"].items() if not c["ok"]}
    assert not failed
    assert len(session["checks"]) >= 24, sorted(session["checks"])


def test_decks_left_on_disk(session):
    """What the session wrote, checked from outside FreeCAD too."""
    folder = OUT / "decks"
    assert sorted(os.listdir(folder)) == ["driver_bag.rad", "file_export.k", "flat.vtu",
                                          "no_extension.pc"]
    assert (folder / "driver_bag.rad").read_text().startswith("#RADIOSS STARTER\n")
    assert "*AIRBAG_REFERENCE_GEOMETRY" in (folder / "file_export.k").read_text()
