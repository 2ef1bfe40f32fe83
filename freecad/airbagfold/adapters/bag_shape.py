"""Outline wires from sketches and the two-layer shell of a flat bag (FreeCAD Part)."""
import numpy as np
import FreeCAD
import Part

from ..core.errors import AirbagFoldError
from ..core.limits import check_extent
from ..core.outline import self_intersections, signed_area

PLANAR_TOLERANCE = 1e-6   # mm


def outline_wire(sketch):
    """The closed outer wire of a sketch, moved to z = 0, checked for the usual faults."""
    label = getattr(sketch, "Label", "?")
    shape = getattr(sketch, "Shape", None)
    if shape is None or shape.isNull() or not shape.Edges:
        raise AirbagFoldError(f"sketch '{label}' has no geometry")
    normal = shape.Placement.Rotation.multVec(FreeCAD.Vector(0, 0, 1))
    if hasattr(sketch, "getGlobalPlacement"):
        normal = sketch.getGlobalPlacement().Rotation.multVec(FreeCAD.Vector(0, 0, 1))
    if abs(abs(normal.z) - 1.0) > 1e-9:
        raise AirbagFoldError(
            f"sketch '{label}' is not parallel to the XY plane "
            f"(its normal is ({normal.x:.3g}, {normal.y:.3g}, {normal.z:.3g}))")
    box = shape.BoundBox
    check_extent(max(box.XLength, box.YLength), f"sketch '{label}'")
    if box.ZLength > PLANAR_TOLERANCE:
        raise AirbagFoldError(
            f"sketch '{label}' is not planar: its geometry spans {box.ZLength:.3g} mm in Z")
    wires = shape.Wires
    in_wires = sum(len(w.Edges) for w in wires)
    open_wires = [w for w in wires if not w.isClosed()]
    if open_wires or in_wires < len(shape.Edges):
        where = open_wires[0].Vertexes[0].Point if open_wires else shape.Edges[0].Vertexes[0].Point
        raise AirbagFoldError(
            f"sketch '{label}' is not closed: an outline wire is open near "
            f"({where.x:.3f}, {where.y:.3f}) mm")
    if len(wires) > 1:
        raise AirbagFoldError(
            f"sketch '{label}' has {len(wires)} closed wires; an outline is one closed "
            "wire (openings and separate islands are not supported)")
    wire = wires[0].copy()
    wire.translate(FreeCAD.Vector(0, 0, -box.ZMin))
    points = np.array([(p.x, p.y) for p in wire.discretize(Deflection=0.01 * max(
        box.DiagonalLength, 1e-9) / 100.0)])[:-1]
    hits = self_intersections(points)
    if hits:
        x, y = points[hits[0][0]]
        raise AirbagFoldError(f"sketch '{label}' is self-intersecting near ({x:.3f}, {y:.3f}) mm")
    if len(points) < 3 or abs(signed_area(points)) <= 0:
        raise AirbagFoldError(f"sketch '{label}' encloses no area")
    if signed_area(points) < 0:
        wire.reverse()
    return wire


def wire_extent(wire):
    """The smaller of the outline's X and Y extents (mm)."""
    box = wire.BoundBox
    return min(box.XLength, box.YLength)


def bag_shell(top_wire, bottom_wire, gap):
    """Closed shell: bottom panel at z = 0, top panel at z = gap, rim strip between."""
    if not gap > 0:
        raise AirbagFoldError(f"gap must be greater than 0 mm, got {gap:g} mm")
    bottom = bottom_wire.copy()
    top = top_wire.copy()
    top.translate(FreeCAD.Vector(0, 0, gap))
    try:
        solid = Part.makeLoft([bottom, top], True, True)
    except Exception as exc:  # OCC raises its own types
        raise AirbagFoldError(f"cannot join the top and bottom outlines by a rim: {exc}") from None
    shells = solid.Shells
    if len(shells) != 1 or not shells[0].isClosed():
        raise AirbagFoldError("the bag's two-layer shell does not close")
    return shells[0]
