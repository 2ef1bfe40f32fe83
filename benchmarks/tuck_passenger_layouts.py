"""Probe: layouts of the passenger-bag example (examples/passenger_tucks.json's bag, 700 x
500 mm with 160 mm cut corners, at 10 mm, not coarsened): two tucks, a zigzag and a roll
in different orders, directions and sizes; for each the refusal, or the package's plan
size and height and the fidelity figures of the result (core/fidelity.py).

Run: tools/freecad-python benchmarks/tuck_passenger_layouts.py [--only NAME ...]
The example's layout is "example"; "tucks+..." rows show what a single later fold or a
roll across the tucks alone costs.
"""
import argparse
import json
import os
import sys
import time

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)

with open(os.path.join(REPO, "examples", "passenger_tucks.json")) as f:
    EXAMPLE = json.load(f)
TUCKS = [entry for entry in EXAMPLE["folds"] if "tuck" in entry]


def zigzag_x(width, pitch=100, count=2, x=-100):
    """A zigzag across x (lines along y, parallel to the tucks')."""
    return {"point": [x, 0], "direction": [0, 1], "width": width, "side": "left",
            "sense": "anticlockwise", "zigzag": {"pitch": pitch, "count": count}}


def zigzag_y(width, y, pitch, count):
    """A zigzag across y (lines along x, across the tucks')."""
    return {"point": [0, y], "direction": [1, 0], "width": width, "side": "left",
            "sense": "anticlockwise", "zigzag": {"pitch": pitch, "count": count}}


def zigzag_from_minus_y(y, pitch, count, width=4):
    """A zigzag across y from the y = -250 edge, under the bottom first (its last fold
    under the bottom when the count is odd: the far face from a roll over the top)."""
    return {"point": [0, y], "direction": [1, 0], "width": width, "side": "right",
            "sense": "anticlockwise", "zigzag": {"pitch": pitch, "count": count}}


def roll_y(y, width, turns, margin):
    """A roll across y from the y = 250 edge (lines along x, across the tucks')."""
    return {"point": [0, y], "direction": [1, 0], "width": width, "side": "left",
            "sense": "anticlockwise", "roll": {"turns": turns, "margin": margin}}


def roll_x(x, turns, width=4, margin=2):
    """A roll across x from the tucked x = 200 edge (lines parallel to the tucks')."""
    return {"point": [x, 0], "direction": [0, 1], "width": width, "side": "right",
            "sense": "clockwise", "roll": {"turns": turns, "margin": margin}}


