"""Gmsh geometry (.geo) writing for the facet re-mesh: a sheet's chains, cut into their
pieces (pieces), become fixed line segments and each facet a plane surface (strips
transfinite) with entities of its own (FacetBlock), so that a facet's mesh depends on its
boundary alone: readback keeps it by that boundary across passes and meshes anew only
the facets whose boundary changed, grouped into scripts (script_text) run side by side.
"""
from dataclasses import dataclass

import numpy as np

# Blossom joins two of Gmsh's near-equilateral triangles of side h into a quad of area
# sqrt(3)/2 h^2: Gmsh meshes free facets at this x the target size, so that their quads
# have the area of a square of the target size (the chains keep pieces of the size).
GMSH_LENGTH_FACTOR = (2.0 / np.sqrt(3.0)) ** 0.5
# no coherence: the facets of a script repeat the points and lines they share, each
# surface being meshed from its own fixed boundary
HEADER = ("Mesh.Algorithm = 6;", "Mesh.RecombineAll = 1;", "Mesh.RecombinationAlgorithm = 1;",
          "Mesh.CharacteristicLengthExtendFromBoundary = 0;", "Geometry.AutoCoherence = 0;",
          "Mesh.MshFileVersion = 2.2;")


@dataclass(frozen=True)
class FacetBlock:
    """One facet's Gmsh entities, numbered from 1: its boundary points, the segments
    between them and its loops (outer first), meshed at `size` mm."""
    points: np.ndarray          # (k,) the sheet point of each Gmsh point
    xy: np.ndarray              # (k, 2) their reference coordinates
    lines: np.ndarray           # (l, 2) point indices (0-based) of each segment
    loops: tuple                # per loop, its signed segment ids (1-based)
    corners: tuple              # a strip's 4 corner point indices (0-based), else ()
    size: float
    expected: float             # about how many elements Gmsh makes of it

    def key(self):
        """What the facet's mesh depends on: its boundary and how it is meshed."""
        return (self.xy.tobytes(), self.lines.tobytes(), self.loops, self.corners, self.size)


@dataclass(frozen=True)
class SheetBlocks:
    """A sheet's facet blocks and the points they share."""
    blocks: dict                # facet -> its FacetBlock
    point_xy: np.ndarray        # (k, 2) the sheet points' reference coordinates
    node_of_point: np.ndarray   # per sheet point, its node (-1: a new point on a chain,
                                # shared by the facets beside it)


@dataclass(frozen=True)
class SheetPoints:
    xy: list                    # per sheet point, its reference xy
    of_node: dict               # node -> its sheet point
    of_chain: dict              # chain id -> its sheet points, end to end


def facet_blocks(sheet, target_size, cut):
    """The FacetBlock of every facet of a sheet: every chain cut into its pieces (`cut`,
    fixed segments), meshed at GMSH_LENGTH_FACTOR x `target_size` mm, strips
    transfinite."""
    size = GMSH_LENGTH_FACTOR * target_size
    points = _sheet_points(sheet, cut.pieces)
    xy = np.array(points.xy, dtype=float).reshape(-1, 2)
    blocks = {f: _block(sheet, f, points, xy, cut.strips, size) for f in sheet.surfaces}
    node_of_point = np.full(len(xy), -1, dtype=np.int64)
    for node, sp in points.of_node.items():
        node_of_point[sp] = node
    return SheetBlocks(blocks, xy, node_of_point)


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


def _block(sheet, f, points, xy, strips, size):
    loops = sheet.surfaces[f]
    local, used = {}, []            # sheet point -> local index; sheet points by index
    lines, segments_of = [], {}

    def point(sp):
        if sp not in local:
            local[sp] = len(used)
            used.append(sp)
        return local[sp]

    for cid in sorted({abs(c) for loop in loops for c in loop}):
        ids = [point(sp) for sp in points.of_chain[cid]]
        segments_of[cid] = list(range(len(lines) + 1, len(lines) + len(ids)))
        lines += zip(ids[:-1], ids[1:])
    areas = [abs(sheet.loop_area(lp)) for lp in loops]
    signed_loops = []
    for k in np.argsort(areas)[::-1]:
        signed = []
        for c in loops[k]:
            segs = segments_of[abs(c)]
            signed += segs if c > 0 else [-s for s in segs[::-1]]
        signed_loops.append(tuple(signed))
    corners = tuple(point(points.of_node[n]) for n in strips[f]) if f in strips else ()
    area = max(2 * max(areas) - sum(areas), 0.0)      # the outer loop less the holes
    return FacetBlock(np.array(used, dtype=np.int64), xy[used],
                      np.array(lines, dtype=np.int64).reshape(-1, 2), tuple(signed_loops),
                      corners, size, area / (size / GMSH_LENGTH_FACTOR) ** 2)


def script_text(blocks):
    """One Gmsh script of facet blocks, block k as Plane Surface(k + 1), each with
    entities of its own."""
    out = [*HEADER, f"Mesh.CharacteristicLengthMax = {max(b.size for b in blocks)!r};"]
    n_points = n_lines = n_loops = 0
    for k, block in enumerate(blocks):
        s = block.size
        out += [f"Point({n_points + i + 1}) = {{{float(x)!r}, {float(y)!r}, 0, {s!r}}};"
                for i, (x, y) in enumerate(block.xy)]
        out += [f"Line({n_lines + i + 1}) = {{{n_points + a + 1}, {n_points + b + 1}}};"
                for i, (a, b) in enumerate(block.lines.tolist())]
        out.append(f"Transfinite Curve{{{n_lines + 1}:{n_lines + len(block.lines)}}} = 2;")
        loop_ids = []
        for loop in block.loops:
            n_loops += 1
            segs = ", ".join(str(n_lines + s if s > 0 else -(n_lines - s)) for s in loop)
            out.append(f"Curve Loop({n_loops}) = {{{segs}}};")
            loop_ids.append(str(n_loops))
        out.append(f"Plane Surface({k + 1}) = {{{', '.join(loop_ids)}}};")
        if block.corners:
            corners = ", ".join(str(n_points + c + 1) for c in block.corners)
            out.append(f"Transfinite Surface{{{k + 1}}} = {{{corners}}};")
        n_points += len(block.xy)
        n_lines += len(block.lines)
    return "\n".join(out) + "\n"
