"""Benchmark: the paper's four folds on bags of about 10k, 40k and 160k elements.

Run: tools/freecad-python benchmarks/fold_benchmark.py [--sizes 8.8 4.4 2.2] [--no-check]
         [--relax] [--repeats N] [--meshes DIR]
Meshes come from real Gmsh through FreeCAD (not timed; Gmsh does not give the same mesh
twice, so --meshes DIR keeps them for runs that must compare like with like); each size
then runs in its own process so that its peak memory is its own. Prints time per fold
(of the run with the median total, of --repeats runs of the four folds), total, the
processor time of the same run (all its threads: OpenBLAS may add one), peak memory
(tracemalloc's peak of Python/numpy allocations during the folds, and the process's peak
RSS), the transient patches' edge strain after the four folds (99th percentile and
maximum) and the scaling ratio time(160k) / time(10k) / 16.
"""
import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
import tracemalloc

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)

PAPER_FOLDS = [((160, 0), (0, 1), "right", "clockwise"),
               ((-160, 0), (0, 1), "left", "anticlockwise"),
               ((0, 160), (1, 0), "left", "anticlockwise"),
               ((0, -160), (1, 0), "right", "clockwise")]


def mesh_bag(size, path):
    """The demo's flat bag at `size` mm into `path` (.npz), without the element limit (2.2 mm
    is above it)."""
    from freecad.airbagfold.adapters.freecad_env import ensure_freecad
    FreeCAD = ensure_freecad()
    from freecad.airbagfold import api
    doc = FreeCAD.newDocument("bench")
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(640, doc=doc), gap=0.4), size=size,
                            max_elements=0)
    doc.recompute()
    api.layered_mesh(mesh).save(path)
    FreeCAD.closeDocument(doc.Name)


def mesh_in_child(size, path):
    """Mesh the paper's bag at `size` mm into `path` (.npz) in a process of its own (FreeCAD
    and Gmsh there; the caller's memory and timing stay its own)."""
    subprocess.run([sys.executable, os.path.abspath(__file__), "--child", "mesh", path],
                   check=True, env=dict(os.environ, BENCH_SIZE=str(size)),
                   stdout=subprocess.DEVNULL)


def child_row(script, args, env=None):
    """Run `script` with `args` in a process of its own; its last output line, as JSON."""
    out = subprocess.run([sys.executable, script] + list(args), check=True,
                         capture_output=True, text=True, env=env).stdout
    return json.loads(out.strip().splitlines()[-1])


