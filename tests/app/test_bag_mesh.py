"""Flat bag meshes through real Gmsh, judged on the written deck by independent code."""
import json
import math
import os

import numpy as np
import pytest

from freecad.airbagfold import api
from freecad.airbagfold.core.errors import AirbagFoldError
from freecad.airbagfold.batch.plan_runner import run_plan
from freecad.airbagfold.features.base import LayeredMeshStore
from persistence import assert_reopens_identical
from independent import (characteristic_length, edge_check, polygon_area, polygon_of,
                         read_deck, signed_volume)

GAP = 0.4


def disc_area(d, g=GAP):
    return 2 * math.pi * (d / 2) ** 2 + math.pi * d * g


def rect_area(w, h, g=GAP):
    return 2 * w * h + 2 * (w + h) * g


def frustum_rect_area(w1, h1, w2, h2, g=GAP):
    s_w = math.hypot(g, (h2 - h1) / 2)     # slant across the sides of length w
    s_h = math.hypot(g, (w2 - w1) / 2)
    return w1 * h1 + w2 * h2 + (w1 + w2) * s_w + (h1 + h2) * s_h


L_SHAPE = [[0, 0], [300, 0], [300, 120], [120, 120], [120, 260], [0, 260]]
L_AREA = 300 * 120 + 120 * 140
L_PERIMETER = 2 * (300 + 260)

PLANS = {
    "seed_disc": ({"disc": {"diameter": 640}}, None, 10, "quad", disc_area(640)),
    "rectangle_tria": ({"rectangle": {"width": 400, "height": 300}}, None, 8, "tria",
                       rect_area(400, 300)),
    "l_polygon": ({"polygon": {"points": L_SHAPE[::-1]}}, None, 12, "quad",
                  2 * L_AREA + L_PERIMETER * GAP),
    "differing_rectangles": ({"rectangle": {"width": 400, "height": 300}},
                             {"rectangle": {"width": 410, "height": 312}}, 10, "quad",
                             frustum_rect_area(400, 300, 410, 312)),
    "differing_discs": ({"disc": {"diameter": 600}}, {"disc": {"diameter": 640}}, 10, "tria",
                        math.pi * 300 ** 2 + math.pi * 320 ** 2
                        + math.pi * 620 * math.hypot(GAP, 20)),
}


def judge_deck(path, size, exact_area):
    nodes, shells, parts, reference = read_deck(path)
    polys = {eid: polygon_of(conn) for eid, (pid, conn) in shells.items()}
    bad_edges, flipped = edge_check(list(polys.values()))
    assert bad_edges == 0, "deck is not closed"
    assert flipped == 0, "deck is not consistently oriented"
    assert signed_volume(nodes, polys.values()) > 0, "normals do not point out of the bag"
    coords = np.array(list(nodes.values()))
    rounded = {tuple(np.round(c, 6)) for c in coords}
    assert len(rounded) == len(coords), "duplicate nodes"
    area = sum(polygon_area([nodes[n] for n in poly]) for poly in polys.values())
    assert abs(area - exact_area) / exact_area < 0.005, (area, exact_area)
    assert reference.keys() == nodes.keys()
    assert max(math.dist(nodes[i], reference[i]) for i in nodes) < 1e-6
    rim = [pid for pid, title in parts.items() if title == "rim"]
    panel_cl = [characteristic_length([nodes[n] for n in polys[eid]])
                for eid, (pid, _) in shells.items() if pid not in rim]
    assert min(panel_cl) >= 0.2 * size, min(panel_cl)
    return area


@pytest.mark.parametrize("name", sorted(PLANS))
def test_plan_meshes_are_closed_oriented_and_keep_area(name, tmp_path, freecad):
    outline, bottom, size, elements, exact = PLANS[name]
    plan = {"name": name, "bag": {"outline": outline, "gap": GAP},
            "mesh": {"size": size, "elements": elements}}
    if bottom:
        plan["bag"]["bottom_outline"] = bottom
    report = run_plan(plan, str(tmp_path), pictures=False)
    assert sorted(os.listdir(tmp_path)) == sorted([f"{name}.FCStd", f"{name}.k", "report.json"])
    area = judge_deck(str(tmp_path / f"{name}.k"), size, exact)
    saved = json.loads((tmp_path / "report.json").read_text())
    assert saved["closed"] and saved["outward"] and saved["duplicate_nodes"] == 0
    assert saved["area_mm2"]["total"] == pytest.approx(area, rel=1e-6)
    assert report["nodes"] == saved["nodes"]
    if elements == "tria":
        assert saved["quads"] == 0
    else:
        assert saved["quality"]["panels"]["triangles"] < 0.05 * saved["elements"]


