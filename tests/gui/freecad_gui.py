"""Runs a session script inside the real FreeCAD GUI under Xvfb and returns the result file
it writes. FreeCAD gets a user folder of its own (FREECAD_USER_HOME) holding only a link
to this checkout in Mod/ and FreeCAD's AdditionalPythonPackages (OpenMesh): the run sees
this tree whatever is installed in the user's Mod folder, and leaves the user's settings
alone."""
import json
import os
import shutil
import signal
import subprocess
import tempfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
USER_PACKAGES = Path.home() / ".local/share/FreeCAD/AdditionalPythonPackages"


def _user_home():
    home = Path(tempfile.mkdtemp(prefix="airbagfold-freecad-home-"))
    (home / "Mod").mkdir()
    (home / "Mod" / "AirbagFold").symlink_to(REPO)
    if USER_PACKAGES.is_dir():
        (home / "AdditionalPythonPackages").symlink_to(USER_PACKAGES)
    return home


def run_session(script, out, timeout, env_extra=None):
    """Run tests/gui/<script> in FreeCAD's GUI, writing into `out` (emptied first); returns
    the parsed out/result.json. Fails the test on a timeout or a missing result."""
    if not (shutil.which("freecad") and shutil.which("xvfb-run")):
        pytest.skip("needs the FreeCAD GUI (freecad) and xvfb-run")
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    home = _user_home()
    env = dict(os.environ, QTWEBENGINE_DISABLE_SANDBOX="1", AIRBAGFOLD_GUI_OUT=str(out),
               FREECAD_USER_HOME=str(home), **(env_extra or {}))
    command = ["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", "freecad",
               str(REPO / "tests" / "gui" / script)]
    try:
        with open(out / "freecad.log", "wb") as log:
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
    result = out / "result.json"
    assert result.is_file(), f"no result file (exit code {proc.returncode}); see {out}/freecad.log"
    return json.loads(result.read_text())