LAYOUTS = {
    "example": EXAMPLE["folds"],
    "before (zigzag 4 mm, roll from y=150, 3 turns, margin 10)":
        TUCKS + [zigzag_x(4), roll_y(150, 4, 3, 10)],
    "zigzag 1 mm, roll from y=150, 3 turns, margin 10": TUCKS + [zigzag_x(1), roll_y(150, 4, 3, 10)],
    "zigzag 1 mm, roll from y=175, 4 turns width 2": TUCKS + [zigzag_x(1), roll_y(175, 2, 4, 2)],
    "zigzag 1 mm, roll from y=200, 4 turns": TUCKS + [zigzag_x(1), roll_y(200, 4, 4, 2)],
    "zigzag 1 mm, roll from y=180, 4 turns, margin 0.5": TUCKS + [zigzag_x(1),
                                                                  roll_y(180, 4, 4, 0.5)],
    "zigzag 1 mm, roll from y=180, 4 turns of width 1, margin 0.5":
        TUCKS + [zigzag_x(1), roll_y(180, 1, 4, 0.5)],
    "zigzag 1 mm, roll from y=200, 2 turns, margin 0.5": TUCKS + [zigzag_x(1),
                                                                  roll_y(200, 4, 2, 0.5)],
    "zigzag 1 mm, roll from y=200, 2 turns; zigzag across y, 3 of pitch 100 from y=20":
        TUCKS + [zigzag_x(1), roll_y(200, 4, 2, 0.5), zigzag_y(4, 20, 100, 3)],
    "zigzag 1 mm, roll from y=200, 2 turns; zigzag across y, 3 of pitch 100 from y=40":
        TUCKS + [zigzag_x(1), roll_y(200, 4, 2, 0.5), zigzag_y(4, 40, 100, 3)],
    "zigzag 1 mm, roll from y=200, 2 turns; zigzag from y=-250, 3 of pitch 100":
        TUCKS + [zigzag_x(1), roll_y(200, 4, 2, 0.5), zigzag_from_minus_y(-150, 100, 3)],
    "zigzag 1 mm, roll from y=180, 2 turns, margin 2; zigzag from y=-250, 3 of pitch 95":
        TUCKS + [zigzag_x(1), roll_y(180, 4, 2, 2), zigzag_from_minus_y(-195, 95, 3)],
    "tucks+zigzag across y, 4 of pitch 100": TUCKS + [zigzag_y(4, 150, 100, 4)],
    "zigzag across y, 4 of pitch 100; roll across x, 1 turn at x=0":
        TUCKS + [zigzag_y(4, 150, 100, 4), roll_x(0, 1)],
    "zigzag across y, 4 of pitch 100; roll across x, 2 turns":
        TUCKS + [zigzag_y(4, 150, 100, 4), roll_x(100, 2)],
    "zigzag across y, 4 of pitch 100; roll across x, 2 turns of width 8, margin 10":
        TUCKS + [zigzag_y(4, 150, 100, 4), roll_x(100, 2, 8, 10)],
    "zigzag across y, 4 of pitch 100, bends 1 mm; roll across x, 2 turns":
        TUCKS + [zigzag_y(1, 150, 100, 4), roll_x(100, 2)],
    "roll across x, 2 turns; zigzag across y, 4 of pitch 100, bends 12 mm":
        TUCKS + [roll_x(100, 2), zigzag_y(12, 150, 100, 4)],
    "roll across x, 2 turns; zigzag across y, 4 of pitch 100 from y=160, bends 12 mm":
        TUCKS + [roll_x(100, 2), zigzag_y(12, 160, 100, 4)],
    "roll across x, 2 turns; zigzag across y, 4 of pitch 100, bends 16 mm":
        TUCKS + [roll_x(100, 2), zigzag_y(16, 150, 100, 4)],
    "roll across x, 2 turns of width 2, margin 0.5; zigzag across y, 4 of pitch 100, "
    "bends 12 mm": TUCKS + [roll_x(100, 2, 2, 0.5), zigzag_y(12, 150, 100, 4)],
    "zigzag 1 mm; zigzag across y, 4 of pitch 100": TUCKS + [zigzag_x(1),
                                                           zigzag_y(4, 150, 100, 4)],
    "roll across x (parallel to the tucks), 3 turns; zigzag across y, 2 of pitch 170":
        TUCKS + [roll_x(115, 3), zigzag_y(4, 90, 170, 2)],
    "roll across x, 2 turns; zigzag across y, 4 of pitch 100":
        TUCKS + [roll_x(100, 2), zigzag_y(4, 150, 100, 4)],
    "tucks+roll across x, 2 turns": TUCKS + [roll_x(100, 2)],
    "tucks+roll across y, 2 turns": TUCKS + [roll_y(150, 4, 2, 10)],
    "tucks+roll across y, 3 turns": TUCKS + [roll_y(150, 4, 3, 10)],
    "tucks+one fold at y=150": TUCKS + [{"point": [0, 150], "direction": [1, 0], "width": 4,
                                        "side": "left", "sense": "anticlockwise"}],
    "flat bag+roll across y, 3 turns": [roll_y(150, 4, 3, 10)],
    "roll across y, then the tucks": [roll_y(150, 4, 3, 10)] + TUCKS,
}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--only", nargs="*", help="layout names (default: all)")
    args = parser.parse_args()
    from freecad.airbagfold.adapters.freecad_env import ensure_freecad
    FreeCAD = ensure_freecad()
    from freecad.airbagfold import api
    from freecad.airbagfold.batch.plan import parse_plan
    from freecad.airbagfold.batch.plan_runner import build_document
    from freecad.airbagfold.core.errors import AirbagFoldError
    from freecad.airbagfold.core.fidelity import fidelity_figures
    from freecad.airbagfold.core.intersect import self_intersections
    for name, folds in LAYOUTS.items():
        if args.only and name not in args.only:
            continue
        plan = {"name": "layout", "bag": EXAMPLE["bag"], "mesh": EXAMPLE["mesh"],
                "folds": folds, "coarsen": False}
        doc = FreeCAD.newDocument("layout")
        started = time.perf_counter()
        try:
            steps = build_document(parse_plan(plan), doc, progress=lambda message: None)
        except AirbagFoldError as refused:
            print(f"{name}: refused: {refused}")
            FreeCAD.closeDocument(doc.Name)
            continue
        mesh, last = api.layered_mesh(steps[-1]), steps[-1]
        extent = np.ptp(mesh.positions, axis=0)
        figures = fidelity_figures(mesh)
        shares = figures["fabric_area_share_percent"]
        lines = ([f"{p.y if abs(p.x) < 1e-9 else p.x:.1f}" for p in last.FoldPoints]
                 if hasattr(last, "FoldPoints") else [])
        print(f"{name}: {extent[0]:.1f} x {extent[1]:.1f} x {extent[2]:.1f} mm, "
              f"{len(self_intersections(mesh))} self-intersections, stretch "
              f"{figures['stretch_max_percent']:.1f} %, rim "
              f"{figures['by_kind']['rim']['stretch_max_percent']:.1f} %, fabric over 1 % "
              f"{shares['over_1_percent']:.1f} %, over 5 % {shares['over_5_percent']:.1f} %"
              + (f", last lines at {', '.join(lines)}" if lines else "")
              + f" ({time.perf_counter() - started:.0f} s)", flush=True)
        FreeCAD.closeDocument(doc.Name)


if __name__ == "__main__":
    main()