def sketch_file(freecad, path):
    """An FCStd with a sketch of lines, an arc and a B-spline making one closed outline."""
    import Part
    V = freecad.Vector
    doc = freecad.newDocument("SketchSource")
    sketch = doc.addObject("Sketcher::SketchObject", "Sketch")
    sketch.Label = "Driver bag"
    sketch.addGeometry(Part.LineSegment(V(-200, -100, 0), V(200, -100, 0)))
    sketch.addGeometry(Part.ArcOfCircle(Part.Circle(V(200, 0, 0), V(0, 0, 1), 100),
                                        -math.pi / 2, math.pi / 2))
    spline = Part.BSplineCurve()
    spline.interpolate([V(200, 100, 0), V(60, 160, 0), V(-60, 120, 0), V(-200, 100, 0)])
    sketch.addGeometry(spline)
    sketch.addGeometry(Part.LineSegment(V(-200, 100, 0), V(-200, -100, 0)))
    doc.recompute()
    face_area = Part.Face(sketch.Shape.Wires[0]).Area
    perimeter = sketch.Shape.Wires[0].Length
    doc.saveAs(path)
    freecad.closeDocument(doc.Name)
    return face_area, perimeter


def test_sketch_from_file_with_arcs_and_splines(tmp_path, freecad):
    face_area, perimeter = sketch_file(freecad, str(tmp_path / "outline.FCStd"))
    plan_path = tmp_path / "plan.json"
    plan_path.write_text(json.dumps({
        "name": "from_sketch", "bag": {"outline": {"sketch": {"file": "outline.FCStd",
                                                              "name": "Driver bag"}}},
        "mesh": {"size": 8}}))
    out = tmp_path / "out"
    run_plan(str(plan_path), str(out), pictures=False)
    judge_deck(str(out / "from_sketch.k"), 8, 2 * face_area + perimeter * GAP)


def test_mesh_size_errors_leave_the_bag_intact(doc):
    bag = api.add_bag(api.disc_outline(200, doc=doc))
    with pytest.raises(AirbagFoldError, match="size must be greater than 0 mm, got 0"):
        api.add_bag_mesh(bag, size=0)
    with pytest.raises(AirbagFoldError, match="elements must be one of quad, tria, got 'hex'"):
        api.add_bag_mesh(bag, elements="hex")
    mesh = api.add_bag_mesh(bag, size=250)
    doc.recompute()
    assert "Invalid" in mesh.State
    assert "ElementSize 250 mm is larger than the bag (200 mm across)" in mesh.getStatusString()
    assert "Invalid" not in bag.State and bag.Shape.isClosed()
    with pytest.raises(AirbagFoldError, match="larger than the bag"):
        api.report(mesh)
    mesh.ElementSize = 20
    doc.recompute()
    assert api.report(mesh)["closed"]


def test_upstream_edit_recomputes_the_mesh(doc):
    outline = api.disc_outline(200, doc=doc)
    bag = api.add_bag(outline)
    mesh = api.add_bag_mesh(bag, size=10)
    doc.recompute()
    before = api.report(mesh)["area_mm2"]["total"]
    outline.setDatum(1, 300.0)                  # the diameter constraint
    bag.Gap = 1.0
    doc.recompute()
    after = api.report(mesh)
    assert after["area_mm2"]["total"] == pytest.approx(disc_area(300, 1.0), rel=5e-3)
    assert after["area_mm2"]["total"] > 2 * before
    assert max(after["extent_mm"]) == pytest.approx(300, abs=0.1)
    assert after["extent_mm"][2] == pytest.approx(1.0)
    # a failing upstream edit leaves the mesh reporting the failure, not stale figures
    bag.Gap = -1
    doc.recompute()
    with pytest.raises(AirbagFoldError,     # the Length property holds -1 as 0
                       match=r"Bag failed: Bag\.Gap: must be greater than 0 mm, got 0\.0"):
        api.report(mesh)


