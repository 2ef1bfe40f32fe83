"""The Tuck command and its task panel in the real FreeCAD GUI (under Xvfb).
tuck_session.py does the work inside FreeCAD; this test judges what it wrote."""
import pytest

from freecad_gui import ARTIFACTS, assert_all_checks_passed, assert_no_traceback, run_session

OUT = ARTIFACTS / "gui_tuck"
TIMEOUT = 240


@pytest.fixture(scope="module")
def session():
    return run_session("tuck_session.py", OUT, TIMEOUT)


def test_session_ran_without_error(session):
    assert session["error"] is None, session["error"]


def test_no_python_errors_in_log(session):
    assert_no_traceback(OUT)


def test_all_checks_passed(session):
    assert_all_checks_passed(session, 19)


def test_pictures_written(session):
    for name in ("tuck_panel.png", "tuck_panel_form.png"):
        path = OUT / name
        assert path.is_file() and path.stat().st_size > 5000, name
