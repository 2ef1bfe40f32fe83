"""Area correction: the total fabric area restored after the mapping.

Area lost or added in the fold is volume lost or added at inflation (the paper's area and
volume figures, section 6).  On the folded flat the area is linear in the rate field.  Two
corrections of rho are tried and the one that strains the fabric less is kept: a uniform
stretch of the folded flats across the line (the least largest strain for the area it
gives back: a 4-layer fold's stagger taken as compression costs about 1 % of its flaps'
area), and the least-shear correction (one sparse solve and a few Newton steps with the
same factors), which gives a local defect back locally.
"""
import numpy as np

from ..fidelity import strained_area
from ..geometry import area_gradient, element_areas
from ..topology import element_any
from .rate_field import coupled, rate_edges
from .sparse_factor import spd_factor
from .spec import AREA_STEPS, AREA_TOLERANCE, MAX_AREA_SHIFT

# a uniform stretch this small is taken without trying the least-shear correction: it
# stretches no edge by more, and the least-shear one crowds the same area into less fabric
UNIFORM_ENOUGH = 0.01


def keep_area(folded, max_step, joined, share):
    """Give the folded flats back the area the fold took or added: the uniform stretch or
    the least-shear correction, whichever leaves the less fabric strained
    (fidelity.strained_area).  `folded`: a FoldedCut; max_step: an element size; share < 1
    restores only that share of the defect.  Returns the positions, rho and the relative
    change of the total area left."""
    reference_area = float(element_areas(folded.mesh.reference, folded.mesh.elements).sum())
    uniform = _uniform_stretch(folded, max_step, share, reference_area)
    if uniform is not None and uniform[3] <= UNIFORM_ENOUGH:
        uniform = uniform[:3]
        if uniform[2] <= AREA_TOLERANCE:
            return uniform        # no edge stretched by 1 % more: as good as it gets
    elif uniform is not None:
        uniform = uniform[:3]
    least_shear = _least_shear(folded, max_step, joined, share, reference_area)
    if uniform is None or least_shear[2] < uniform[2] - AREA_TOLERANCE:
        return least_shear
    if uniform[2] < least_shear[2] - AREA_TOLERANCE:
        return uniform
    # the two differ only on the elements touching the flats they move
    cut = folded.mesh
    moved = element_any(folded.moving & ~folded.rolled, cut.elements)
    cost = [strained_area(positions, cut.reference, cut.elements[moved])
            for positions, _, _ in (least_shear, uniform)]
    return uniform if cost[1] < cost[0] else least_shear


def _uniform_stretch(folded, max_step, share, reference_area):
    """The folded flats stretched uniformly across the line: rho changes by c d at a node
    the distance d = t - pi rho beyond the end of its bend, so the flat grows by pi c and
    the bend keeps its rows.  c by Newton steps on the total area.  Returns the positions,
    rho, the relative area change left and the stretch pi |c|; None when it would move a
    node further than MAX_AREA_SHIFT element sizes."""
    cut, positions, t, rho = folded.mesh, folded.positions, folded.across, folded.rho
    s, nvec = folded.axis.frame.sign, folded.axis.frame.normal
    el = cut.elements
    free = folded.moving & ~folded.rolled & (folded.phase > 1.0 + 1e-9)
    if not free.any():
        return None
    beyond = np.maximum(t[free] - np.pi * rho[free], 0.0)
    direction = (np.pi * s * beyond)[:, None] * nvec       # d position / dc
    touching = element_any(free, el)
    sub = el[touching]
    areas = element_areas(positions, el)
    sub_area = float(areas[touching].sum())
    target = reference_area - float(areas.sum()) + sub_area
    target += (1.0 - share) * (sub_area - target)
    c, corrected = 0.0, positions.copy()
    area = sub_area                          # of the sub-mesh, as corrected so far
    for _ in range(AREA_STEPS):
        defect = area - target
        if abs(defect) <= AREA_TOLERANCE * reference_area:
            break
        gain = float(np.sum(area_gradient(corrected, sub)[free] * direction))
        if not abs(gain) > 0:
            return None
        c -= defect / gain
        if np.pi * abs(c) * float(beyond.max()) > MAX_AREA_SHIFT * max_step:
            return None
        corrected[free] = positions[free] + c * direction
        area = float(element_areas(corrected, sub).sum())
    defect = area - target
    new_rho = rho.copy()
    new_rho[free] += c * beyond
    return corrected, new_rho, abs(defect) / reference_area, np.pi * abs(c)


def _least_shear(folded, max_step, joined, share, reference_area):
    """The least-shear correction.

    On the mirrored flat a node lies at -(t - pi rho) across the line, so the area of the
    flat fabric is linear in rho there (each triangle's area is).  The correction of rho
    that restores the total area with the least shear is the one that minimises the rate
    field's own energy (the same couplings as solve_rho, connectors tied stiff) under that
    one linear constraint: delta = lambda K^-1 g, g = dA / drho.  Only nodes beyond the last
    bend line move, so the cut stays conforming; the correction concentrates where the
    defect comes from, at the fibres' ends (rim, connectors).  Joints standing on the flat
    (rim strips, earlier bends) make the area slightly nonlinear: a few Newton steps with
    the one factorisation finish it."""
    cut, positions, t, rho, radius = (folded.mesh, folded.positions, folded.across,
                                      folded.rho, folded.radius)
    s, nvec = folded.axis.frame.sign, folded.axis.frame.normal
    el = cut.elements
    free = folded.moving & ~folded.rolled & (folded.phase > 1.0 + 1e-9)
    touching = element_any(free, el)
    sub = el[touching]
    # only the elements touching free nodes change area: the rest is summed once
    areas = element_areas(positions, el)
    target = reference_area - float(areas[~touching].sum())
    defect = float(areas[touching].sum()) - target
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
