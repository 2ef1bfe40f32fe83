"""The planar-facet re-mesh (core/facet_remesh/) through real Gmsh: it keeps the fabric's
surface and references and replaces the fold's slivers."""
import numpy as np
import pytest

from freecad.airbagfold.core.bag_assembly import assemble_bag
from freecad.airbagfold.core.facet_remesh import driver, planar_facets, remesh_facets
from freecad.airbagfold.core.fold import FoldSpec, fold
from freecad.airbagfold.core.intersect import self_intersections
from freecad.airbagfold.core.layered_mesh import KIND_RIM, kind_family
from freecad.airbagfold.core.quality import characteristic_length
from freecad.airbagfold.core.topology import edge_use_report, inconsistent_edge_count
from freecad.airbagfold.meshing.script_mesher import script_mesher

from meshes import two_panels
from test_coarsen import fan_area, polygons, reference_at

GAP = 0.4


@pytest.fixture(scope="module")
def oblique():
    pos, el = two_panels(30, 20, 300.0, 200.0, GAP)
    bag = assemble_bag(pos, el, gap=GAP, size=10.0)
    return fold(bag, FoldSpec((47.0, 0.0), (0.2, 1.0), 4.0, "right", "clockwise"))


@pytest.fixture(scope="module")
def remeshed(oblique):
    return remesh_facets(oblique, 10.0, script_mesher())


def test_facets_are_planar_pieces_of_one_part_and_kind(oblique):
    """Facets are planar, of one part and one kind (a transient bend counted with its
    bend), and the rim is in none."""
    facet = planar_facets(oblique)
    assert (facet[oblique.kind == KIND_RIM] < 0).all()
    ids = np.unique(facet[facet >= 0])
    assert len(ids) >= 5                     # two flats and the chord rows, per panel
    for f in ids:
        rows = facet == f
        assert len(np.unique(oblique.part[rows])) == 1
        assert len(np.unique(kind_family(oblique.kind[rows]))) == 1
        x = oblique.positions[np.unique(oblique.elements[rows][oblique.elements[rows] >= 0])]
        centred = x - x.mean(axis=0)
        assert np.linalg.svd(centred, compute_uv=False)[-1] / np.sqrt(len(x)) < 1e-6


def test_remesh_keeps_the_surface_closed_and_the_area(oblique, remeshed):
    out, info = remeshed
    assert info["facets"] > 0
    assert edge_use_report(out.elements, out.n_nodes)["boundary_edges"] == 0
    assert edge_use_report(out.elements, out.n_nodes)["nonmanifold_edges"] == 0
    assert inconsistent_edge_count(out.elements, out.n_nodes) == 0
    assert len(self_intersections(out)) == 0
    assert fan_area(out.reference, polygons(out)) == pytest.approx(
        fan_area(oblique.reference, polygons(oblique)), rel=1e-9)
    assert fan_area(out.positions, polygons(out)) == pytest.approx(
        fan_area(oblique.positions, polygons(oblique)), rel=1e-6)


def test_new_nodes_lie_on_the_input_with_its_reference(oblique, remeshed):
    out, info = remeshed
    new = np.flatnonzero(info["input_node"] < 0)
    assert len(new) > 0
    kept = info["input_node"] >= 0
    assert np.array_equal(out.positions[kept], oblique.positions[info["input_node"][kept]])
    for i in new[:: max(1, len(new) // 40)]:
        found = reference_at(oblique, out.positions[i])
        assert found, f"new node {i} lies on no input element"
        assert min(np.abs(r - out.reference[i]).max() for r in found) < 1e-9


def test_remesh_replaces_slivers_without_refining(oblique, remeshed):
    out, _ = remeshed
    panels_in, panels_out = oblique.kind != KIND_RIM, out.kind != KIND_RIM
    short_in = characteristic_length(oblique.positions, oblique.elements[panels_in]) < 2.0
    short_out = characteristic_length(out.positions, out.elements[panels_out]) < 2.0
    assert out.n_elements <= oblique.n_elements
    assert short_out.sum() < short_in.sum()


def test_a_bag_without_refinement_is_left_alone():
    pos, el = two_panels(10, 8, 100.0, 80.0, GAP)
    bag = assemble_bag(pos, el, gap=GAP, size=10.0)
    out, info = remesh_facets(bag, 10.0, script_mesher())
    assert info["facets"] == 0
    assert np.array_equal(out.elements, bag.elements)


def test_missing_gmsh_is_named(oblique):
    from freecad.airbagfold.core.errors import AirbagFoldError
    with pytest.raises(AirbagFoldError, match="cannot run Gmsh .* as '/nonexistent/gmsh'"):
        remesh_facets(oblique, 10.0, script_mesher("/nonexistent/gmsh"))


def test_facets_meshed_one_script_each_join_into_one_surface(oblique, remeshed, monkeypatch):
    """Facets meshed by Gmsh runs of their own (here one facet per script) share the new
    points along the chains between them: the same closed surface, area and element count
    as one script per panel."""
    monkeypatch.setattr(driver, "SCRIPT_ELEMENTS", 1e-9)
    out, info = remesh_facets(oblique, 10.0, script_mesher())
    together, _ = remeshed
    assert info["facets"] == remeshed[1]["facets"] > 5
    assert edge_use_report(out.elements, out.n_nodes)["boundary_edges"] == 0
    assert edge_use_report(out.elements, out.n_nodes)["nonmanifold_edges"] == 0
    assert inconsistent_edge_count(out.elements, out.n_nodes) == 0
    assert out.n_nodes == together.n_nodes and out.n_elements == together.n_elements
    assert fan_area(out.positions, polygons(out)) == pytest.approx(
        fan_area(together.positions, polygons(together)), rel=1e-9)
