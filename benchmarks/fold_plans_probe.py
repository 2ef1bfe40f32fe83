"""Probe: fold sequences an airbag engineer would try, each on the paper's disc (Gmsh,
10 mm) or a 600 x 400 mm structured bag; which fold, if any, is refused, and the area
change and validity of what comes out.

Run: tools/freecad-python benchmarks/fold_plans_probe.py [NAME ...]
(names: substrings of the plan names printed; none: every plan). A result is valid when
closed, consistently oriented and free of self-intersections; the edge strain (99th
percentile and maximum) of the bends, the transient patches and the transient bends says
how well their shape is kept.
The disc is meshed in a process of its own through FreeCAD (fold_benchmark.py's child),
then everything is core.
"""
import os
import sys
import tempfile
import time

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path[:0] = [REPO, os.path.join(REPO, "tests", "core"), os.path.join(REPO, "benchmarks")]

from fold_benchmark import PAPER_FOLDS, mesh_in_child  # noqa: E402
from random_fold_pairs import _closed_and_clean  # noqa: E402
from freecad.airbagfold.core import geometry  # noqa: E402
from freecad.airbagfold.core.bag_assembly import assemble_bag  # noqa: E402
from freecad.airbagfold.core.errors import AirbagFoldError  # noqa: E402
from freecad.airbagfold.core.fold import FoldSpec, fold  # noqa: E402
from freecad.airbagfold.core.layered_mesh import LayeredMesh  # noqa: E402
from freecad.airbagfold.core.report import edge_strain, layer_count  # noqa: E402
from meshes import two_panels  # noqa: E402

Y, X = (0.0, 1.0), (1.0, 0.0)
OVER = {"right": "clockwise", "left": "anticlockwise"}
UNDER = {"right": "anticlockwise", "left": "clockwise"}


def _turned(vector, degrees):
    a = np.radians(degrees)
    return (vector[0] * np.cos(a) - vector[1] * np.sin(a),
            vector[0] * np.sin(a) + vector[1] * np.cos(a))


def plans():
    """name -> (bag key, [(point, direction, width, side, sense), ...])."""
    demo = [(p, d, 4.0, side, sense) for p, d, side, sense in PAPER_FOLDS]
    out = {
        "demo": ("disc", demo),
        "demo under the bottom": ("disc", [(p, d, w, side, UNDER[side])
                                           for p, d, w, side, _ in demo]),
        "demo turned 17 deg": ("disc", [(_turned(p, 17), _turned(d, 17), w, side, sense)
                                        for p, d, w, side, sense in demo]),
        "demo turned 30 deg": ("disc", [(_turned(p, 30), _turned(d, 30), w, side, sense)
                                        for p, d, w, side, sense in demo]),
        "roll over, 4 folds": ("disc", [((x, 0), Y, 4.0, "right", "clockwise")
                                        for x in (260, 195, 125, 50)]),
        "roll under, 4 folds": ("disc", [((x, 0), Y, 4.0, "right", "anticlockwise")
                                         for x in (260, 195, 125, 50)]),
        "driver roll (examples/driver_roll.json)": (
            "disc", [((x, 0), Y, 4.0, "right", "clockwise") for x in (260, 195, 125)]
            + [((-x, 0), Y, 4.0, "left", "anticlockwise") for x in (260, 195, 125)]),
        "driver roll, then two folds along X": (
            "disc", [((x, 0), Y, 4.0, "right", "clockwise") for x in (260, 195, 125)]
            + [((-x, 0), Y, 4.0, "left", "anticlockwise") for x in (260, 195, 125)]
            + [((0, 150), X, 4.0, "left", "anticlockwise"),
               ((0, -150), X, 4.0, "right", "clockwise")]),
        "disc accordion, 4 folds": ("disc", [((x, 0), Y, 4.0, "right", sense) for x, sense in
                                             zip((260, 195, 130, 65), ("clockwise",
                                                                       "anticlockwise") * 2)]),
        "disc in half four times (32 layers)": (
            "disc", [((0, 0), Y, 4.0, "right", "clockwise"),
                     ((0, 0), X, 4.0, "left", "anticlockwise"),
                     ((-80, 0), Y, 4.0, "left", "anticlockwise"),
                     ((0, -80), X, 4.0, "right", "clockwise")]),
        "oblique pair at 45 deg": ("disc", [((100, 100), (1, -1), 4.0, "left", "clockwise"),
                                            ((-100, -100), (1, -1), 4.0, "right",
                                             "anticlockwise")]),
        "three flaps at 120 deg": ("disc", [(_turned((150, 0), a), _turned(Y, a), 4.0,
                                             "right", "clockwise") for a in (0, 120, 240)]),
        "demo, then a fifth fold at x = 0": ("disc", demo + [((0, 0), Y, 6.0, "right",
                                                              "clockwise")]),
        "rect roll, 5 folds": ("rect", [((x, 0), Y, 4.0, "right", "clockwise")
                                        for x in (250, 195, 135, 70, 0)]),
        "rect accordion, 5 folds": ("rect", [((x, 0), Y, 4.0, "right", sense) for x, sense in
                                             zip((250, 195, 140, 85, 30),
                                                 ("clockwise", "anticlockwise") * 3)]),
        "rect accordions from both sides, then in half": (
            "rect", [((x, 0), Y, 4.0, "right", sense) for x, sense in
                     zip((250, 195, 140), ("clockwise", "anticlockwise", "clockwise"))]
            + [((-x, 0), Y, 4.0, "left", sense) for x, sense in
               zip((250, 195, 140), ("anticlockwise", "clockwise", "anticlockwise"))]
            + [((0, 0), X, 6.0, "left", "anticlockwise")]),
        "rect in half four times": ("rect", [((0, 0), Y, 4.0, "right", "clockwise"),
                                             ((0, 0), X, 4.0, "left", "anticlockwise"),
                                             ((-150, 0), Y, 4.0, "left", "anticlockwise"),
                                             ((0, -100), X, 4.0, "right", "clockwise")]),
    }
    return out


