"""Fold lines taken from geometry (LineSource) and documents saved by an older version, in
real FreeCAD without the GUI."""
import os
import shutil
import zipfile

import numpy as np
import pytest

from freecad.airbagfold import api
from freecad.airbagfold.core.errors import AirbagFoldError

from conftest import REPO
from persistence import assert_reopens_identical

FIXTURE = os.path.join(REPO, "tests", "data", "fold_chain_v0_1.FCStd")


@pytest.fixture
def chain(doc, freecad):
    import Part
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(300, doc=doc)), size=15)
    lines = doc.addObject("Sketcher::SketchObject", "FoldLines")
    lines.addGeometry(Part.LineSegment(freecad.Vector(60, -200, 0), freecad.Vector(60, 200, 0)))
    lines.addGeometry(Part.Circle(freecad.Vector(0, 0, 0), freecad.Vector(0, 0, 1), 30))
    doc.recompute()
    f1 = api.add_fold(mesh, line=(lines, "Edge1"), width=4, side="right", sense="clockwise")
    f2 = api.add_fold(f1, (0, 50), (1, 0), width=4, side="left", sense="anticlockwise")
    doc.recompute()
    return mesh, lines, f1, f2


def test_fold_follows_a_sketch_line(doc, chain, freecad):
    mesh, lines, f1, f2 = chain
    assert f1.LineSource == (lines, ["Edge1"])
    assert (f1.Point.x, f1.Point.y) == (60, -200) and (f1.Direction.x, f1.Direction.y) == (0, 1)
    assert "Invalid" not in f2.State and f2.LayerCount == 8
    before = api.layered_mesh(f2).positions.copy()
    lines.movePoint(0, 1, freecad.Vector(70, -200, 0))
    lines.movePoint(0, 2, freecad.Vector(70, 200, 0))
    doc.recompute()
    assert abs(f1.Point.x - 70) < 1e-9 and "Invalid" not in f2.State
    after = api.layered_mesh(f2).positions
    assert after.shape != before.shape or not np.allclose(after, before)
    # x > 70 folded over: nothing left beyond the line but the bend
    assert api.layered_mesh(f1).positions[:, 0].max() < 70 + 2 * np.pi * 4


def test_unlinking_keeps_the_last_line(doc, chain):
    mesh, lines, f1, f2 = chain
    f1.LineSource = None
    doc.recompute()
    assert "Invalid" not in f1.State and abs(f1.Point.x - 60) < 1e-9


def test_fold_line_from_a_straight_edge_and_an_origin_axis(doc, chain, freecad):
    # (PartDesign datum lines are taken from the selection in the GUI test)
    import Part
    mesh = chain[0]
    edge = doc.addObject("Part::Feature", "Edge")
    edge.Shape = Part.makeLine(freecad.Vector(-50, -10, 5), freecad.Vector(-50, 10, 5))
    origin = doc.addObject("App::Origin", "Origin")
    doc.recompute()
    by_edge = api.add_fold(mesh, line=edge, side="left", sense="anticlockwise")
    y_axis = next(o for o in origin.OriginFeatures if o.Role == "Y_Axis")
    by_axis = api.add_fold(mesh, line=y_axis, side="right")
    doc.recompute()
    assert (by_edge.Point.x, by_edge.Point.z) == (-50, 0) and "Invalid" not in by_edge.State
    assert by_axis.Point.x == 0 and abs(by_axis.Direction.y - 1) < 1e-9
    assert "Invalid" not in by_axis.State


def test_bad_fold_lines_are_refused_with_the_reason(doc, chain, freecad):
    import Part
    mesh, lines, f1, f2 = chain
    with pytest.raises(AirbagFoldError, match="has 2 edges; name one"):
        api.add_fold(mesh, line=lines)
    with pytest.raises(AirbagFoldError, match="Edge2 is a Circle, not a straight line"):
        api.add_fold(mesh, line=(lines, "Edge2"))
    upright = doc.addObject("Part::Feature", "Upright")
    upright.Shape = Part.makeLine(freecad.Vector(0, 0, 0), freecad.Vector(0, 0, 10))
    with pytest.raises(AirbagFoldError, match="runs across the bag's plane"):
        api.add_fold(mesh, line=upright)
    with pytest.raises(AirbagFoldError, match="needs a fold line"):
        api.add_fold(mesh)
    # a link that stops being a line puts the fold in error, upstream untouched
    f1.LineSource = (lines, ["Edge2"])
    doc.recompute()
    assert "Invalid" in f1.State and "not a straight line" in f1.getStatusString()
    assert "Invalid" not in mesh.State


def test_linked_folds_reopen_identical(doc, chain, tmp_path, freecad):
    assert_reopens_identical(freecad, doc, chain[3], str(tmp_path / "linked.FCStd"))


def test_document_of_version_0_1_opens_with_defaults(tmp_path, freecad):
    with zipfile.ZipFile(FIXTURE) as fcstd:
        assert b"LineSource" not in fcstd.read("Document.xml")  # written before it existed
    path = tmp_path / "old.FCStd"
    shutil.copy(FIXTURE, path)
    doc = freecad.openDocument(str(path))
    try:
        f1, f2, bad = (doc.getObject(n) for n in ("Fold", "Fold001", "Fold002"))
        stored = {o.Name: api.layered_mesh(o).copy() for o in (f1, f2)}
        for fold in (f1, f2, bad):
            assert "LineSource" in fold.PropertiesList and not fold.LineSource
        # the stored results need no recompute; the fold saved without one is marked for it
        assert "Touched" not in f1.State and "Touched" not in f2.State
        assert "Touched" in bad.State
        doc.recompute()
        assert "Invalid" in bad.State and "leaves nothing to move" in bad.getStatusString()
        for fold in (f1, f2):
            assert "Invalid" not in fold.State
            assert np.array_equal(api.layered_mesh(fold).positions, stored[fold.Name].positions)
        assert f2.NodeCount == stored["Fold001"].n_nodes
    finally:
        freecad.closeDocument(doc.Name)
