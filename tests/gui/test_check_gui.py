"""The Coarsen and Check commands and the Check task panel in the real FreeCAD GUI (under
Xvfb). check_session.py does the work inside FreeCAD; this test judges what it wrote."""
from pathlib import Path

import pytest

from freecad_gui import run_session

REPO = Path(__file__).resolve().parents[2]
OUT = REPO / "tests" / "artifacts" / "gui_check"
TIMEOUT = 240


@pytest.fixture(scope="module")
def session():
    return run_session("check_session.py", OUT, TIMEOUT)


def test_session_ran_without_error(session):
    assert session["error"] is None, session["error"]


def test_no_python_errors_in_log(session):
    log = (OUT / "freecad.log").read_text(errors="replace")
    assert "Traceback" not in log, log[log.index("Traceback"):][:2000]


def test_all_checks_passed(session):
    failed = {name: c["detail"] for name, c in session["checks"].items() if not c["ok"]}
    assert not failed
    assert len(session["checks"]) >= 15, sorted(session["checks"])


def test_pictures_written(session):
    for name in ("check_histogram.png", "check_highlight.png", "check_panel.png"):
        path = OUT / name
        assert path.is_file() and path.stat().st_size > 5000, name
