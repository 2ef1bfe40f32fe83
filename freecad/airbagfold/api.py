"""The console API: what a user types in FreeCAD's Python console, and what plans run.

    from freecad.airbagfold import api
    doc = App.newDocument("Bag")
    outline = api.disc_outline(640, doc=doc)          # mm
    bag = api.make_bag(outline, gap=0.4)
    mesh = api.make_bag_mesh(bag, size=10, elements="quad")
    doc.recompute()
    api.check(mesh)                                   # raises with the reason if invalid
    print(api.report(mesh)["area_mm2"]["total"])
    api.export_lsdyna(mesh, "/tmp/bag.k")

Everything works without the GUI; with the GUI up, objects get their view providers.
"""
import FreeCAD

from . import outline_sketch
from .core.errors import AirbagFoldError
from .core.report import mesh_report
from .features.bag import DEFAULT_GAP, Bag
from .features.bag_mesh import DEFAULT_SIZE, ELEMENT_TYPES, BagMesh
from .features.base import LayeredMeshStore
from .features.fold import DEFAULT_WIDTH, Fold
from .core.fold import DEFAULT_BEND_RESOLUTION, DEFAULT_CLEARANCE, SENSES, SIDES
from .gmsh_mesher import gmsh_source_property
from .io.lsdyna import write_keyword

__all__ = ["disc_outline", "rectangle_outline", "polygon_outline", "outline_from_file",
           "make_bag", "make_bag_mesh", "add_fold", "layered_mesh", "report", "check", "export_lsdyna",
           "AirbagFoldError"]


def _document(doc):
    doc = doc or FreeCAD.ActiveDocument
    return doc if doc is not None else FreeCAD.newDocument("Airbag")


def disc_outline(diameter, doc=None, name="Outline"):
    """Sketch of a disc outline, diameter in mm, centred on the origin."""
    return outline_sketch.disc_sketch(_document(doc), float(diameter), name)


def rectangle_outline(width, height, doc=None, name="Outline"):
    """Sketch of a width x height rectangle (mm) centred on the origin."""
    return outline_sketch.rectangle_sketch(_document(doc), float(width), float(height), name)


def polygon_outline(points, doc=None, name="Outline"):
    """Sketch of a closed polygon through [(x, y), ...] in mm (either orientation)."""
    return outline_sketch.polygon_sketch(_document(doc), points, name)


def outline_from_file(path, sketch="Sketch", doc=None, name="Outline"):
    """Copy of the sketch named `sketch` from the FCStd file at `path`."""
    return outline_sketch.sketch_from_file(_document(doc), path, sketch, name)


def _view_provider(obj, kind):
    if FreeCAD.GuiUp:
        from .gui import view_providers
        view_providers.attach(obj, kind)


def make_bag(outline, bottom_outline=None, gap=DEFAULT_GAP, name="Bag"):
    """Bag feature from an outline sketch (and an optional different bottom outline).

    gap: distance between the panels in mm (> 0).
    """
    if outline is None or not outline.isDerivedFrom("Sketcher::SketchObject"):
        raise AirbagFoldError(f"outline must be a sketch, got {outline!r}")
    if bottom_outline is not None and not bottom_outline.isDerivedFrom("Sketcher::SketchObject"):
        raise AirbagFoldError(f"bottom_outline must be a sketch, got {bottom_outline!r}")
    if not float(gap) > 0:
        raise AirbagFoldError(f"gap must be greater than 0 mm, got {gap}")
    doc = outline.Document
    obj = doc.addObject("Part::FeaturePython", name)
    Bag(obj)
    obj.Outline = outline
    obj.BottomOutline = bottom_outline
    obj.Gap = float(gap)
    _view_provider(obj, "Bag")
    return obj


def make_bag_mesh(bag, size=DEFAULT_SIZE, elements="quad", name="BagMesh"):
    """BagMesh feature: Gmsh shell mesh of `bag`, element size in mm, 'quad' or 'tria'."""
    import ObjectsFem
    if bag is None or not isinstance(getattr(bag, "Proxy", None), Bag):
        raise AirbagFoldError(f"bag must be a Bag object, got {bag!r}")
    if elements not in ELEMENT_TYPES:
        raise AirbagFoldError(f"elements must be one of {', '.join(ELEMENT_TYPES)}, "
                              f"got {elements!r}")
    if not float(size) > 0:
        raise AirbagFoldError(f"size must be greater than 0 mm, got {size}")
    obj = ObjectsFem.makeMeshGmsh(bag.Document, name)
    BagMesh(obj)
    setattr(obj, gmsh_source_property(obj), bag)
    obj.ElementSize = float(size)
    obj.ElementType = elements
    _view_provider(obj, "BagMesh")
    return obj


