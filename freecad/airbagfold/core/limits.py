"""Sanity limits on what a user asks for, checked before any long work: an outline's size,
the gap between the panels, the element count a mesh size would give."""
import numpy as np

from .errors import AirbagFoldError

# Outline extent, mm: the largest bags (roof curtains) are some 3 m long; beyond 10 m, or
# below 1 mm, a value is a slip (a unit mix-up), and OCC's tolerances stop holding.
MIN_EXTENT = 1.0
MAX_EXTENT = 10_000.0
MAX_GAP_FRACTION = 0.05     # the gap is at most this x the outline's smaller extent


def check_extent(extent, what):
    """Refuse an outline `extent` mm across outside [MIN_EXTENT, MAX_EXTENT]."""
    if not np.isfinite(extent) or extent > MAX_EXTENT:
        raise AirbagFoldError(f"{what} is {extent:g} mm across; an airbag outline is at most "
                              f"{MAX_EXTENT:g} mm across (is the unit mm?)")
    if extent < MIN_EXTENT:
        raise AirbagFoldError(f"{what} is {extent:g} mm across; an airbag outline is at least "
                              f"{MIN_EXTENT:g} mm across (is the unit mm?)")


def check_gap(gap, smaller_extent):
    """Refuse a gap between the panels that the outline cannot hold as a flat bag."""
    limit = MAX_GAP_FRACTION * smaller_extent
    if gap > limit:
        raise AirbagFoldError(f"Gap {gap:g} mm is too large for the bag: at most "
                              f"{100 * MAX_GAP_FRACTION:g} % of its smaller extent "
                              f"({smaller_extent:g} mm), {limit:g} mm")


# Production bags have 20k-200k elements; beyond this an element size is most likely a slip
# (0.1 mm for 1 mm) that would keep Gmsh busy for hours: refused unless the user raises it.
DEFAULT_ELEMENT_LIMIT = 2_000_000
# elements per (panel area / size^2): Gmsh's near-equilateral triangles of side `size`,
# or the quads Blossom joins them into
ELEMENTS_PER_SQUARE = {"quad": 2.0 / 3.0 ** 0.5, "tria": 4.0 / 3.0 ** 0.5}


def estimated_elements(fabric_area, rim_length, size, element_type):
    """Elements Gmsh makes of the panels (`fabric_area` mm^2 in all) and the rim strip (one
    row along `rim_length` mm) at element size `size` mm, to within some 15 %."""
    return ELEMENTS_PER_SQUARE[element_type] * fabric_area / size ** 2 + rim_length / size
