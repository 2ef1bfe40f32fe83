"""Bring your own bag mesh, in real FreeCAD (in-process): a disc meshed by PyPI's Gmsh,
its two panels sharing their seam nodes with a pre-processor's ids, written by hand as an
LS-DYNA deck (an *INCLUDE of its nodes) and by meshio as Nastran bulk data, imported
through a plan, folded by the paper's four folds, coarsened and exported; the deck judged
by the independent readers.  Also: our own BagMesh's deck imported back, the ImportedBag
found by Check and Coarsen, a saved document reopened without the file, and bad input
refused with nothing written and the document untouched."""
import json
import math
import os

import numpy as np
import pytest

from conftest import REPO
from freecad.airbagfold import api
from freecad.airbagfold.batch.plan import PlanError, load_plan
from freecad.airbagfold.batch.plan_runner import run_plan
from freecad.airbagfold.core.errors import AirbagFoldError
from freecad.airbagfold.features.imported_bag import imported_upstream
from independent import edge_check, polygon_area, polygon_of, read_deck, signed_volume
from independent_fidelity import deck_fidelity
from independent_intersect import count_self_intersections
import foreign_bag
from foreign_bag import ELEMENT_BASE, FRONT, NODE_BASE, REAR

PAPER = os.path.join(REPO, "examples", "paper_case_study.json")
GAP = 0.4


@pytest.fixture(scope="module")
def foreign(tmp_path_factory, freecad):
    folder = tmp_path_factory.mktemp("foreign")
    msh = foreign_bag.gmsh_disc(str(folder / "disc.msh"), 640.0, 10.0)
    bag = foreign_bag.shared_seam_bag(msh)
    keyword = foreign_bag.write_keyword_by_hand(str(folder), bag)
    nastran = foreign_bag.write_nastran_with_meshio(str(folder / "bag.bdf"), bag)
    return folder, bag, keyword, nastran


def plan_of(folder, imported, **changes):
    """The paper's plan with the bag imported (bag.mesh) instead of meshed."""
    with open(PAPER) as handle:
        plan = json.load(handle)
    plan.pop("mesh")
    plan["name"] = "imported_bag"
    plan["bag"] = {"mesh": imported}
    plan.update(changes)
    path = folder / "imported_bag.json"
    path.write_text(json.dumps(plan, indent=2))
    return str(path)


@pytest.fixture(scope="module")
def paper_run(foreign, tmp_path_factory):
    folder, bag, keyword, _ = foreign
    plan = plan_of(folder, {"file": os.path.basename(keyword), "format": "k"},
                   export=["k", "rad"])
    out = tmp_path_factory.mktemp("paper_out")
    report = run_plan(plan, str(out), pictures=False)
    return report, read_deck(str(out / "imported_bag.k")), out


def test_the_plan_imports_folds_four_times_and_coarsens(paper_run):
    report, _, out = paper_run
    labels = [step["label"] for step in report["steps"]]
    assert labels == ["ImportedBag", "Fold001", "Fold002", "Fold003", "Fold004", "Coarsen"]
    assert report["steps"][0]["layers"] == 2
    assert sorted(os.listdir(out)) == ["imported_bag.FCStd", "imported_bag.k",
                                       "imported_bag.rad", "report.json"]


def test_the_folded_deck_is_closed_keeps_its_area_and_does_not_cross_itself(paper_run):
    report, (nodes, shells, parts, reference), _ = paper_run
    polys = [polygon_of(conn) for _, conn in shells.values()]
    assert edge_check(polys) == (0, 0)
    assert signed_volume(nodes, polys) > 0
    area = sum(polygon_area([nodes[n] for n in p]) for p in polys)
    ref_area = sum(polygon_area([reference[n] for n in p]) for p in polys)
    assert abs(area - ref_area) / ref_area <= 0.0005                   # at most 0.05 %
    exact = math.pi * 320 ** 2 * 2 + math.pi * 640 * GAP
    assert abs(ref_area - exact) / exact < 0.005
    assert count_self_intersections(nodes, polys) == 0
    assert report["layers"] >= 8


