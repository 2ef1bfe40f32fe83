"""The inflated-volume measure on real Gmsh meshes of a coarse disc: converged, the same
volume for the same rest lengths, less volume for shorter (compressed) fabric."""
import numpy as np
import pytest

from freecad.airbagfold.core.fold import FoldSpec, fold
from freecad.airbagfold.core.inflation import InflationSpec, inflate, inflated_volume_ratio
from freecad.airbagfold.core.topology import unique_edges


@pytest.fixture(scope="module")
def coarse_disc(freecad):
    from freecad.airbagfold import api
    doc = freecad.newDocument("InflationDisc")
    try:
        mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(640, doc=doc)), size=40)
        doc.recompute()
        return api.layered_mesh(mesh)
    finally:
        freecad.closeDocument(doc.Name)


def test_the_flat_disc_inflates_to_a_converged_pillow(coarse_disc):
    figures = inflated_volume_ratio(coarse_disc)
    assert figures["ratio"] == pytest.approx(1.0, abs=1e-9)     # nothing folded
    assert max(figures["residuals"]) <= InflationSpec().tolerance
    # an inflated pillow of two 640 mm discs: tens of litres (the paper: 48.8 L)
    assert 35.0 < figures["reference_litres"] < 60.0


def test_shorter_fabric_holds_less_volume(coarse_disc):
    edges, _ = unique_edges(coarse_disc.elements, coarse_disc.n_nodes)
    rest = np.linalg.norm(coarse_disc.reference[edges[:, 0]] -
                          coarse_disc.reference[edges[:, 1]], axis=1)
    full, r_full, _, _ = inflate(coarse_disc, rest)
    short, r_short, _, _ = inflate(coarse_disc, 0.97 * rest)
    assert max(r_full, r_short) <= InflationSpec().tolerance
    assert short < 0.97 * full


def test_a_folded_disc_keeps_nearly_all_its_volume(coarse_disc):
    folded = fold(coarse_disc, FoldSpec((160, 0), (0, 1), 4.0, "right", "clockwise"))
    figures = inflated_volume_ratio(folded)
    assert max(figures["residuals"]) <= InflationSpec().tolerance
    assert 0.95 < figures["ratio"] < 1.05
