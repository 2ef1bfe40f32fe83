"""Probe: tucks along random lines of Gmsh discs, each sound or refused with a reason.

Run: tools/freecad-python benchmarks/tuck_lines_probe.py [--count 12] [--seed 3]
Meshes the 300 mm and the 640 mm disc at 10 mm (real Gmsh through FreeCAD) and tucks each
along `count` lines at random angles, 0.3 to 0.93 of the radius from the centre, the part
beyond the line (away from the centre) moving; prints for each the refusal, or whether
the result is sound (no self-intersection, closed, oriented, clearance at least 0.2 mm
between fabric 30 mm apart on the reference), its largest stretch and the rim's.
"""
import argparse
import os
import sys

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--count", type=int, default=12)
    parser.add_argument("--seed", type=int, default=3)
    args = parser.parse_args()
    from freecad.airbagfold.adapters.freecad_env import ensure_freecad
    FreeCAD = ensure_freecad()
    from freecad.airbagfold import api
    from freecad.airbagfold.core import topology
    from freecad.airbagfold.core.errors import AirbagFoldError
    from freecad.airbagfold.core.fidelity import fidelity_figures
    from freecad.airbagfold.core.intersect import min_clearance, self_intersections
    from freecad.airbagfold.core.tuck import TuckSpec, tuck
    doc = FreeCAD.newDocument("probe")
    for diameter in (300, 640):
        mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(diameter, doc=doc)), size=10)
        doc.recompute()
        bag, radius = api.layered_mesh(mesh), diameter / 2
        rng = np.random.default_rng(args.seed)
        counts = {"sound": 0, "refused": 0, "unsound": 0}
        for _ in range(args.count):
            angle, offset = rng.uniform(0, np.pi), rng.uniform(0.3, 0.93) * radius
            d = (np.cos(angle), np.sin(angle))
            spec = TuckSpec((-offset * d[1], offset * d[0]), d, side="left")
            try:
                out = tuck(bag, spec)
            except AirbagFoldError as refused:
                counts["refused"] += 1
                print(f"{diameter} mm, line {offset:5.1f} mm out: refused: {refused}")
                continue
            edges = topology.edge_use_report(out.elements, out.n_nodes)
            clearance = min_clearance(out, 30.0)[0]
            sound = (len(self_intersections(out)) == 0 and edges["boundary_edges"] == 0
                     and edges["nonmanifold_edges"] == 0 and clearance >= 0.2
                     and topology.inconsistent_edge_count(out.elements, out.n_nodes) == 0)
            counts["sound" if sound else "unsound"] += 1
            figures = fidelity_figures(out)
            print(f"{diameter} mm, line {offset:5.1f} mm out: "
                  f"{'sound' if sound else 'UNSOUND'}, stretch "
                  f"{figures['stretch_max_percent']:.2f} %, rim "
                  f"{figures['by_kind']['rim']['stretch_max_percent']:.2f} %, clearance "
                  f"{clearance:.3f} mm", flush=True)
        print(f"{diameter} mm: {counts}")


if __name__ == "__main__":
    main()
