"""The console API: what a user types in FreeCAD's Python console, and what plans run.

    from freecad.airbagfold import api
    doc = App.newDocument("Bag")
    outline = api.disc_outline(640, doc=doc)          # mm
    bag = api.add_bag(outline, gap=0.4)
    mesh = api.add_bag_mesh(bag, size=10, elements="quad")
    doc.recompute()
    api.require_valid(mesh)                           # raises with the reason if invalid
    print(api.report(mesh)["area_mm2"]["total"])
    api.export_lsdyna(mesh, "/tmp/bag.k")

Every feature is added by an `add_*` call after the object it follows (its first
argument); defaults and rules of their parameters are those of core/parameters.py.
Everything works without the GUI; with the GUI up, objects get their view providers.
"""
import functools
import os
import warnings

import FreeCAD
import ObjectsFem

from .adapters import outline_sketch
from .core.errors import AirbagFoldError
from .core.report import mesh_report
from .core.vents import vent_node_ids, vent_set_keys
from .core.parameters import (BAG, CHECK, COARSEN, FOLD, IMPORT, INFLATION, MESH, OUTLINE,
                              ROLL, TUCK, ZIGZAG, checked)
from .features.bag import Bag
from .features.bag_mesh import BagMesh
from .features.imported_bag import AUTOMATIC, ImportedBag, import_mesh
from .features.base import (LayeredMeshStore, is_mesh_feature, progress_lines,
                            upstream_bag_mesh)
from .features import fold_line
from .features.fold import Fold
from .features.fold_sequence import Roll, Zigzag
from .features.tuck import Tuck
from .features import expand as sequence_expansion
from .features.coarsen import Coarsen
from .features.check import Check, stored_report
from .core.check import CheckSpec, check_mesh
from .core import quality_limits
from .core.inflation import InflationSpec, inflated_volume_ratio
from .core.quality_limits import ResultLimits
from .adapters.gmsh_mesher import gmsh_source_property
from .io import formats as export_formats

if FreeCAD.GuiUp:
    from .gui import view_providers

__all__ = ["disc_outline", "rectangle_outline", "polygon_outline", "outline_from_file",
           "add_bag", "add_bag_mesh", "add_imported_bag", "add_fold", "add_roll",
           "add_zigzag", "add_tuck", "expand", "add_coarsen", "add_check", "check_report",
           "layered_mesh", "report", "require_valid", "result_warnings", "solver_readiness",
           "inflated_volume", "export_lsdyna", "export", "AirbagFoldError",
           # deprecated aliases, removed in 0.3
           "make_bag", "make_bag_mesh", "make_check", "check"]


def _document(doc):
    doc = doc or FreeCAD.ActiveDocument
    return doc if doc is not None else FreeCAD.newDocument("Airbag")


def disc_outline(diameter, doc=None, name="Outline"):
    """Sketch of a disc outline, diameter in mm, centred on the origin."""
    return outline_sketch.disc_sketch(_document(doc), OUTLINE["diameter"].check(diameter),
                                      name)


def rectangle_outline(width, height, doc=None, name="Outline"):
    """Sketch of a width x height rectangle (mm) centred on the origin."""
    return outline_sketch.rectangle_sketch(_document(doc), OUTLINE["width"].check(width),
                                           OUTLINE["height"].check(height), name)


def polygon_outline(points, doc=None, name="Outline"):
    """Sketch of a closed polygon through [(x, y), ...] in mm (either orientation)."""
    corners = [OUTLINE["point"].check(point, f"points[{i}]") for i, point in enumerate(points)]
    return outline_sketch.polygon_sketch(_document(doc), corners, name)


def outline_from_file(path, sketch="Sketch", doc=None, name="Outline"):
    """Copy of the sketch named `sketch` from the FCStd file at `path`."""
    return outline_sketch.sketch_from_file(_document(doc), path, sketch, name)


def _set_properties(obj, group, values):
    """Each checked value of the group's parameters into the feature property that holds it."""
    for name, value in values.items():
        setattr(obj, group[name].feature_property, value)


def _feature_after(base, type_id, proxy, name, group, values):
    """A new `proxy` feature whose Base is the mesh feature `base`, its parameters set to
    the checked `values`."""
    obj = base.Document.addObject(type_id, name)
    proxy(obj)
    obj.Base = base
    _set_properties(obj, group, values)
    return obj


