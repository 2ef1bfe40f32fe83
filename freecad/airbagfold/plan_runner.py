"""Run a plan: build the document through the console API, recompute, write the outputs.

Outputs (DIR/NAME.FCStd, DIR/NAME.k, DIR/report.json) are written only when everything
succeeded, each atomically, so a failed run leaves none of them behind.
"""
import json
import os
import shutil
import tempfile
import time

import FreeCAD

from . import api
from .core.errors import AirbagFoldError
from .io.atomic import atomic_write
from .io.lsdyna import keyword_deck
from .plan import load_plan, parse_plan


def _console_progress(message):
    FreeCAD.Console.PrintMessage(f"airbagfold: {message}\n")


def _outline(spec, doc, name):
    kind, values = next(iter(spec.items()))
    if kind == "disc":
        return api.disc_outline(values["diameter"], doc=doc, name=name)
    if kind == "rectangle":
        return api.rectangle_outline(values["width"], values["height"], doc=doc, name=name)
    if kind == "polygon":
        return api.polygon_outline(values["points"], doc=doc, name=name)
    return api.outline_from_file(values["file"], values["name"], doc=doc, name=name)


def _first_error(doc):
    for obj in doc.Objects:
        if "Invalid" in obj.State or "Error" in obj.State:
            status = obj.getStatusString() if hasattr(obj, "getStatusString") else "invalid"
            return f"{obj.Label}: {status}"
    return None


def build_document(plan, doc, progress=_console_progress):
    """Objects of the plan in `doc`, recomputed; returns the last mesh object."""
    bag_spec = plan["bag"]
    top = _outline(bag_spec["outline"], doc, "Outline")
    bottom = (_outline(bag_spec["bottom_outline"], doc, "BottomOutline")
              if bag_spec["bottom_outline"] else None)
    bag = api.make_bag(top, bottom, gap=bag_spec["gap"])
    mesh = api.make_bag_mesh(bag, size=plan["mesh"]["size"], elements=plan["mesh"]["elements"])
    last = mesh
    for i, fold in enumerate(plan["folds"]):
        options = {k: fold[k] for k in ("bend_resolution", "clearance") if k in fold}
        last = api.add_fold(last, fold["point"], fold["direction"], width=fold["width"],
                            side=fold["side"], sense=fold["sense"], name=f"Fold{i + 1:03d}",
                            **options)
    progress(f"meshing the bag (Gmsh, element size {plan['mesh']['size']:g} mm)"
             + (f" and folding it {len(plan['folds'])} times" if plan["folds"] else ""))
    started = time.time()
    doc.recompute()
    error = _first_error(doc)
    if error:
        raise AirbagFoldError(error)
    progress(f"meshed and folded in {time.time() - started:.1f} s: "
              f"{last.NodeCount} nodes, {last.ElementCount} elements")
    return last


def run_plan(plan, out_dir, progress=_console_progress):
    """Run a plan (a path or an already parsed dict) into out_dir; returns the report."""
    if isinstance(plan, str):
        plan = load_plan(plan)
    elif "export" not in plan or "folds" not in plan:
        plan = parse_plan(plan)
    out_dir = os.path.abspath(out_dir)
    if os.path.exists(out_dir) and not os.path.isdir(out_dir):
        raise AirbagFoldError(f"output folder {out_dir!r} is a file")
    name = plan["name"]
    doc = FreeCAD.newDocument(name)
    staging = None
    try:
        mesh = build_document(plan, doc, progress)
        report = {"plan": name, "mesh_object": mesh.Name, **api.report(mesh)}
        deck = keyword_deck(api.layered_mesh(mesh), title=name) if "k" in plan["export"] else None
        os.makedirs(out_dir, exist_ok=True)
        staging = tempfile.mkdtemp(prefix=f".{name}.", dir=out_dir)
        doc.saveAs(os.path.join(staging, f"{name}.FCStd"))
        outputs = [f"{name}.FCStd"]
        if deck is not None:
            with atomic_write(os.path.join(staging, f"{name}.k")) as handle:
                handle.write(deck)
            outputs.append(f"{name}.k")
        with atomic_write(os.path.join(staging, "report.json"), encoding="utf-8") as handle:
            json.dump(report, handle, indent=2)
            handle.write("\n")
        outputs.append("report.json")
        for item in outputs:
            os.replace(os.path.join(staging, item), os.path.join(out_dir, item))
        progress("wrote " + ", ".join(os.path.join(out_dir, item) for item in outputs))
        return report
    finally:
        FreeCAD.closeDocument(doc.Name)
        if staging:
            shutil.rmtree(staging, ignore_errors=True)
