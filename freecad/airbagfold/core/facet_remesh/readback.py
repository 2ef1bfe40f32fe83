"""Gmsh's meshes back into the facet re-mesh: what the caller's mesher returns for each
script (PlanarMesh: core runs no process, the caller brings Gmsh), split into the mesh of
each facet and kept by the facet's boundary across passes (FacetMeshes: a later pass
meshes only the facets whose boundary changed), and a sheet's facet meshes joined into
one (joined_meshes), their boundary nodes matched to the sheet's points.
"""
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from .geo import script_text

SIDE_BY_SIDE = 2            # scripts at least, for a mesher that runs them side by side


@dataclass(frozen=True)
class PlanarMesh:
    """Gmsh's mesh of one script: what the mesher of remesh_facets returns per script."""
    node_ids: np.ndarray        # (k,) Gmsh's node ids
    xy: np.ndarray              # (k, 2) their coordinates
    elements: np.ndarray        # (m, 4) node ids, -1 for a triangle's fourth
    surface: np.ndarray         # (m,) the Gmsh surface of each element


@dataclass(frozen=True)
class FacetMesh:
    """Gmsh's mesh of one facet block: its nodes and its elements on them."""
    xy: np.ndarray              # (k, 2)
    elements: np.ndarray        # (m, 4) indices into xy, -1 for a triangle's fourth


@dataclass(frozen=True)
class SheetMesh:
    """A sheet's meshes as one: node ids up to the sheet's point count are its points."""
    node_ids: np.ndarray
    xy: np.ndarray
    elements: np.ndarray        # (m, 4) node ids, -1 for a triangle's fourth
    facet: np.ndarray           # (m,) the facet of each element


class FacetMeshes:
    """The meshes of facet blocks through mesh_scripts (scripts -> a PlanarMesh each),
    each boundary meshed once; the blocks not meshed yet go into scripts of about equal
    size, at most script_elements elements each and at least SIDE_BY_SIDE of them (the
    mesher runs them on as many processors)."""

    def __init__(self, mesh_scripts, script_elements):
        self.mesh_scripts = mesh_scripts
        self.script_elements = script_elements
        self.by_key = {}

    def __call__(self, blocks):
        """The FacetMesh of each block."""
        todo = list({b.key(): b for b in blocks if b.key() not in self.by_key}.values())
        if todo:
            expected = np.array([b.expected for b in todo])
            total = expected.sum()
            count = max(min(SIDE_BY_SIDE, len(todo)), int(np.ceil(total / self.script_elements)))
            group = ((np.cumsum(expected) - expected) * count // max(total, 1e-300)).astype(int)
            scripts = [[todo[k] for k in np.flatnonzero(group == g)] for g in np.unique(group)]
            meshed = self.mesh_scripts([script_text(s) for s in scripts])
            for script, gmsh_mesh in zip(scripts, meshed):
                for k, block in enumerate(script):
                    self.by_key[block.key()] = _surface_mesh(gmsh_mesh, k + 1)
        return [self.by_key[b.key()] for b in blocks]


def _surface_mesh(gmsh_mesh, surface):
    """The FacetMesh of one Gmsh surface of a script's mesh."""
    el = gmsh_mesh.elements[gmsh_mesh.surface == surface]
    used = np.unique(el[el >= 0])
    index = np.full(int(gmsh_mesh.node_ids.max()) + 1, -1, dtype=np.int64)
    index[gmsh_mesh.node_ids] = np.arange(len(gmsh_mesh.node_ids))
    renumber = np.full(len(index), -1, dtype=np.int64)
    renumber[used] = np.arange(len(used))
    return FacetMesh(gmsh_mesh.xy[index[used]],
                     np.where(el >= 0, renumber[np.maximum(el, 0)], -1))


def joined_meshes(facet_meshes, facets, sheet_blocks):
    """One sheet's facet meshes (FacetMesh of each of `facets`) as one SheetMesh.  Nodes
    at a sheet point (matched by distance: Gmsh writes coordinates back to 16 digits)
    take its id (1-based) and exact coordinates, the others ids after them."""
    point_xy = sheet_blocks.point_xy
    xy = np.vstack([m.xy for m in facet_meshes])
    offset = np.cumsum([0] + [len(m.xy) for m in facet_meshes])
    rows = np.vstack([np.where(m.elements >= 0, m.elements + start, -1)
                      for m, start in zip(facet_meshes, offset)])
    facet = np.repeat(np.asarray(facets, dtype=np.int64), [len(m.elements) for m in facet_meshes])
    dist, near = cKDTree(point_xy).query(xy)
    at_point = dist <= 1e-9 * (1.0 + np.abs(xy).max())
    node_id = np.where(at_point, near + 1, 0)
    node_id[~at_point] = len(point_xy) + 1 + np.arange(np.count_nonzero(~at_point))
    xy[at_point] = point_xy[near[at_point]]
    # a sheet point is one node, however many facets hold it
    ids, first = np.unique(node_id, return_index=True)
    return SheetMesh(ids, xy[first], np.where(rows >= 0, node_id[np.maximum(rows, 0)], -1),
                     facet)
