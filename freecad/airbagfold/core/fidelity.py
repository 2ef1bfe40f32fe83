"""How faithfully a folded mesh keeps its fabric: signed edge strain against the reference,
stretch and compression apart, per element kind, and the share of fabric strained.

Stretch is what matters most: a solver takes the reference as stress-free, so a stretched
element starts the run under tension, while compressed fabric carries nothing and
wrinkles. An edge belongs to the highest kind among the elements sharing it (as in
report.edge_strain); an element counts as strained when one of its edges is.
"""
from dataclasses import dataclass

import numpy as np

from .geometry import element_areas, element_side_lengths
from .layered_mesh import KIND_NAMES
from .topology import edge_incidence

SHARE_LEVELS = (1.0, 5.0)      # percent: the fabric-area shares reported


@dataclass(frozen=True)
class EdgeStrain:
    """Every unique edge: its end nodes a, b, strain (l - l_ref) / l_ref and kind (the
    highest of its elements'); owner / inverse as topology.edge_incidence (the element of
    each half-edge, the unique edge of each half-edge)."""
    a: np.ndarray
    b: np.ndarray
    strain: np.ndarray
    kind: np.ndarray
    owner: np.ndarray
    inverse: np.ndarray


def signed_edge_strain(mesh):
    """The EdgeStrain of the mesh against its reference."""
    a, b, owner, inverse = edge_incidence(mesh.elements, mesh.n_nodes)
    kind = np.zeros(len(a), dtype=np.int8)
    np.maximum.at(kind, inverse, mesh.kind[owner])
    length = np.linalg.norm(mesh.positions[a] - mesh.positions[b], axis=1)
    ref = np.linalg.norm(mesh.reference[a] - mesh.reference[b], axis=1)
    return EdgeStrain(a, b, (length - ref) / np.maximum(ref, 1e-300), kind, owner, inverse)


def _percentile(values, q):
    return float(100 * np.percentile(values, q)) if len(values) else None


def _worst_side_strains(positions, reference, elements):
    """Per element, the largest |strain| and the largest stretch of its sides, and its
    reference area."""
    ref_length = element_side_lengths(reference, elements)
    side = (element_side_lengths(positions, elements) - ref_length) \
        / np.maximum(ref_length, 1e-300)
    return np.abs(side).max(axis=1), side.max(axis=1), element_areas(reference, elements)


def strained_shares(mesh):
    """Percent of the reference fabric area whose elements have an edge with |strain|,
    and with stretch, beyond each SHARE_LEVELS: {"over_1_percent": ..., ...}.  An
    element's edges are its sides, so no edge list is needed (the fold asks this of every
    candidate)."""
    worst_abs, worst_stretch, ref_area = _worst_side_strains(mesh.positions, mesh.reference,
                                                            mesh.elements)
    total = float(ref_area.sum())
    shares = {}
    for level in SHARE_LEVELS:
        shares[f"over_{level:g}_percent"] = float(
            100 * ref_area[worst_abs > level / 100].sum() / total)
        shares[f"stretched_over_{level:g}_percent"] = float(
            100 * ref_area[worst_stretch > level / 100].sum() / total)
    return shares


def strain_cost(mesh):
    """What the fold minimises between its attempts: percent of the fabric strained over
    5 % either way plus percent stretched over 1 % (stretch counts twice: a solver starts
    stretched fabric under tension, compressed fabric only wrinkles)."""
    shares = strained_shares(mesh)
    return shares["over_5_percent"] + shares["stretched_over_1_percent"]


def strained_area(positions, reference, elements):
    """strain_cost's measure over `elements` alone, as reference area (mm^2): to compare
    candidates that differ only there."""
    worst_abs, worst_stretch, ref_area = _worst_side_strains(positions, reference, elements)
    return float(ref_area[worst_abs > 0.05].sum() + ref_area[worst_stretch > 0.01].sum())


def fidelity_figures(mesh, edges=None):
    """JSON-ready figures: per kind the largest and 99th-percentile stretch and compression
    (percent; compression as a negative strain), over all edges the 99th percentile of
    |strain|, the shares of reference fabric area whose elements have an edge with
    |strain| (and with stretch) beyond each SHARE_LEVELS, and the 99th percentile of
    |element area change|. `edges`: the mesh's signed_edge_strain, if computed already."""
    edges = edges or signed_edge_strain(mesh)
    strain, kind = edges.strain, edges.kind
    by_kind = {}
    for code, name in KIND_NAMES.items():
        e = strain[kind == code]
        stretch, squeeze = e[e > 0], -e[e < 0]
        by_kind[name] = {
            "edges": int(len(e)),
            "stretch_max_percent": float(100 * stretch.max()) if len(stretch) else 0.0,
            "stretch_p99_percent": _percentile(np.maximum(e, 0.0), 99) or 0.0,
            "compression_max_percent": -float(100 * squeeze.max()) if len(squeeze) else 0.0,
            "compression_p99_percent": -(_percentile(np.maximum(-e, 0.0), 99) or 0.0)}
    shares = strained_shares(mesh)
    ref_area = element_areas(mesh.reference, mesh.elements)
    area = element_areas(mesh.positions, mesh.elements)
    change = np.abs(area - ref_area) / np.maximum(ref_area, 1e-300)
    return {"by_kind": by_kind,
            "abs_p99_percent": _percentile(np.abs(strain), 99),
            "stretch_max_percent": float(100 * max(strain.max(), 0.0)),
            "fabric_area_share_percent": shares,
            "element_area_change_p99_percent": _percentile(change, 99)}
