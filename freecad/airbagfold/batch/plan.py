"""Plan files: JSON descriptions of a bag, its mesh, its folds and its exports.

Parsing and validation only (pure Python); plan_runner.py builds the document.  Unknown
keys, wrong types and bad values are errors that name the offending key and value; values
follow the rules of core/parameters.py, as in the console API.
"""
import json
import os
import re

from ..core.errors import AirbagFoldError
from ..core.parameters import (BAG, COARSEN, FOLD, IMPORT, INFLATION, MESH, OUTLINE,
                               REMESH_AFTER_IMPORT, ROLL, TUCK, ZIGZAG, OneOf,
                               Parameter)
from ..core.vents import vent_node_ids, vent_set_keys
from ..io.mesh_import import IMPORT_FORMATS
from ..io.options import ExportOptions

OUTLINE_KINDS = ("disc", "rectangle", "polygon", "sketch")
EXPORT_FORMAT = Parameter("export", "k", "", OneOf(("k", "pc", "rad", "inp", "bdf", "vtu")),
                          "A solver format (io.formats.FORMATS names)")


class PlanError(AirbagFoldError):
    """A plan that cannot be run; the message names the offending key."""


def _keys(value, where, required=(), optional=()):
    if not isinstance(value, dict):
        raise PlanError(f"{where}: expected an object, got {json.dumps(value)}")
    unknown = sorted(set(value) - set(required) - set(optional))
    if unknown:
        allowed = ", ".join(sorted(set(required) | set(optional)))
        raise PlanError(f"{where}: unknown key {unknown[0]!r} (allowed: {allowed})")
    for key in required:
        if key not in value:
            raise PlanError(f"{where}: missing key {key!r}")
    return value


def _checked(parameter, value, where):
    """The value by the parameter's rule (core/parameters.py), or a PlanError naming the key
    and the value as JSON."""
    return parameter.check(value, where, show=json.dumps, error=PlanError)


def _parameters(value, where, group, names, defaults=False):
    """{name: checked value} of the group's parameters `names` in `value` (an object of the
    plan at `where`); with `defaults`, a missing one gets its default, else it is left out
    (the API's default applies)."""
    found = {}
    for name in names:
        if name in value:
            found[name] = _checked(group[name], value[name], f"{where}.{name}")
        elif defaults:
            found[name] = group[name].default
    return found


def _string(value, where):
    if not isinstance(value, str) or not value:
        raise PlanError(f"{where}: expected a non-empty string, got {json.dumps(value)}")
    return value


def _outline(value, where, base_dir):
    if not isinstance(value, dict) or len(value) != 1:
        raise PlanError(f"{where}: expected one of {{{', '.join(OUTLINE_KINDS)}}}, "
                        f"got {json.dumps(value)}")
    kind, spec = next(iter(value.items()))
    here = f"{where}.{kind}"
    if kind == "disc":
        _keys(spec, here, required=("diameter",))
        return {"disc": _parameters(spec, here, OUTLINE, ("diameter",))}
    if kind == "rectangle":
        _keys(spec, here, required=("width", "height"))
        return {"rectangle": _parameters(spec, here, OUTLINE, ("width", "height"))}
    if kind == "polygon":
        _keys(spec, here, required=("points",))
        pts = spec["points"]
        if not isinstance(pts, list) or len(pts) < 3:
            raise PlanError(f"{here}.points: expected a list of at least 3 [x, y] points")
        return {"polygon": {"points": [_checked(OUTLINE["point"], p, f"{here}.points[{i}]")
                                       for i, p in enumerate(pts)]}}
    if kind == "sketch":
        _keys(spec, here, required=("file",), optional=("name",))
        path = _string(spec["file"], here + ".file")
        full = path if os.path.isabs(path) else os.path.join(base_dir, path)
        if not os.path.isfile(full):
            raise PlanError(f"{here}.file: file {path!r} not found (looked at {full})")
        name = _string(spec.get("name", "Sketch"), here + ".name")
        return {"sketch": {"file": os.path.abspath(full), "name": name}}
    raise PlanError(f"{where}: unknown outline kind {kind!r} "
                    f"(allowed: {', '.join(OUTLINE_KINDS)})")