def size_arguments(description):
    """The command line of a benchmark that runs a child per mesh size: --sizes, --meshes
    and the hidden --child PATH."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--sizes", type=float, nargs="+", default=[4.4, 2.2],
                        help="element sizes in mm (defaults give about 40k and 160k)")
    parser.add_argument("--meshes", metavar="DIR", help="keep the meshes in DIR and reuse them")
    parser.add_argument("--child", help=argparse.SUPPRESS)
    return parser.parse_args()


def rows_by_size(script, sizes, meshes=None):
    """(size, row) per element size: the paper's bag meshed at that size (kept in `meshes`
    and reused if given), then `script --child PATH` run on it in a process of its own."""
    with tempfile.TemporaryDirectory() as scratch:
        folder = meshes or scratch
        os.makedirs(folder, exist_ok=True)
        for size in sizes:
            path = os.path.join(folder, f"bag_{size}.npz")
            if not (meshes and os.path.exists(path)):
                mesh_in_child(size, path)
            yield size, child_row(script, ["--child", path])


def scaling_ratio(rows, seconds):
    """Time of the largest over the smallest of `rows`, per element (1: linear), with the
    element counts and their ratio."""
    small, large = rows[0], rows[-1]
    factor = large["elements"] / small["elements"]
    return large[seconds] / small[seconds] / factor, small["elements"], large["elements"], factor


def fold_bag(path, check, relax, repeats=1):
    from freecad.airbagfold.core.fold import FoldSpec, fold
    from freecad.airbagfold.core.layered_mesh import LayeredMesh
    from freecad.airbagfold.core.report import edge_strain
    flat = LayeredMesh.load(path)
    elements = flat.n_elements
    specs = [FoldSpec(p, d, 4.0, side, sense, relax=relax) for p, d, side, sense in PAPER_FOLDS]
    fold(flat, specs[0], check_penetration=check)          # warm-up (imports, caches)
    runs = []
    for _ in range(repeats):
        times, cpu, mesh = [], 0.0, flat
        for spec in specs:
            started, started_cpu = time.perf_counter(), time.process_time()
            mesh = fold(mesh, spec, check_penetration=check)
            times.append(time.perf_counter() - started)
            cpu += time.process_time() - started_cpu
        runs.append((times, cpu))
    # the run of median total: timings on a shared machine are noisy
    times, cpu = sorted(runs, key=lambda run: sum(run[0]))[(len(runs) - 1) // 2]
    # memory in a second pass: tracing allocations slows numpy down
    tracemalloc.start()
    traced = flat
    for spec in specs:
        traced = fold(traced, spec, check_penetration=check)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    strain = edge_strain(mesh)["transient"]
    return {"elements": elements, "elements_after": mesh.n_elements, "fold_seconds": times,
            "transient_p99_percent": strain["p99_percent"],
            "transient_max_percent": strain["max_percent"],
            "total_seconds": sum(times), "cpu_seconds": cpu, "peak_traced_bytes": peak,
            "peak_rss_bytes": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--sizes", type=float, nargs="+", default=[8.8, 4.4, 2.2],
                        help="element sizes in mm (defaults give about 10k, 40k, 160k)")
    parser.add_argument("--no-check", action="store_true",
                        help="skip the self-intersection check after each fold")
    parser.add_argument("--relax", action="store_true",
                        help="relax the transient patches (FoldSpec.relax, off by default)")
    parser.add_argument("--repeats", type=int, default=1,
                        help="runs of the four folds per size; the run of median total "
                             "is reported")
    parser.add_argument("--meshes", metavar="DIR",
                        help="keep the meshes in DIR and reuse them (Gmsh's meshes differ "
                             "from run to run)")
    parser.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        mode, path = args.child
        if mode == "mesh":
            mesh_bag(float(os.environ["BENCH_SIZE"]), path)
        else:
            print(json.dumps(fold_bag(path, os.environ.get("BENCH_CHECK", "1") == "1",
                                      os.environ.get("BENCH_RELAX", "0") == "1",
                                      int(os.environ.get("BENCH_REPEATS", "1")))))
        return
    rows = []
    print("self-intersection check after each fold: " + ("off" if args.no_check else "on")
          + "; transient patches relaxed: "
          + ("yes" if args.relax else "no"))
    with tempfile.TemporaryDirectory() as scratch:
        folder = args.meshes or scratch
        os.makedirs(folder, exist_ok=True)
        for size in args.sizes:
            path = os.path.join(folder, f"bag_{size}.npz")
            if not (args.meshes and os.path.exists(path)):
                mesh_in_child(size, path)
            env = dict(os.environ)
            env["BENCH_CHECK"] = "0" if args.no_check else "1"
            env["BENCH_RELAX"] = "1" if args.relax else "0"
            env["BENCH_REPEATS"] = str(max(1, args.repeats))
            row = child_row(__file__, ["--child", "fold", path], env)
            row["size"] = size
            rows.append(row)
            print(f"size {size:4.1f} mm: {row['elements']:7d} elements -> "
                  f"{row['elements_after']:7d}; folds "
                  + " ".join(f"{t:.3f}" for t in row["fold_seconds"])
                  + f" s; total {row['total_seconds']:.3f} s (processor "
                  f"{row['cpu_seconds']:.3f} s); peak traced "
                  f"{row['peak_traced_bytes'] / row['elements']:.0f} B/element, peak RSS "
                  f"{row['peak_rss_bytes'] / 2**20:.0f} MiB; transient strain p99 "
                  f"{row['transient_p99_percent']:.1f} %, max "
                  f"{row['transient_max_percent']:.1f} %", flush=True)
    if len(rows) >= 2:
        ratio, small, large, factor = scaling_ratio(rows, "total_seconds")
        print(f"scaling ratio: time({large}) / time({small}) / {factor:.1f} = {ratio:.2f}")
        per_100k = rows[-1]["total_seconds"] * 1e5 / large
        print(f"four folds, scaled to 100k elements: {per_100k:.2f} s")


if __name__ == "__main__":
    main()
