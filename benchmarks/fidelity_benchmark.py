"""Benchmark: the fold fidelity figures of a plan, step by step (core/fidelity.py).

Run: tools/freecad-python benchmarks/fidelity_benchmark.py [--plan PLAN]
Builds the plan's document (default: the demo, examples/paper_case_study.json; real Gmsh
through FreeCAD) and prints per step: elements, its seconds, the largest stretch (and the
kind that carries it), the 99th percentile of |edge strain|, the shares of the fabric with
an edge strained over 1 % and over 5 %, the share stretched over 1 %, the strain cost the
fold minimises between its attempts (fidelity.strain_cost) and the total area change.
"""
import argparse
import os
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plan", default=os.path.join(REPO, "examples", "paper_case_study.json"))
    args = parser.parse_args()
    from freecad.airbagfold.adapters.freecad_env import ensure_freecad
    FreeCAD = ensure_freecad()
    from freecad.airbagfold import api
    from freecad.airbagfold.core.fidelity import fidelity_figures, strain_cost
    from freecad.airbagfold.core.geometry import element_areas
    from freecad.airbagfold.batch.plan import load_plan
    from freecad.airbagfold.batch.plan_runner import build_document
    doc = FreeCAD.newDocument("FidelityBenchmark")
    try:
        steps = build_document(load_plan(args.plan), doc, progress=lambda m: None)
        columns = ("step", "elements", "s", "max stretch %", "(kind)", "p99 %", ">1 %",
                   ">5 %", "str>1 %", "cost", "area %")
        row = "{:<10} {:>8} {:>6} {:>13} {:>16} {:>6} {:>6} {:>6} {:>7} {:>6} {:>9}"
        print(row.format(*columns))
        for obj in steps:
            mesh = api.layered_mesh(obj)
            figures = fidelity_figures(mesh)
            shares = figures["fabric_area_share_percent"]
            kinds = figures["by_kind"]
            worst = max(kinds, key=lambda k: kinds[k]["stretch_max_percent"])
            area = element_areas(mesh.positions, mesh.elements).sum()
            ref = element_areas(mesh.reference, mesh.elements).sum()
            seconds = getattr(obj, "FoldSeconds", float("nan"))
            values = (obj.Label, mesh.n_elements, "%.2f" % seconds,
                      "%.1f" % figures["stretch_max_percent"], f"({worst})",
                      "%.1f" % figures["abs_p99_percent"], "%.1f" % shares["over_1_percent"],
                      "%.2f" % shares["over_5_percent"],
                      "%.1f" % shares["stretched_over_1_percent"], "%.2f" % strain_cost(mesh),
                      "%.5f" % (100 * (area / ref - 1)))
            print(row.format(*values), flush=True)
    finally:
        FreeCAD.closeDocument(doc.Name)


if __name__ == "__main__":
    main()
