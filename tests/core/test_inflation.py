"""The inflated-volume measure on real Gmsh meshes of the paper's 640 mm disc: the paper's
volume, converged within the spec's tolerance (the residual reported is the one at the
positions returned), exactly 1 for an unfolded bag, less volume for shorter (compressed)
fabric, a volume that has settled long before the tolerance."""
import numpy as np
import pytest

from freecad.airbagfold.core.fold import FoldSpec, fold
from freecad.airbagfold.core.inflation import InflationSpec, inflate, inflated_volume_ratio
from freecad.airbagfold.core.inflation_energy import InflationEnergy
from freecad.airbagfold.core.topology import unique_edges

PAPER_LITRES = 48.8       # the paper's unfolded 640 mm disc, inflated


def disc_mesh(freecad, size):
    from freecad.airbagfold import api
    doc = freecad.newDocument(f"InflationDisc{size}")
    try:
        mesh = api.add_bag_mesh(api.add_bag(api.disc_outline(640, doc=doc)), size=size)
        doc.recompute()
        return api.layered_mesh(mesh)
    finally:
        freecad.closeDocument(doc.Name)


@pytest.fixture(scope="module")
def coarse_disc(freecad):
    return disc_mesh(freecad, 40)


@pytest.fixture(scope="module")
def disc(freecad):
    return disc_mesh(freecad, 20)


def fold_once(mesh):
    return fold(mesh, FoldSpec((160, 0), (0, 1), 4.0, "right", "clockwise"))


def reference_lengths(mesh):
    edges, _ = unique_edges(mesh.elements, mesh.n_nodes)
    return edges, np.linalg.norm(mesh.reference[edges[:, 0]] - mesh.reference[edges[:, 1]],
                                 axis=1)


def test_the_flat_disc_inflates_to_the_papers_volume(disc):
    spec = InflationSpec()
    figures = inflated_volume_ratio(disc, spec)
    assert figures["ratio"] == 1.0                               # nothing folded
    assert max(figures["residuals"]) <= spec.tolerance
    assert 0 < figures["steps"][0] < spec.max_steps
    # 20 mm elements hold a little less than the 10 mm ones the pressure is set for
    assert figures["reference_litres"] == pytest.approx(PAPER_LITRES, rel=0.02)


def test_the_residual_reported_is_the_one_at_the_positions_returned(coarse_disc):
    edges, rest = reference_lengths(coarse_disc)
    spec = InflationSpec()
    volume, residual, steps, x = inflate(coarse_disc, rest, spec)
    bag = InflationEnergy(coarse_disc.elements, coarse_disc.n_nodes, edges, rest,
                          spec.membrane_stiffness, spec.pressure)
    _, grad, volume_grad, _, _ = bag.derivatives(x)
    assert residual == pytest.approx(
        np.linalg.norm(grad) / (spec.pressure * np.linalg.norm(volume_grad)), rel=1e-9)
    assert residual <= spec.tolerance
    assert volume == pytest.approx(bag.volume(x), rel=1e-12)


def test_a_solve_cut_short_says_so(coarse_disc):
    _, rest = reference_lengths(coarse_disc)
    spec = InflationSpec(max_steps=2)
    _, residual, steps, _ = inflate(coarse_disc, rest, spec)
    assert steps == 2
    assert residual > spec.tolerance


def test_the_volume_has_settled_long_before_the_tolerance(disc):
    """Why the tolerance is safe for the volume: stopped at a residual of 1e-2, the volume
    is already within 1e-4 of the one at 1e-6."""
    _, rest = reference_lengths(disc)
    tight, r_tight, _, _ = inflate(disc, rest, InflationSpec())
    loose, r_loose, _, _ = inflate(disc, rest, InflationSpec(tolerance=1e-2))
    assert r_tight <= 1e-6 and r_loose <= 1e-2
    assert loose == pytest.approx(tight, rel=1e-4)


def test_shorter_fabric_holds_less_volume(coarse_disc):
    _, rest = reference_lengths(coarse_disc)
    full, r_full, _, _ = inflate(coarse_disc, rest)
    short, r_short, _, _ = inflate(coarse_disc, 0.97 * rest)
    assert max(r_full, r_short) <= InflationSpec().tolerance
    assert short < 0.97 * full


def test_a_folded_disc_keeps_nearly_all_its_volume(coarse_disc):
    figures = inflated_volume_ratio(fold_once(coarse_disc))
    assert max(figures["residuals"]) <= InflationSpec().tolerance
    assert 0.95 < figures["ratio"] < 1.05
