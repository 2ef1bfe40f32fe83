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
import ObjectsFem

from .adapters import outline_sketch
from .core.errors import AirbagFoldError
from .core.report import mesh_report
from .features.bag import DEFAULT_GAP, Bag
from .core.limits import DEFAULT_ELEMENT_LIMIT
from .features.bag_mesh import DEFAULT_SIZE, ELEMENT_TYPES, BagMesh
from .features.base import LayeredMeshStore, is_mesh_feature, upstream_bag_mesh
from .features import fold_line
from .features.fold import DEFAULT_WIDTH, Fold
from .features.coarsen import Coarsen
from .features.check import Check, stored_report
from .core.check import CheckSpec, check_mesh
from .core.coarsen import DEFAULT_BEND_ROWS, DEFAULT_TOLERANCE
from .core import quality_limits
from .core.inflation import InflationSpec, inflated_volume_ratio
from .core.quality import FABRIC_E, FABRIC_NU, FABRIC_RHO
from .core.quality_limits import ResultLimits
from .core.fold import DEFAULT_BEND_RESOLUTION, DEFAULT_CLEARANCE, SENSES, SIDES
from .gmsh_mesher import gmsh_source_property
from .io import formats as export_formats

if FreeCAD.GuiUp:
    from .gui import view_providers

__all__ = ["disc_outline", "rectangle_outline", "polygon_outline", "outline_from_file",
           "make_bag", "make_bag_mesh", "add_fold", "add_coarsen", "make_check", "check_report",
           "layered_mesh", "report", "check", "result_warnings", "solver_readiness", "inflated_volume",
           "export_lsdyna",
           "export", "AirbagFoldError"]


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


def _view_provider(obj):
    if FreeCAD.GuiUp:
        view_providers.attach(obj)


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
    _view_provider(obj)
    return obj


def make_bag_mesh(bag, size=DEFAULT_SIZE, elements="quad", name="BagMesh",
                  max_elements=DEFAULT_ELEMENT_LIMIT):
    """BagMesh feature: Gmsh shell mesh of `bag`, element size in mm, 'quad' or 'tria'.

    max_elements: a mesh estimated to have more elements is refused before Gmsh runs
    (0: no limit)."""
    if bag is None or not isinstance(getattr(bag, "Proxy", None), Bag):
        raise AirbagFoldError(f"bag must be a Bag object, got {bag!r}")
    if elements not in ELEMENT_TYPES:
        raise AirbagFoldError(f"elements must be one of {', '.join(ELEMENT_TYPES)}, "
                              f"got {elements!r}")
    if not float(size) > 0:
        raise AirbagFoldError(f"size must be greater than 0 mm, got {size}")
    if isinstance(max_elements, bool) or not isinstance(max_elements, int) or max_elements < 0:
        raise AirbagFoldError(f"max_elements must be a whole number >= 0, got {max_elements!r}")
    obj = ObjectsFem.makeMeshGmsh(bag.Document, name)
    BagMesh(obj)
    setattr(obj, gmsh_source_property(obj), bag)
    obj.ElementSize = float(size)
    obj.ElementType = elements
    obj.ElementLimit = max_elements
    _view_provider(obj)
    return obj


def _line_source(line):
    """LineSource value from `line`: an object, or (object, "Edge3") / (object, ["Edge3"])."""
    if isinstance(line, (tuple, list)):
        obj, sub = line
        return obj, [sub] if isinstance(sub, str) else list(sub)
    return line, []


