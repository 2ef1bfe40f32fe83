"""Benchmark: the Gmshes the workbench can run, on the demo's meshing.

Run: tools/freecad-python benchmarks/gmsh_benchmark.py [--runs 200] [--size 10]
FEM writes the input of the demo's BagMesh (640 mm disc, gap 0.4 mm, quads at 10 mm) once;
each Gmsh then meshes that same input --runs times, as FEM writes it (one thread per
processor) and with one thread (as the BagMesh runs it). Prints per Gmsh and thread count:
runs, crashes (a signal or no mesh), distinct meshes among the runs that made one (by the
bytes of the mesh file; 1 means the same mesh every run), node count(s) and the median and
slowest time of a run.
"""
import argparse
import collections
import hashlib
import os
import shutil
import statistics
import sys
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)


def demo_input(folder, size):
    """FEM's Gmsh input for the demo bag, written into `folder`: (geo script, mesh path)."""
    from freecad.airbagfold.adapters.freecad_env import ensure_freecad
    FreeCAD = ensure_freecad()
    from femmesh.gmshtools import GmshTools
    from freecad.airbagfold import api
    from freecad.airbagfold.adapters import gmsh_mesher
    doc = FreeCAD.newDocument("GmshBenchmark")
    try:
        bag = api.add_bag(api.disc_outline(640, doc=doc), gap=0.4)
        mesh = api.add_bag_mesh(bag, size=size)
        doc.recompute([bag])
        gmsh_mesher.configure(mesh, size, quads=True)
        tools = GmshTools(mesh)
        tools.update_mesh_data()
        tools.get_tmp_file_paths(param_working_dir=folder)
        tools.write_gmsh_input_files()
        with open(tools.temp_file_geo) as handle:
            script = handle.read()
        return script, tools.temp_file_mesh
    finally:
        FreeCAD.closeDocument(doc.Name)


def nodes_of(unv):
    """Node count of a .unv mesh (dataset 2411: two lines per node, between -1 lines)."""
    with open(unv) as handle:
        lines = [line.strip() for line in handle]
    for k in range(1, len(lines)):
        if lines[k] == "2411" and lines[k - 1] == "-1":
            end = lines.index("-1", k + 1)
            return (end - k - 1) // 2
    return -1


def measure(command, geo, mesh, runs):
    from freecad.airbagfold.meshing import gmsh_process
    job = gmsh_process.GmshRun(("-", geo), mesh, timeout=300, cwd=os.path.dirname(geo))
    seconds, crashes, meshes, nodes = [], 0, collections.Counter(), collections.Counter()
    for _ in range(runs):
        if os.path.exists(mesh):
            os.remove(mesh)
        t, code, _ = gmsh_process.elapsed(command, job)
        seconds.append(t)
        if code != 0 or not os.path.exists(mesh):
            crashes += 1
            continue
        with open(mesh, "rb") as handle:
            meshes[hashlib.sha256(handle.read()).hexdigest()] += 1
        nodes[nodes_of(mesh)] += 1
    return {"crashes": crashes, "distinct": len(meshes), "nodes": dict(nodes),
            "median_s": statistics.median(seconds), "max_s": max(seconds)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=200)
    parser.add_argument("--size", type=float, default=10.0, help="element size, mm")
    parser.add_argument("--gmsh", nargs="+", default=["system", "pypi"],
                        help="Gmshes to measure: system, pypi or paths")
    args = parser.parse_args()
    if args.runs < 1:
        parser.error("--runs must be at least 1")
    from freecad.airbagfold.adapters import gmsh_mesher
    from freecad.airbagfold.meshing import gmsh_process
    folder = tempfile.mkdtemp(prefix="airbagfold-gmsh-benchmark-")
    try:
        script, mesh = demo_input(folder, args.size)
        threads = os.cpu_count() or 1
        print(f"demo meshing (640 mm disc, {args.size:g} mm quads), {args.runs} runs each, "
              f"{threads} processors")
        print(f"{'gmsh':<8} {'version':<8} {'threads':>7} {'crashes':>8} {'distinct':>8} "
              f"{'median s':>9} {'max s':>7}  nodes (runs)")
        for choice in args.gmsh:
            command = gmsh_process.gmsh_command(choice)
            _, _, text = gmsh_process.elapsed(command, gmsh_process.GmshRun(
                ("-version",), os.devnull))
            version = (text.strip().splitlines() or ["?"])[-1]
            for n in sorted({threads, 1}, reverse=True):
                geo = os.path.join(folder, f"threads{n}.geo")
                with open(geo, "w") as handle:
                    handle.write(gmsh_mesher.with_threads(script, n))
                row = measure(command, geo, mesh, args.runs)
                nodes = ", ".join(f"{k} ({v})" for k, v in sorted(row["nodes"].items()))
                print(f"{command.name:<8} {version:<8} {n:>7} {row['crashes']:>8} "
                      f"{row['distinct']:>8} {row['median_s']:>9.2f} {row['max_s']:>7.2f}  "
                      f"{nodes}", flush=True)
    finally:
        shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