def _view_provider(obj):
    if FreeCAD.GuiUp:
        view_providers.attach(obj)


def add_bag(outline, bottom_outline=None, gap=BAG["gap"].default, name="Bag"):
    """Bag feature on an outline sketch (and an optional different bottom outline).

    gap: distance between the panels in mm (> 0).
    """
    if outline is None or not outline.isDerivedFrom("Sketcher::SketchObject"):
        raise AirbagFoldError(f"outline must be a sketch, got {outline!r}")
    if bottom_outline is not None and not bottom_outline.isDerivedFrom("Sketcher::SketchObject"):
        raise AirbagFoldError(f"bottom_outline must be a sketch, got {bottom_outline!r}")
    gap = BAG["gap"].check(gap)
    doc = outline.Document
    obj = doc.addObject("Part::FeaturePython", name)
    Bag(obj)
    obj.Outline = outline
    obj.BottomOutline = bottom_outline
    obj.Gap = gap
    _view_provider(obj)
    return obj


def add_bag_mesh(bag, size=MESH["size"].default, elements=MESH["elements"].default,
                 name="BagMesh", max_elements=MESH["max_elements"].default):
    """BagMesh feature after `bag`: Gmsh shell mesh, element size in mm, 'quad' or 'tria'.

    max_elements: a mesh estimated to have more elements is refused before Gmsh runs
    (0: no limit)."""
    if bag is None or not isinstance(getattr(bag, "Proxy", None), Bag):
        raise AirbagFoldError(f"bag must be a Bag object, got {bag!r}")
    values = checked(MESH, size=size, elements=elements, max_elements=max_elements)
    obj = ObjectsFem.makeMeshGmsh(bag.Document, name)
    BagMesh(obj)
    setattr(obj, gmsh_source_property(obj), bag)
    _set_properties(obj, MESH, values)
    _view_provider(obj)
    return obj


def add_imported_bag(path, format=None, gap=IMPORT["gap"].default, doc=None,
                     name="ImportedBag", vents=(), vent_sets=()):
    """ImportedBag feature: the flat bag mesh in the file at `path`, standing where a
    BagMesh stands (fold, coarsen, check and export it); its node, element and part ids
    are kept in every export.

    format: 'k' (LS-DYNA), 'inp' (Abaqus), 'bdf' (Nastran), 'vtu', 'vtk', 'msh', 'med';
    by default from the extension.  gap: mm the two panels of a shared-seam bag are set
    apart (a bag with a rim strip keeps its own).  vents: the ids of nodes on the edges of
    the bag's vent holes (one node per hole), which stay open in every export; vent_sets:
    node sets of the deck (LS-DYNA *SET_NODE ids, Abaqus *NSET names) holding nodes of
    vent edges, alike; any other opening is refused.  The file is read and checked first: a missing or unreadable file,
    or a bag that is not flat and closed but for its vents, raises AirbagFoldError and
    leaves the document as it was."""
    gap = IMPORT["gap"].check(gap)
    vents, vent_sets = vent_node_ids(vents), vent_set_keys(vent_sets)
    import_mesh(path, format, gap, vents, vent_sets)    # refuse a bad file first
    obj = _document(doc).addObject("Fem::FemMeshObjectPython", name)
    ImportedBag(obj)
    obj.File = os.path.abspath(os.fspath(path))
    obj.Format = AUTOMATIC if format is None else str(format).lower().lstrip(".")
    obj.Gap = gap
    obj.Vents = list(vents)
    obj.VentSets = list(vent_sets)
    _view_provider(obj)
    return obj


def _line_source(line):
    """LineSource value from `line`: an object, or (object, "Edge3") / (object, ["Edge3"])."""
    if isinstance(line, (tuple, list)):
        obj, sub = line
        return obj, [sub] if isinstance(sub, str) else list(sub)
    return line, []