def test_saved_document_reopens_with_identical_mesh_without_recompute(doc, tmp_path, freecad):
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(300, doc=doc)), size=15,
                             elements="tria")
    doc.recompute()
    assert_reopens_identical(freecad, doc, mesh, str(tmp_path / "saved.FCStd"))


def test_a_gmsh_that_writes_no_mesh_is_named_and_tried_again(doc, freecad, tmp_path):
    """A Gmsh that dies without a mesh (as Debian's 4.8.4 does now and then, at random) is
    tried GMSH_ATTEMPTS times, then the BagMesh goes into error naming it, its Bag is
    untouched, and with a working Gmsh the same document meshes."""
    from freecad.airbagfold.adapters.gmsh_mesher import GMSH_ATTEMPTS
    runs = tmp_path / "runs"
    crashing = tmp_path / "gmsh"
    crashing.write_text(f"#!/bin/sh\necho run >> {runs}\nexit 139\n")
    crashing.chmod(0o755)
    prefs = freecad.ParamGet("User parameter:BaseApp/Preferences/Mod/Fem/Gmsh")
    standard = prefs.GetBool("UseStandardGmshLocation", True)
    path = prefs.GetString("gmshBinaryPath", "")
    prefs.SetBool("UseStandardGmshLocation", False)
    prefs.SetString("gmshBinaryPath", str(crashing))
    try:
        bag = api.add_bag(api.disc_outline(200, doc=doc))
        mesh = api.add_bag_mesh(bag, size=20)
        doc.recompute()
        assert "Invalid" in mesh.State and "Invalid" not in bag.State
        assert f"made no mesh in {GMSH_ATTEMPTS} runs" in api.error_of(mesh)
        assert "killed by signal" not in api.error_of(mesh)
        assert "exit code 139" in api.error_of(mesh)
        assert runs.read_text().count("run") == GMSH_ATTEMPTS
    finally:
        prefs.SetBool("UseStandardGmshLocation", standard)
        prefs.SetString("gmshBinaryPath", path)
    mesh.touch()
    doc.recompute()
    assert "Invalid" not in mesh.State and mesh.FemMesh.FaceCount > 0


def test_meshing_leaves_no_temporary_folder(doc):
    """FEM makes a temporary working folder for every Gmsh run (its default setting) and
    leaves it; the BagMesh removes its own."""
    import glob
    import tempfile
    before = set(glob.glob(os.path.join(tempfile.gettempdir(), "fcfem_*")))
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(200, doc=doc)), size=20)
    doc.recompute()
    assert mesh.FemMesh.FaceCount > 0
    assert set(glob.glob(os.path.join(tempfile.gettempdir(), "fcfem_*"))) - before == set()


@pytest.mark.parametrize("elements", ["quad", "tria"])
def test_the_element_estimate_that_guards_gmsh_is_close(doc, elements):
    """The count the limit is judged on (estimated before Gmsh runs) is within 15 % of what
    Gmsh makes, so that the limit means what it says."""
    from freecad.airbagfold.core.limits import estimated_elements
    bag = api.add_bag(api.polygon_outline([(0, 0), (300, 0), (300, 120), (80, 200)], doc=doc))
    mesh = api.add_bag_mesh(bag, size=8, elements=elements)
    doc.recompute()
    estimate = estimated_elements(bag.Shape.Area, bag.Outline.Shape.Length, 8.0, elements)
    assert abs(estimate - mesh.ElementCount) < 0.15 * mesh.ElementCount, (estimate,
                                                                          mesh.ElementCount)


def test_closing_a_document_drops_its_meshes_from_memory(freecad):
    """The layered meshes kept in memory for speed leave with their document (and with a
    deleted object), so a long session does not keep every mesh it ever made."""
    doc = freecad.newDocument("CacheClose")
    mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(200, doc=doc)), size=20)
    doc.recompute()
    assert api.layered_mesh(mesh).n_elements > 0
    assert "CacheClose" in LayeredMeshStore.cached_documents()
    freecad.closeDocument("CacheClose")
    assert "CacheClose" not in LayeredMeshStore.cached_documents()
