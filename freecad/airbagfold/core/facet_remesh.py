"""Re-mesh of a folded bag's planar facets in reference space, through Gmsh.

A fold moves flat fabric rigidly and bends it along chords, so its result is a set of
planar facets (connected elements of one part and kind in one plane, a transient patch
counted with the fabric it lies in: flat layers, chord rows of bends, in-plane patches)
joined along straight creases.  Each facet is a polygon in the reference (unfolded) plane
of its panel, mapped into 3D piecewise affinely by the input elements.  Meshing every
facet anew in the reference plane, with
its boundary chains as Gmsh curves shared by the facets on either side, and placing each
new node at the input's image of its reference point, gives a mesh of the input's
surface: the same creases, area and clearance, and every node's reference exact.  (A
border that curves in the reference is re-cut straight to CHAIN_TOL; a node within that
of it is placed by its own facet's map, extended.)  What
changes is the discretisation: the slivers and fans that the fold's conforming cut leaves
give way to elements of the target size, and a bend row that is a four-sided strip becomes
one row of quads (a transfinite surface).

Elements outside every planar facet of two or more elements (the rim strip, curved
transient elements) are kept with their nodes, which bound the facets next to them as
fixed Gmsh points; so are the nodes where three facets meet and the ends of every
straight piece of a facet's boundary.
"""
import os
import tempfile
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from ..meshing import gmsh_process
from .errors import AirbagFoldError
from .geometry import element_normals, element_vector_areas
from .quality import characteristic_length
from .layered_mesh import KIND_RIM, LayeredMesh, kind_family
from .topology import directed_edges, edge_incidence, flip_elements

FACET_ANGLE_DEG = 1e-3      # elements joined across an edge this flat are one facet
FLAT_CORNER_SIN = 0.02      # a quad corner this close to 180 deg splits it into triangles
PLANE_TOL = 1e-4            # mm, a facet's nodes lie this close to its plane
CHAIN_TOL = 0.02            # mm, a boundary chain is re-cut straight where it is this straight
STRIP_WIDTH = 0.5           # a facet narrower than this x size may be meshed as a strip
STRIP_COS = np.cos(np.radians(30.0))   # a strip's sides run this close to its axis
SCRIPT_ELEMENTS = 4000      # about this many new elements per Gmsh script (each run
                            # costs some 0.1 s to start; a later pass meshes anew only
                            # the scripts it changed)
GROWTH = 1.0                # a re-meshed facet may have this many times its elements, plus 2
                            # (more would mean Gmsh made it finer than the fold left it)
SHORT_FACTOR = 0.5          # a facet with an element shorter than this x size is re-meshed
MAX_ATTEMPTS = 8            # re-mesh passes, each keeping the facets the last one got wrong
# Blossom joins two of Gmsh's near-equilateral triangles of side h into a quad of area
# sqrt(3)/2 h^2: Gmsh meshes free facets at this x the target size, so that their quads
# have the area of a square of the target size (the chains keep pieces of the size).
GMSH_LENGTH_FACTOR = (2.0 / np.sqrt(3.0)) ** 0.5


def _twin_half_edges(elements, n_nodes):
    """Half-edges (node pairs in element order) and their elements, and the two half-edges
    h1[i], h2[i] of each edge that two elements share."""
    pairs, owner = directed_edges(elements)
    a, _, _, inverse = edge_incidence(elements, n_nodes)
    count = np.bincount(inverse, minlength=len(a))
    if count.max(initial=0) > 2:
        raise AirbagFoldError("the mesh to re-mesh has edges shared by more than two elements")
    order = np.argsort(inverse, kind="stable")
    first = np.zeros(len(a) + 1, dtype=np.int64)
    np.cumsum(count, out=first[1:])
    two = first[np.flatnonzero(count == 2)]
    return pairs, owner, order[two], order[two + 1]


def planar_facets(mesh):
    """Facet id per element (-1: not in a planar facet of two or more elements)."""
    el = mesh.elements
    _, owner, h1, h2 = _twin_half_edges(el, mesh.n_nodes)
    e1, e2 = owner[h1], owner[h2]
    normal = element_normals(mesh.positions, el)
    flat = np.einsum("ij,ij->i", normal[e1], normal[e2]) >= np.cos(np.radians(FACET_ANGLE_DEG))
    member = mesh.kind != KIND_RIM
    family = kind_family(mesh.kind)
    join = flat & (mesh.part[e1] == mesh.part[e2]) & (family[e1] == family[e2]) \
        & member[e1] & member[e2]
    m = len(el)
    graph = coo_matrix((np.ones(join.sum()), (e1[join], e2[join])), shape=(m, m))
    _, label = connected_components(graph, directed=False)
    size = np.bincount(label, minlength=m)
    label = np.where(member & (size[label] >= 2), label, -1)
    # the joins test neighbours only: a facet must also be planar as a whole
    inside = np.flatnonzero(label >= 0)
    seed = np.full(m, -1, dtype=np.int64)
    seed[label[inside][::-1]] = inside[::-1]          # the first element of each facet
    anchor = seed[label[inside]]
    origin = mesh.positions[el[anchor, 0]]
    off = np.zeros(m)
    for k in range(4):
        nodes = np.where(el[inside, k] >= 0, el[inside, k], el[inside, 0])
        d = np.abs(np.einsum("ij,ij->i", mesh.positions[nodes] - origin, normal[anchor]))
        np.maximum.at(off, label[inside], d)
    label = np.where((label >= 0) & (off[np.maximum(label, 0)] <= PLANE_TOL), label, -1)
    member = label >= 0
    label[member] = np.unique(label[member], return_inverse=True)[1]
    return label