def add_fold(base, point=None, direction=None, width=FOLD["width"].default,
             side=FOLD["side"].default, sense=FOLD["sense"].default,
             bend_resolution=FOLD["bend_resolution"].default,
             clearance=FOLD["clearance"].default, relax=FOLD["relax"].default, name="Fold",
             line=None):
    """Fold feature after `base` (a BagMesh, a Fold or a Coarsen).

    point (x, y) and direction (dx, dy) give the fold line in XY (mm); or `line` does: a
    sketch line, straight edge or datum line, as (object, "Edge3") or an object with one
    edge; the fold keeps following it (its LineSource property); width: distance
    between the innermost facing layers after the fold (mm); side: 'left' or 'right' of the
    direction moves; sense: 'anticlockwise' (+180 deg about the direction) or 'clockwise';
    bend_resolution: element rows per half turn (1 to 64); clearance: least gap kept (mm);
    relax: relax the strained fabric on its layers (see docs/method.md, Folds).
    """
    values = checked(FOLD, width=width, side=side, sense=sense,
                     bend_resolution=bend_resolution, clearance=clearance, relax=relax)
    return _fold_feature(base, Fold, name, FOLD, values, point, direction, line, "add_fold")


def _fold_feature(base, proxy, name, group, values, point, direction, line, caller):
    """A new Fold, Roll or Zigzag after `base`: its line from point and direction or from
    `line` (then followed, its LineSource), its other parameters the checked `values`."""
    if not is_mesh_feature(base):
        raise AirbagFoldError(f"base must be a BagMesh or a Fold (or a Coarsen), got {base!r}")
    if line is not None:
        source = _line_source(line)
        line_point, line_direction = fold_line.resolve(*source)
        point = point if point is not None else (line_point.x, line_point.y)
        direction = direction if direction is not None else (line_direction.x,
                                                             line_direction.y)
    if point is None and values.get("first_width"):
        point = (0.0, 0.0)                   # the first width places the line
    if point is None or direction is None:
        raise AirbagFoldError(f"{caller} needs a fold line: point and direction, or line")
    px, py = FOLD["point"].check(point)
    dx, dy = FOLD["direction"].check(direction)
    obj = _feature_after(base, "Fem::FemMeshObjectPython", proxy, name, group, values)
    obj.Point = FreeCAD.Vector(px, py, 0)
    obj.Direction = FreeCAD.Vector(dx, dy, 0)
    if line is not None:
        obj.LineSource = source
    _view_provider(obj)
    return obj


def add_roll(base, point=None, direction=None, turns=ROLL["turns"].default,
             length=ROLL["length"].default, first_width=ROLL["first_width"].default,
             width=ROLL["width"].default, side=ROLL["side"].default,
             sense=ROLL["sense"].default, margin=ROLL["margin"].default,
             bend_resolution=ROLL["bend_resolution"].default,
             clearance=ROLL["clearance"].default, relax=ROLL["relax"].default, name="Roll",
             line=None):
    """Roll feature after `base`: the part beyond the first line (`side` of it) rolled
    in `turns` simple folds, each over the same side in the same `sense`, each line placed
    beside the package the turns before it landed (docs/api.md, "Rolls and zigzags").

    point, direction or line: the first line, as for add_fold; first_width > 0 places it
    that far inside the edge of the moving side instead (mm); length > 0: as many turns
    as keep every line within `length` mm of that edge and inside the bag (turns is then
    ignored; a length beyond the bag rolls all of it); margin:
    flat fabric left between a turn's bend and the package (mm); width, side, sense,
    bend_resolution, clearance, relax: every simple fold's, as for add_fold.
    """
    values = checked(ROLL, turns=turns, length=length, first_width=first_width,
                     width=width, side=side, sense=sense, margin=margin,
                     bend_resolution=bend_resolution, clearance=clearance, relax=relax)
    return _fold_feature(base, Roll, name, ROLL, values, point, direction, line, "add_roll")


def add_zigzag(base, point=None, direction=None, pitch=ZIGZAG["pitch"].default,
               count=ZIGZAG["count"].default, first_width=ZIGZAG["first_width"].default,
               width=ZIGZAG["width"].default, side=ZIGZAG["side"].default,
               sense=ZIGZAG["sense"].default,
               bend_resolution=ZIGZAG["bend_resolution"].default,
               clearance=ZIGZAG["clearance"].default, relax=ZIGZAG["relax"].default,
               name="Zigzag", line=None):
    """Zigzag (accordion) feature after `base`: `count` simple folds along lines `pitch`
    mm apart, from the first line into its stationary side, the part beyond each line
    moving (`side`), the senses alternating from `sense` (docs/api.md, "Rolls and
    zigzags").

    point, direction or line: the first line, as for add_fold; first_width > 0 places it
    that far inside the edge of the moving side instead (mm; the first pleat should be
    no wider than the pitch); width, bend_resolution, clearance, relax: every simple
    fold's, as for add_fold.
    """
    values = checked(ZIGZAG, pitch=pitch, count=count, first_width=first_width,
                     width=width, side=side, sense=sense, bend_resolution=bend_resolution,
                     clearance=clearance, relax=relax)
    return _fold_feature(base, Zigzag, name, ZIGZAG, values, point, direction, line,
                         "add_zigzag")


