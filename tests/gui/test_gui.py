"""The workbench in the real FreeCAD GUI (under Xvfb): commands, undo, view providers and a
screenshot. gui_session.py does the work inside FreeCAD; this test runs it and judges the
result file it writes."""
import struct
import zlib
import pytest

from freecad_gui import ARTIFACTS, assert_all_checks_passed, assert_no_traceback, run_session

OUT = ARTIFACTS / "gui" / "basics"
TIMEOUT = 240  # s; a run takes about 10 s


def png_info(path):
    """(width, height, raw scanline bytes) of a PNG, decoded with zlib only."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, header = 8, [], None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        chunk = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBB", chunk[:10])
        elif kind == b"IDAT":
            idat.append(chunk)
        pos += 12 + length
    width, height, _, _ = header
    return width, height, zlib.decompress(b"".join(idat)), sum(map(len, idat))


@pytest.fixture(scope="module")
def session():
    return run_session("gui_session.py", OUT, TIMEOUT)


def test_session_ran_without_error(session):
    assert session["error"] is None, session["error"]


def test_no_python_errors_in_log(session):
    assert_no_traceback(OUT)


def test_all_checks_passed(session):
    assert_all_checks_passed(session, 25)


def test_screenshot_shows_the_mesh(session):
    path = OUT / "meshed_bag.png"
    assert path.is_file()
    width, height, raw, packed = png_info(path)
    assert (width, height) == (1280, 960)
    # A one-colour 1280x960 image packs to about 6 kB (ratio ~600) and all its filtered
    # scanlines are alike; the mesh view packs to about 30 kB with most rows distinct.
    assert packed > 15_000 and len(raw) / packed < 300, (len(raw), packed)
    stride = len(raw) // height
    rows = {raw[i * stride:(i + 1) * stride] for i in range(height)}
    assert len(rows) > height / 4, len(rows)
    # Sampled by Qt inside FreeCAD: the bag fills part of the view, black element edges on it.
    shot = session["screenshot"]
    assert shot["non_background"] > 0.1 and shot["dark"] > 0.01, shot
