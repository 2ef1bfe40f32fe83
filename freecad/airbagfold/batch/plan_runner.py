"""Run a plan: build the document through the console API, recompute, write the outputs.

Outputs (DIR/NAME.FCStd, a DIR/NAME.<format> deck per plan export, DIR/report.json, the
step pictures) are published together only when everything succeeded, so a failed run
leaves none of them behind and a re-run replaces the earlier run's set.
"""
import json
import os
import time

import FreeCAD

from .. import api
from ..core.errors import AirbagFoldError
from ..features.base import stage_listener
from ..io import formats
from ..io.atomic import atomic_write
from ..io.render import render_png
from .output_folder import OutputFolder, plan_results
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
        message = api.error_of(obj)
        if message:
            return message if message.startswith(obj.Label) else f"{obj.Label}: {message}"
    return None


def _fold_step(base, i, fold):
    """The plan's fold entry i after `base`: a Fold, or a Roll, Zigzag or Tuck when the
    entry has a "roll", "zigzag" or "tuck" object."""
    keys = {k: v for k, v in fold.items() if k not in ("roll", "zigzag", "tuck")}
    if "tuck" in fold:
        return api.add_tuck(base, name=f"Tuck{i + 1:03d}", **keys, **fold["tuck"])
    if "roll" in fold:
        return api.add_roll(base, name=f"Roll{i + 1:03d}", **keys, **fold["roll"])
    if "zigzag" in fold:
        return api.add_zigzag(base, name=f"Zigzag{i + 1:03d}", **keys, **fold["zigzag"])
    return api.add_fold(base, name=f"Fold{i + 1:03d}", **keys)


def build_document(plan, doc, progress=_console_progress):
    """Objects of the plan in `doc`, recomputed; returns the mesh objects in order (the
    BagMesh or ImportedBag, then each Fold)."""
    bag_spec = plan["bag"]
    if "mesh" in bag_spec:
        imported = bag_spec["mesh"]
        steps = [api.add_imported_bag(imported["file"], imported["format"],
                                      gap=imported["gap"], doc=doc,
                                      vents=imported["vents"],
                                      vent_sets=imported["vent_sets"])]
        first = f"importing {os.path.basename(imported['file'])}"
    else:
        top = _outline(bag_spec["outline"], doc, "Outline")
        bottom = (_outline(bag_spec["bottom_outline"], doc, "BottomOutline")
                  if bag_spec["bottom_outline"] else None)
        bag = api.add_bag(top, bottom, gap=bag_spec["gap"])
        steps = [api.add_bag_mesh(bag, **plan["mesh"])]
        first = f"meshing the bag (Gmsh, element size {plan['mesh']['size']:g} mm)"
    for i, fold in enumerate(plan["folds"]):
        steps.append(_fold_step(steps[-1], i, fold))
    if plan.get("coarsen") is not None:
        steps.append(api.add_coarsen(steps[-1], name="Coarsen", **plan["coarsen"]))
    progress(first + (f" and folding it {len(plan['folds'])} times" if plan["folds"] else ""))
    started = time.time()
    for k, obj in enumerate(steps):
        # step by step (each with what it depends on), so that a long plan shows progress
        step_started = time.time()
        with stage_listener(progress):
            doc.recompute([obj])
        error = _first_error(doc)
        if error:
            raise AirbagFoldError(error)
        progress(f"step {k + 1} of {len(steps)}, {obj.Label}: {obj.ElementCount} elements "
                 f"in {time.time() - step_started:.1f} s")
    progress(f"meshed and folded in {time.time() - started:.1f} s: "
              f"{steps[-1].NodeCount} nodes, {steps[-1].ElementCount} elements")
    return steps


def step_summary(obj):
    """Figures of one step (the flat mesh or a fold) for the report."""
    figures = api.report(obj)
    summary = {"object": obj.Name, "label": obj.Label,
               "area_mm2": figures["area_mm2"]["total"],
               "area_change_percent": figures["area_change_percent"],
               "layers": figures["layers"], "extent_mm": figures["extent_mm"],
               "nodes": figures["nodes"], "elements": figures["elements"]}
    if hasattr(obj, "FoldSeconds"):
        summary["fold_seconds"] = obj.FoldSeconds
    if hasattr(obj, "CoarsenSeconds"):
        summary["coarsen_seconds"] = obj.CoarsenSeconds
    return summary


