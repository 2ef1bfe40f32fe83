"""Draw the README's pictures of the four side / sense combinations of a fold.

Run: tools/freecad-python tools/make_doc_pictures.py   (writes docs/images/fold_*.png)
A 300 x 200 mm bag meshed by Gmsh through FreeCAD, folded about the line through (50, 0)
along +Y (so N = Z x D = -X: 'left' is x < 50), width 10 mm, heights drawn x3.
"""
import os
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)

from freecad.airbagfold.adapters.freecad_env import ensure_freecad  # noqa: E402

FreeCAD = ensure_freecad()

from freecad.airbagfold import api  # noqa: E402
from freecad.airbagfold.core.fold import FoldSpec, fold  # noqa: E402
from freecad.airbagfold.io.render import render_png  # noqa: E402


def main():
    out = os.path.join(REPO, "docs", "images")
    os.makedirs(out, exist_ok=True)
    doc = FreeCAD.newDocument("pictures")
    mesh_obj = api.add_bag_mesh(api.add_bag(api.rectangle_outline(300, 200, doc=doc)),
                                 size=10)
    doc.recompute()
    flat = api.layered_mesh(mesh_obj)
    for side in ("left", "right"):
        for sense in ("anticlockwise", "clockwise"):
            spec = FoldSpec((50.0, 0.0), (0.0, 1.0), 10.0, side, sense)
            where = "over the top" if spec.over else "under the bottom"
            moves = "x < 50" if side == "left" else "x > 50"
            path = os.path.join(out, f"fold_{side}_{sense}.png")
            render_png(fold(flat, spec), path,
                       f"side={side} ({moves} moves), sense={sense}: {where}",
                       elevation=18.0, azimuth=-75.0, z_scale=3.0, size_px=(900, 520))
            print(path)
    FreeCAD.closeDocument(doc.Name)


if __name__ == "__main__":
    main()
