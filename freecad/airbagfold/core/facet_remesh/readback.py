"""Gmsh's meshes back into the facet re-mesh: what the caller's mesher returns for each
script (PlanarMesh: core runs no process, the caller brings Gmsh), kept by script across
passes (CachedMeshes), and a sheet's meshes joined into one (joined_meshes), the points
its scripts share matched to their sheet points.
"""
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree


@dataclass(frozen=True)
class PlanarMesh:
    """Gmsh's mesh of one script: what the mesher of remesh_facets returns per script."""
    node_ids: np.ndarray        # (k,) Gmsh's node ids
    xy: np.ndarray              # (k, 2) their coordinates
    elements: np.ndarray        # (m, 4) node ids, -1 for a triangle's fourth
    surface: np.ndarray         # (m,) the Gmsh surface of each element


@dataclass(frozen=True)
class SheetMesh:
    """A sheet's meshes as one: node ids up to the sheet's point count are its points."""
    node_ids: np.ndarray
    xy: np.ndarray
    elements: np.ndarray        # (m, 4) node ids, -1 for a triangle's fourth
    facet: np.ndarray           # (m,) the facet of each element


class CachedMeshes:
    """The meshes of scripts through mesh_scripts (scripts -> a PlanarMesh each), each
    script meshed once: a later pass meshes only the scripts it changed."""

    def __init__(self, mesh_scripts):
        self.mesh_scripts = mesh_scripts
        self.by_script = {}

    def __call__(self, scripts):
        todo_scripts = [sc for sc in dict.fromkeys(scripts) if sc not in self.by_script]
        if todo_scripts:
            for sc, result in zip(todo_scripts, self.mesh_scripts(todo_scripts)):
                self.by_script[sc] = result
        return [self.by_script[sc] for sc in scripts]


def joined_meshes(meshes, sheet_scripts):
    """One sheet's Gmsh meshes (one per script of `sheet_scripts`) as one SheetMesh.  Nodes
    at a script point (matched by distance: Gmsh writes coordinates back to 16 digits)
    take its sheet point's id (1-based) and exact coordinates, the others ids after them."""
    point_xy = sheet_scripts.point_xy
    ids, xys, rows, facets, next_id = [], [], [], [], len(point_xy) + 1
    for gmsh_mesh, script in zip(meshes, sheet_scripts.scripts):
        gids, gxy, points = gmsh_mesh.node_ids, gmsh_mesh.xy, script.points
        mine = point_xy[points]
        dist, near = cKDTree(mine).query(gxy)
        at_point = dist <= 1e-9 * (1.0 + np.abs(gxy).max())
        new_id = np.where(at_point, points[near] + 1, 0)
        new_id[~at_point] = next_id + np.arange(np.count_nonzero(~at_point))
        next_id += int(np.count_nonzero(~at_point))
        xy = gxy.copy()
        xy[at_point] = mine[near[at_point]]
        renumber = np.zeros(gids.max() + 1, dtype=np.int64)
        renumber[gids] = new_id
        ids.append(new_id)
        xys.append(xy)
        el = gmsh_mesh.elements
        rows.append(np.where(el >= 0, renumber[np.maximum(el, 0)], -1))
        facets.append(gmsh_mesh.surface - 1)
    return SheetMesh(np.concatenate(ids), np.concatenate(xys), np.concatenate(rows),
                     np.concatenate(facets))
