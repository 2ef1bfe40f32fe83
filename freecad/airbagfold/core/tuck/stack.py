"""The stack a tuck parts: its two groups of layers at the line, the lift that makes room
for the tucked fabric, and how the lift fades toward the ends of the line and beyond the
tucked tip (docs/method.md, "Tucks").

The stack at the line splits at mid-height into a top and a bottom group.  Tucked, the
bottom group's moving part lands the width above the bottom group's top, the top group's
moving part the width below the lifted top group, and the two tucked groups keep the gap
they had: the top group rises by lift = 2 width + the two groups' thicknesses.  Toward
the ends of the line (where it meets the rim) the width fades to nothing over `ramp`, so
the rim crossing the line is not stretched; beyond the tucked tip the lift comes down over
`ramp` too.
"""
from dataclasses import dataclass, replace

import numpy as np

from ..errors import AirbagFoldError
from ..fold.axis import mesh_scale
from ..fold.spec import FoldFrame
from ..geometry import element_areas
from ..topology import unique_edges
from .spec import MARGIN_ELEMENTS


def smoothstep(u):
    """3u^2 - 2u^3 on [0, 1], 0 below, 1 above: a slope with level ends."""
    u = np.clip(u, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


def smoothstep_excess(u):
    """The integral of smoothstep'(u)^2 from 0 to u (1.2 at u = 1): a slope of height h over
    length L lengthens the path to u by h^2 / (2 L) times this."""
    u = np.clip(u, 0.0, 1.0)
    return u ** 3 * (12.0 - u * (18.0 - 7.2 * u))


@dataclass(frozen=True)
class TuckStack:
    """What the tuck reads off the mesh: the frame; along the line, in bins of one element
    size (centres `bins`), the bottom group's highest layer, the top group's lowest and
    both groups' thicknesses summed, and the lowest and highest layer (the outer layers,
    which an inner tuck leaves where they are); the line's span along it (v_lo..v_hi), the
    moving part's reach and the tuck's depth."""
    frame: FoldFrame
    bins: np.ndarray
    bottom_tops: np.ndarray
    top_bottoms: np.ndarray
    thicknesses: np.ndarray
    outer_bottoms: np.ndarray
    outer_tops: np.ndarray
    v_lo: float
    v_hi: float
    reach: float                # the moving part's farthest distance beyond the line
    depth: float                # how far in the stationary layers part fully
    width: float
    ramp: float
    element_size: float
    eps: float
    inner: bool                 # only the layers inside the outer ones move

    @classmethod
    def of(cls, mesh, spec):
        frame = FoldFrame.of(spec)
        x = mesh.positions
        eps = 1e-9 * mesh_scale(x)
        t = frame.across(x)
        moving = t > eps
        if not moving.any():
            raise AirbagFoldError("the tuck line leaves nothing to push in: the whole bag "
                                  f"lies on the stationary side of the line through "
                                  f"{tuple(spec.point)}")
        if not (t < -eps).any():
            raise AirbagFoldError("the tuck line misses the bag: the whole bag would move "
                                  f"(line through {tuple(spec.point)})")
        size = float(np.sqrt(np.median(element_areas(x, mesh.elements))))
        v, z = _crossings(mesh, t, frame.along(x), eps)
        bins, groups, span = _groups(v, z, size, 1e-6 * mesh_scale(x), spec.inner)
        if not len(bins):
            raise AirbagFoldError(
                f"the tuck line through {tuple(spec.point)} crosses "
                + ("no layers inside the outer two: an inner tuck pushes in the flap of an "
                   "earlier tuck" if spec.inner else
                   "a single layer: a tuck pushes fabric in between layers"))
        stack = cls(frame, bins, *groups, *span, 0.0, 0.0, float(spec.width),
                    float(spec.ramp), size, eps, bool(spec.inner))
        return stack.reaching(float(t[moving].max()), spec)

    def reaching(self, reach, spec):
        """The stack with the moving part reaching `reach` beyond the line, the depth at
        least that; a depth given below it is refused."""
        if spec.depth and spec.depth < reach - 1e3 * self.eps:
            raise AirbagFoldError(
                f"the part beyond the tuck line reaches {reach:.1f} mm beyond it, deeper than "
                f"the tuck depth {spec.depth:g} mm: a tuck pushes in all of it; move the line "
                f"{reach - spec.depth:.1f} mm toward the edge or set the depth to 0")
        return replace(self, reach=reach, depth=max(float(spec.depth), reach))

    def heights(self, v):
        """Per position along the line: the bottom group's top, the top group's bottom and
        the two groups' thicknesses summed."""
        return tuple(np.interp(v, self.bins, values) for values in
                     (self.bottom_tops, self.top_bottoms, self.thicknesses))

    def outer(self, v):
        """Per position along the line: the lowest and the highest layer there."""
        return (np.interp(v, self.bins, self.outer_bottoms),
                np.interp(v, self.bins, self.outer_tops))

    def beyond_share(self, t):
        """0..1 beyond the line: 1 up to one element size past it, 0 a ramp farther: how
        much of the lift the outer top layer of an inner tuck keeps there, over the bends."""
        margin = MARGIN_ELEMENTS * self.element_size
        return smoothstep((margin + self.ramp - t) / self.ramp)

    def fade(self, v):
        """0..1 along the line: 0 beyond its ends, 1 farther than `ramp` inside them."""
        return smoothstep(np.minimum(v - self.v_lo, self.v_hi - v) / self.ramp)

    def width_at(self, v):
        """The bend width along the line (fading toward its ends)."""
        return self.width * self.fade(v)

    def lift_at(self, v):
        """How far the top group rises at the line."""
        return 2.0 * self.width_at(v) + self.heights(v)[2] * self.fade(v)

    @property
    def full_lift_until(self):
        """t (negative) down to which the stationary top group is lifted fully."""
        return -(self.depth + MARGIN_ELEMENTS * self.element_size)

    def slope_share(self, t):
        """0..1 across the stationary side: 1 up to full_lift_until, 0 a ramp beyond."""
        return smoothstep((t - (self.full_lift_until - self.ramp)) / self.ramp)

    def slope_shift(self, t, lift):
        """How far the lifted fabric at t moves away from the line so that the slope it
        climbs takes no more fabric than it had (the path lengthens by h^2 / 2L)."""
        if self.inner:
            return np.zeros_like(t)          # the outer layers are held at both ends
        u = (t - (self.full_lift_until - self.ramp)) / self.ramp
        return lift ** 2 / (2.0 * self.ramp) * smoothstep_excess(u)



def _crossings(mesh, t, v, eps):
    """Where the mesh's edges meet the line t = 0: (v, z) of each meeting point (both ends
    of an edge lying on the line)."""
    a, b = unique_edges(mesh.elements, mesh.n_nodes)[0].T
    ta, tb = t[a], t[b]
    on_a, on_b = np.abs(ta) <= eps, np.abs(tb) <= eps
    across = (ta * tb < 0) & ~on_a & ~on_b
    s = np.where(across, -ta / np.where(across, tb - ta, 1.0), 0.0)[across]
    x = mesh.positions
    pa, pb = x[a[across]], x[b[across]]
    z = np.concatenate([pa[:, 2] + s * (pb[:, 2] - pa[:, 2]), x[a[on_a], 2], x[b[on_b], 2]])
    v = np.concatenate([v[a[across]] + s * (v[b[across]] - v[a[across]]), v[a[on_a]],
                        v[b[on_b]]])
    return v, z


def _groups(v, z, size, tol, inner):
    """The stack at the line, bin by bin along it: bin centres; per bin the bottom group's
    top, the top group's bottom and both groups' thicknesses summed (the groups split at
    the bin's mid-height), the lowest and the highest layer; and the span (v_lo, v_hi) of
    the meeting points that belong to the groups.  `inner`: the groups leave out the
    lowest and the highest layer.  Bins without two groups are left out."""
    index = np.floor((v - v.min()) / size).astype(np.int64)
    order = np.argsort(index, kind="stable")
    index, v, z = index[order], v[order], z[order]
    starts = np.flatnonzero(np.r_[True, np.diff(index) > 0])
    rows, kept = [], np.zeros(len(v), dtype=bool)
    for lo, hi in zip(starts, np.r_[starts[1:], len(index)]):
        zs = z[lo:hi]
        low, high = zs.min(), zs.max()
        member = ((zs > low + tol) & (zs < high - tol)) if inner else np.ones(len(zs), bool)
        if not member.any() or np.ptp(zs[member]) <= tol:
            continue
        group = zs[member]
        split = 0.5 * (group.min() + group.max())
        below, above = group[group <= split], group[group > split]
        rows.append((v[lo:hi][member].mean(), below.max(), above.min(),
                     np.ptp(below) + np.ptp(above), low, high))
        kept[lo:hi] = member
    if not rows:
        return np.zeros(0), (np.zeros(0),) * 5, (0.0, 0.0)
    rows = np.array(rows)
    return rows[:, 0], tuple(rows[:, k] for k in range(1, 6)), (float(v[kept].min()),
                                                               float(v[kept].max()))
