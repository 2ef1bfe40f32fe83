"""Patch relaxation (optional, FoldSpec.relax): the strained fabric the fold moved placed
anew on its layers' surfaces by constrained least squares (core/relax.py), the paper's
optimisation of the transient patches' nodes so that area and geometry change least.
Each node slides along the line and along its own chord or flat, within bounds that keep
every element on one chord or flat, so layers keep their spacing.
"""
import numpy as np

from ..geometry import element_side_strains
from ..layered_mesh import KIND_RIM
from ..relax import SlideSurfaces, relax
from ..topology import element_any
from .spec import RELAX_RINGS, RELAX_STRAIN, SNAP_ROWS


def relax_patches(folded, max_shift):
    """The positions of a FoldedCut with its strained fabric relaxed (edges strained beyond
    RELAX_STRAIN and RELAX_RINGS rings of elements around them); max_shift: an element
    size, the furthest relax.py moves a node."""
    cut, positions, t, v, radius, rho, phase, moving = (
        folded.mesh, folded.positions, folded.across, folded.along, folded.radius,
        folded.rho, folded.phase, folded.moving)
    frame, n_rows = folded.axis.frame, folded.axis.rows
    s, nvec, d = frame.sign, frame.normal, frame.direction
    x = cut.positions
    z = x[:, 2]
    el = cut.elements
    safe = np.maximum(el, 0)
    valid = el >= 0
    strained = (element_side_strains(positions, cut.reference, el) > RELAX_STRAIN).any(axis=1)
    mobile = moving & ~folded.rolled
    free = np.zeros(cut.n_nodes, dtype=bool)
    free[el[strained][valid[strained]]] = True
    free &= mobile
    for _ in range(RELAX_RINGS):
        grow = element_any(free, el)
        free[el[grow][valid[grow]]] = True
        free &= mobile
    if not free.any():
        return positions
    chord = 2.0 * radius * np.sin(np.pi / (2 * n_rows))
    in_bend = moving & (phase < 1.0)
    k = np.clip(np.floor(phase * n_rows + 1e-9), 0, n_rows - 1)
    frac = np.clip(phase * n_rows - k, 0.0, 1.0)
    arc = np.where(in_bend, (k + frac) * chord,
                   np.where(moving, n_rows * chord + (t - np.pi * rho), t))
    lower = np.where(in_bend, k * chord, n_rows * chord)
    upper = np.where(in_bend, (k + 1) * chord, np.inf)
    # nodes the cut took onto a bend line (within its snapping distance) keep their arc
    near = SNAP_ROWS * 1.01
    on_line = np.where(in_bend, (frac < near) | (frac > 1 - near),
                       np.abs(phase - 1.0) * n_rows < near)
    lower = np.where(on_line, arc, lower)
    upper = np.where(on_line, arc, upper)
    a0 = k * np.pi / n_rows
    a1 = (k + 1) * np.pi / n_rows
    du = (np.sin(a1) - np.sin(a0)) * radius / np.maximum(chord, 1e-300)
    dw = (np.cos(a0) - np.cos(a1)) * radius / np.maximum(chord, 1e-300)
    zdir = 1.0 if folded.axis.over else -1.0
    tangent = np.where(in_bend[:, None],
                       (s * du)[:, None] * nvec + (zdir * dw)[:, None] * np.array([0, 0, 1.0]),
                       -s * nvec[None, :])
    # level elements: all nodes at one height before the fold; orientation in (t, v)
    heights = np.where(valid, z[safe], z[safe[:, :1]])
    level = (np.ptp(heights, axis=1) < 1e-9 * max(1.0, float(np.ptp(x)))) & \
        (cut.kind != KIND_RIM)
    p0, p1, p2 = safe[:, 0], safe[:, 1], safe[:, 2]
    orient = (t[p1] - t[p0]) * (v[p2] - v[p0]) - (t[p2] - t[p0]) * (v[p1] - v[p0])
    sign = np.where(orient >= 0, 1.0, -1.0)
    # earlier bends keep their shape: their nested layers would slide into each other
    held = ~level & (cut.kind != KIND_RIM)
    free[el[held][valid[held]]] = False
    surfaces = SlideSurfaces(tangent, arc, np.stack([lower, upper], axis=1), d, level, sign,
                             max_shift)
    out, _ = relax(positions, cut.reference, el, free, surfaces)
    return out