def assert_ids_kept_or_above(deck, bag, every_node=False):
    nodes, shells, parts, reference = deck
    node_ids, xyz, element_ids, _, _ = bag
    imported = dict(zip(node_ids.tolist(), xyz.tolist()))
    top_node, top_element = int(node_ids.max()), int(element_ids.max())
    kept = [nid for nid in nodes if nid <= top_node]
    assert set(kept) <= set(imported)
    if every_node:
        assert set(kept) == set(imported)
    # a kept id is the imported node: its reference is where the deck had it (the top
    # panel's nodes lifted by the gap)
    for nid in kept:
        x, y, z = reference[nid]
        assert (x, y) == pytest.approx(imported[nid][:2], abs=1e-6) and z in (0.0, GAP)
    assert min(nid for nid in nodes if nid > top_node) > top_node
    kept_elements = [eid for eid in shells if eid <= top_element]
    assert set(kept_elements) <= set(element_ids.tolist()) and kept_elements
    assert min(set(shells) - set(kept_elements)) > top_element
    assert parts == {FRONT: "front panel", REAR: "rear panel", REAR + 1: "rim"}
    assert {pid for pid, _ in shells.values()} == {FRONT, REAR, REAR + 1}
    return len(kept) / len(imported), len(kept_elements) / len(element_ids)


def test_the_folded_deck_keeps_every_imported_node_id_and_numbers_new_ones_above(
        paper_run, foreign, freecad, tmp_path):
    """After the fourth fold (from the saved document): every imported node keeps its id."""
    _, _, out = paper_run
    doc = freecad.openDocument(str(out / "imported_bag.FCStd"))
    try:
        path = api.export(doc.getObject("Fold004"), str(tmp_path / "fold4.k"))
    finally:
        freecad.closeDocument(doc.Name)
    nodes_kept, elements_kept = assert_ids_kept_or_above(read_deck(path), foreign[1],
                                                         every_node=True)
    print(f"after four folds: {100 * nodes_kept:.1f} % of the imported node ids, "
          f"{100 * elements_kept:.1f} % of the element ids")


def test_the_coarsened_deck_keeps_the_imported_ids_it_can_and_numbers_new_ones_above(
        paper_run, foreign):
    nodes_kept, elements_kept = assert_ids_kept_or_above(paper_run[1], foreign[1])
    print(f"coarsened: {100 * nodes_kept:.1f} % of the imported node ids, "
          f"{100 * elements_kept:.1f} % of the element ids")
    assert nodes_kept > 0.85


@pytest.mark.xfail(strict=True, reason="issue 20: every imported id kept in every export; "
                   "the Coarsen (remesh off, a plan's default after an imported bag) "
                   "collapses the fold's refinement: 90.7 % of the node ids and 81.9 % of "
                   "the element ids stay in the coarsened deck (14.9 % and 10.2 % with "
                   "remesh on)")
def test_every_imported_node_id_is_in_the_coarsened_deck(paper_run, foreign):
    assert_ids_kept_or_above(paper_run[1], foreign[1], every_node=True)


def test_the_radioss_deck_has_the_same_ids(paper_run):
    _, (nodes, shells, _, _), out = paper_run
    text = (out / "imported_bag.rad").read_text()
    assert f"/PART/{FRONT}" in text and f"/XREF/{REAR}" in text
    first = text.split("/NODE", 1)[1].splitlines()[2]
    assert int(first[:10]) in nodes


@pytest.fixture(scope="module")
def fidelity(paper_run):
    return deck_fidelity(paper_run[1])


def test_the_imported_bag_is_ready_for_the_solver(paper_run, fidelity):
    report = paper_run[0]
    print("imported bag, four folds, coarsened:", json.dumps(
        {k: round(v, 3) for k, v in fidelity.items() if isinstance(v, float)}))
    print("solver readiness:", json.dumps(report["solver_readiness"]))
    assert report["solver_readiness"]["added_mass_percent"] <= 0.1


def _target(figure, limit, measured):
    return pytest.mark.xfail(strict=True, reason=f"issue 17's {figure} <= {limit} on the "
                             f"imported disc (shared seam set apart, four folds, coarsened "
                             f"without re-mesh): {measured}; the demo's own: "
                             "tests/app/test_fidelity.py")


