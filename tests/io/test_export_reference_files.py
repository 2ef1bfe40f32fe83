"""Decks of a small folded bag against reference files kept in tests/data/export/, compared
numerically (the same words in the same places, numbers within 1e-9), as FreeCAD's FEM
tests compare written input decks.  AIRBAGFOLD_WRITE_REFERENCE=1 rewrites the files
(after a deliberate format change; review the diff before committing it)."""
import os
import sys

import numpy as np
import pytest

sys.path.append(os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "core"))

from freecad.airbagfold.core.bag_assembly import assemble_bag  # noqa: E402
from freecad.airbagfold.io import formats  # noqa: E402
from meshes import two_panels  # noqa: E402
from solver_readers import READERS, numeric_differences  # noqa: E402

DATA = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "data",
                    "export")
OPTIONS = {"title": "small bag", "node_offset": 100, "element_offset": 200, "part_offset": 0}
CASES = [(f"small_bag.{fmt}", fmt, {}) for fmt in formats.FORMATS] + [
    ("small_bag_inflation.k", "k", {"inflation": True})]


def small_folded_bag():
    """A 40 x 30 mm bag of 3 x 2 quads a panel, its top half turned over as by a fold."""
    pos, el = two_panels(3, 2, 40.0, 30.0, 0.4)
    mesh = assemble_bag(pos, el, gap=0.4, size=10.0)
    p = mesh.positions.copy()
    moving = p[:, 0] > 0
    p[moving, 0] = -p[moving, 0] + 0.5
    p[moving, 2] = 2.0 - p[moving, 2]
    mesh.positions = p
    return mesh


@pytest.mark.parametrize("name, fmt, extra", CASES, ids=[c[0] for c in CASES])
def test_matches_reference_file(name, fmt, extra, tmp_path):
    path = formats.write(small_folded_bag(), str(tmp_path / name), fmt, **OPTIONS, **extra)
    reference = os.path.join(DATA, name)
    if os.environ.get("AIRBAGFOLD_WRITE_REFERENCE") == "1":
        os.makedirs(DATA, exist_ok=True)
        with open(path) as src, open(reference, "w") as dst:
            dst.write(src.read())
    with open(path) as a, open(reference) as b:
        differences = numeric_differences(a.read(), b.read())
    assert not differences, "\n".join(differences[:20])


@pytest.mark.parametrize("fmt", list(formats.FORMATS))
def test_reference_file_is_the_bag(fmt):
    """The kept file itself, read independently, is the small bag (so a reference file
    rewritten from a broken writer would not pass unnoticed)."""
    mesh = small_folded_bag()
    deck = READERS[fmt](os.path.join(DATA, f"small_bag.{fmt}"))
    got = np.array([deck.nodes[101 + i] for i in range(mesh.n_nodes)])
    assert np.allclose(got, mesh.positions, atol=1e-7)
    conn = [deck.elements[201 + j][1] for j in range(mesh.n_elements)]
    assert conn == (mesh.elements + 101).tolist()
    if deck.reference:
        ref = np.array([deck.reference[101 + i] for i in range(mesh.n_nodes)])
        assert np.allclose(ref, mesh.reference, atol=1e-7)


def test_numeric_comparison_sees_a_changed_number():
    assert numeric_differences("NODE 1 2.0000000001\n", "NODE 1 2.0\n") == []
    assert numeric_differences("NODE 1 2.001\n", "NODE 1 2.0\n")
    assert numeric_differences("NODE 1 2.0\n", "SHELL 1 2.0\n")
    assert numeric_differences("a\nb\n", "a\n")
