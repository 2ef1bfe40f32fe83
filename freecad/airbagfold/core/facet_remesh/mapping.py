"""Mapping back, after Gmsh: a sheet's meshes (readback), in its reference plane, become
elements of the bag.  Sheet points at input nodes are those nodes again; every new node
is placed at the input's image of its reference point (its facet's piecewise affine map,
the input elements split along 0-2), so its reference is exact.
"""
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from ..topology import stable_argsort
from .geo import SheetBlocks


@dataclass(frozen=True)
class SheetJob:
    """A sheet's part in a pass: its reference plane's height and its facet blocks."""
    height: float
    blocks: SheetBlocks


@dataclass(frozen=True)
class RemeshedFacets:
    """The facets' new elements, before they are checked (tiling)."""
    positions: np.ndarray       # (n + k, 3) the input's nodes, then the new ones
    reference: np.ndarray       # (n + k, 3)
    elements: np.ndarray        # (m, 4) -1 for a triangle's fourth
    facet: np.ndarray           # (m,) the facet of each


def mapped_back(mesh, facet, sheets, joined, memo=None):
    """The RemeshedFacets of the sheets (SheetJob each) and their joined meshes (SheetMesh
    each); `facet` the facet of each input element.  `memo` (a dict kept across the
    passes of a re-mesh) keeps each facet's new positions by their reference points."""
    memo = {} if memo is None else memo
    new_pos, new_ref, new_el, new_facet = [], [], [], []
    n_next = mesh.n_nodes
    for sheet, sheet_mesh in zip(sheets, joined):
        pos3, ref3, rows = _mapped_sheet(mesh, facet, sheet, sheet_mesh, n_next, memo)
        n_next += len(ref3)
        new_pos.append(pos3)
        new_ref.append(ref3)
        new_el.append(rows)
        new_facet.append(sheet_mesh.facet)
    made = np.vstack(new_el) if new_el else np.zeros((0, 4), dtype=np.int64)
    made_facet = np.concatenate(new_facet) if new_facet else np.zeros(0, dtype=np.int64)
    return RemeshedFacets(np.vstack([mesh.positions] + new_pos),
                          np.vstack([mesh.reference] + new_ref), made, made_facet)


def _mapped_sheet(mesh, facet, sheet, sheet_mesh, n_next, memo):
    """One sheet's new nodes (positions, references; numbered from n_next on) and its
    elements in bag numbering."""
    point_xy, node_of_point = sheet.blocks.point_xy, sheet.blocks.node_of_point
    gids, rows, surface = sheet_mesh.node_ids, sheet_mesh.elements, sheet_mesh.facet
    # ids up to the sheet's point count are its points (readback.joined_meshes)
    at_point = gids <= len(point_xy)
    old = np.where(at_point, node_of_point[np.minimum(gids, len(point_xy)) - 1], -1)
    index = np.full(gids.max() + 1, -1, dtype=np.int64)
    index[gids[old >= 0]] = old[old >= 0]
    used = np.zeros(len(index), dtype=bool)
    used[rows[rows >= 0]] = True
    fresh_ids = np.flatnonzero(used & (index < 0))
    index[fresh_ids] = n_next + np.arange(len(fresh_ids))
    xy_of = np.zeros((len(index), 2))
    xy_of[gids] = sheet_mesh.xy
    ref3 = np.column_stack([xy_of[fresh_ids], np.full(len(fresh_ids), sheet.height)])
    # each new node is placed by its own facet's map (a node within CHAIN_TOL of a
    # curved border may lie just across it): the facet of the first element using it
    node_facet = np.full(len(index), -1, dtype=np.int64)
    flat_rows, flat_surface = rows.ravel()[::-1], np.repeat(surface, 4)[::-1]
    node_facet[flat_rows[flat_rows >= 0]] = flat_surface[flat_rows >= 0]
    pos3 = _facet_positions(mesh, facet, ref3, node_facet[fresh_ids], memo)
    return pos3, ref3, np.where(rows >= 0, index[np.maximum(rows, 0)], -1)


def _facet_positions(mesh, facet, ref3, of, memo):
    """Positions of reference points, each by the piecewise affine map of the input
    elements of its facet `of` (quads split along 0-2): interpolated in the triangle
    that holds it, or extrapolated from the one it is least outside of."""
    el = mesh.elements
    out = np.zeros((len(ref3), 3))
    by_facet = stable_argsort(facet + 1)            # each facet's elements, a slice each
    bounds = np.searchsorted(facet[by_facet], np.arange(int(facet.max()) + 2))
    for f in np.unique(of).tolist():
        pick = np.flatnonzero(of == f)
        p = ref3[pick, :2]
        # a facet's elements are the same in every pass: so are the images of its points
        key = (f, p.tobytes())
        if key in memo:
            out[pick] = memo[key]
            continue
        rows = el[by_facet[bounds[f]:bounds[f + 1]]]
        tri = rows[:, 3] < 0
        corners = np.concatenate([rows[:, :3], rows[~tri][:, [0, 2, 3]]])
        a, b, c = (mesh.reference[corners[:, k], :2] for k in range(3))
        near = min(8, len(corners))
        _, cand = cKDTree((a + b + c) / 3).query(p, k=near)
        cand = cand.reshape(len(p), near)
        v0, v1 = b[cand] - a[cand], c[cand] - a[cand]
        v2 = p[:, None, :] - a[cand]
        den = v0[..., 0] * v1[..., 1] - v0[..., 1] * v1[..., 0]
        wb = (v2[..., 0] * v1[..., 1] - v2[..., 1] * v1[..., 0]) / den
        wc = (v0[..., 0] * v2[..., 1] - v0[..., 1] * v2[..., 0]) / den
        w = np.stack([1 - wb - wc, wb, wc], axis=-1)
        best = np.argmax(w.min(axis=-1), axis=1)
        t = corners[cand[np.arange(len(p)), best]]
        wt = w[np.arange(len(p)), best]
        out[pick] = memo[key] = np.einsum("ij,ijk->ik", wt, mesh.positions[t])
    return out