def _inflated_volume(mesh, plan, progress):
    """The paper's inflated-volume measure of the result, its progress lines on the run's
    progress; a solve that stops short is a warning."""
    with stage_listener(progress):
        measured = api.inflated_volume(mesh, **plan["inflated_volume"])
    if not measured["converged"]:
        progress(f"warning: the inflation solves stopped at a residual of "
                 f"{max(measured['residuals']):.2g} (converged at {measured['tolerance']:g}): "
                 "the inflated volumes are not settled")
    return measured


def run_plan(plan, out_dir, progress=_console_progress, pictures=True):
    """Run a plan (a path or an already parsed dict) into out_dir; returns the report.

    The output folder is locked and checked writable before any work; results appear
    together when all are written (output_folder.OutputFolder). With pictures, each step
    (flat bag, every fold) is drawn to NAME_step<k>.png."""
    if isinstance(plan, str):
        plan = load_plan(plan)
    elif "export" not in plan or "folds" not in plan:
        plan = parse_plan(plan)
    name = plan["name"]
    owns = plan_results(name, formats.FORMATS)
    with OutputFolder(out_dir, name, owns) as out:
        doc = FreeCAD.newDocument(name)
        try:
            steps = build_document(plan, doc, progress)
            mesh = steps[-1]
            check = api.check_report(mesh)
            ready = api.solver_readiness(mesh)
            warnings = api.result_warnings(mesh, check, ready)
            for warning in warnings:
                progress(f"warning: {warning['message']}")
            report = {"plan": name, "mesh_object": mesh.Name, **api.report(mesh),
                      "steps": [step_summary(obj) for obj in steps],
                      "check": check, "solver_readiness": ready,
                      "warnings": warnings}
            if plan.get("inflated_volume") is not None:
                report["inflated_volume"] = _inflated_volume(mesh, plan, progress)
            outputs = _write_results(plan, doc, steps, report, out.staging, pictures, progress)
        finally:
            FreeCAD.closeDocument(doc.Name)
        out.commit(outputs)
    progress("wrote " + ", ".join(os.path.join(out.path, item) for item in outputs))
    return report


def _write_results(plan, doc, steps, report, folder, pictures, progress):
    """Every result file of the run into `folder`; returns their names."""
    name, mesh = plan["name"], steps[-1]
    doc.saveAs(os.path.join(folder, f"{name}.FCStd"))
    outputs = [f"{name}.FCStd"]
    for fmt in dict.fromkeys(plan["export"]):       # each format once, in plan order
        deck = f"{name}.{fmt}"
        options = {"title": name, **plan.get("export_options", {})}
        formats.write(api.layered_mesh(mesh), os.path.join(folder, deck), fmt, **options)
        outputs.append(deck)
    with atomic_write(os.path.join(folder, "report.json"), encoding="utf-8") as handle:
        json.dump(report, handle, indent=2)
        handle.write("\n")
    outputs.append("report.json")
    if pictures:
        for k, obj in enumerate(steps):
            picture = f"{name}_step{k}.png"
            title = f"{name}: {'flat bag' if k == 0 else f'after fold {k}'}"
            if getattr(obj, "FoldPoints", None):           # a Roll or a Zigzag
                title = f"{name}: after {obj.Label} ({len(obj.FoldPoints)} folds)"
            if hasattr(obj, "CoarsenSeconds"):
                title = f"{name}: coarsened"
            render_png(api.layered_mesh(obj), os.path.join(folder, picture), title,
                       z_scale=5.0 if k else 1.0)
            outputs.append(picture)
            if k:                                    # the flat bag is unstrained
                picture = f"{name}_step{k}_strain.png"
                render_png(api.layered_mesh(obj), os.path.join(folder, picture),
                           title + ", strain", z_scale=5.0, colour_by="strain")
                outputs.append(picture)
        progress(f"drew {len(outputs) - len(plan['export']) - 2} pictures")
    return outputs
