"""Benchmark: tucks on the paper's bag at about 40k and 160k elements.

Run: tools/freecad-python benchmarks/tuck_benchmark.py [--sizes 4.4 2.2] [--meshes DIR]
Meshes come from real Gmsh through FreeCAD (fold_benchmark.py's child; not timed); each
size then runs in its own process.  Times a tuck of the part beyond x = 200 on the flat
bag, then a second from the other side (x = -200), each with the penetration check on
(core/tuck), and prints the time of each, the elements, the area change, the largest edge
stretch and compression (signed edge strain, every kind) and the share of the fabric with
an edge strained over 1 % and 5 %.
"""
import json
import os
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path[:0] = [REPO, os.path.join(REPO, "benchmarks")]

from fold_benchmark import rows_by_size, size_arguments  # noqa: E402

Y = (0.0, 1.0)


def run_tucks(path):
    from freecad.airbagfold.core.fidelity import signed_edge_strain, strained_shares
    from freecad.airbagfold.core.geometry import element_areas
    from freecad.airbagfold.core.layered_mesh import LayeredMesh
    from freecad.airbagfold.core.tuck import TuckSpec, tuck
    flat = LayeredMesh.load(path)
    mesh, seconds = flat, []
    for spec in (TuckSpec((200.0, 0.0), Y, side="right"),
                 TuckSpec((-200.0, 0.0), Y, side="left")):
        started = time.perf_counter()
        mesh = tuck(mesh, spec)
        seconds.append(time.perf_counter() - started)
    area = element_areas(mesh.positions, mesh.elements).sum()
    ref = element_areas(mesh.reference, mesh.elements).sum()
    strain = signed_edge_strain(mesh).strain
    shares = strained_shares(mesh)
    return {"elements": flat.n_elements, "elements_after": mesh.n_elements,
            "tuck_seconds": seconds, "area_change_percent": 100 * (area / ref - 1),
            "stretch_max_percent": 100 * float(strain.max()),
            "compression_max_percent": -100 * float(strain.min()),
            "share_over_1": shares["over_1_percent"], "share_over_5": shares["over_5_percent"]}


def main():
    args = size_arguments(__doc__.splitlines()[0])
    if args.child:
        print(json.dumps(run_tucks(args.child)))
        return
    for size, row in rows_by_size(__file__, args.sizes, args.meshes):
        print(f"size {size:4.1f} mm, {row['elements']:7d} elements -> "
              f"{row['elements_after']:7d}: tucks at x = 200, -200 "
              + " ".join(f"{t:.2f}" for t in row["tuck_seconds"])
              + f" s; area change {row['area_change_percent']:+.4f} %, largest edge "
              f"stretch {row['stretch_max_percent']:.2f} %, compression "
              f"{row['compression_max_percent']:.1f} %, fabric over 1 % "
              f"{row['share_over_1']:.2f} %, over 5 % {row['share_over_5']:.3f} %",
              flush=True)


if __name__ == "__main__":
    main()