def _is_mesh_feature(obj):
    return isinstance(getattr(obj, "Proxy", None), (BagMesh, Fold))


def add_fold(base, point, direction, width=DEFAULT_WIDTH, side="right", sense="clockwise",
             bend_resolution=DEFAULT_BEND_RESOLUTION, clearance=DEFAULT_CLEARANCE,
             name="Fold"):
    """Fold feature after `base` (a BagMesh or a Fold).

    point (x, y) and direction (dx, dy) give the fold line in XY (mm); width: distance
    between the innermost facing layers after the fold (mm); side: 'left' or 'right' of the
    direction moves; sense: 'anticlockwise' (+180 deg about the direction) or 'clockwise';
    bend_resolution: element rows per half turn; clearance: least gap kept (mm).
    """
    if not _is_mesh_feature(base):
        raise AirbagFoldError(f"base must be a BagMesh or a Fold, got {base!r}")
    if side not in SIDES:
        raise AirbagFoldError(f"side must be 'left' or 'right', got {side!r}")
    if sense not in SENSES:
        raise AirbagFoldError(f"sense must be 'anticlockwise' or 'clockwise', got {sense!r}")
    px, py = (float(v) for v in point)
    dx, dy = (float(v) for v in direction)
    if dx == 0 and dy == 0:
        raise AirbagFoldError("direction must not be (0, 0)")
    if not float(width) > 0:
        raise AirbagFoldError(f"width must be greater than 0 mm, got {width}")
    if not (isinstance(bend_resolution, int) and 1 <= bend_resolution <= 64):
        raise AirbagFoldError(f"bend_resolution must be a whole number from 1 to 64, "
                              f"got {bend_resolution!r}")
    obj = base.Document.addObject("Fem::FemMeshObjectPython", name)
    Fold(obj)
    obj.Base = base
    obj.Point = FreeCAD.Vector(px, py, 0)
    obj.Direction = FreeCAD.Vector(dx, dy, 0)
    obj.Width = float(width)
    obj.Side = side
    obj.Sense = sense
    obj.BendResolution = bend_resolution
    obj.Clearance = float(clearance)
    _view_provider(obj, "Fold")
    return obj


def layered_mesh(obj):
    """The LayeredMesh (numpy arrays) of a BagMesh, or None before its first recompute."""
    return LayeredMeshStore.load(obj)


def error_of(obj):
    """The object's error message if it is in FreeCAD's error state, else None."""
    state = getattr(obj, "State", [])
    if "Invalid" in state or "Error" in state:
        return obj.getStatusString() if hasattr(obj, "getStatusString") else "invalid"
    return None


def check(obj):
    """Raise AirbagFoldError with the reason if the object, or anything it is built from,
    is in error, or if it has no mesh."""
    message = error_of(obj)
    if message:
        raise AirbagFoldError(message if message.startswith(obj.Label) else
                              f"{obj.Label}: {message}")
    for upstream in obj.OutListRecursive:
        message = error_of(upstream)
        if message:
            raise AirbagFoldError(f"{obj.Label} is out of date: {upstream.Label} failed: "
                                  f"{message}")
    if "Touched" in obj.State:
        raise AirbagFoldError(f"{obj.Label}: needs a recompute")
    if layered_mesh(obj) is None:
        raise AirbagFoldError(f"{obj.Label}: has no mesh yet (recompute the document)")
    return obj


def report(obj):
    """Counts, area, closedness and element quality of the object's mesh (a dict)."""
    check(obj)
    return mesh_report(layered_mesh(obj))


def export_lsdyna(obj, path, title=None):
    """Write the object's mesh as an LS-DYNA keyword deck with reference geometry."""
    check(obj)
    return write_keyword(layered_mesh(obj), path, title=title or obj.Label)