@_target("fabric with an edge |e| > 5 %", "1 % of the area", "6.9 %")
def test_little_imported_fabric_strained_over_5_percent(fidelity):
    assert fidelity["share_over_5"] <= 1.0


def test_most_imported_fabric_strained_under_1_percent(fidelity):
    """Issue 17's target, met on the imported disc as on the demo (9.7 % measured)."""
    assert fidelity["share_over_1"] <= 15.0


@_target("largest stretch anywhere", "30 %", "139.5 %")
def test_no_imported_edge_stretched_over_30_percent(fidelity):
    assert fidelity["stretch_max"] <= 30.0


@_target("stretch of the rim part's edges", "10 %", "42.4 %")
def test_imported_rim_stretched_at_most_10_percent(fidelity):
    assert fidelity["rim_stretch_max"] <= 10.0


@_target("99th percentile of |e| over all edges", "5 %", "30.1 %")
def test_imported_strain_p99_at_most_5_percent(fidelity):
    assert fidelity["abs_p99"] <= 5.0


def test_nastran_written_by_meshio_imports_as_the_keyword_deck(foreign, doc):
    _, _, keyword, nastran = foreign
    a = api.add_imported_bag(keyword, doc=doc)
    b = api.add_imported_bag(nastran, doc=doc, name="FromNastran")
    doc.recompute()
    ma, mb = api.layered_mesh(a), api.layered_mesh(b)
    assert b.Layout == a.Layout == "shared seam"
    assert np.array_equal(ma.elements, mb.elements)
    assert np.allclose(ma.positions, mb.positions, atol=1e-4)      # meshio writes 8 digits
    assert sorted(set(mb.ids.part.tolist())) == [FRONT, REAR, REAR + 1]
    assert mb.ids.node.tolist()[:3] == [1, 2, 3]                    # meshio's own GRID ids
    assert ma.ids.node.tolist()[:3] == [NODE_BASE + 3, NODE_BASE + 10, NODE_BASE + 17]
    assert ma.ids.element[0] == ELEMENT_BASE


@pytest.fixture
def own_deck(doc, tmp_path):
    """A BagMesh of ours, written as an LS-DYNA deck, imported back: the rim-strip layout."""
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(240, doc=doc)), size=15)
    doc.recompute()
    path = api.export(mesh, str(tmp_path / "own.k"))
    return mesh, path


def test_our_own_deck_imports_as_the_mesh_it_was_and_folds_alike(own_deck, doc):
    mesh, path = own_deck
    bag = api.add_imported_bag(path, doc=doc)
    doc.recompute()
    mine, theirs = api.layered_mesh(mesh), api.layered_mesh(bag)
    assert bag.Layout == "rim strip" and bag.PanelGap.Value == pytest.approx(GAP)
    assert np.allclose(theirs.positions, mine.positions, atol=1e-6)
    assert np.array_equal(theirs.elements, mine.elements)
    assert np.array_equal(theirs.part, mine.part) and np.array_equal(theirs.kind, mine.kind)
    folds = [api.add_fold(base, (50, 0), (0, 1), width=4, side="right", sense="clockwise")
             for base in (mesh, bag)]
    doc.recompute()
    a, b = (api.report(f) for f in folds)
    # the deck keeps 9 digits of each coordinate: the fold's cut of the read-back mesh may
    # place a sliver differently (916 against 917 elements here), nothing more
    assert abs(a["elements"] - b["elements"]) <= 0.005 * a["elements"]
    assert a["layers"] == b["layers"] and a["closed"] and b["closed"]
    assert b["area_change_percent"] == pytest.approx(a["area_change_percent"], abs=1e-6)


def test_check_and_coarsen_find_the_imported_bag_upstream(own_deck, doc):
    mesh, path = own_deck
    bag = api.add_imported_bag(path, doc=doc)
    fold = api.add_fold(bag, (50, 0), (0, 1), width=4, side="right", sense="clockwise")
    coarse = api.add_coarsen(fold)
    assert imported_upstream(coarse) and not imported_upstream(mesh)
    check = api.add_check(coarse)
    doc.recompute()
    assert coarse.TargetSize.Value == 0 and bag.ElementSize.Value == pytest.approx(15, rel=0.2)
    assert api.flat_bag(check.Base) is bag
    ready = api.solver_readiness(coarse)
    assert ready["flat_time_step_s"] > 0
    assert api.check_report(check)["solver_readiness"]["flat_time_step_s"] == pytest.approx(
        ready["flat_time_step_s"])