def _straight_pieces(xy, chain):
    """Indices into `chain` (node ids) that split it into pieces straight to CHAIN_TOL
    (Douglas-Peucker): each piece is then re-cut along the straight line between its
    ends, which moves the facet border by no more than that."""
    keep = {0, len(chain) - 1}
    stack = [(0, len(chain) - 1)]
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            continue
        p, d = xy[chain[i]], xy[chain[j]] - xy[chain[i]]
        mid = xy[chain[i + 1:j]] - p
        length = np.hypot(d[0], d[1])
        off = (np.abs(mid[:, 0] * d[1] - mid[:, 1] * d[0]) / length if length > 0
               else np.hypot(mid[:, 0], mid[:, 1]))
        k = int(np.argmax(off))
        if off[k] > CHAIN_TOL:
            keep.add(i + 1 + k)
            stack += [(i, i + 1 + k), (i + 1 + k, j)]
    return sorted(keep)


class _Sheet:
    """One panel's facets as a planar straight-line graph in its reference plane: chains
    (node id runs from corner to corner along facet boundaries) and, per facet, its loops
    as lists of signed chains."""

    def __init__(self, xy, fixed, half_edges, facet_of_half_edge, outer):
        self.xy = xy
        self.outer = outer            # undirected edges with no facet on their far side
        self.chains = []              # node id sequences, corner to corner
        self.surfaces = {}            # facet -> list of loops, each a list of signed chains
        self._build(fixed, half_edges, facet_of_half_edge)

    def _build(self, fixed, half_edges, facet):
        neighbours = {}
        for a, b in {(min(a, b), max(a, b)) for a, b in half_edges.tolist()}:
            neighbours.setdefault(a, []).append(b)
            neighbours.setdefault(b, []).append(a)
        corner = {n for n, nb in neighbours.items() if len(nb) != 2 or fixed[n]}
        chain_of = {}

        def add(start, nxt):
            chain = [start, nxt]
            while chain[-1] not in corner:
                a, b = neighbours[chain[-1]]
                chain.append(b if a == chain[-2] else a)
            cuts = _straight_pieces(self.xy, chain)
            for i, j in zip(cuts[:-1], cuts[1:]):
                piece = chain[i:j + 1]
                corner.update((piece[0], piece[-1]))
                cid = len(self.chains) + 1
                self.chains.append(piece)
                for p, q in zip(piece[:-1], piece[1:]):
                    chain_of[(p, q)], chain_of[(q, p)] = cid, -cid

        for c in sorted(corner):
            for nb in neighbours[c]:
                if (c, nb) not in chain_of:
                    add(c, nb)
        for a in sorted(neighbours):             # closed loops without a corner
            if (a, neighbours[a][0]) not in chain_of:
                corner.add(a)
                add(a, neighbours[a][0])
        by_facet = {}
        for (a, b), f in zip(half_edges.tolist(), facet.tolist()):
            successor = by_facet.setdefault(f, {})
            if successor is None:
                continue
            if a in successor:
                by_facet[f] = None               # pinched: the facet touches itself
            else:
                successor[a] = b
        self.pinched = [f for f, s in by_facet.items() if s is None]
        for f, successor in by_facet.items():
            if successor is None:
                continue
            loops, done = [], set()
            for start in successor:
                if start in done:
                    continue
                node = start                     # walk on to a chain's end
                while node not in corner and node not in done:
                    done.add(node)
                    node = successor[node]
                loop, first = [], node
                while True:
                    done.add(node)
                    cid = chain_of[(node, successor[node])]
                    if not loop or loop[-1] != cid:
                        loop.append(cid)
                    node = successor[node]
                    if node == first:
                        break
                loops.append(loop)
            self.surfaces[f] = loops

    def chain_length(self, cid):
        p = self.xy[self.chains[abs(cid) - 1]]
        return float(np.hypot(*np.diff(p, axis=0).T).sum())

    def chain_points(self, cid, pieces):
        """`pieces + 1` points at equal arc length along a chain (its ends included), on its
        edges."""
        p = self.xy[self.chains[abs(cid) - 1]]
        run = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
        at = np.linspace(0.0, run[-1], pieces + 1)
        k = np.clip(np.searchsorted(run, at, side="right") - 1, 0, len(p) - 2)
        t = ((at - run[k]) / np.maximum(run[k + 1] - run[k], 1e-300))[:, None]
        return p[k] * (1 - t) + p[k + 1] * t


