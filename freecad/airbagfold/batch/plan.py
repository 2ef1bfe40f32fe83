"""Plan files: JSON descriptions of a bag, its mesh, its folds and its exports.

Parsing and validation only (pure Python); plan_runner.py builds the document.  Unknown
keys, wrong types and bad values are errors that name the offending key and value.
"""
import json
import numbers
import os
import re

from ..core.errors import AirbagFoldError
from ..core.limits import DEFAULT_ELEMENT_LIMIT
from ..io.options import ExportOptions

DEFAULT_GAP = 0.4            # mm
DEFAULT_ELEMENTS = "quad"
EXPORT_FORMATS = ("k", "pc", "rad", "inp", "bdf", "vtu")   # io.formats.FORMATS names
ELEMENT_TYPES = ("quad", "tria")
OUTLINE_KINDS = ("disc", "rectangle", "polygon", "sketch")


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


def _number(value, where, positive=False):
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise PlanError(f"{where}: expected a number, got {json.dumps(value)}")
    value = float(value)
    if value != value or value in (float("inf"), float("-inf")):
        raise PlanError(f"{where}: expected a finite number, got {value}")
    if positive and value <= 0:
        raise PlanError(f"{where}: must be greater than 0, got {value:g}")
    return value


def _whole(value, where):
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise PlanError(f"{where}: expected a whole number >= 0, got {json.dumps(value)}")
    return value


def _string(value, where, choices=None):
    if not isinstance(value, str) or not value:
        raise PlanError(f"{where}: expected a non-empty string, got {json.dumps(value)}")
    if choices and value not in choices:
        raise PlanError(f"{where}: {value!r} is not one of {', '.join(choices)}")
    return value


def _point(value, where):
    if not isinstance(value, list) or len(value) != 2:
        raise PlanError(f"{where}: expected [x, y], got {json.dumps(value)}")
    return [_number(v, f"{where}[{i}]") for i, v in enumerate(value)]


