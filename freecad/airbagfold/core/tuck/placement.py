"""Where a tuck takes each node: the stationary bottom group stays, the stationary top group
is lifted (TuckStack), and each group's moving part turns through a half turn of its own,
the bottom group up and the top group down, onto the flats between the parted layers.

A half turn is a polygon of `rows` chords, as in a fold (core/fold/mapping.py): a node at
distance t beyond the line lies on its chord at the share t / (pi rho), rho = R times the
chord factor, R its distance from its group's axis; beyond t = pi rho it lies on the
tucked flat, mirrored.  Nodes between the groups (the rim strip's) lie between the two
maps, at the share of the gap their height gives.
"""
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Placement:
    """Per node: its new position and its phase through its half turn (0..1 in the bend,
    above 1 on the tucked flat, 0 on the stationary side)."""
    positions: np.ndarray
    phase: np.ndarray
    moving: np.ndarray


def row_rates(stack, v, z, chord_factor):
    """rho at full width, per node: the rate the cut's bend rows follow (the rows stay
    where they are along the line; where the width fades the bend lies inside them)."""
    return _radius(stack.heights(v), z, stack.width)[2] * chord_factor


def _radius(heights, z, width):
    """Per node: the share f of the gap between the groups it lies at, and its radius in
    the bottom group's half turn and in the top group's."""
    bottom_top, top_bottom, _ = heights
    f = np.clip((z - bottom_top) / np.maximum(top_bottom - bottom_top, 1e-300), 0.0, 1.0)
    r_bottom = bottom_top - np.minimum(z, bottom_top) + 0.5 * width
    r_top = np.maximum(z, top_bottom) - top_bottom + 0.5 * width
    return f, r_bottom, (1.0 - f) * r_bottom + f * r_top, r_top


def _half_turn(t, radius, chord_factor, rows):
    """A node's offset along the line's normal and up its radius for a half turn that
    starts at the line, and its phase: (across, up, phase); up runs 0..2R."""
    rho = np.maximum(radius * chord_factor, 1e-300)
    phase = t / (np.pi * rho)
    k = np.clip(np.floor(phase * rows + 1e-9), 0, rows - 1)
    frac = np.clip(phase * rows - k, 0.0, 1.0)
    a0, a1 = k * np.pi / rows, (k + 1) * np.pi / rows
    across = radius * (np.sin(a0) + (np.sin(a1) - np.sin(a0)) * frac)
    up = radius * (1.0 - np.cos(a0) + (np.cos(a0) - np.cos(a1)) * frac)
    flat = phase >= 1.0
    across = np.where(flat, -(t - np.pi * rho), across)
    up = np.where(flat, 2.0 * radius, up)
    return across, up, phase


def place(stack, positions, chord_factor, rows, moves=None):
    """The Placement of `positions` (the cut mesh's nodes) by the tuck of `stack`;
    `moves`: the sheets an inner tuck moves beyond the line (layers.inner_sheets),
    None: all fabric beyond the line.  Beyond the line, the top layers an inner tuck does
    not move are lifted over its bends as on the stationary side."""
    frame = stack.frame
    t, v, z = frame.across(positions), frame.along(positions), positions[:, 2]
    beyond = t > stack.eps
    moving = beyond if moves is None else beyond & moves
    width, lift, heights = stack.width_at(v), stack.lift_at(v), stack.heights(v)
    bottom_top, top_bottom, _ = heights
    f, r_bottom, _, r_top = _radius(heights, z, width)
    # stationary: the bottom group stays, the top group rises and slides off its slope
    share = np.where(moving, 1.0, np.where(beyond, stack.beyond_share(t),
                                           stack.slope_share(t)))
    top_t = t - stack.slope_shift(np.minimum(t, 0.0), lift)
    top_z = np.maximum(z, top_bottom) + lift * share
    bottom_t, bottom_z = t.copy(), np.minimum(z, bottom_top)
    # moving: the bottom group turns up about its axis, the top group down about its own
    across_b, up_b, phase_b = _half_turn(t, r_bottom, chord_factor, rows)
    across_t, up_t, phase_t = _half_turn(t, r_top, chord_factor, rows)
    bottom_t = np.where(moving, across_b, bottom_t)
    bottom_z = np.where(moving, bottom_z + up_b, bottom_z)
    top_t = np.where(moving, across_t + (top_t - t), top_t)
    top_z = np.where(moving, top_z - up_t, top_z)
    new_t = (1.0 - f) * bottom_t + f * top_t
    new_z = (1.0 - f) * bottom_z + f * top_z
    out = (frame.point + v[:, None] * frame.direction
           + (frame.sign * new_t)[:, None] * frame.normal)
    out[:, 2] = new_z
    kept = (new_t == t) & (new_z == z)              # exactly where it was, not recomputed
    out[kept] = positions[kept]
    phase = np.where(moving, np.where(f < 0.5, phase_b, phase_t), 0.0)
    return Placement(out, phase, moving)