def add_tuck(base, point=None, direction=None, width=TUCK["width"].default,
             side=TUCK["side"].default, depth=TUCK["depth"].default,
             ramp=TUCK["ramp"].default, bend_resolution=TUCK["bend_resolution"].default,
             clearance=TUCK["clearance"].default, inner=TUCK["inner"].default, name="Tuck",
             line=None):
    """Tuck feature after `base` (a BagMesh, a Fold, a Tuck, ...): the part beyond the line
    (`side` of it) pushed in between the stationary layers, its top layers turning down
    and its bottom layers up (docs/method.md, "Tucks").

    point, direction or line: the tuck line, as for add_fold; width: the gap each of the
    two bends keeps between its layers (mm); depth: how far in the stationary layers part
    (mm; 0: as deep as the part beyond the line reaches, no less); ramp: length over which
    the parted layers come together beyond the depth and toward the ends of the line
    (mm); bend_resolution: element rows per half turn (1 to 64); clearance: as for
    add_fold; inner: tuck only the layers inside the outer two, the flap of an earlier
    tuck (a tuck into a tuck, HyperCrash's DBL_TUCK), the outer layers staying.
    """
    values = checked(TUCK, width=width, side=side, depth=depth, ramp=ramp,
                     bend_resolution=bend_resolution, clearance=clearance, inner=inner)
    return _fold_feature(base, Tuck, name, TUCK, values, point, direction, line, "add_tuck")


def expand(obj):
    """Replace a Roll or Zigzag by the simple Folds of its last recompute, in order, for
    hand editing (what followed it follows the last Fold); returns the Folds.  The
    document needs a recompute after it (the Folds fold again).  Undoable in one step
    when run inside a transaction (the GUI's Expand command opens one)."""
    folds = sequence_expansion.expand(obj)
    for fold in folds:
        _view_provider(fold)
    return folds


def add_coarsen(base, target_size=COARSEN["target_size"].default,
                bend_rows=COARSEN["bend_rows"].default, tolerance=COARSEN["tolerance"].default,
                remesh=COARSEN["remesh"].default, name="Coarsen"):
    """Coarsen feature after `base` (a Fold, usually the last; any mesh feature works).

    target_size: target element size in mm (0: the BagMesh's element size); bend_rows:
    least element rows per half turn of a bend (1 to 64); tolerance: how far the coarse
    surface may lie from the input (mm); remesh: first mesh the refined planar facets anew
    through Gmsh (after an ImportedBag, remesh=False keeps most of its ids: plans and the
    GUI's Coarsen mesh pass it there, core/parameters.REMESH_AFTER_IMPORT).
    """
    if not is_mesh_feature(base):
        raise AirbagFoldError(f"base must be a BagMesh, Fold or Coarsen, got {base!r}")
    values = checked(COARSEN, target_size=target_size, bend_rows=bend_rows,
                     tolerance=tolerance, remesh=remesh)
    obj = _feature_after(base, "Fem::FemMeshObjectPython", Coarsen, name, COARSEN, values)
    _view_provider(obj)
    return obj


def add_check(base, E=CHECK["E"].default, rho=CHECK["rho"].default, nu=CHECK["nu"].default,
              clearance_separation=CHECK["clearance_separation"].default,
              measure_inflation=INFLATION["measure_inflation"].default,
              pressure=INFLATION["pressure"].default, name="Check"):
    """Check feature after `base` (a BagMesh, Fold or Coarsen): the FE check as read-only
    properties.  E in MPa, rho in t/mm^3; clearance_separation in mm (0: three element
    sizes); measure_inflation: also the paper's inflated-volume measure at `pressure` MPa
    (as inflated_volume(); tens of seconds at 10k elements)."""
    if not is_mesh_feature(base):
        raise AirbagFoldError(f"base must be a BagMesh, Fold or Coarsen, got {base!r}")
    values = checked(CHECK, E=E, rho=rho, nu=nu, clearance_separation=clearance_separation)
    inflation = checked(INFLATION, measure_inflation=measure_inflation, pressure=pressure)
    obj = _feature_after(base, "App::FeaturePython", Check, name, CHECK, values)
    _set_properties(obj, INFLATION, inflation)
    _view_provider(obj)
    return obj


