"""Area correction: the total fabric area restored after the mapping.

Area lost or added in the fold is volume lost or added at inflation (the paper's area and
volume figures, section 6).  On the folded flat the area is linear in the rate field, so
the least-shear correction of rho that restores the total area is one sparse solve, and a
few Newton steps with the same factors finish it.
"""
import numpy as np

from ..geometry import area_gradient, element_areas
from ..topology import element_any
from .rate_field import coupled, rate_edges, spd_factor
from .spec import AREA_STEPS, AREA_TOLERANCE, MAX_AREA_SHIFT


def keep_area(folded, max_step, joined, share):
    """Give the folded flats back the area the fold took or added.

    On the mirrored flat a node lies at -(t - pi rho) across the line, so the area of the
    flat fabric is linear in rho there (each triangle's area is).  The correction of rho
    that restores the total area with the least shear is the one that minimises the rate
    field's own energy (the same couplings as solve_rho, connectors tied stiff) under that
    one linear constraint: delta = lambda K^-1 g, g = dA / drho.  Only nodes beyond the last
    bend line move, so the cut stays conforming; the correction concentrates where the
    defect comes from, at the fibres' ends (rim, connectors).  Joints standing on the flat
    (rim strips, earlier bends) make the area slightly nonlinear: a few Newton steps with
    the one factorisation finish it.  share < 1 restores only that share of the defect.
    `folded`: a FoldedCut; max_step: an element size.
    Returns the positions, rho and the relative change of the total area left."""
    cut, positions, t, rho, radius = (folded.mesh, folded.positions, folded.across,
                                      folded.rho, folded.radius)
    s, nvec = folded.axis.frame.sign, folded.axis.frame.normal
    el = cut.elements
    reference_area = float(element_areas(cut.reference, el).sum())
    free = folded.moving & ~folded.rolled & (folded.phase > 1.0 + 1e-9)
    touching = element_any(free, el)
    sub = el[touching]
    # only the elements touching free nodes change area: the rest is summed once
    target = reference_area - float(element_areas(positions, el[~touching]).sum())
    defect = float(element_areas(positions, sub).sum()) - target
    target += (1.0 - share) * defect
    defect *= share
    if abs(defect) <= AREA_TOLERANCE * reference_area or not free.any():
        return positions, rho, abs(defect) / reference_area
    a, b, weight, _, _, _ = rate_edges(cut.positions, sub, cut.kind[touching], radius, t,
                                    joined)
    keep = free[a] | free[b]
    a, b, weight = a[keep], b[keep], weight[keep]
    index = -np.ones(cut.n_nodes, dtype=np.int64)
    m = int(np.count_nonzero(free))
    index[free] = np.arange(m)
    ia, ib = index[a], index[b]
    # a pair with one fixed end pins the free one (delta = 0 beyond the free region)
    diag = np.bincount(ia[ia >= 0], weight[ia >= 0], m) + np.bincount(ib[ib >= 0],
                                                                     weight[ib >= 0], m)
    diag += 1e-9 * (1.0 + diag.max(initial=0.0))
    both = (ia >= 0) & (ib >= 0)
    factor = spd_factor(coupled(diag, ia[both], ib[both], weight[both]))
    first = defect
    total = np.zeros(m)
    corrected, new_rho = positions.copy(), rho.copy()
    for _ in range(AREA_STEPS):
        g = np.pi * s * (area_gradient(corrected, sub) @ nvec)[free]     # dA / drho
        response = factor.solve(g)
        gain = float(g @ response)
        if not gain > 0:
            break
        shift = (-defect / gain) * response
        total += shift
        if np.pi * float(np.abs(total).max()) > MAX_AREA_SHIFT * max_step:
            # too far for a correction: leave the defect seen
            return positions, rho, abs(first) / reference_area
        corrected[free] += (np.pi * s * shift)[:, None] * nvec
        new_rho[free] += shift
        defect = float(element_areas(corrected, sub).sum()) - target
        if abs(defect) <= AREA_TOLERANCE * reference_area:
            break
    return corrected, new_rho, abs(defect) / reference_area


def signed_area_change(mesh):
    """(folded area / reference area) - 1."""
    area = element_areas(mesh.positions, mesh.elements).sum()
    return area / element_areas(mesh.reference, mesh.elements).sum() - 1.0


def area_change(mesh):
    return abs(signed_area_change(mesh))
