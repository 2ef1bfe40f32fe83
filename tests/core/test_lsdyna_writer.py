"""The keyword deck, written by the export entry point (io.formats.write), read back through
dynakw (a published LS-DYNA keyword parser)."""
import os

import numpy as np
import pytest

from freecad.airbagfold.core.bag_assembly import assemble_bag
from freecad.airbagfold.core.errors import AirbagFoldError
from freecad.airbagfold.core.layered_mesh import LayeredMesh
from freecad.airbagfold.io.formats import write
from independent import read_deck
from meshes import two_panels


@pytest.fixture
def mesh():
    pos, el = two_panels(4, 3, 40.0, 30.0, 0.4)
    m = assemble_bag(pos, el, gap=0.4, size=10.0)
    m.positions = m.positions + np.array([1000.0, -2000.5, 3.25])   # "folded" somewhere else
    return m


def test_deck_round_trip(mesh, tmp_path):
    path = write(mesh, str(tmp_path / "bag.k"), title="round trip")
    nodes, shells, parts, reference = read_deck(path)
    assert sorted(nodes) == list(range(1, mesh.n_nodes + 1))
    assert np.allclose([nodes[i + 1] for i in range(mesh.n_nodes)], mesh.positions, atol=1e-6)
    assert np.allclose([reference[i + 1] for i in range(mesh.n_nodes)], mesh.reference,
                       atol=1e-6)
    assert parts == {1: "bottom panel", 2: "top panel", 3: "rim"}
    assert sorted(shells) == list(range(1, mesh.n_elements + 1))
    for eid, (pid, conn) in shells.items():
        expected = mesh.elements[eid - 1].copy()
        if expected[3] < 0:
            expected[3] = expected[2]          # a triangle repeats n3 as n4
        assert pid == mesh.part[eid - 1]
        assert conn == (expected + 1).tolist()


def test_triangles_repeat_n3(tmp_path):
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.]])
    tri = LayeredMesh(pos, pos, [[0, 1, 2, -1]], [1], [0])
    deck = open(write(tri, str(tmp_path / "tri.k"))).read()
    line = [l for l in deck.splitlines() if l.startswith("       1       1")][0]
    assert line.split() == ["1", "1", "1", "2", "3", "3"]


def test_offsets_and_overflow(mesh, tmp_path):
    path = write(mesh, str(tmp_path / "o.k"), node_offset=1000, element_offset=5000)
    nodes, shells, _, _ = read_deck(path)
    assert min(nodes) == 1001 and min(shells) == 5001
    with pytest.raises(AirbagFoldError, match=r"node id 1000000\d\d does not fit the 8-character"):
        write(mesh, str(tmp_path / "big.k"), node_offset=10 ** 8 - 1)
    assert not (tmp_path / "big.k").exists()


def test_failed_write_leaves_nothing(mesh, tmp_path):
    target = tmp_path / "bag.k"
    target.write_text("good old deck\n")
    with pytest.raises(AirbagFoldError):
        write(mesh, str(target), node_offset=10 ** 8)
    assert target.read_text() == "good old deck\n"
    assert os.listdir(tmp_path) == ["bag.k"]
    with pytest.raises(AirbagFoldError, match="does not exist"):
        write(mesh, str(tmp_path / "no" / "bag.k"))