def _strip_sides(sheet, loop, size):
    """A thin facet's loop as a strip: (side, end, side, end) runs of signed chains and the
    4 corner nodes where they meet, or None.  A strip is narrower than STRIP_WIDTH x size;
    its two sides are chains running along its principal axis, one each way, and its two
    ends the chains between them, each no longer than the size."""
    nodes = [n for c in loop for n in (sheet.chains[abs(c) - 1][:-1] if c > 0
                                       else sheet.chains[abs(c) - 1][::-1][:-1])]
    p = sheet.xy[nodes]
    lengths = np.array([sheet.chain_length(c) for c in loop])
    area = abs(_loop_area(sheet, loop))
    if len(loop) < 4 or 2 * area / lengths.sum() > STRIP_WIDTH * size:
        return None
    axis = np.linalg.svd(p - p.mean(axis=0), full_matrices=False)[2][0]
    label = []
    for c, length in zip(loop, lengths):
        chain = sheet.chains[abs(c) - 1]
        d = sheet.xy[chain[-1]] - sheet.xy[chain[0]]
        along = (1 if c > 0 else -1) * float(d @ axis) / max(length, 1e-300)
        label.append(1 if along >= STRIP_COS else -1 if along <= -STRIP_COS else 0)
        if label[-1] == 0 and length > size:
            return None
    # rotate so that the loop starts with a side run, then cut it into runs
    k = len(loop)
    starts = [i for i in range(k) if label[i] != 0 and label[i - 1] != label[i]]
    if len(starts) != 2:
        return None
    first = starts[0]
    order = [(first + i) % k for i in range(k)]
    runs, current = [], [order[0]]
    for i in order[1:]:
        if label[i] == label[current[-1]]:
            current.append(i)
        else:
            runs.append(current)
            current = [i]
    runs.append(current)
    if [label[r[0]] for r in runs] not in ([1, 0, -1, 0], [-1, 0, 1, 0]):
        return None
    # one chain per side and end: sides made of several chains (where the facets beside
    # change) would need a piece per chain on both sides, more elements than they save
    if max(len(r) for r in runs) > 1:
        return None
    corners = [nodes_of_signed(sheet, loop[r[0]])[0] for r in runs]
    return [[loop[i] for i in r] for r in runs], corners


def nodes_of_signed(sheet, c):
    chain = sheet.chains[abs(c) - 1]
    return chain if c > 0 else chain[::-1]


def _pieces(sheet, size, free=()):
    """Pieces per chain, and the facets meshed as strips (their 4 corner nodes): a thin
    facet whose two sides get the same count of pieces (so that its row of quads lines up:
    a transfinite surface) and whose ends have as many chains each, one piece per chain."""
    pieces = {c: max(1, int(round(sheet.chain_length(c) / size)))
              for c in range(1, len(sheet.chains) + 1)}
    locked = set()
    for c, chain in enumerate(sheet.chains, start=1):
        if (min(chain[0], chain[1]), max(chain[0], chain[1])) in sheet.outer:
            pieces[c] = 1                        # an edge of a kept element: no new node
            locked.add(c)
    strips = {}
    for f, loops in sheet.surfaces.items():
        found = (_strip_sides(sheet, loops[0], size) if len(loops) == 1 and f not in free
                 else None)
        if found is None:
            continue
        (side_a, end_a, side_b, end_b), corners = found
        ends = [abs(c) for c in end_a + end_b]
        if len(end_a) != len(end_b) or any(pieces[c] != 1 for c in ends if c in locked):
            continue
        trial = dict(pieces)
        for c in ends:
            trial[c] = 1
        if not _balance(sheet, trial, locked, [abs(c) for c in side_a],
                        [abs(c) for c in side_b]):
            continue
        pieces = trial
        locked.update(ends, (abs(c) for c in side_a + side_b))
        strips[f] = corners
    _even_boundaries(sheet, pieces, locked, strips, size)
    return pieces, strips


def _balance(sheet, pieces, locked, side_a, side_b):
    """Give two sides as many pieces each by adding pieces to the free chains of the
    shorter count (or, failing that, taking them from the other side); False if the
    locked chains do not allow it."""
    def total(side):
        return sum(pieces[c] for c in side)

    for _ in range(64):
        a, b = total(side_a), total(side_b)
        if a == b:
            return True
        low, high = (side_a, side_b) if a < b else (side_b, side_a)
        grow = [c for c in low if c not in locked]
        shrink = [c for c in high if c not in locked and pieces[c] > 1]
        if grow:
            c = max(grow, key=lambda c: sheet.chain_length(c) / pieces[c])
            pieces[c] += 1
        elif shrink:
            c = min(shrink, key=lambda c: sheet.chain_length(c) / pieces[c])
            pieces[c] -= 1
        else:
            return False
    return False


