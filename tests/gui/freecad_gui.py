"""Both sides of a GUI test: the session script run inside the real FreeCAD GUI, and the
pytest driver that runs it under Xvfb and judges the result file it writes.

Driver (pytest): run_session starts `freecad tests/gui/<script>` under xvfb-run. FreeCAD
gets a user folder of its own (FREECAD_USER_HOME) holding only a link to this checkout in
Mod/ and FreeCAD's AdditionalPythonPackages (OpenMesh): the run sees this tree whatever is
installed in the user's Mod folder, and leaves the user's settings alone.

Session (inside FreeCAD): a Session records every check's outcome and, when the script's
run() ends, writes them to $AIRBAGFOLD_GUI_OUT/result.json and quits FreeCAD.

FreeCAD's interpreter has no pytest, and the driver must not load FreeCAD's GUI: each
side imports its modules inside its own functions.
"""
import json
import os
import shutil
import signal
import subprocess
import tempfile
import time
import traceback
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
ARTIFACTS = REPO / "tests" / "artifacts"
OUT_VARIABLE = "AIRBAGFOLD_GUI_OUT"
RESULT_FILE = "result.json"
LOG_FILE = "freecad.log"
SCREEN = "1280x1024x24"
SHOT_SIZE = (1280, 960)


# --- driver side: pytest's interpreter ------------------------------------------------

def _user_home():
    from conftest import FREECAD_USER_DIR
    user_packages = Path(FREECAD_USER_DIR) / "AdditionalPythonPackages"
    home = Path(tempfile.mkdtemp(prefix="airbagfold-freecad-home-"))
    (home / "Mod").mkdir()
    (home / "Mod" / "AirbagFold").symlink_to(REPO)
    if user_packages.is_dir():
        (home / "AdditionalPythonPackages").symlink_to(user_packages)
    return home


def run_session(script, out, timeout, env_extra=None):
    """Run tests/gui/<script> in FreeCAD's GUI, writing into `out` (emptied first); returns
    the parsed out/result.json. Fails the test on a timeout or a missing result."""
    import pytest

    if not (shutil.which("freecad") and shutil.which("xvfb-run")):
        pytest.skip("needs the FreeCAD GUI (freecad) and xvfb-run")
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    home = _user_home()
    env = {**os.environ, "QTWEBENGINE_DISABLE_SANDBOX": "1", OUT_VARIABLE: str(out),
           "FREECAD_USER_HOME": str(home), **(env_extra or {})}
    command = ["xvfb-run", "-a", "-s", f"-screen 0 {SCREEN}", "freecad",
               str(REPO / "tests" / "gui" / script)]
    try:
        with open(out / LOG_FILE, "wb") as log:
            # Own process group: on timeout, kill xvfb-run, Xvfb and FreeCAD together.
            proc = subprocess.Popen(command, cwd=REPO, env=env, stdout=log,
                                    stderr=subprocess.STDOUT, start_new_session=True)
            try:
                proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
                pytest.fail(f"FreeCAD GUI session timed out after {timeout} s; see {log.name}")
    finally:
        shutil.rmtree(home, ignore_errors=True)
    result = out / RESULT_FILE
    assert result.is_file(), f"no result file (exit code {proc.returncode}); see {out}/{LOG_FILE}"
    return json.loads(result.read_text())


def session_log(out):
    """What FreeCAD printed during the session that wrote into `out`."""
    return (out / LOG_FILE).read_text(errors="replace")


def assert_no_traceback(out):
    # Errors inside view providers or commands are printed, not raised: look for them.
    log = session_log(out)
    assert "Traceback" not in log, log[log.index("Traceback"):][:2000]


def assert_all_checks_passed(session, at_least):
    """Every check passed, and at least `at_least` of them ran (none was skipped)."""
    failed = {name: c["detail"] for name, c in session["checks"].items() if not c["ok"]}
    assert not failed
    assert len(session["checks"]) >= at_least, sorted(session["checks"])


# --- session side: inside FreeCAD's GUI -----------------------------------------------

class Session:
    """The record of one session script: `results` holds every check's outcome, an error
    traceback or None, the seconds it took and whatever the script adds."""

    def __init__(self, default_out, **results):
        self.out = os.path.abspath(os.environ.get(OUT_VARIABLE, default_out))
        self.results = {"checks": {}, "error": None, **results}

    def check(self, name, ok, detail=""):
        import FreeCAD
        self.results["checks"][name] = {"ok": bool(ok), "detail": str(detail)}
        FreeCAD.Console.PrintMessage(f"gui check {name}: {'ok' if ok else 'FAILED'} {detail}\n")
        return ok

    def start(self, run):
        """Call run() once the event loop is up and the main window shown; then write the
        result file and quit FreeCAD."""
        from PySide import QtCore
        QtCore.QTimer.singleShot(0, lambda: self._main(run))

    def _main(self, run):
        import FreeCAD
        import FreeCADGui
        from PySide import QtCore

        start = time.time()
        try:
            os.makedirs(self.out, exist_ok=True)
            run()
        except Exception:
            self.results["error"] = traceback.format_exc()
            FreeCAD.Console.PrintError(self.results["error"])
        finally:
            self.results["seconds"] = round(time.time() - start, 2)
            with open(os.path.join(self.out, RESULT_FILE), "w") as f:
                json.dump(self.results, f, indent=1)
            # Close a task panel and the documents first (no dialog waits), then quit.
            if FreeCADGui.Control.activeDialog():
                FreeCADGui.Control.closeDialog()
            for name in list(FreeCAD.listDocuments()):
                FreeCAD.closeDocument(name)
            FreeCADGui.getMainWindow().close()
            QtCore.QTimer.singleShot(0, QtCore.QCoreApplication.quit)


def view_providers_of(doc, expected):
    """(whether each object named in `expected` has a view provider of the class given for
    it, {name: the class name of its view provider})."""
    proxies = {name: doc.getObject(name).ViewObject.Proxy for name in expected}
    return (all(isinstance(proxies[name], cls) for name, cls in expected.items()),
            {name: type(proxy).__name__ for name, proxy in proxies.items()})


def select(*items):
    """Select objects, or (object, sub-element name) pairs, as a user's clicks would."""
    import FreeCADGui
    from PySide import QtGui

    FreeCADGui.Selection.clearSelection()
    for item in items:
        if isinstance(item, tuple):
            FreeCADGui.Selection.addSelection(*item)
        else:
            FreeCADGui.Selection.addSelection(item)
    QtGui.QApplication.processEvents()


def screenshot(path, orientation=None):
    """Save the active 3D view to `path` on white, SHOT_SIZE pixels; `orientation` (a view
    method's name: "viewTop", "viewIsometric") first turns the view and fits all in."""
    import FreeCADGui
    from PySide import QtGui

    view = FreeCADGui.ActiveDocument.ActiveView
    if orientation is not None:
        getattr(view, orientation)()
        view.fitAll()
        QtGui.QApplication.processEvents()
    view.saveImage(path, *SHOT_SIZE, "White")
    return path
