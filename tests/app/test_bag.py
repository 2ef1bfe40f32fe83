"""Bag feature in real FreeCAD: shells from sketches, and clear errors for bad outlines."""
import math

import pytest

from freecad.airbagfold import api
from freecad.airbagfold.core.errors import AirbagFoldError


def recompute_error(doc, obj):
    doc.recompute()
    assert "Invalid" in obj.State, f"{obj.Label} should have failed"
    return obj.getStatusString()


def test_disc_bag_is_a_closed_shell_with_exact_area(doc):
    bag = api.add_bag(api.disc_outline(640, doc=doc), gap=0.4)
    doc.recompute()
    assert bag.Shape.ShapeType == "Shell" and bag.Shape.isClosed()
    assert bag.Shape.Area == pytest.approx(2 * math.pi * 320 ** 2 + math.pi * 640 * 0.4,
                                           rel=1e-9)
    box = bag.Shape.BoundBox
    assert (box.ZMin, box.ZMax) == pytest.approx((0.0, 0.4))


def test_two_outlines_give_an_inclined_rim(doc):
    top = api.rectangle_outline(400, 300, doc=doc, name="Top")
    bottom = api.rectangle_outline(420, 320, doc=doc, name="Bottom")
    bag = api.add_bag(top, bottom, gap=0.5)
    doc.recompute()
    assert bag.Shape.isClosed()
    box = bag.Shape.BoundBox
    assert (box.XLength, box.YLength, box.ZLength) == pytest.approx((420, 320, 0.5))


def test_sketch_at_a_height_is_moved_to_the_bag_plane(doc, freecad):
    sketch = api.disc_outline(100, doc=doc)
    sketch.Placement.Base = freecad.Vector(0, 0, 25)
    bag = api.add_bag(sketch)
    doc.recompute()
    assert bag.Shape.BoundBox.ZMin == pytest.approx(0.0)


def test_open_sketch_is_refused(doc, freecad):
    import Part
    sketch = doc.addObject("Sketcher::SketchObject", "Open")
    V = freecad.Vector
    sketch.addGeometry(Part.LineSegment(V(0, 0, 0), V(100, 0, 0)))
    sketch.addGeometry(Part.LineSegment(V(100, 0, 0), V(100, 80, 0)))
    bag = api.add_bag(sketch)
    assert "is not closed" in recompute_error(doc, bag)
    assert "Invalid" not in sketch.State


def test_self_intersecting_sketch_is_refused(doc, freecad):
    import Part
    sketch = doc.addObject("Sketcher::SketchObject", "BowTie")
    V = freecad.Vector
    pts = [V(0, 0, 0), V(100, 100, 0), V(100, 0, 0), V(0, 100, 0)]
    for a, b in zip(pts, pts[1:] + pts[:1]):
        sketch.addGeometry(Part.LineSegment(a, b))
    bag = api.add_bag(sketch)
    message = recompute_error(doc, bag)
    assert "self-intersecting" in message or "closed wires" in message


def test_sketch_not_parallel_to_xy_is_refused(doc, freecad):
    sketch = api.disc_outline(100, doc=doc)
    sketch.Placement = freecad.Placement(freecad.Vector(), freecad.Rotation(freecad.Vector(1, 0, 0), 30))
    bag = api.add_bag(sketch)
    assert "not parallel to the XY plane" in recompute_error(doc, bag)


def test_non_planar_outline_is_refused(doc, freecad):
    import Part
    V = freecad.Vector
    wire = Part.makePolygon([V(0, 0, 0), V(100, 0, 0), V(100, 100, 5), V(0, 100, 0), V(0, 0, 0)])
    feature = doc.addObject("Part::Feature", "Warped")
    feature.Shape = wire
    bag = doc.addObject("Part::FeaturePython", "Bag")
    from freecad.airbagfold.features.bag import Bag
    Bag(bag)
    bag.Outline = feature
    assert "not planar" in recompute_error(doc, bag)


def test_outline_with_an_opening_is_refused(doc, freecad):
    import Part
    sketch = api.disc_outline(300, doc=doc)
    sketch.addGeometry(Part.Circle(freecad.Vector(0, 0, 0), freecad.Vector(0, 0, 1), 20))
    bag = api.add_bag(sketch)
    assert "openings" in recompute_error(doc, bag)


def test_gap_must_be_positive(doc):
    outline = api.disc_outline(100, doc=doc)
    with pytest.raises(AirbagFoldError, match="gap must be greater than 0 mm, got -1"):
        api.add_bag(outline, gap=-1)
    bag = api.add_bag(outline)
    doc.recompute()
    bag.Gap = 0
    assert "Bag.Gap: must be greater than 0 mm, got 0.0" in recompute_error(doc, bag)
    assert "Invalid" not in outline.State


def test_polygon_outline_errors_name_the_edges(doc):
    with pytest.raises(AirbagFoldError, match=r"self-intersecting: edge 0 .* meets edge 2"):
        api.polygon_outline([(0, 0), (1, 1), (1, 0), (0, 1)], doc=doc)
    with pytest.raises(AirbagFoldError, match="at least 3 points, got 2"):
        api.polygon_outline([(0, 0), (1, 1)], doc=doc)
    assert doc.Objects == []
