"""The "Export for solver" command in the real FreeCAD GUI (under Xvfb): its file dialog
answered as a user would, the decks it writes read back, and File > Export.
export_gui_session.py does the work inside FreeCAD; this test runs it and judges the
result file it writes."""
import os

import pytest

from freecad_gui import ARTIFACTS, assert_all_checks_passed, assert_no_traceback, run_session

OUT = ARTIFACTS / "gui_export"
TIMEOUT = 240  # s; a run takes about 10 s


@pytest.fixture(scope="module")
def session():
    return run_session("export_gui_session.py", OUT, TIMEOUT)


def test_session_ran_without_error(session):
    assert session["error"] is None, session["error"]


def test_no_python_errors_in_log(session):
    assert_no_traceback(OUT)


def test_all_checks_passed(session):
    assert_all_checks_passed(session, 24)


def test_decks_left_on_disk(session):
    """What the session wrote, checked from outside FreeCAD too."""
    folder = OUT / "decks"
    assert sorted(os.listdir(folder)) == ["driver_bag.rad", "file_export.k", "flat.vtu",
                                          "no_extension.pc"]
    assert (folder / "driver_bag.rad").read_text().startswith("#RADIOSS STARTER\n")
    assert "*AIRBAG_REFERENCE_GEOMETRY" in (folder / "file_export.k").read_text()
