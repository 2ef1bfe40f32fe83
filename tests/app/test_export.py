"""Export in real FreeCAD (real Gmsh mesh, real folds): the console API, File > Export's
entry point, its registration at FreeCAD start-up, and the plan runner's export list."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import FREECAD_USER_DIR, REPO
from freecad.airbagfold import api
from freecad.airbagfold.core.errors import AirbagFoldError
from freecad.airbagfold.core.layered_mesh import PART_NAMES
from freecad.airbagfold.io.abaqus import elset_name
from freecad.airbagfold.batch.plan import parse_plan
from freecad.airbagfold.batch.plan_runner import run_plan

sys.path.append(os.path.join(REPO, "tests", "io"))
from solver_readers import READERS  # noqa: E402

FORMATS = ["k", "pc", "rad", "inp", "bdf", "vtu"]


@pytest.fixture
def folded(doc):
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(240, doc=doc)), size=15)
    fold = api.add_fold(mesh, (50, 0), (0, 1), width=4, side="right", sense="clockwise")
    doc.recompute()
    return mesh, fold


def assert_deck_is_the_mesh(deck, fmt, layered, node_offset=0, element_offset=0):
    n, m = layered.n_nodes, layered.n_elements
    assert sorted(deck.nodes) == list(range(node_offset + 1, node_offset + n + 1))
    got = np.array([deck.nodes[node_offset + 1 + i] for i in range(n)])
    assert np.allclose(got, layered.positions, rtol=1e-8, atol=1e-6)
    assert sorted(deck.elements) == list(range(element_offset + 1, element_offset + m + 1))
    for j in range(m):
        part, polygon = deck.elements[element_offset + 1 + j]
        row = layered.elements[j]
        row = row[:3] if row[3] < 0 else row
        assert polygon == (row + 1 + node_offset).tolist()
        code = int(layered.part[j])
        assert part == (elset_name(PART_NAMES[code]) if fmt == "inp" else code)
    if fmt != "bdf":
        ref = np.array([deck.reference[node_offset + 1 + i] for i in range(n)])
        assert np.allclose(ref, layered.reference, rtol=1e-8, atol=1e-6)


@pytest.mark.parametrize("fmt", FORMATS)
def test_api_export_of_a_fold(fmt, folded, tmp_path):
    mesh, fold = folded
    layered = api.layered_mesh(fold)
    assert not np.allclose(layered.positions, layered.reference)   # it really is folded
    path = api.export(fold, str(tmp_path / f"bag.{fmt}"), node_offset=500, element_offset=7000)
    assert_deck_is_the_mesh(READERS[fmt](path), fmt, layered, 500, 7000)


def test_api_export_of_the_flat_mesh_and_by_format_name(folded, tmp_path):
    mesh, _ = folded
    path = api.export(mesh, str(tmp_path / "flat.txt"), format="rad", title="flat bag")
    deck = READERS["rad"](path)
    assert deck.extra["run_name"] == "flat_bag"
    assert_deck_is_the_mesh(deck, "rad", api.layered_mesh(mesh))


def test_export_lsdyna_keeps_working(folded, tmp_path):
    _, fold = folded
    path = api.export_lsdyna(fold, str(tmp_path / "bag.k"))
    deck = READERS["k"](path)
    assert_deck_is_the_mesh(deck, "k", api.layered_mesh(fold))
    assert open(path).read().splitlines()[2] == fold.Label        # the title
    path = api.export_lsdyna(fold, str(tmp_path / "run.k"), inflation=True)
    assert "*AIRBAG_SIMPLE_AIRBAG_MODEL" in READERS["k"](path).extra["keywords"]


def test_export_refuses_what_it_cannot_write(doc, folded, tmp_path, freecad):
    mesh, fold = folded
    bag = mesh.Document.getObject("Bag")
    with pytest.raises(AirbagFoldError, match="can only export a BagMesh, a Fold or a Coarsen"):
        api.export(bag, str(tmp_path / "bag.k"))
    with pytest.raises(AirbagFoldError, match="does not exist"):
        api.export(fold, str(tmp_path / "nowhere" / "bag.k"))
    with pytest.raises(AirbagFoldError, match="cannot tell the solver format"):
        api.export(fold, str(tmp_path / "bag.step"))
    fold.Point = freecad.Vector(900, 0, 0)            # a fold line that misses the bag
    doc.recompute()
    with pytest.raises(AirbagFoldError, match="leaves nothing to move"):
        api.export(fold, str(tmp_path / "bag.k"))
    assert os.listdir(tmp_path) == []


def test_file_export_entry_point(folded, tmp_path):
    """What FreeCAD's File > Export calls: export(selected objects, file name)."""
    from freecad.airbagfold import export
    mesh, fold = folded
    path = str(tmp_path / "bag.pc")
    export.export([mesh, fold], path)                 # the last of the chain is written
    assert_deck_is_the_mesh(READERS["pc"](path), "pc", api.layered_mesh(fold))
    export.export([mesh], str(tmp_path / "flat.vtu"))
    assert_deck_is_the_mesh(READERS["vtu"](str(tmp_path / "flat.vtu")), "vtu",
                            api.layered_mesh(mesh))
    bag = mesh.Document.getObject("Bag")
    with pytest.raises(AirbagFoldError, match=r"select a BagMesh, Fold or Coarsen to export"):
        export.export([bag], str(tmp_path / "bag.k"))
    assert sorted(os.listdir(tmp_path)) == ["bag.pc", "flat.vtu"]