def test_a_saved_document_opens_without_the_file(own_deck, doc, tmp_path, freecad):
    _, path = own_deck
    copy = tmp_path / "moved.k"
    copy.write_bytes(open(path, "rb").read())
    bag = api.add_imported_bag(str(copy), doc=doc)
    doc.recompute()
    before = api.layered_mesh(bag)
    saved = str(tmp_path / "saved.FCStd")
    doc.saveAs(saved)
    copy.unlink()
    name, bag_name = doc.Name, bag.Name
    freecad.closeDocument(name)
    again = freecad.openDocument(saved)
    try:
        restored = api.layered_mesh(again.getObject(bag_name))
        assert np.array_equal(restored.positions, before.positions)
        assert np.array_equal(restored.ids.node, before.ids.node)
    finally:
        freecad.closeDocument(again.Name)


def write(path, text):
    path.write_text(text)
    return str(path)


NODES = "*NODE\n" + "\n".join(f"{i},{x},{y},0" for i, (x, y) in enumerate(
    [(0, 0), (10, 0), (10, 10), (0, 10)], start=1)) + "\n"


@pytest.mark.parametrize("make, message", [
    (lambda d: str(d / "missing.k"), "mesh file .*missing.k' not found"),
    (lambda d: write(d / "bag.stp", "ISO-10303-21;"), "cannot tell the mesh format of "
                                                      "'bag.stp'"),
    (lambda d: write(d / "card.k", "*KEYWORD\n*NODE\n1,0.0,zero,0.0\n"),
     "card.k line 3: cannot read 'zero' as a coordinate"),
    (lambda d: write(d / "open.k", NODES + "*ELEMENT_SHELL\n1,1,1,2,3,4\n"),
     r"open.k: the edge between nodes 1 and 2 \(element 1, part 1\) is open"),
    (lambda d: write(d / "domed.k", "*NODE\n" + "\n".join(
        f"{i},{x},{y},{z}" for i, (x, y, z) in enumerate(
            [(0, 0, 0), (10, 0, 0), (10, 10, 0), (0, 10, 0), (5, 5, 3)], start=1))
        + "\n*ELEMENT_SHELL\n" + "\n".join(
            f"{e},1,{a},{b},5" for e, (a, b) in enumerate(
                [(1, 2), (2, 3), (3, 4), (4, 1)], start=1)) + "\n"
        + "".join(f"{e},2,{b},{a},5\n" for e, (a, b) in enumerate(
            [(1, 2), (2, 3), (3, 4), (4, 1)], start=5))),
     "shared by more than two elements|is not flat"),
])
def test_bad_input_is_refused_and_the_document_is_untouched(doc, tmp_path, make, message):
    path = make(tmp_path)
    before = [o.Name for o in doc.Objects]
    with pytest.raises(AirbagFoldError, match=message):
        api.add_imported_bag(path, doc=doc)
    assert [o.Name for o in doc.Objects] == before


def test_a_plan_with_a_bad_mesh_writes_nothing(foreign, tmp_path):
    folder = tmp_path / "plan"
    folder.mkdir()
    bad = write(folder / "flat.k", "*KEYWORD\n" + NODES + "*ELEMENT_SHELL\n1,1,1,2,3,4\n")
    out = tmp_path / "out"
    out.mkdir()
    with pytest.raises(AirbagFoldError, match="is open"):
        run_plan(plan_of(folder, {"file": os.path.basename(bad)}), str(out), pictures=False)
    assert os.listdir(out) == []
    with pytest.raises(PlanError, match=r"plan.bag.mesh.file: file 'none.k' not found"):
        load_plan(plan_of(folder, {"file": "none.k"}))
    with pytest.raises(PlanError, match=r"plan.bag.mesh.format: must be one of k, inp"):
        load_plan(plan_of(folder, {"file": os.path.basename(bad), "format": "ansa"}))
    with pytest.raises(PlanError, match=r"plan.mesh: not used with plan.bag.mesh"):
        load_plan(plan_of(folder, {"file": os.path.basename(bad)}, mesh={"size": 10}))


