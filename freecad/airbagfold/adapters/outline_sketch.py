"""Outline sketches in the XY plane: disc, rectangle, polygon, or a copy from a file."""
import os

import FreeCAD
import Part
import Sketcher

from ..core.errors import AirbagFoldError
from ..core.limits import check_extent
from ..core.outline import repeated_points, self_intersections, signed_area

V = FreeCAD.Vector


def _new_sketch(doc, name):
    sketch = doc.addObject("Sketcher::SketchObject", name)
    sketch.Placement = FreeCAD.Placement()
    return sketch


def disc_sketch(doc, diameter, name="Outline"):
    """A circle of the given diameter (mm) centred on the origin."""
    if not diameter > 0:
        raise AirbagFoldError(f"disc diameter must be greater than 0 mm, got {diameter:g}")
    check_extent(diameter, f"a disc of diameter {diameter:g} mm")
    sketch = _new_sketch(doc, name)
    sketch.addGeometry(Part.Circle(V(0, 0, 0), V(0, 0, 1), diameter / 2.0), False)
    sketch.addConstraint(Sketcher.Constraint("Coincident", 0, 3, -1, 1))
    sketch.addConstraint(Sketcher.Constraint("Diameter", 0, diameter))
    return sketch


def polygon_sketch(doc, points, name="Outline"):
    """A closed polygon through the given (x, y) points (mm), closed implicitly."""
    pts = [(float(x), float(y)) for x, y in points]
    if len(pts) >= 2 and pts[0] == pts[-1]:
        pts = pts[:-1]
    if len(pts) < 3:
        raise AirbagFoldError(f"a polygon outline needs at least 3 points, got {len(pts)}")
    box = [max(c) - min(c) for c in zip(*pts)]
    check_extent(max(box), "the polygon outline")
    repeats = repeated_points(pts)
    if repeats:
        i, j = repeats[0]
        raise AirbagFoldError(f"the polygon outline repeats a point: point {j} {pts[j]} is "
                              f"point {i} {pts[i]} (points count from 0)")
    hits = self_intersections(pts)
    if hits:
        i, j = hits[0]
        raise AirbagFoldError(
            f"the polygon outline is self-intersecting: edge {i} ({pts[i]} -> "
            f"{pts[(i + 1) % len(pts)]}) meets edge {j} ({pts[j]} -> {pts[(j + 1) % len(pts)]})")
    if abs(signed_area(pts)) <= 0:
        raise AirbagFoldError("the polygon outline encloses no area")
    sketch = _new_sketch(doc, name)
    n = len(pts)
    for k in range(n):
        (x0, y0), (x1, y1) = pts[k], pts[(k + 1) % n]
        sketch.addGeometry(Part.LineSegment(V(x0, y0, 0), V(x1, y1, 0)), False)
    for k in range(n):
        sketch.addConstraint(Sketcher.Constraint("Coincident", k, 2, (k + 1) % n, 1))
    return sketch


def rectangle_sketch(doc, width, height, name="Outline"):
    """A width x height rectangle (mm) centred on the origin."""
    for key, value in (("width", width), ("height", height)):
        if not value > 0:
            raise AirbagFoldError(f"rectangle {key} must be greater than 0 mm, got {value:g}")
        check_extent(value, f"a rectangle of {key} {value:g} mm")
    w, h = width / 2.0, height / 2.0
    return polygon_sketch(doc, [(-w, -h), (w, -h), (w, h), (-w, h)], name=name)


def sketch_from_file(doc, path, sketch_name="Sketch", name="Outline"):
    """Copy the sketch named `sketch_name` (object name or label) from another document."""
    if not os.path.isfile(path):
        raise AirbagFoldError(f"sketch file {path!r} not found")
    opened = [d for d in FreeCAD.listDocuments().values()
              if os.path.abspath(d.FileName or "") == os.path.abspath(path)]
    source = opened[0] if opened else FreeCAD.openDocument(path, True)
    try:
        found = source.getObject(sketch_name) or (source.getObjectsByLabel(sketch_name) or
                                                  [None])[0]
        if found is None or not found.isDerivedFrom("Sketcher::SketchObject"):
            names = [o.Label for o in source.Objects if o.isDerivedFrom("Sketcher::SketchObject")]
            raise AirbagFoldError(f"no sketch named {sketch_name!r} in {path!r} "
                                  f"(sketches there: {', '.join(names) or 'none'})")
        copy = doc.copyObject(found, False)
        copy.Label = name
        return copy
    finally:
        if not opened:
            FreeCAD.closeDocument(source.Name)