def _even_boundaries(sheet, pieces, fixed, strips, size):
    """Give every freely meshed facet an even number of boundary nodes, so that Gmsh's
    Blossom recombination can make it all quads: along a spanning forest of the facets
    joined by free chains, an odd facet adds or drops a piece on the chain to its parent."""
    free = [f for f in sheet.surfaces if f not in strips]
    odd = {f: sum(pieces[abs(c)] for lp in sheet.surfaces[f] for c in lp) % 2 for f in free}
    facets_of = {}
    for f in free:
        for lp in sheet.surfaces[f]:
            for c in lp:
                if abs(c) not in fixed:
                    facets_of.setdefault(abs(c), []).append(f)
    adjacent = {}
    for c, fs in facets_of.items():
        if len(fs) == 2 and fs[0] != fs[1]:
            adjacent.setdefault(fs[0], []).append((fs[1], c))
            adjacent.setdefault(fs[1], []).append((fs[0], c))
    seen = set()
    for root in free:
        if root in seen:
            continue
        seen.add(root)
        order, parent = [root], {root: None}
        for f in order:                          # breadth first
            for g, c in adjacent.get(f, ()):
                if g not in seen:
                    seen.add(g)
                    parent[g] = (f, c)
                    order.append(g)
        for f in reversed(order[1:]):
            if odd[f]:
                up, c = parent[f]
                exact = sheet.chain_length(c) / size
                pieces[c] += 1 if pieces[c] == 1 else -1 if pieces[c] > exact else 1
                odd[f], odd[up] = 0, odd[up] ^ 1


def _geo_scripts(sheet, size, pieces, strips, script_of_facet):
    """The Gmsh scripts of a sheet: every chain cut into its pieces (fixed segments), the
    facets as plane surfaces meshed at `size` mm, strips transfinite.  The facets are
    split into groups (`script_of_facet`), a script each: Gmsh meshes every surface from
    its fixed boundary alone, so the groups mesh side by side, and a later pass meshes
    again only the groups it changed.  Returns the scripts, each with the sheet point of
    each of its points (in Gmsh point order, 1-based ids), and the sheet points'
    coordinates and nodes (-1: a new point on a chain, shared by the facets beside it)."""
    header = ["Mesh.Algorithm = 6;", "Mesh.RecombineAll = 1;",
              "Mesh.RecombinationAlgorithm = 1;",
              "Mesh.CharacteristicLengthExtendFromBoundary = 0;",
              f"Mesh.CharacteristicLengthMax = {size!r};",
              "Mesh.MshFileVersion = 2.2;"]
    point_of_node, xy_points = {}, []

    def sheet_point(xy, node=None):
        if node is not None and node in point_of_node:
            return point_of_node[node]
        xy_points.append(xy)
        if node is not None:
            point_of_node[node] = len(xy_points) - 1
        return len(xy_points) - 1

    chain_points = {}
    for cid, chain in enumerate(sheet.chains, start=1):
        xy = sheet.chain_points(cid, pieces[cid])
        chain_points[cid] = ([sheet_point(xy[0], chain[0])]
                             + [sheet_point(q) for q in xy[1:-1]]
                             + [sheet_point(xy[-1], chain[-1])])
    groups = {}
    for f in sheet.surfaces:
        groups.setdefault(script_of_facet[f], []).append(f)
    scripts = []
    for facets in groups.values():
        lines, local, points = list(header), {}, []

        def point(sp):
            if sp not in local:
                points.append(sp)
                local[sp] = len(points)
                x, y = xy_points[sp]
                lines.append(f"Point({local[sp]}) = {{{float(x)!r}, {float(y)!r}, 0, {size!r}}};")
            return local[sp]

        segments_of, line_id, loop_id = {}, 0, 0
        for f in facets:
            loops = sheet.surfaces[f]
            for cid in sorted({abs(c) for loop in loops for c in loop} - segments_of.keys()):
                ids = [point(sp) for sp in chain_points[cid]]
                segs = []
                for a, b in zip(ids[:-1], ids[1:]):
                    line_id += 1
                    lines.append(f"Line({line_id}) = {{{a}, {b}}};")
                    segs.append(line_id)
                lines.append(f"Transfinite Curve{{{', '.join(map(str, segs))}}} = 2;")
                segments_of[cid] = segs
            areas = [abs(_loop_area(sheet, lp)) for lp in loops]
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
                corners = [point(point_of_node[n]) for n in strips[f]]
                lines.append(f"Transfinite Surface{{{f + 1}}} = "
                             f"{{{', '.join(map(str, corners))}}};")
        scripts.append(("\n".join(lines) + "\n", np.array(points, dtype=np.int64)))
    node_of_point = np.full(len(xy_points), -1, dtype=np.int64)
    for node, sp in point_of_node.items():
        node_of_point[sp] = node
    return scripts, np.array(xy_points, dtype=float).reshape(-1, 2), node_of_point


