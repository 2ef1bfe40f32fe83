"""Benchmark: writing the paper's bag (about 150k elements) in every solver format.

Run: tools/freecad-python benchmarks/export_benchmark.py [--size 2.2]
The mesh comes from real Gmsh through FreeCAD (fold_benchmark.py's child process, not
timed); each format is written to a temporary folder, and its time and size printed.
"""
import argparse
import os
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)
sys.path.insert(0, os.path.join(REPO, "benchmarks"))

from fold_benchmark import mesh_in_child  # noqa: E402


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--size", type=float, default=2.2, help="element size in mm")
    args = parser.parse_args()
    from freecad.airbagfold.core.layered_mesh import LayeredMesh
    from freecad.airbagfold.io import formats
    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, "bag.npz")
        mesh_in_child(args.size, path)
        mesh = LayeredMesh.load(path)
        print(f"{mesh.n_elements} elements, {mesh.n_nodes} nodes")
        for name in formats.FORMATS:
            deck = os.path.join(folder, f"bag.{name}")
            started = time.perf_counter()
            formats.write(mesh, deck, name)
            seconds = time.perf_counter() - started
            print(f"{name:4s} {seconds:.2f} s, {os.path.getsize(deck) / 1e6:.1f} MB", flush=True)


if __name__ == "__main__":
    main()