IMPORT_FORMAT = Parameter("format", None, "", OneOf(tuple(IMPORT_FORMATS)),
                          "The imported mesh's format (io.mesh_import.IMPORT_FORMATS names)")


def _imported_mesh(value, where, base_dir):
    """plan.bag.mesh: the flat bag mesh read from a file (an ImportedBag)."""
    _keys(value, where, required=("file",), optional=("format", "gap", "vents", "vent_sets"))
    path = _string(value["file"], where + ".file")
    full = path if os.path.isabs(path) else os.path.join(base_dir, path)
    if not os.path.isfile(full):
        raise PlanError(f"{where}.file: file {path!r} not found (looked at {full})")
    spec = {"file": os.path.abspath(full), "format": None,
            **_parameters(value, where, IMPORT, ("gap",), defaults=True)}
    if "format" in value:
        spec["format"] = _checked(IMPORT_FORMAT, value["format"], where + ".format")
    spec["vents"] = vent_node_ids(value.get("vents"), where + ".vents", PlanError)
    spec["vent_sets"] = vent_set_keys(value.get("vent_sets"), where + ".vent_sets", PlanError)
    return spec


def _bag(data, base_dir):
    """plan.bag (and plan.mesh): an outline bag meshed by Gmsh, or an imported mesh."""
    bag = data["bag"]
    if isinstance(bag, dict) and "mesh" in bag:
        _keys(bag, "plan.bag", required=("mesh",))
        if "mesh" in data:
            raise PlanError("plan.mesh: not used with plan.bag.mesh (the imported mesh is "
                            "the bag's mesh); remove it")
        return {"mesh": _imported_mesh(bag["mesh"], "plan.bag.mesh", base_dir)}, None
    bag = _keys(bag, "plan.bag", required=("outline",), optional=("bottom_outline", "gap"))
    if "mesh" not in data:
        raise PlanError("plan: missing key 'mesh' (or give plan.bag.mesh, an imported mesh)")
    mesh = _keys(data["mesh"], "plan.mesh", required=("size",),
                 optional=("elements", "max_elements"))
    return ({"outline": _outline(bag["outline"], "plan.bag.outline", base_dir),
             "bottom_outline": (_outline(bag["bottom_outline"], "plan.bag.bottom_outline",
                                         base_dir) if "bottom_outline" in bag else None),
             **_parameters(bag, "plan.bag", BAG, ("gap",), defaults=True)},
            _parameters(mesh, "plan.mesh", MESH, ("size", "elements", "max_elements"),
                        defaults=True))


FOLD_KEYS = ("point", "direction", "width", "side", "sense")
FOLD_OPTIONS = ("bend_resolution", "clearance", "relax")


# a fold entry may make a roll or a zigzag of it: its keys give the first fold, and one of
# these objects the sequence's own parameters (required ones first)
SEQUENCES = {"roll": (ROLL, (), ("turns", "length", "first_width", "margin")),
             "zigzag": (ZIGZAG, ("pitch",), ("count", "first_width"))}


# a fold entry with a "tuck" object is a tuck: the entry gives its line and side (and the
# clearance), the object the tuck's own parameters (every one optional)
TUCK_KEYS = ("point", "direction", "side")
TUCK_OPTIONS = ("width", "depth", "ramp", "bend_resolution", "inner")


def _tuck(value, where):
    _keys(value, where, required=TUCK_KEYS, optional=("clearance", "tuck"))
    tuck = _parameters(value, where, TUCK, TUCK_KEYS + ("clearance",))
    _keys(value["tuck"], f"{where}.tuck", optional=TUCK_OPTIONS)
    tuck["tuck"] = _parameters(value["tuck"], f"{where}.tuck", TUCK, TUCK_OPTIONS)
    return tuck


def _fold(value, where):
    if isinstance(value, dict) and "tuck" in value:
        return _tuck(value, where)
    kinds = [kind for kind in SEQUENCES if isinstance(value, dict) and kind in value]
    _keys(value, where, required=FOLD_KEYS, optional=FOLD_OPTIONS + tuple(kinds[:1]))
    fold = _parameters(value, where, FOLD, FOLD_KEYS + FOLD_OPTIONS)
    for kind in kinds:
        group, required, optional = SEQUENCES[kind]
        here = f"{where}.{kind}"
        _keys(value[kind], here, required=required, optional=optional)
        fold[kind] = _parameters(value[kind], here, group, required + optional)
    return fold


