"""The fold line of a Fold taken from geometry: a sketch line, a straight edge of any shape,
a PartDesign datum line or an App::Line (an origin axis). Returns the line projected onto the
bag's plane (XY), as the Fold's Point and Direction."""
import FreeCAD
import Part

from ..core.errors import AirbagFoldError

# A direction shorter than this once projected on XY is a line across the bag's plane.
MIN_XY_DIRECTION = 1e-9


def _straight_edge(shape, label, subname):
    """The straight edge `subname` of `shape` (or its only edge when no subname is given)."""
    if subname:
        try:
            edge = shape.getElement(subname)
        except (ValueError, IndexError, Part.OCCError) as exc:
            raise AirbagFoldError(f"fold line: {label} has no element {subname!r} ({exc})") \
                from None
        if not isinstance(edge, Part.Edge):
            raise AirbagFoldError(f"fold line: {label}.{subname} is not an edge")
    elif len(shape.Edges) == 1:
        edge = shape.Edges[0]
    else:
        raise AirbagFoldError(f"fold line: {label} has {len(shape.Edges)} edges; "
                              "name one (for instance Edge1)")
    if not isinstance(edge.Curve, (Part.Line, Part.LineSegment)):
        raise AirbagFoldError(f"fold line: {label}.{subname or 'Edge1'} is a "
                              f"{type(edge.Curve).__name__}, not a straight line")
    if len(edge.Vertexes) < 2:  # an infinite line (a PartDesign datum line): its curve
        return edge.Curve.Location, edge.Curve.Direction
    start, end = edge.Vertexes[0].Point, edge.Vertexes[-1].Point
    return start, end - start


def resolve(link, subnames):
    """(point, direction) in XY, FreeCAD.Vectors with z = 0, of the linked line."""
    label = link.Label
    sub = next((s for s in subnames if s), "") if subnames else ""
    if link.isDerivedFrom("App::Line"):
        placement = link.getGlobalPlacement() if hasattr(link, "getGlobalPlacement") \
            else link.Placement
        point, direction = placement.Base, placement.Rotation.multVec(FreeCAD.Vector(1, 0, 0))
    elif hasattr(link, "Shape") and not link.Shape.isNull():
        point, direction = _straight_edge(link.Shape, label, sub)
    else:
        raise AirbagFoldError(f"fold line: {label} is neither a line nor a shape with edges")
    direction = FreeCAD.Vector(direction.x, direction.y, 0)
    if direction.Length < MIN_XY_DIRECTION:
        raise AirbagFoldError(f"fold line: {label}{'.' + sub if sub else ''} runs across the "
                              "bag's plane (its direction has no XY part)")
    direction.normalize()
    return FreeCAD.Vector(point.x, point.y, 0), direction