def main():
    wanted = sys.argv[1:]
    todo = {name: plan for name, plan in plans().items()
            if not wanted or any(w in name for w in wanted)}
    bags = {}
    if any(bag == "disc" for bag, _ in todo.values()):
        with tempfile.TemporaryDirectory() as folder:
            path = os.path.join(folder, "disc.npz")
            mesh_in_child(10.0, path)
            bags["disc"] = LayeredMesh.load(path)
    pos, el = two_panels(60, 40, 600.0, 400.0, 0.4)
    bags["rect"] = assemble_bag(pos, el, gap=0.4, size=10.0)
    done = 0
    for name, (bag, folds) in todo.items():
        mesh, started, outcome = bags[bag], time.perf_counter(), "all folds made"
        for k, (p, d, w, side, sense) in enumerate(folds, start=1):
            try:
                mesh = fold(mesh, FoldSpec(tuple(map(float, p)), tuple(map(float, d)),
                                           float(w), side, sense))
            except AirbagFoldError as exc:
                outcome = f"fold {k} of {len(folds)} refused: {str(exc).split(';')[0]}"
                break
        else:
            done += 1
        change = (geometry.element_areas(mesh.positions, mesh.elements).sum()
                  / geometry.element_areas(mesh.reference, mesh.elements).sum() - 1)
        strain = edge_strain(mesh)
        worst = ", ".join(f"{kind} p99 {strain[kind]['p99_percent'] or 0:.1f} % max "
                          f"{strain[kind]['max_percent'] or 0:.1f} %"
                          for kind in ("bend", "transient", "transient bend"))
        print(f"{name}: {outcome}; area change {100 * change:+.4f} %, "
              f"{'valid' if _closed_and_clean(mesh) else 'INVALID'}, "
              f"{layer_count(mesh)} layers, {mesh.n_elements} elements; edge strain {worst}; "
              f"{time.perf_counter() - started:.1f} s", flush=True)
    print(f"{done} of {len(todo)} plans folded to the end")


if __name__ == "__main__":
    main()
