"""Benchmark: the paper's inflated-volume measure (core/inflation.py) on the demo.

Run: tools/freecad-python benchmarks/inflation_benchmark.py [--plan PLAN] [--pressure MPa]
                                                             [--meshes flat,fold,last]
                                                             [--progress]
Builds the plan's document (default: the demo, examples/paper_case_study.json), then
inflates its flat bag, its last fold and its last step (the Coarsen plans end with; each
mesh once, if two are the same), or those --meshes names, each with rest lengths from the
reference and from the mesh itself (that solve starting from the first one's
equilibrium). Prints per mesh: elements, both volumes (litres), their ratio (the paper:
48.1 / 48.8 = 0.986 for its folder, 39 / 48.8 = 0.80 for SAFE EDITOR), each solve's
relative residual and Newton steps, and the time, wall clock and this process's CPU (the
machine may be shared).
"""
import argparse
import os
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plan", default=os.path.join(REPO, "examples", "paper_case_study.json"))
    parser.add_argument("--pressure", type=float, default=None, help="MPa")
    parser.add_argument("--progress", action="store_true",
                        help="print the solves' progress lines (residual and volume every "
                             "few Newton steps) to stderr")
    parser.add_argument("--meshes", default="flat,fold,last",
                        help="comma-separated: flat (the BagMesh), fold (the last fold), "
                             "last (the plan's last step)")
    args = parser.parse_args()
    names = args.meshes.split(",")
    unknown = sorted(set(names) - {"flat", "fold", "last"})
    if unknown:
        parser.error(f"--meshes: unknown {', '.join(unknown)}; choose from flat, fold, last")
    from freecad.airbagfold.adapters.freecad_env import ensure_freecad
    FreeCAD = ensure_freecad()
    from freecad.airbagfold import api
    from freecad.airbagfold.core.inflation import InflationSpec, inflated_volume_ratio
    from freecad.airbagfold.batch.plan import load_plan
    from freecad.airbagfold.batch.plan_runner import build_document
    spec = InflationSpec() if args.pressure is None else InflationSpec(pressure=args.pressure)
    doc = FreeCAD.newDocument("InflationBenchmark")
    try:
        steps = build_document(load_plan(args.plan), doc, progress=lambda m: None)
        print(f"pressure {spec.pressure:g} MPa, membrane stiffness {spec.membrane_stiffness:g} "
              "N/mm, tension-only edge springs")
        folds = [obj for obj in steps[1:] if hasattr(obj, "FoldSeconds")]
        chosen = {"flat": [steps[0]], "fold": folds[-1:], "last": [steps[-1]]}
        for obj in dict.fromkeys(obj for name in names for obj in chosen[name]):
            started, cpu = time.perf_counter(), time.process_time()
            f = inflated_volume_ratio(api.layered_mesh(obj), spec, progress=(
                (lambda line: print(line, file=sys.stderr)) if args.progress
                else (lambda line: None)))
            print(f"{obj.Label:<10} {obj.ElementCount:>7} elements: reference rest lengths "
                  f"{f['reference_litres']:.3f} L, own rest lengths {f['folded_litres']:.3f} L, "
                  f"ratio {f['ratio']:.4f}; residuals {f['residuals'][0]:.1e} "
                  f"{f['residuals'][1]:.1e}, steps {f['steps'][0]} {f['steps'][1]}, "
                  f"{time.perf_counter() - started:.1f} s ({time.process_time() - cpu:.1f} s "
                  "CPU)", flush=True)
    finally:
        FreeCAD.closeDocument(doc.Name)


if __name__ == "__main__":
    main()