def _coarsen(value, where):
    """The Coarsen step after the last fold (an object: every key optional, the API's
    defaults apply)."""
    _keys(value, where, optional=tuple(COARSEN))
    return _parameters(value, where, COARSEN, tuple(COARSEN))


def _inflated_volume(value, where):
    """The inflated-volume measure of the result: None (false, the default), or its options
    (true: the defaults; an object: its `pressure` in MPa)."""
    if value is False or value is True:
        return {} if value else None
    if not isinstance(value, dict):
        raise PlanError(f"{where}: expected true, false or an object, got {json.dumps(value)}")
    _keys(value, where, optional=("pressure",))
    return _parameters(value, where, INFLATION, ("pressure",))


def parse_plan(data, base_dir="."):
    """Validate a plan (already decoded from JSON); returns it with defaults filled in."""
    _keys(data, "plan", required=("name", "bag"),
          optional=("mesh", "folds", "coarsen", "export", "export_options",
                    "inflated_volume"))
    name = _string(data["name"], "plan.name")
    if not re.fullmatch(r"[A-Za-z0-9_][A-Za-z0-9_.-]*", name):
        raise PlanError(f"plan.name: {name!r} must be a file name "
                        "(letters, digits, '_', '.', '-')")
    bag, mesh = _bag(data, base_dir)
    plan = {"name": name, "bag": bag, "mesh": mesh}
    folds = data.get("folds", [])
    if not isinstance(folds, list):
        raise PlanError(f"plan.folds: expected a list, got {json.dumps(folds)}")
    plan["folds"] = [_fold(f, f"plan.folds[{i}]") for i, f in enumerate(folds)]
    # a folded bag is coarsened by default (the fold's cut leaves specks that set the time
    # step); false switches it off, true or an object (its options) switches it on
    coarsen = data.get("coarsen", bool(plan["folds"]))
    plan["coarsen"] = (None if coarsen is False else {} if coarsen is True
                       else _coarsen(coarsen, "plan.coarsen"))
    if plan["coarsen"] is not None and "mesh" in bag:
        plan["coarsen"].setdefault("remesh", REMESH_AFTER_IMPORT)
    plan["inflated_volume"] = _inflated_volume(data.get("inflated_volume", False),
                                               "plan.inflated_volume")
    exports = data.get("export", [EXPORT_FORMAT.default])
    if not isinstance(exports, list):
        raise PlanError(f"plan.export: expected a list, got {json.dumps(exports)}")
    plan["export"] = [_checked(EXPORT_FORMAT, e, f"plan.export[{i}]")
                      for i, e in enumerate(exports)]
    plan["export_options"] = _export_options(data.get("export_options", {}),
                                             "plan.export_options")
    others = sorted(set(plan["export"]) - {"k"})
    if plan["export_options"].get("inflation") and others:
        raise PlanError(f"plan.export_options.inflation: inflation decks are LS-DYNA only, "
                        f"but the plan also exports {', '.join(others)}")
    return plan


def _export_options(value, where):
    """Options of every export (the fields of io.options.ExportOptions), checked now so
    that a bad value stops the plan before anything is built."""
    if not isinstance(value, dict):
        raise PlanError(f"{where}: expected an object, got {json.dumps(value)}")
    options = {k: (tuple(v) if k == "units" and isinstance(v, list) else v)
               for k, v in value.items()}
    try:
        ExportOptions.of(**options)
    except AirbagFoldError as exc:
        raise PlanError(f"{where}: {exc}") from None
    return options


def load_plan(path):
    """Read and validate a plan file."""
    try:
        with open(path, encoding="utf-8") as handle:
            data = json.load(handle)
    except FileNotFoundError:
        raise PlanError(f"plan file {path!r} not found") from None
    except json.JSONDecodeError as exc:
        raise PlanError(f"plan file {path!r} is not valid JSON: {exc}") from None
    return parse_plan(data, base_dir=os.path.dirname(os.path.abspath(path)))