def test_the_example_plan_runs(tmp_path):
    report = run_plan(os.path.join(REPO, "examples", "imported_bag.json"), str(tmp_path),
                      pictures=False)
    assert [s["label"] for s in report["steps"]] == ["ImportedBag", "Fold001", "Fold002",
                                                     "Coarsen"]
    assert report["closed"] and abs(report["area_change_percent"]) <= 0.05
    nodes, shells, parts, _ = read_deck(str(tmp_path / "imported_bag.k"))
    assert parts == {FRONT: "front panel", REAR: "rear panel", REAR + 1: "rim"}
    assert min(nodes) == NODE_BASE + 3 and min(shells) == ELEMENT_BASE


def test_the_demo_bag_exported_and_imported_folds_no_worse_than_the_demo(tmp_path, freecad):
    """The paper's plan run on its own BagMesh, and on that BagMesh's deck imported back
    (Coarsen with its re-mesh in both): the import strains the fabric no more than the
    demo (measured: the same figures within 0.15 but the 99th percentile, 30.4 against
    31.7 %: the deck's 9 digits a coordinate move the Coarsen's choices a little)."""
    demo_out, imported_out = tmp_path / "demo", tmp_path / "imported"
    demo_out.mkdir()
    imported_out.mkdir()
    run_plan(PAPER, str(demo_out), pictures=False)
    doc = freecad.openDocument(str(demo_out / "paper_case_study.FCStd"))
    try:
        flat = api.export(doc.getObject("BagMesh"), str(tmp_path / "demo_flat.k"))
    finally:
        freecad.closeDocument(doc.Name)
    plan = plan_of(tmp_path, {"file": os.path.basename(flat)}, coarsen={"remesh": True})
    run_plan(plan, str(imported_out), pictures=False)
    demo = deck_fidelity(read_deck(str(demo_out / "paper_case_study.k")))
    imported = deck_fidelity(read_deck(str(imported_out / "imported_bag.k")))
    print("demo:", json.dumps({k: round(v, 3) for k, v in demo.items()}))
    print("imported demo deck:", json.dumps({k: round(v, 3) for k, v in imported.items()}))
    for key in ("stretch_max", "rim_stretch_max", "abs_p99", "share_over_1", "share_over_5",
                "stretched_share_over_1", "area_change_p99"):
        assert imported[key] <= demo[key] + 0.2, key


def test_a_plans_coarsen_after_an_imported_bag_keeps_its_ids_unless_told(foreign):
    folder, _, keyword, _ = foreign
    given = {"file": os.path.basename(keyword)}
    assert load_plan(plan_of(folder, given))["coarsen"] == {"remesh": False}
    assert load_plan(plan_of(folder, given, coarsen={"remesh": True}))["coarsen"] == {
        "remesh": True}
    assert load_plan(PAPER)["coarsen"] == {}          # a drawn bag: the API's default


def test_a_roll_and_its_expansion_after_an_imported_bag_keep_the_ids(own_deck, doc, tmp_path):
    _, path = own_deck
    bag = api.add_imported_bag(path, doc=doc)
    roll = api.add_roll(bag, point=(70, 0), direction=(0, 1), turns=2, side="right",
                        sense="clockwise")
    doc.recompute()
    flat, rolled = api.layered_mesh(bag), api.layered_mesh(roll)
    assert rolled.ids is not None and set(flat.ids.node) <= set(rolled.ids.node)
    assert rolled.ids.node[~np.isin(rolled.ids.node, flat.ids.node)].min() > flat.ids.node_top
    nodes, _, parts, _ = read_deck(api.export(roll, str(tmp_path / "roll.k")))
    assert sorted(nodes) == sorted(rolled.ids.node.tolist())
    assert parts == {1: "bottom panel", 2: "top panel", 3: "rim"}
    folds = api.expand(roll)
    doc.recompute()
    last = api.layered_mesh(folds[-1])
    assert set(flat.ids.node) <= set(last.ids.node)
