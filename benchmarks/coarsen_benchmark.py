"""Benchmark: Coarsen at defaults after the demo's four folds, at the demo's mesh size and
finer.

Run: tools/freecad-python benchmarks/coarsen_benchmark.py [--sizes 10 4.4] [--rows N] [--repeat N]
Meshes come from real Gmsh through FreeCAD (fold_benchmark.py's child process); each size
is meshed (without the element limit) and then folded and coarsened in processes of its
own. Prints the element counts (unfolded, folded, coarsened, and the coarsened count over
the unfolded one: issue target 1.2 x), the coarsening time (target at 2.2 mm 15 s, at 10 mm
2 s), the mass that mass scaling to the flat bag's least time step adds, folded and
coarsened (quality_limits.solver_readiness; target 0.1 %), the elements below a fiftieth
of the mesh size and the least characteristic length of the non-rim elements, where the
elements below a fifth of the size lie (per kind: count, of them triangles, least length),
the fidelity shares folded -> coarsened (fidelity.strained_shares: strained over 1 %,
stretched over 1 %, largest stretch; target: not worse), the folded nodes' largest
distance from the coarse surface (random_fold_pairs.py's; the tolerance is 0.05 mm), the
area change, and the coarsened elements and fabric area per kind.
--rows N folds with N chords per half turn and coarsens with BendRows N (default: both at
their defaults); --no-remesh coarsens by merges alone (CoarsenSpec(remesh=False));
--repeat N coarsens the same folded mesh N times and prints each run's wall-clock and
processor time (the main process's; Gmsh runs in processes of its own) too.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
sys.path.insert(0, os.path.join(REPO, "benchmarks"))

from fold_benchmark import PAPER_FOLDS, child_row, mesh_bag  # noqa: E402


def coarsen_bag(path, size, rows=None, remesh=True, repeat=1):
    from freecad.airbagfold.adapters.freecad_env import ensure_freecad
    ensure_freecad()         # FreeCAD's AdditionalPythonPackages: PyPI's Gmsh is there
    from freecad.airbagfold.core.coarsen import CoarsenSpec, coarsen
    from freecad.airbagfold.core.fidelity import fidelity_figures
    from freecad.airbagfold.core.quality_limits import flat_time_step, solver_readiness
    from freecad.airbagfold.core.fold import FoldSpec, fold
    from freecad.airbagfold.core.geometry import element_areas
    from freecad.airbagfold.core.layered_mesh import KIND_NAMES, KIND_RIM, LayeredMesh
    from freecad.airbagfold.core.quality import characteristic_length
    from freecad.airbagfold.meshing.script_mesher import script_mesher
    flat = LayeredMesh.load(path)
    folded = flat
    for p, d, side, sense in PAPER_FOLDS:
        extra = {} if rows is None else {"bend_resolution": rows}
        folded = fold(folded, FoldSpec(p, d, 4.0, side, sense, **extra))
    extra = {} if rows is None else {"bend_rows": rows}
    runs, processor = [], []
    for _ in range(repeat):
        started, cpu = time.perf_counter(), time.process_time()
        coarse, _ = coarsen(folded, CoarsenSpec(target_size=size, remesh=remesh, **extra),
                            mesh_scripts=script_mesher())
        runs.append(time.perf_counter() - started)
        processor.append(time.process_time() - cpu)
    seconds = runs[0]
    not_rim = coarse.kind != KIND_RIM
    area = element_areas(coarse.positions, coarse.elements).sum()
    ref = element_areas(coarse.reference, coarse.elements).sum()
    areas = element_areas(coarse.reference, coarse.elements)
    by_kind = {name: [int((coarse.kind == code).sum()), float(areas[coarse.kind == code].sum())]
               for code, name in KIND_NAMES.items()}
    length = characteristic_length(coarse.positions, coarse.elements)
    short = not_rim & (length < size / 5)
    short_by_kind = {name: [int(mine.sum()), int((mine & coarse.is_triangle).sum()),
                            float(length[mine].min())]
                     for code, name in KIND_NAMES.items()
                     for mine in [short & (coarse.kind == code)] if mine.any()}
    dt_flat = flat_time_step(flat)
    from random_fold_pairs import _distance_from

    def judged(mesh):
        figures = fidelity_figures(mesh)
        shares = figures["fabric_area_share_percent"]
        return {"added_mass_percent": solver_readiness(mesh, dt_flat)["added_mass_percent"],
                "over_1": shares["over_1_percent"],
                "stretched_over_1": shares["stretched_over_1_percent"],
                "stretch_max": figures["stretch_max_percent"]}

    return {"by_kind": by_kind, "short_by_kind": short_by_kind, "unfolded": flat.n_elements,
            "below_fiftieth": int((length < size / 50).sum()),
            "folded_figures": judged(folded), "coarse_figures": judged(coarse),
            "folded": folded.n_elements, "coarsened": coarse.n_elements, "seconds": seconds,
            "runs": runs, "processor": processor,
            "least_length": float(length[not_rim].min()),
            "deviation": _distance_from(coarse, folded),
            "area_change_percent": float(100 * (area - ref) / ref)}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--sizes", type=float, nargs="+", default=[10.0, 4.4],
                        help="element sizes in mm (10: the demo's)")
    parser.add_argument("--rows", type=int, default=None,
                        help="chords per half turn of the folds and BendRows of the Coarsen")
    parser.add_argument("--no-remesh", action="store_true",
                        help="merges only, without the Gmsh re-mesh of the refined facets")
    parser.add_argument("--repeat", type=int, default=1,
                        help="coarsen the same folded mesh this many times (times each)")
    parser.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    parser.add_argument("--mesh", nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.mesh:
        mesh_bag(float(args.mesh[1]), args.mesh[0])
        return
    if args.child:
        print(json.dumps(coarsen_bag(args.child[0], float(args.child[1]), args.rows,
                                     not args.no_remesh, args.repeat)))
        return
    with tempfile.TemporaryDirectory() as folder:
        for size in args.sizes:
            path = os.path.join(folder, f"bag_{size}.npz")
            subprocess.run([sys.executable, os.path.abspath(__file__), "--mesh", path,
                            str(size)], check=True, stdout=subprocess.DEVNULL)
            rows = [] if args.rows is None else ["--rows", str(args.rows)]
            rows += ["--no-remesh"] if args.no_remesh else []
            rows += ["--repeat", str(args.repeat)]
            row = child_row(__file__, ["--child", path, str(size)] + rows)
            fold, coarse = row["folded_figures"], row["coarse_figures"]
            print(f"size {size:4.1f} mm: {row['unfolded']} unfolded, {row['folded']} folded, "
                  f"{row['coarsened']} coarsened elements "
                  f"({row['coarsened'] / row['unfolded']:.2f} x unfolded) in "
                  f"{row['seconds']:.1f} s"
                  + (f" (runs {', '.join(f'{t:.1f}' for t in row['runs'])} s, processor "
                     f"{', '.join(f'{t:.1f}' for t in row['processor'])} s)"
                     if len(row["runs"]) > 1 else "")
                  + f"; added mass {fold['added_mass_percent']:.4f} -> "
                  f"{coarse['added_mass_percent']:.4f} %; {row['below_fiftieth']} elements "
                  f"below {size / 50:.3f} mm, least characteristic length "
                  f"{row['least_length']:.3f} mm; strained > 1 % {fold['over_1']:.2f} -> "
                  f"{coarse['over_1']:.2f} %, stretched > 1 % {fold['stretched_over_1']:.2f} "
                  f"-> {coarse['stretched_over_1']:.2f} %, largest stretch "
                  f"{fold['stretch_max']:.1f} -> {coarse['stretch_max']:.1f} %; below "
                  f"{size / 5:.2f} mm (elements, "
                  f"triangles, least mm): "
                  + (", ".join(f"{k} {n} {t} {low:.3f}" for k, (n, t, low)
                               in row["short_by_kind"].items()) or "none")
                  + f"; folded nodes within {row['deviation']:.4f} mm of the coarse surface"
                  + "; area change "
                  f"{row['area_change_percent']:+.6f} %; by kind (elements, mm^2): "
                  + ", ".join(f"{k} {n} {a:.0f}" for k, (n, a) in row["by_kind"].items()),
                  flush=True)


if __name__ == "__main__":
    main()
