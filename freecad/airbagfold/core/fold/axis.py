"""Where the new bend's axis lies, and the bend it describes.

Every moving point bends about one axis parallel to the fold line, half the width above the
stack's top (below its bottom, for folds under it), at the radius its height gives: layers
keep their spacing and never cross, and the innermost facing layers end the paper's width
apart (section 4, parameter 2).
"""
from dataclasses import dataclass

import numpy as np

from ..topology import element_max, element_min
from .spec import FoldFrame


@dataclass(frozen=True)
class BendAxis:
    """The new bend: its axis parallel to the fold line at `height`, and the polygon of
    `rows` chords that makes its half turn (the same angles on every layer)."""
    frame: FoldFrame
    over: bool                  # the moving part turns over the top (else under the bottom)
    height: float               # z_c, the axis's height
    rows: int                   # chords per half turn
    width: float                # mm, between the innermost facing layers
    chord_factor: float         # rho / R of an isometric chord (FoldSpec.chord_factor)

    @classmethod
    def at(cls, spec, base):
        """The axis half the width beyond `base` (see axis_base)."""
        height = base + 0.5 * spec.width if spec.over else -base - 0.5 * spec.width
        return cls(FoldFrame.of(spec), spec.over, height, int(spec.bend_resolution),
                   spec.width, spec.chord_factor)

    def radius(self, z):
        """R = |z_c - z|, the radius the height z bends at."""
        return (self.height - z) if self.over else (z - self.height)

    def isometric(self, radius):
        """The rate that bends fabric at `radius` isometrically.  Stationary material may lie
        higher than the axis (outside the footprint): its rho only shapes the bend rows next
        to the line, and must stay positive so that no row cuts it."""
        return np.maximum(radius, 0.5 * self.width) * self.chord_factor


def axis_base(mesh, spec, tight):
    """The height (depth, for folds under the bottom) the axis keeps half the width above
    (below).  Clear: the highest fabric within reach of the moving side's mirror image, so
    that every layer of the moving side lands at least the width above everything there.
    Tight: the moving side's top and the top of the fabric it lands on meet the width
    apart (their mean height), unless the fabric crossing the line lies higher; a thick
    package on the moving side then lands on the thin fabric beside the line, not the
    width above its own top, so stacked folds (rolls) do not pile air up."""
    t, z, eps = across_and_up(mesh, spec)
    moving = t > eps
    if not moving.any() or moving.all():
        return -np.inf                       # mapping.fold_cut refuses with the reason
    footprint = t >= -float(t.max()) - eps
    if not tight:
        return float(z[footprint].max())
    at_line = line_nodes(mesh.elements, t, eps)
    landing = footprint & ~moving
    top_crossing = float(z[at_line].max()) if len(at_line) else -np.inf
    top_landing = float(z[landing].max()) if landing.any() else float(z[moving].max())
    return max(top_crossing, 0.5 * (float(z[moving].max()) + top_landing))


def across_and_up(mesh, spec):
    """Each node's distance t across the line into the moving side, its height in the
    fold's sense (z for folds over the top, -z under the bottom), and the length below
    which a distance counts as zero."""
    x = mesh.positions
    return (FoldFrame.of(spec).across(x), (x[:, 2] if spec.over else -x[:, 2]),
            1e-9 * mesh_scale(x))


def mesh_scale(positions):
    """The largest extent of `positions` along an axis (at least 1e-9 mm): what the fold's
    length tolerances are relative to."""
    return max(max(float(np.ptp(positions[:, k])) for k in range(3)), 1e-9)


def line_nodes(elements, t, eps):
    """Nodes of the elements that reach the fold line (t = 0) or cross it."""
    at = (element_min(t, elements) <= eps) & (element_max(t, elements) >= -eps)
    nodes = elements[at]
    return np.unique(nodes[nodes >= 0])
