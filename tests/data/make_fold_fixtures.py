"""Writes the saved-document fixtures of the persistence tests (run from the repository root
with tools/freecad-python). fold_chain_v0_1.FCStd was written by version 0.1.0, before Fold
had a LineSource property: it is kept as written then, to test that documents of an older
version open and take the properties added since with their defaults.

    fold_chain_v0_1.FCStd: a 300 mm disc, 15 mm quads, Fold (x = 60, right, clockwise)
    and Fold001 (y = 50, left, anticlockwise), both valid; Fold002 (x = 900) fails: its
    line misses the bag. Saved without the GUI, so it has no view providers of ours.
"""
import os
import sys

sys.path.insert(0, os.getcwd())
from freecad.airbagfold.adapters.freecad_env import ensure_freecad  # noqa: E402

FreeCAD = ensure_freecad()
from freecad.airbagfold import api  # noqa: E402

# Rerunning this now writes the current version's document (with LineSource): keep the
# committed fixture unless a new old-version fixture is wanted.


def main(out):
    doc = FreeCAD.newDocument("fold_chain_v0_1")
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(300, doc=doc)), size=15)
    f1 = api.add_fold(mesh, (60, 0), (0, 1), width=4, side="right", sense="clockwise")
    f2 = api.add_fold(f1, (0, 50), (1, 0), width=4, side="left", sense="anticlockwise")
    api.add_fold(f2, (900, 0), (0, 1), width=4)
    doc.recompute()
    doc.saveAs(os.path.join(out, "fold_chain_v0_1.FCStd"))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__)))
