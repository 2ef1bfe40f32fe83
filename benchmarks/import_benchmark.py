"""Benchmark: importing a production-size flat bag (a 640 mm disc, about 136k elements at
2.2 mm) and carrying its ids through a fold.

Run: tools/freecad-python benchmarks/import_benchmark.py [--size 2.2]
The disc is meshed by PyPI's Gmsh and written as a pre-processor's deck (two coincident
panels sharing their seam nodes, free format, nodes in an *INCLUDE) by
tests/app/foreign_bag.py (not timed); then reading it, the layout, one fold and carrying
the ids through it are timed, and the same for our own deck of the flat bag (the rim-strip
layout, fixed format).
"""
import argparse
import os
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path[:0] = [REPO, os.path.join(REPO, "tests", "app")]

from freecad.airbagfold.adapters.freecad_env import ensure_freecad  # noqa: E402


def timed(label, work):
    started = time.perf_counter()
    result = work()
    print(f"{label:32s} {time.perf_counter() - started:6.2f} s", flush=True)
    return result


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--size", type=float, default=2.2, help="element size in mm")
    args = parser.parse_args()
    ensure_freecad()         # PyPI's Gmsh lives in FreeCAD's AdditionalPythonPackages
    import foreign_bag
    from freecad.airbagfold.core.fold import FoldSpec, fold
    from freecad.airbagfold.core.imported_bag import layered_bag
    from freecad.airbagfold.core.mesh_ids import carry_ids
    from freecad.airbagfold.io import formats
    from freecad.airbagfold.io.mesh_import import read_mesh
    with tempfile.TemporaryDirectory() as folder:
        bag = foreign_bag.shared_seam_bag(
            foreign_bag.gmsh_disc(os.path.join(folder, "disc.msh"), 640.0, args.size))
        deck = foreign_bag.write_keyword_by_hand(folder, bag)
        print(f"{len(bag[2])} elements, {len(bag[0])} nodes (shared seam, free format)")
        imported = timed("read the deck", lambda: read_mesh(deck))
        mesh, _ = timed("the layout", lambda: layered_bag(imported, 0.4))
        spec = FoldSpec((160.0, 0.0), (0.0, 1.0), 4.0, "right", "clockwise")
        folded = timed("a fold", lambda: fold(mesh, spec))
        timed("the ids through it", lambda: carry_ids(folded, mesh))
        own = formats.write(mesh.with_ids(None), os.path.join(folder, "own.k"))
        again = timed("read our deck (rim strip)", lambda: read_mesh(own))
        timed("its layout", lambda: layered_bag(again, 0.4))


if __name__ == "__main__":
    main()
