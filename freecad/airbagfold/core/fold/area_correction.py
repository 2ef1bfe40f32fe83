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
    touching = element_any(free, el)
    # every node moves along nvec, linearly in c: each triangle's doubled area vector is
    # n0 + c n1 (the c^2 term is nvec x nvec = 0), so the Newton steps need no gathers
    shift = np.zeros(cut.n_nodes)
    shift[free] = np.pi * s * beyond
    n0, n1 = _area_vectors_along(positions, el[touching], shift, nvec)
    target = reference_area - float(element_areas(positions, el[~touching]).sum())
    sub_area = 0.5 * float(np.sqrt(_dot(n0, n0)).sum())
    target += (1.0 - share) * (sub_area - target)
    c = 0.0
    for _ in range(AREA_STEPS):
        n = n0 + c * n1
        length = np.sqrt(_dot(n, n))
        defect = 0.5 * float(length.sum()) - target
        if abs(defect) <= AREA_TOLERANCE * reference_area:
            break
        gain = 0.5 * float((_dot(n, n1) / np.maximum(length, 1e-300)).sum())
        if not abs(gain) > 0:
            return None
        c -= defect / gain
        if np.pi * abs(c) * float(beyond.max()) > MAX_AREA_SHIFT * max_step:
            return None
    n = n0 + c * n1
    defect = 0.5 * float(np.sqrt(_dot(n, n)).sum()) - target
    corrected = positions.copy()
    corrected[free] += (c * shift[free])[:, None] * nvec
    new_rho = rho.copy()
    new_rho[free] += c * beyond
    return corrected, new_rho, abs(defect) / reference_area, np.pi * abs(c)


def _dot(u, v):
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def _area_vectors_along(positions, elements, shift, direction):
    """(3, k) n0 and n1 of the k triangles of `elements` (quads as the two of diagonal
    0-2, as element_areas measures them): a triangle's doubled area vector is n0 + c n1
    when every node moves by c shift[node] along the unit `direction`."""
    quad = elements[:, 3] >= 0
    tri = np.concatenate([elements[:, :3], elements[quad][:, [0, 2, 3]]])
    x = np.take(positions, tri, axis=0)                  # (k, 3 corners, 3)
    u, w = x[:, 1] - x[:, 0], x[:, 2] - x[:, 0]
    du = shift[tri[:, 1]] - shift[tri[:, 0]]
    dw = shift[tri[:, 2]] - shift[tri[:, 0]]
    n0 = np.cross(u, w).T
    n1 = (du[:, None] * np.cross(direction, w) + dw[:, None] * np.cross(u, direction)).T
    return n0, n1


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
