"""Gmsh geometry (.geo) writing for the facet re-mesh: a sheet's chains, cut into their
pieces (pieces), become fixed line segments and its facets plane surfaces (strips
transfinite), grouped into scripts that the caller's mesher runs side by side (readback
takes the meshes back).
"""
from dataclasses import dataclass

import numpy as np

# Blossom joins two of Gmsh's near-equilateral triangles of side h into a quad of area
# sqrt(3)/2 h^2: Gmsh meshes free facets at this x the target size, so that their quads
# have the area of a square of the target size (the chains keep pieces of the size).
GMSH_LENGTH_FACTOR = (2.0 / np.sqrt(3.0)) ** 0.5
HEADER = ("Mesh.Algorithm = 6;", "Mesh.RecombineAll = 1;", "Mesh.RecombinationAlgorithm = 1;",
          "Mesh.CharacteristicLengthExtendFromBoundary = 0;")


@dataclass(frozen=True)
class GeoScript:
    text: str
    points: np.ndarray          # the sheet point of each Gmsh point, in Gmsh's order (1-based ids)


@dataclass(frozen=True)
class SheetScripts:
    """A sheet's Gmsh scripts and the points they share."""
    scripts: list               # GeoScript each
    point_xy: np.ndarray        # (k, 2) the sheet points' reference coordinates
    node_of_point: np.ndarray   # per sheet point, its node (-1: a new point on a chain,
                                # shared by the facets beside it)


@dataclass(frozen=True)
class SheetPoints:
    xy: list                    # per sheet point, its reference xy
    of_node: dict               # node -> its sheet point
    of_chain: dict              # chain id -> its sheet points, end to end


def geo_scripts(sheet, target_size, cut, script_of_facet):
    """The Gmsh scripts of a sheet: every chain cut into its pieces (`cut`, fixed segments),
    the facets as plane surfaces meshed at GMSH_LENGTH_FACTOR x `target_size` mm, strips
    transfinite.  The facets are split into groups (`script_of_facet`), a script each:
    Gmsh meshes every surface from its fixed boundary alone, so the groups mesh side by
    side, and a later pass meshes again only the groups it changed."""
    size = GMSH_LENGTH_FACTOR * target_size
    points = _sheet_points(sheet, cut.pieces)
    groups = {}
    for f in sheet.surfaces:
        groups.setdefault(script_of_facet[f], []).append(f)
    scripts = [_script(sheet, facets, points, cut.strips, size) for facets in groups.values()]
    node_of_point = np.full(len(points.xy), -1, dtype=np.int64)
    for node, sp in points.of_node.items():
        node_of_point[sp] = node
    return SheetScripts(scripts, np.array(points.xy, dtype=float).reshape(-1, 2), node_of_point)


def _sheet_points(sheet, pieces):
    """The points of every chain cut into its pieces: a node's point once, shared by the
    chains that end at it."""
    points = SheetPoints([], {}, {})

    def sheet_point(xy, node=None):
        if node is not None and node in points.of_node:
            return points.of_node[node]
        points.xy.append(xy)
        if node is not None:
            points.of_node[node] = len(points.xy) - 1
        return len(points.xy) - 1

    for cid, chain in enumerate(sheet.chains, start=1):
        xy = sheet.chain_points(cid, pieces[cid])
        points.of_chain[cid] = ([sheet_point(xy[0], chain[0])]
                                + [sheet_point(q) for q in xy[1:-1]]
                                + [sheet_point(xy[-1], chain[-1])])
    return points


def _script(sheet, facets, points, strips, size):
    """The script of one group of facets, meshed at `size` mm."""
    lines = [*HEADER, f"Mesh.CharacteristicLengthMax = {size!r};", "Mesh.MshFileVersion = 2.2;"]
    local, used = {}, []            # sheet point -> Gmsh point id; sheet points by id

    def point(sp):
        if sp not in local:
            used.append(sp)
            local[sp] = len(used)
            x, y = points.xy[sp]
            lines.append(f"Point({local[sp]}) = {{{float(x)!r}, {float(y)!r}, 0, {size!r}}};")
        return local[sp]

    segments_of, line_id, loop_id = {}, 0, 0
    for f in facets:
        loops = sheet.surfaces[f]
        for cid in sorted({abs(c) for loop in loops for c in loop} - segments_of.keys()):
            ids = [point(sp) for sp in points.of_chain[cid]]
            segs = []
            for a, b in zip(ids[:-1], ids[1:]):
                line_id += 1
                lines.append(f"Line({line_id}) = {{{a}, {b}}};")
                segs.append(line_id)
            lines.append(f"Transfinite Curve{{{', '.join(map(str, segs))}}} = 2;")
            segments_of[cid] = segs
        areas = [abs(sheet.loop_area(lp)) for lp in loops]
        ids = []
        for k in np.argsort(areas)[::-1]:
            signed = []
            for c in loops[k]:
                segs = segments_of[abs(c)]
                signed += segs if c > 0 else [-s for s in segs[::-1]]
            loop_id += 1
            lines.append(f"Curve Loop({loop_id}) = {{{', '.join(map(str, signed))}}};")
            ids.append(loop_id)
        lines.append(f"Plane Surface({f + 1}) = {{{', '.join(map(str, ids))}}};")
        if f in strips:
            corners = [point(points.of_node[n]) for n in strips[f]]
            lines.append(f"Transfinite Surface{{{f + 1}}} = "
                         f"{{{', '.join(map(str, corners))}}};")
    return GeoScript("\n".join(lines) + "\n", np.array(used, dtype=np.int64))