def add_fold(base, point=None, direction=None, width=DEFAULT_WIDTH, side="right",
             sense="clockwise", bend_resolution=DEFAULT_BEND_RESOLUTION,
             clearance=DEFAULT_CLEARANCE, relax=False, name="Fold", line=None):
    """Fold feature after `base` (a BagMesh, a Fold or a Coarsen).

    point (x, y) and direction (dx, dy) give the fold line in XY (mm); or `line` does: a
    sketch line, straight edge or datum line, as (object, "Edge3") or an object with one
    edge; the fold keeps following it (its LineSource property); width: distance
    between the innermost facing layers after the fold (mm); side: 'left' or 'right' of the
    direction moves; sense: 'anticlockwise' (+180 deg about the direction) or 'clockwise';
    bend_resolution: element rows per half turn; clearance: least gap kept (mm);
    relax: relax the strained fabric on its layers (see README, Folds).
    """
    if not is_mesh_feature(base):
        raise AirbagFoldError(f"base must be a BagMesh or a Fold (or a Coarsen), got {base!r}")
    if side not in SIDES:
        raise AirbagFoldError(f"side must be 'left' or 'right', got {side!r}")
    if sense not in SENSES:
        raise AirbagFoldError(f"sense must be 'anticlockwise' or 'clockwise', got {sense!r}")
    if line is not None:
        source = _line_source(line)
        line_point, line_direction = fold_line.resolve(*source)
        point = point if point is not None else (line_point.x, line_point.y)
        direction = direction if direction is not None else (line_direction.x,
                                                             line_direction.y)
    if point is None or direction is None:
        raise AirbagFoldError("add_fold needs a fold line: point and direction, or line")
    px, py = (float(v) for v in point)
    dx, dy = (float(v) for v in direction)
    if dx == 0 and dy == 0:
        raise AirbagFoldError("direction must not be (0, 0)")
    if not float(width) > 0:
        raise AirbagFoldError(f"width must be greater than 0 mm, got {width}")
    if not isinstance(relax, bool):
        raise AirbagFoldError(f"relax must be True or False, got {relax!r}")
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
    obj.Relax = relax
    if line is not None:
        obj.LineSource = source
    _view_provider(obj)
    return obj


def add_coarsen(base, target_size=0.0, bend_rows=DEFAULT_BEND_ROWS,
                tolerance=DEFAULT_TOLERANCE, remesh=True, name="Coarsen"):
    """Coarsen feature after `base` (a Fold, usually the last; any mesh feature works).

    target_size: target element size in mm (0: the BagMesh's element size); bend_rows:
    least element rows per half turn of a bend; tolerance: how far the coarse surface may
    lie from the input (mm); remesh: first mesh the refined planar facets anew through
    Gmsh.
    """
    if not is_mesh_feature(base):
        raise AirbagFoldError(f"base must be a BagMesh, Fold or Coarsen, got {base!r}")
    if not float(target_size) >= 0:
        raise AirbagFoldError(f"target_size must be 0 (the mesh size) or more mm, got "
                              f"{target_size}")
    if not (isinstance(bend_rows, int) and 1 <= bend_rows <= 64):
        raise AirbagFoldError(f"bend_rows must be a whole number from 1 to 64, got "
                              f"{bend_rows!r}")
    if not float(tolerance) > 0:
        raise AirbagFoldError(f"tolerance must be greater than 0 mm, got {tolerance}")
    if not isinstance(remesh, bool):
        raise AirbagFoldError(f"remesh must be True or False, got {remesh!r}")
    obj = base.Document.addObject("Fem::FemMeshObjectPython", name)
    Coarsen(obj)
    obj.Base = base
    obj.TargetSize = float(target_size)
    obj.BendRows = bend_rows
    obj.Tolerance = float(tolerance)
    obj.Remesh = remesh
    _view_provider(obj)
    return obj


def make_check(base, E=FABRIC_E, rho=FABRIC_RHO, nu=FABRIC_NU, clearance_separation=0.0,
               name="Check"):
    """Check feature of `base` (a BagMesh, Fold or Coarsen): the FE check as read-only
    properties.  E in MPa, rho in t/mm^3; clearance_separation in mm (0: three element
    sizes)."""
    if not is_mesh_feature(base):
        raise AirbagFoldError(f"base must be a BagMesh, Fold or Coarsen, got {base!r}")
    CheckSpec(E=float(E), rho=float(rho), nu=float(nu),
              clearance_separation=float(clearance_separation)).validate()
    obj = base.Document.addObject("App::FeaturePython", name)
    Check(obj)
    obj.Base = base
    obj.YoungsModulus = float(E)
    obj.Density = float(rho)
    obj.PoissonRatio = float(nu)
    obj.ClearanceSeparation = float(clearance_separation)
    _view_provider(obj)
    return obj