def test_file_export_types_registered_at_start_up(tmp_path):
    """FreeCAD runs the workbench's Init.py at start-up: each format is an export type."""
    link = os.path.join(FREECAD_USER_DIR, "Mod", "AirbagFold")
    if os.path.realpath(link) != REPO:
        pytest.fail(f"the workbench is not installed as {link}: run tools/setup.sh")
    code = ("import FreeCAD, json\n"
            "types = FreeCAD.getExportType()\n"
            "print('TYPES=' + json.dumps({k: v for k, v in types.items()}))\n")
    result = subprocess.run(["freecadcmd", "-c", code], capture_output=True, text=True,
                            timeout=120, cwd=tmp_path)
    line = [l for l in result.stdout.splitlines() if l.startswith("TYPES=")]
    assert line, result.stdout + result.stderr
    types = json.loads(line[0][len("TYPES="):])
    for ext in ("k", "key", "pc", "rad", "inp", "bdf", "vtu"):
        modules = types[ext] if isinstance(types[ext], list) else [types[ext]]
        assert "freecad.airbagfold.export" in modules, (ext, types[ext])


def test_plan_exports_every_format(tmp_path):
    plan = {"name": "small", "bag": {"outline": {"rectangle": {"width": 200, "height": 120}}},
            "mesh": {"size": 20}, "folds": [{"point": [40, 0], "direction": [0, 1],
                                            "width": 4, "side": "right",
                                            "sense": "clockwise"}],
            "export": FORMATS + ["k"]}
    report = run_plan(parse_plan(plan), str(tmp_path), progress=lambda message: None, pictures=False)
    assert sorted(os.listdir(tmp_path)) == sorted(
        ["small.FCStd", "report.json"] + [f"small.{f}" for f in FORMATS])
    for fmt in FORMATS:
        deck = READERS[fmt](str(tmp_path / f"small.{fmt}"))
        assert len(deck.nodes) == report["nodes"] and len(deck.elements) == report["elements"]


def test_plan_export_options_reach_every_deck(tmp_path):
    """Offsets, units and title from the plan's export_options, read back independently."""
    plan = {"name": "small", "bag": {"outline": {"rectangle": {"width": 200, "height": 120}}},
            "mesh": {"size": 20}, "export": ["k", "rad"],
            "export_options": {"node_offset": 100000, "element_offset": 200000,
                               "part_offset": 10, "units": ["mm", "kg", "ms"],
                               "title": "Driver bag"}}
    report = run_plan(parse_plan(plan), str(tmp_path), progress=lambda message: None,
                      pictures=False)
    for fmt in ("k", "rad"):
        deck = READERS[fmt](str(tmp_path / f"small.{fmt}"))
        assert min(deck.nodes) == 100001 and max(deck.nodes) == 100000 + report["nodes"]
        assert min(deck.elements) == 200001
        assert sorted({part for part, _ in deck.elements.values()}) == [11, 12, 13]
    assert "Driver bag" in (tmp_path / "small.k").read_text()


def test_plan_refuses_an_unknown_format(tmp_path):
    plan = {"name": "small", "bag": {"outline": {"disc": {"diameter": 200}}},
            "mesh": {"size": 20}, "export": ["k", "ansys"]}
    with pytest.raises(AirbagFoldError, match=r'plan.export\[1\]: must be one of k, pc, rad, '
                                              r'inp, bdf, vtu, got "ansys"'):
        run_plan(parse_plan(plan), str(tmp_path / "out"), progress=lambda message: None, pictures=False)
    assert not os.path.exists(tmp_path / "out")