def check_report(obj, E=CHECK["E"].default, rho=CHECK["rho"].default,
                 nu=CHECK["nu"].default,
                 clearance_separation=CHECK["clearance_separation"].default):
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
    require_valid(obj)
    spec = CheckSpec(**checked(CHECK, E=E, rho=rho, nu=nu,
                               clearance_separation=clearance_separation))
    figures, _, _ = check_mesh(layered_mesh(obj), spec)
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


def require_valid(obj):
    """The object, or AirbagFoldError with the reason if it, or anything it is built from,
    is in error, needs a recompute or has no mesh."""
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
    """The BagMesh or ImportedBag a mesh feature is folded from (the object itself for
    one of them)."""
    found = upstream_bag_mesh(obj)
    if found is None:
        raise AirbagFoldError(f"{obj.Label}: no BagMesh or ImportedBag upstream")
    return found


def _flat_time_step(obj, limits):
    return quality_limits.flat_time_step(layered_mesh(flat_bag(obj)), limits)


def solver_readiness(obj, limits=ResultLimits()):
    """Time-step figures of the object's mesh against its flat bag's least time step
    (flat_time_step_s, min_time_step_s and its element, elements_below_flat and
    added_mass_percent: what mass scaling to the flat bag's time step would add)."""
    require_valid(obj)
    return quality_limits.solver_readiness(layered_mesh(obj), _flat_time_step(obj, limits),
                                           limits)


def inflated_volume(obj, pressure=INFLATION["pressure"].default):
    """The paper's inflated-volume measure of the object's mesh (core/inflation.py): its bag
    inflated by `pressure` MPa with rest lengths from the reference and from the mesh; a
    dict of both volumes (litres), their ratio, the solves' residuals and steps, `converged`
    (False: a residual above InflationSpec.tolerance, the solve stopped short) and the
    seconds taken. Tens of seconds at 10k elements (benchmarks/inflation_benchmark.py);
    progress lines go to FreeCAD's console (a plan run's progress in a plan)."""
    require_valid(obj)
    spec = InflationSpec(pressure=INFLATION["pressure"].check(pressure))
    return inflated_volume_ratio(layered_mesh(obj), spec, progress_lines(obj.Label))


def result_warnings(obj, figures=None, ready=None, limits=ResultLimits()):
    """The quality limits the object's mesh exceeds, one dict per limit (what, how much,
    where, a message), judged against its flat bag's least time step; `figures`, `ready`:
    its check_report and solver_readiness, if computed already. An empty list: within
    every limit."""
    require_valid(obj)
    figures = figures or check_report(obj, E=limits.E, rho=limits.rho, nu=limits.nu)
    ready = ready or solver_readiness(obj, limits)
    return quality_limits.result_warnings(layered_mesh(obj), figures, ready, limits)


def report(obj):
    """Counts, area, closedness and element quality of the object's mesh (a dict)."""
    require_valid(obj)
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
    require_valid(obj)
    options.setdefault("title", obj.Label)
    return export_formats.write(layered_mesh(obj), path, format, **options)


def export_lsdyna(obj, path, title=None, **options):
    """Write the object's mesh as an LS-DYNA keyword deck with reference geometry."""
    return export(obj, path, "k", title=title or obj.Label, **options)


def _deprecated(function, old_name):
    """`function` under the name it had before 0.2, warning that the name goes in 0.3."""
    @functools.wraps(function)
    def alias(*args, **kwargs):
        warnings.warn(f"api.{old_name} is deprecated and goes in 0.3: use "
                      f"api.{function.__name__}", DeprecationWarning, stacklevel=2)
        return function(*args, **kwargs)
    alias.__name__ = alias.__qualname__ = old_name
    return alias


# the names of 0.1, kept for one release (docs/api.md, "Deprecated names")
make_bag = _deprecated(add_bag, "make_bag")
make_bag_mesh = _deprecated(add_bag_mesh, "make_bag_mesh")
make_check = _deprecated(add_check, "make_check")
check = _deprecated(require_valid, "check")
