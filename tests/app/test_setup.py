"""Set-up as a new user meets it: a home folder with nothing in it, root or not.

tools/setup.sh runs for real (dpkg queries, pip, FreeCAD's own answer for its user data
folder, the Mod link); then FreeCAD, started with that home, must find the workbench and
OpenMesh. OpenMesh compiles from source in minutes: where this machine's pip cache holds
the wheel an earlier set-up built, pip is pointed at a copy of it (PIP_FIND_LINKS), so the
test installs the same file a first set-up would, without the compiler run.
"""
import glob
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

from conftest import REPO

SETUP = os.path.join(REPO, "tools", "setup.sh")
NOBODY = 65534
PROBE = ("import FreeCAD, openmesh\n"
         "types = FreeCAD.getExportType()\n"
         "print('WORKBENCH=' + str('freecad.airbagfold.export' in str(types.get('k'))))\n"
         "print('USERDIR=' + FreeCAD.getUserAppDataDir())\n")


def _wheelhouse(folder):
    """A folder holding the OpenMesh wheel from this machine's pip cache, if it has one."""
    folder.mkdir(exist_ok=True)
    for wheel in glob.glob(os.path.expanduser("~/.cache/pip/wheels/**/openmesh-*.whl"),
                           recursive=True):
        shutil.copy(wheel, folder)
    return folder


def _fresh_env(home, wheels):
    env = {k: v for k, v in os.environ.items()
           if not k.startswith(("XDG_", "FREECAD_", "PIP_", "PYTHON"))}
    env.update(HOME=str(home), PIP_FIND_LINKS=str(wheels), LANG="C.UTF-8")
    return env


def _run(command, env, user=None, timeout=900):
    if user is not None:
        command = ["setpriv", f"--reuid={user}", f"--regid={user}", "--clear-groups"] + command
    return subprocess.run(command, env=env, capture_output=True, text=True, timeout=timeout,
                          cwd="/")


def _freecad_sees_the_workbench(env, user=None):
    result = _run(["freecadcmd", "-c", PROBE], env, user, timeout=180)
    lines = dict(line.split("=", 1) for line in result.stdout.splitlines() if "=" in line
                 and line.split("=", 1)[0] in ("WORKBENCH", "USERDIR"))
    assert lines.get("WORKBENCH") == "True", result.stdout + result.stderr
    return lines["USERDIR"]


def test_setup_on_an_empty_home(tmp_path):
    home = tmp_path / "home"
    home.mkdir()
    env = _fresh_env(home, _wheelhouse(tmp_path / "wheels"))
    assert not (home / ".local").exists()
    first = _run([SETUP], env)
    assert first.returncode == 0, first.stdout + first.stderr
    userdir = home / ".local" / "share" / "FreeCAD"
    assert os.path.realpath(userdir / "Mod" / "AirbagFold") == REPO
    assert glob.glob(str(userdir / "AdditionalPythonPackages" / "openmesh*"))
    assert Path(_freecad_sees_the_workbench(env)).resolve() == userdir.resolve()
    again = _run([SETUP], env)                   # idempotent: nothing installed twice
    assert again.returncode == 0, again.stderr
    assert "installing" not in again.stdout + again.stderr, again.stdout


@pytest.mark.skipif(os.geteuid() != 0, reason="the suite itself runs as a non-root user")
def test_setup_as_a_user_who_is_not_root():
    """A user with the Debian packages (installed by root) sets up without root."""
    base = Path(tempfile.mkdtemp(prefix="airbagfold-nonroot-"))
    try:
        home = base / "home"
        home.mkdir()
        wheels = _wheelhouse(base / "wheels")
        for path in (base, home, wheels, *wheels.iterdir()):
            os.chown(path, NOBODY, NOBODY)
        env = _fresh_env(home, wheels)
        result = _run([SETUP], env, user=NOBODY)
        assert result.returncode == 0, result.stdout + result.stderr
        assert "ready" in result.stdout
        link = home / ".local" / "share" / "FreeCAD" / "Mod" / "AirbagFold"
        assert os.path.realpath(link) == REPO
        assert link.lstat().st_uid == NOBODY
        _freecad_sees_the_workbench(env, user=NOBODY)
    finally:
        shutil.rmtree(base, ignore_errors=True)