def _joined_meshes(meshes, scripts, point_xy):
    """One sheet's Gmsh meshes (one per script) as one: (node ids, their xy, element rows
    (m, 4) of node ids with -1 for a triangle's fourth, each element's facet).  Nodes at a
    script point (matched by distance: Gmsh writes coordinates back to 16 digits) take
    its sheet point's id (1-based) and exact coordinates, the others ids after them."""
    ids, xys, rows, facets, next_id = [], [], [], [], len(point_xy) + 1
    for (gids, gxy, el, surface), (_, points) in zip(meshes, scripts):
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
        rows.append(np.where(el >= 0, renumber[np.maximum(el, 0)], -1))
        facets.append(surface - 1)
    return (np.concatenate(ids), np.concatenate(xys), np.concatenate(rows),
            np.concatenate(facets))


def _loop_area(sheet, loop):
    nodes = []
    for c in loop:
        chain = sheet.chains[abs(c) - 1]
        nodes.extend(chain[:-1] if c > 0 else chain[::-1][:-1])
    p = sheet.xy[nodes]
    return 0.5 * float(np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1]))


def _read_msh22(path):
    """Node ids, their xy, surface elements (m, 4) of node ids (-1 for a triangle's
    fourth) and each element's surface id, of a Gmsh 2.2 file."""
    with open(path) as handle:
        text = handle.read().split("$")
    ids, xy, rows, surface = [], [], [], []
    for block in text:
        if block.startswith("Nodes"):
            for row in block.split("\n")[2:]:
                parts = row.split()
                if len(parts) == 4:
                    ids.append(int(parts[0]))
                    xy.append((float(parts[1]), float(parts[2])))
        elif block.startswith("Elements"):
            for row in block.split("\n")[2:]:
                parts = row.split()
                if len(parts) < 3 or parts[1] not in ("2", "3"):
                    continue
                ntags = int(parts[2])
                surface.append(int(parts[3 + ntags - 1]))
                nodes = [int(p) for p in parts[3 + ntags:]]
                rows.append(nodes + [-1] * (4 - len(nodes)))
    return (np.array(ids, dtype=np.int64), np.array(xy, dtype=float).reshape(-1, 2),
            np.array(rows, dtype=np.int64).reshape(-1, 4), np.array(surface, dtype=np.int64))


def _run_gmsh(scripts, gmsh, cache=None):
    """Each script's mesh (nodes, elements), Gmsh running on all of them at once (a run
    that writes no mesh is tried again: gmsh_process.run).  `cache` (a dict)
    keeps meshes by script, so a panel that a new pass leaves as it was is not meshed
    again."""
    cache = {} if cache is None else cache
    todo_scripts = [sc for sc in dict.fromkeys(scripts) if sc not in cache]
    if todo_scripts:
        for sc, result in zip(todo_scripts, _run_gmsh_now(todo_scripts, gmsh)):
            cache[sc] = result
    return [cache[sc] for sc in scripts]


def _run_gmsh_now(scripts, gmsh):
    """Gmsh on each script, as many at once as there are processors (the longest
    scripts first); each script's mesh (nodes, elements)."""
    command = gmsh if isinstance(gmsh, gmsh_process.GmshCommand) else \
        gmsh_process.gmsh_command(gmsh)
    with tempfile.TemporaryDirectory(prefix="airbagfold-remesh-") as folder:
        jobs = []
        for k, script in enumerate(scripts):
            geo, msh = (os.path.join(folder, f"facets{k}.{ext}") for ext in ("geo", "msh"))
            with open(geo, "w") as handle:
                handle.write(script)
            jobs.append(gmsh_process.GmshRun((geo, "-2", "-nt", "1", "-o", msh), msh))

        def run(k):
            gmsh_process.run(command, jobs[k])
            return _read_msh22(jobs[k].output)

        order = sorted(range(len(scripts)), key=lambda k: -len(scripts[k]))
        results = [None] * len(scripts)
        with ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
            for k, result in zip(order, pool.map(run, order)):
                results[k] = result
        return results


