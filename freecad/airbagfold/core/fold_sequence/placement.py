"""Where the next line of a fold sequence goes: beside the fabric the last fold moved.

A roll's or a zigzag's turns are simple folds (core/fold) along parallel lines.  Each
line must cross only the fabric beside the package the previous fold landed, beyond the
fabric its bend takes (a package inside it cannot bend with it: the fold penetrates or
stretches the fabric and is refused, attempts.py).  Distances are taken across the first
line, into its moving side (FoldFrame.across).
"""
from dataclasses import replace

import numpy as np

from ..errors import AirbagFoldError
from ..fold.axis import across_and_up, axis_base, line_nodes
from ..fold.spec import FoldFrame


def moved_nodes(folded, before):
    """Nodes of `folded` that the fold from `before` moved (the cut's new nodes count)."""
    n = before.n_nodes
    moved = np.ones(folded.n_nodes, dtype=bool)
    moved[:n] = np.any(folded.positions[:n] != before.positions, axis=1)
    return moved


def line_at(spec, offset):
    """`spec` with its line moved `offset` mm across itself, into its moving side
    (a negative offset: into the stationary side)."""
    frame = FoldFrame.of(spec)
    point = frame.point + frame.sign * offset * frame.normal
    return replace(spec, point=(float(point[0]), float(point[1])))


def edge_offset(mesh, spec):
    """How far the mesh reaches beyond the line of `spec` into its moving side (mm)."""
    return float(FoldFrame.of(spec).across(mesh.positions).max())


def crosses(mesh, spec):
    """Whether the mesh has fabric on both sides of the line of `spec`."""
    t = FoldFrame.of(spec).across(mesh.positions)
    return bool(t.min() < 0 < t.max())


def bend_take(mesh, spec):
    """The fabric the bend of `spec` takes beyond its line (mm): half a turn at the radius
    of the innermost layer at the line, about the axis the fold would take (its tight
    axis, fold.axis.axis_base)."""
    t, z, eps = across_and_up(mesh, spec)
    at_line = line_nodes(mesh.elements, t, eps)
    if not len(at_line):
        raise AirbagFoldError(f"the line through ({spec.point[0]:.1f}, {spec.point[1]:.1f}) "
                              f"mm misses the bag")
    top = float(z[at_line].max())
    base = axis_base(mesh, spec, True)
    return float(np.pi * (base + 0.5 * spec.width - top) * spec.chord_factor)


def line_beside(mesh, spec, moved, margin, rounds=3):
    """`spec` with its line moved into its stationary side until the fabric in `moved` (a
    node mask of `mesh`: the package the last fold landed) lies beyond the bend's take
    plus `margin` on its moving side.  The take depends on the package's height above the
    fabric at the line, so the line is placed a few times over.  Returns the spec and the
    line's offset from `spec`'s; the spec is None when the line would leave the bag (no
    fabric left on its stationary side)."""
    frame = FoldFrame.of(spec)
    near = float(frame.across(mesh.positions[moved]).min())      # package edge, from spec
    offset = near - margin
    for _ in range(rounds):
        if not crosses(mesh, line_at(spec, offset)):
            return None, offset
        take = bend_take(mesh, line_at(spec, offset))
        wanted = near - take - margin
        if abs(wanted - offset) < 1e-3:
            break
        offset = wanted
    return line_at(spec, offset), offset


def first_line(mesh, spec, first_width):
    """`spec`, its line moved `first_width` inside the mesh's edge on its moving side (as
    given when `first_width` is 0)."""
    if not first_width:
        return spec
    return line_at(spec, edge_offset(mesh, spec) - first_width)