def check_report(obj, E=FABRIC_E, rho=FABRIC_RHO, nu=FABRIC_NU, clearance_separation=0.0):
    """The FE check as a dict: a Check object's stored report, or the check of a mesh
    feature computed now with the given fabric values."""
    if isinstance(getattr(obj, "Proxy", None), Check):
        for item in [obj] + list(obj.OutListRecursive):
            message = error_of(item)
            if message:
                raise AirbagFoldError(message if message.startswith(obj.Label) else
                                      f"{obj.Label}: {item.Label}: {message}")
        if "Touched" in obj.State or not obj.ReportJson:
            raise AirbagFoldError(f"{obj.Label}: needs a recompute")
        return stored_report(obj)
    check(obj)
    figures, _, _ = check_mesh(layered_mesh(obj), CheckSpec(
        E=float(E), rho=float(rho), nu=float(nu),
        clearance_separation=float(clearance_separation)))
    return figures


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


def flat_bag(obj):
    """The BagMesh a mesh feature is folded from (the object itself for a BagMesh)."""
    found = upstream_bag_mesh(obj)
    if found is None:
        raise AirbagFoldError(f"{obj.Label}: no BagMesh upstream")
    return found


def _flat_time_step(obj, limits):
    return quality_limits.flat_time_step(layered_mesh(flat_bag(obj)), limits)


def solver_readiness(obj, limits=ResultLimits()):
    """Time-step figures of the object's mesh against its flat bag's least time step
    (flat_time_step_s, min_time_step_s and its element, elements_below_flat and
    added_mass_percent: what mass scaling to the flat bag's time step would add)."""
    check(obj)
    return quality_limits.solver_readiness(layered_mesh(obj), _flat_time_step(obj, limits),
                                           limits)


def inflated_volume(obj, pressure=InflationSpec.pressure):
    """The paper's inflated-volume measure of the object's mesh (core/inflation.py): its bag
    inflated by `pressure` MPa with rest lengths from the reference and from the mesh; a
    dict of both volumes (litres), their ratio, the solves' residuals and steps (judge the
    residuals: a folded mesh may stop short of InflationSpec.tolerance). Minutes at 10k
    elements."""
    check(obj)
    if not float(pressure) > 0:
        raise AirbagFoldError(f"pressure must be greater than 0 MPa, got {pressure}")
    return inflated_volume_ratio(layered_mesh(obj), InflationSpec(pressure=float(pressure)))


def result_warnings(obj, figures=None, ready=None, limits=ResultLimits()):
    """The quality limits the object's mesh exceeds, one dict per limit (what, how much,
    where, a message), judged against its flat bag's least time step; `figures`, `ready`:
    its check_report and solver_readiness, if computed already. An empty list: within
    every limit."""
    check(obj)
    figures = figures or check_report(obj, E=limits.E, rho=limits.rho, nu=limits.nu)
    ready = ready or solver_readiness(obj, limits)
    return quality_limits.result_warnings(layered_mesh(obj), figures, ready, limits)


def report(obj):
    """Counts, area, closedness and element quality of the object's mesh (a dict)."""
    check(obj)
    return mesh_report(layered_mesh(obj))


def export(obj, path, format=None, **options):
    """Write the object's mesh (a BagMesh, Fold or Coarsen) for a solver, atomically.

    format: 'k' (LS-DYNA), 'pc' (PAM-CRASH), 'rad' (Radioss), 'inp' (Abaqus), 'bdf'
    (Nastran) or 'vtu' (VTK); by default from the file extension.  options: the fields of
    io.options.ExportOptions (title defaults to the object's label; node_offset,
    element_offset, part_offset, units, thickness, density, young, poisson, and for
    LS-DYNA inflation=True with end_time and the inflator values).
    """
    if not is_mesh_feature(obj):
        raise AirbagFoldError(f"can only export a BagMesh, a Fold or a Coarsen, got "
                              f"{getattr(obj, 'Label', obj)!r}")
    check(obj)
    options.setdefault("title", obj.Label)
    return export_formats.write(layered_mesh(obj), path, format, **options)


def export_lsdyna(obj, path, title=None, **options):
    """Write the object's mesh as an LS-DYNA keyword deck with reference geometry."""
    return export(obj, path, "k", title=title or obj.Label, **options)