def remesh_facets(mesh, size, gmsh=None, short=SHORT_FACTOR, progress=None):
    """The mesh with its refined planar facets (those holding an element whose
    characteristic length is below `short` x `size`) meshed anew at `size` mm, and a dict
    of what was done.  Other elements keep their nodes; new nodes carry the reference of
    their place.  A facet whose new mesh does not tile it (Gmsh can miss a boundary edge
    where a facet is much thinner than the size) is kept as it was, and the others meshed
    again.  progress(fraction, message), if given, hears of each pass."""
    if not np.isfinite(size) or size <= 0:
        raise AirbagFoldError(f"target element size must be greater than 0 mm, got {size}")
    facet = planar_facets(mesh)
    refined = np.zeros(int(facet.max()) + 1, dtype=bool)
    length = characteristic_length(mesh.positions, mesh.elements)
    refined[facet[(facet >= 0) & (length < short * size)]] = True
    facet = np.where((facet >= 0) & refined[np.maximum(facet, 0)], facet, -1)
    if not (facet >= 0).any():
        return mesh.copy(), {"facets": 0, "strips": 0, "attempts": 0,
                             "input_node": np.arange(mesh.n_nodes),
                             "elements_before": mesh.n_elements,
                             "elements_after": mesh.n_elements}
    member = facet >= 0
    facet[member] = np.unique(facet[member], return_inverse=True)[1]
    # facets in id order, about SCRIPT_ELEMENTS new elements per Gmsh script; fixed for
    # all passes, so that a pass's unchanged scripts are not meshed again
    area = np.abs(element_vector_areas(mesh.reference, mesh.elements)[member, 2])
    expected = np.bincount(facet[member], weights=area) / size ** 2
    script_of_facet = ((np.cumsum(expected) - expected) // SCRIPT_ELEMENTS).astype(np.int64)
    free = set()                   # facets that failed as strips: meshed freely next
    meshed = {}                    # Gmsh's meshes by script, across passes
    for attempt in range(1, MAX_ATTEMPTS + 1):
        if progress:
            # the first pass meshes everything, later ones what changed: half the rest each
            progress(1 - 0.5 ** (attempt - 1), f"re-meshing {len(expected)} refined facets "
                     f"through Gmsh, pass {attempt}")
        out, bad, info = _remesh_pass(mesh, facet, size, gmsh, script_of_facet, free, meshed)
        if not len(bad):
            break
        retry = [f for f in bad.tolist() if f in info["strip_facets"] and f not in free]
        free.update(retry)
        facet = np.where(np.isin(facet, np.setdiff1d(bad, retry)), -1, facet)
        if not (facet >= 0).any():
            break
    if out is None:                # every facet failed, or kept failing: the mesh as it was
        out, info = mesh.copy(), {"facets": 0, "strips": 0,
                                  "input_node": np.arange(mesh.n_nodes)}
    info.update(attempts=attempt, elements_before=mesh.n_elements,
                elements_after=out.n_elements)
    return out, info


def _remesh_pass(mesh, facet, size, gmsh, script_of_facet, free=(), cache=None):
    """One re-mesh of the given facets (`script_of_facet`: the Gmsh script of each; `free`:
    ids not to mesh as strips; `cache`: Gmsh's meshes by script): (mesh, facets whose new
    mesh is wrong, info)."""
    el = mesh.elements
    n_facets = int(facet.max() + 1)
    # a facet holding a transient patch (strained) is re-meshed as one
    facet_kind = np.zeros(n_facets, dtype=np.int8)
    np.maximum.at(facet_kind, facet[facet >= 0], mesh.kind[facet >= 0])
    kept = facet < 0
    fixed = np.zeros(mesh.n_nodes, dtype=bool)
    fixed[el[kept][el[kept] >= 0]] = True
    pairs, owner, h1, h2 = _twin_half_edges(el, mesh.n_nodes)
    # facet on the other side of each half-edge (-2: none)
    other = np.full(len(pairs), -2, dtype=np.int64)
    other[h1], other[h2] = facet[owner[h2]], facet[owner[h1]]
    mine = facet[owner]
    boundary = (mine >= 0) & (other != mine)
    # each facet's reference area, and the sign its elements have in the reference plane
    signed = element_vector_areas(mesh.reference, el)[:, 2]
    facet_area = np.bincount(facet[~kept], weights=signed[~kept], minlength=n_facets)
    new_pos, new_ref, new_el, new_facet = [], [], [], []
    n_next = mesh.n_nodes
    info = {"facets": n_facets, "strips": 0, "strip_facets": set()}
    sheets = []
    for part in np.unique(mesh.part[~kept]):
        in_part = (mesh.part == part) & ~kept
        z = mesh.reference[el[in_part][:, 0], 2]
        if np.ptp(z) > PLANE_TOL:
            raise AirbagFoldError(f"the reference of part {part} is not one plane")
        sel = boundary & in_part[owner]
        outer = {(min(a, b), max(a, b)) for a, b in pairs[sel & (other < 0)].tolist()}
        sheet = _Sheet(mesh.reference[:, :2], fixed, pairs[sel], mine[sel], outer)
        if sheet.pinched:
            return None, np.asarray(sheet.pinched), info
        pieces, strips = _pieces(sheet, size, free)
        info["strip_facets"].update(strips)
        info["strips"] += len(strips)
        sheets.append((part, in_part, z) + _geo_scripts(sheet, GMSH_LENGTH_FACTOR * size,
                                                          pieces, strips, script_of_facet))
    # the scripts of both panels' Gmsh runs side by side
    meshed = _run_gmsh([sc for sh in sheets for sc, _ in sh[3]], gmsh, cache)
    joined, done = [], 0
    for sh in sheets:
        joined.append(_joined_meshes(meshed[done:done + len(sh[3])], sh[3], sh[4]))
        done += len(sh[3])
    for (part, in_part, z, _, point_xy, node_of_point), (gids, gxy, rows, surface) in zip(
            sheets, joined):
        # ids up to the sheet's point count are its points (_joined_meshes)
        at_point = gids <= len(point_xy)
        old = np.where(at_point, node_of_point[np.minimum(gids, len(point_xy)) - 1], -1)
        index = np.full(gids.max() + 1, -1, dtype=np.int64)
        index[gids[old >= 0]] = old[old >= 0]
        used = np.zeros(len(index), dtype=bool)
        used[rows[rows >= 0]] = True
        fresh_ids = np.flatnonzero(used & (index < 0))
        index[fresh_ids] = n_next + np.arange(len(fresh_ids))
        n_next += len(fresh_ids)
        xy_of = np.zeros((len(index), 2))
        xy_of[gids] = gxy
        ref3 = np.column_stack([xy_of[fresh_ids], np.full(len(fresh_ids), float(z[0]))])
        # each new node is placed by its own facet's map (a node within CHAIN_TOL of a
        # curved border may lie just across it): the facet of the first element using it
        node_facet = np.full(len(index), -1, dtype=np.int64)
        flat_rows, flat_surface = rows.ravel()[::-1], np.repeat(surface, 4)[::-1]
        node_facet[flat_rows[flat_rows >= 0]] = flat_surface[flat_rows >= 0]
        pos3 = _facet_positions(mesh, facet, ref3, node_facet[fresh_ids])
        new_pos.append(pos3)
        new_ref.append(ref3)
        new_el.append(np.where(rows >= 0, index[np.maximum(rows, 0)], -1))
        new_facet.append(surface)
    pos = np.vstack([mesh.positions] + new_pos)
    ref = np.vstack([mesh.reference] + new_ref)
    made = np.vstack(new_el) if new_el else np.zeros((0, 4), dtype=np.int64)
    made_facet = np.concatenate(new_facet) if new_facet else np.zeros(0, dtype=np.int64)
    made, made_facet = _split_reflex(made, made_facet,
                                     ref[np.where(made >= 0, made, made[:, :1])][..., :2])
    # Gmsh orients each surface its own way: turn a facet's elements to the facet's
    # orientation, then its new elements must tile it: all turned alike, and its area
    area = element_vector_areas(ref, made)[:, 2]
    want = np.sign(facet_area)[made_facet]
    against = np.bincount(made_facet, weights=np.sign(area) != want, minlength=n_facets)
    total = np.bincount(made_facet, minlength=n_facets)
    turn = (2 * against > total)[made_facet]
    made = flip_elements(made, turn)
    area = np.where(turn, -area, area)
    wrong = np.bincount(made_facet, weights=np.sign(area) != want, minlength=n_facets)
    tiled = np.bincount(made_facet, weights=np.abs(area), minlength=n_facets)
    # straightened chains move a facet's border by up to CHAIN_TOL
    half = mesh.reference[pairs[boundary, 1], :2] - mesh.reference[pairs[boundary, 0], :2]
    perimeter = np.bincount(mine[boundary], weights=np.hypot(half[:, 0], half[:, 1]),
                            minlength=n_facets)
    slack = CHAIN_TOL * perimeter + 1e-9 * (1 + np.abs(facet_area))
    bad = (np.abs(tiled - np.abs(facet_area)) > slack) | (wrong > 0)
    # and overlap nothing: no half-edge twice in one direction (kept elements included)
    both = np.vstack([el[kept], made])
    half_edges, half_owner = directed_edges(both)
    key = half_edges[:, 0] * np.int64(len(pos)) + half_edges[:, 1]
    _, inv, times = np.unique(key, return_inverse=True, return_counts=True)
    owner_facet = np.concatenate([np.full(kept.sum(), -1), made_facet])[half_owner]
    twice = owner_facet[(times[inv] > 1) & (owner_facet >= 0)]
    bad[twice] = True
    # and lie in the facet's plane (a node Gmsh puts within CHAIN_TOL of a curved border
    # may fall in the facet beside it)
    # (the facet's normal from its summed vector areas: a sliver's own normal is noise)
    vector = element_vector_areas(mesh.positions, el[~kept])
    plane = np.stack([np.bincount(facet[~kept], weights=vector[:, k], minlength=n_facets)
                      for k in range(3)], axis=1).astype(float)
    plane /= np.maximum(np.linalg.norm(plane, axis=1), 1e-300)[:, None]
    anchor = np.zeros((n_facets, 3))
    anchor[facet[~kept]] = mesh.positions[el[~kept, 0]]
    corners = np.where(made >= 0, made, made[:, :1])
    height = np.abs(np.einsum("ijk,ik->ij", pos[corners] - anchor[made_facet][:, None],
                              plane[made_facet]))
    bad[made_facet[height.max(axis=1) > 10 * PLANE_TOL]] = True
    # and be proper shells in 3D too (a strained transient facet maps a good reference
    # element to a worse one): quads with a bad corner split, then every corner turns
    # the way the facet's normal says
    positive = np.ones(len(made))
    made, made_facet = _split_reflex(made, made_facet,
                                     _in_plane(pos, made, plane[made_facet]), positive)
    turn, flat = _corner_turns(_in_plane(pos, made, plane[made_facet]))
    tri = made[:, 3] < 0
    # a triangle's first corner repeats as its fourth, so only its other two are measured
    # (all three turn alike)
    turn[np.ix_(tri, [0, 3])] = 1.0
    flat[np.ix_(tri, [0, 3])] = 0.0
    bad[made_facet[(turn <= flat).any(axis=1)]] = True
    # and not be finer: a facet Gmsh meshes with clearly more elements than it had (a
    # few more are the price of shape in a large one) stays as it was
    before = np.bincount(facet[~kept], minlength=n_facets)
    bad |= np.bincount(made_facet, minlength=n_facets) > GROWTH * before + 2
    bad = np.flatnonzero(bad)
    if len(bad):
        return None, bad, info
    out_el = np.vstack([el[kept], made])
    out_part = np.concatenate([mesh.part[kept], _facet_part(mesh, facet, n_facets)[made_facet]])
    out_kind = np.concatenate([mesh.kind[kept], facet_kind[made_facet]])
    used = np.zeros(len(pos), dtype=bool)
    used[out_el[out_el >= 0]] = True
    new_index = -np.ones(len(pos), dtype=np.int64)
    new_index[used] = np.arange(used.sum())
    out_el = np.where(out_el >= 0, new_index[np.maximum(out_el, 0)], -1)
    info["kept_elements"] = int(kept.sum())
    source = np.flatnonzero(used)
    info["input_node"] = np.where(source < mesh.n_nodes, source, -1)
    return LayeredMesh(pos[used], ref[used], out_el, out_part, out_kind), [], info


def _corner_turns(p):
    """Per corner of (k, 4, 2) polygon coordinates: the turn (cross product of the sides
    into and out of it) and its bound for a corner of about 180 deg."""
    e1 = p - np.roll(p, 1, axis=1)
    e2 = np.roll(p, -1, axis=1) - p
    turn = e1[..., 0] * e2[..., 1] - e1[..., 1] * e2[..., 0]
    flat = FLAT_CORNER_SIN * np.hypot(e1[..., 0], e1[..., 1]) * np.hypot(e2[..., 0], e2[..., 1])
    return turn, flat


def _split_reflex(el, owner, corner_xy, sign=None):
    """Quads with a corner turning the wrong way or hardly at all (concave, or a node on
    a straight side; `corner_xy` (m, 4, 2) their corners in a plane, `sign` the turn a
    good corner has, else the quad's own) split into two triangles along the diagonal
    through that corner.  Gmsh's recombination can leave such quads."""
    quad = np.flatnonzero(el[:, 3] >= 0)
    turn, flat = _corner_turns(corner_xy[quad])
    s = (np.sign(turn.sum(axis=1)) if sign is None else sign[quad])[:, None]
    reflex = turn * s < flat
    bad = reflex.any(axis=1)
    if not bad.any():
        return el, owner
    rows, corner = quad[bad], np.argmax(reflex[bad], axis=1)
    q = el[rows]
    k = np.arange(len(rows))
    r0, r1, r2, r3 = (q[k, (corner + j) % 4] for j in range(4))
    first = np.stack([r0, r1, r2, np.full(len(rows), -1)], axis=1)
    second = np.stack([r0, r2, r3, np.full(len(rows), -1)], axis=1)
    keep = np.ones(len(el), dtype=bool)
    keep[rows] = False
    return (np.vstack([el[keep], first, second]),
            np.concatenate([owner[keep], owner[rows], owner[rows]]))


def _in_plane(pos, el, normal):
    """(m, 4, 2) coordinates of the elements' corners in the planes of their normals
    (a triangle's fourth corner repeats its first)."""
    u = np.cross(normal, np.where(np.abs(normal[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]]))
    u /= np.linalg.norm(u, axis=1)[:, None]
    v = np.cross(normal, u)
    x = pos[np.where(el >= 0, el, el[:, :1])]
    return np.stack([np.einsum("ijk,ik->ij", x, u), np.einsum("ijk,ik->ij", x, v)], axis=2)


def _facet_positions(mesh, facet, ref3, of):
    """Positions of reference points, each by the piecewise affine map of the input
    elements of its facet `of` (quads split along 0-2): interpolated in the triangle
    that holds it, or extrapolated from the one it is least outside of."""
    el = mesh.elements
    out = np.zeros((len(ref3), 3))
    for f in np.unique(of):
        rows = el[facet == f]
        tri = rows[:, 3] < 0
        corners = np.concatenate([rows[:, :3], rows[~tri][:, [0, 2, 3]]])
        a, b, c = (mesh.reference[corners[:, k], :2] for k in range(3))
        pick = np.flatnonzero(of == f)
        p = ref3[pick, :2]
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
        out[pick] = np.einsum("ij,ijk->ik", wt, mesh.positions[t])
    return out


def _facet_part(mesh, facet, n_facets):
    part = np.zeros(n_facets, dtype=np.int8)
    part[facet[facet >= 0]] = mesh.part[facet >= 0]
    return part