def _outline(value, where, base_dir):
    if not isinstance(value, dict) or len(value) != 1:
        raise PlanError(f"{where}: expected one of {{{', '.join(OUTLINE_KINDS)}}}, "
                        f"got {json.dumps(value)}")
    kind, spec = next(iter(value.items()))
    here = f"{where}.{kind}"
    if kind == "disc":
        _keys(spec, here, required=("diameter",))
        return {"disc": {"diameter": _number(spec["diameter"], here + ".diameter", True)}}
    if kind == "rectangle":
        _keys(spec, here, required=("width", "height"))
        return {"rectangle": {"width": _number(spec["width"], here + ".width", True),
                              "height": _number(spec["height"], here + ".height", True)}}
    if kind == "polygon":
        _keys(spec, here, required=("points",))
        pts = spec["points"]
        if not isinstance(pts, list) or len(pts) < 3:
            raise PlanError(f"{here}.points: expected a list of at least 3 [x, y] points")
        return {"polygon": {"points": [_point(p, f"{here}.points[{i}]")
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


def _fold(value, where):
    _keys(value, where, required=("point", "direction", "width", "side", "sense"),
          optional=("bend_resolution", "clearance", "relax"))
    fold = {"point": _point(value["point"], where + ".point"),
            "direction": _point(value["direction"], where + ".direction"),
            "width": _number(value["width"], where + ".width", True),
            "side": _string(value["side"], where + ".side", ("left", "right")),
            "sense": _string(value["sense"], where + ".sense", ("clockwise", "anticlockwise"))}
    if fold["direction"][0] == 0 and fold["direction"][1] == 0:
        raise PlanError(f"{where}.direction: must not be [0, 0]")
    if "bend_resolution" in value:
        res = value["bend_resolution"]
        if isinstance(res, bool) or not isinstance(res, int) or res < 1:
            raise PlanError(f"{where}.bend_resolution: expected a whole number >= 1, "
                            f"got {json.dumps(res)}")
        fold["bend_resolution"] = res
    if "clearance" in value:
        fold["clearance"] = _number(value["clearance"], where + ".clearance", True)
    if "relax" in value:
        if not isinstance(value["relax"], bool):
            raise PlanError(f"{where}.relax: expected true or false, "
                            f"got {json.dumps(value['relax'])}")
        fold["relax"] = value["relax"]
    return fold


def _coarsen(value, where):
    """The Coarsen step after the last fold (an object: every key optional; defaults: the
    mesh size, 4 rows per bend, 0.05 mm, re-mesh of the refined facets on)."""
    _keys(value, where, optional=("target_size", "bend_rows", "tolerance", "remesh"))
    out = {}
    if "target_size" in value:
        out["target_size"] = _number(value["target_size"], where + ".target_size", True)
    if "bend_rows" in value:
        rows = value["bend_rows"]
        if isinstance(rows, bool) or not isinstance(rows, int) or not 1 <= rows <= 64:
            raise PlanError(f"{where}.bend_rows: expected a whole number from 1 to 64, "
                            f"got {json.dumps(rows)}")
        out["bend_rows"] = rows
    if "tolerance" in value:
        out["tolerance"] = _number(value["tolerance"], where + ".tolerance", True)
    if "remesh" in value:
        if not isinstance(value["remesh"], bool):
            raise PlanError(f"{where}.remesh: expected true or false, got "
                            f"{json.dumps(value['remesh'])}")
        out["remesh"] = value["remesh"]
    return out


def parse_plan(data, base_dir="."):
    """Validate a plan (already decoded from JSON); returns it with defaults filled in."""
    _keys(data, "plan", required=("name", "bag", "mesh"),
          optional=("folds", "coarsen", "export", "export_options"))
    name = _string(data["name"], "plan.name")
    if not re.fullmatch(r"[A-Za-z0-9_][A-Za-z0-9_.-]*", name):
        raise PlanError(f"plan.name: {name!r} must be a file name "
                        "(letters, digits, '_', '.', '-')")
    bag = _keys(data["bag"], "plan.bag", required=("outline",),
                optional=("bottom_outline", "gap"))
    mesh = _keys(data["mesh"], "plan.mesh", required=("size",),
                 optional=("elements", "max_elements"))
    plan = {
        "name": name,
        "bag": {"outline": _outline(bag["outline"], "plan.bag.outline", base_dir),
                "bottom_outline": (_outline(bag["bottom_outline"], "plan.bag.bottom_outline",
                                            base_dir) if "bottom_outline" in bag else None),
                "gap": _number(bag.get("gap", DEFAULT_GAP), "plan.bag.gap", True)},
        "mesh": {"size": _number(mesh["size"], "plan.mesh.size", True),
                 "elements": _string(mesh.get("elements", DEFAULT_ELEMENTS),
                                     "plan.mesh.elements", ELEMENT_TYPES),
                 "max_elements": _whole(mesh.get("max_elements", DEFAULT_ELEMENT_LIMIT),
                                        "plan.mesh.max_elements")},
    }
    folds = data.get("folds", [])
    if not isinstance(folds, list):
        raise PlanError(f"plan.folds: expected a list, got {json.dumps(folds)}")
    plan["folds"] = [_fold(f, f"plan.folds[{i}]") for i, f in enumerate(folds)]
    # a folded bag is coarsened by default (the fold's cut leaves specks that set the time
    # step); false switches it off, true or an object (its options) switches it on
    coarsen = data.get("coarsen", bool(plan["folds"]))
    plan["coarsen"] = (None if coarsen is False else {} if coarsen is True
                       else _coarsen(coarsen, "plan.coarsen"))
    exports = data.get("export", ["k"])
    if not isinstance(exports, list):
        raise PlanError(f"plan.export: expected a list, got {json.dumps(exports)}")
    plan["export"] = [_string(e, f"plan.export[{i}]", EXPORT_FORMATS)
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
