"""Re-mesh of a folded bag's planar facets in reference space, through Gmsh.

A fold moves flat fabric rigidly and bends it along chords, so its result is a set of
planar facets (connected elements of one part and kind in one plane: flat layers, chord
rows of bends, in-plane transient patches) joined along straight creases.  Each facet is
a polygon in the reference (unfolded) plane of its panel, mapped into 3D piecewise
affinely by the input elements.  Meshing every facet anew in the reference plane, with
its boundary chains as Gmsh curves shared by the facets on either side, and placing each
new node at the input's image of its reference point, gives a mesh of the input's
surface: the same creases, area and clearance, and every node's reference exact.  What
changes is the discretisation: the slivers and fans that the fold's conforming cut leaves
give way to elements of the target size, and a bend row that is a four-sided strip becomes
one row of quads (a transfinite surface).

Elements outside every planar facet of two or more elements (the rim strip, curved
transient elements) are kept with their nodes, which bound the facets next to them as
fixed Gmsh points; so are the nodes where three facets meet and the ends of every
straight piece of a facet's boundary.
"""
import os
import subprocess
import tempfile

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from .errors import AirbagFoldError
from .geometry import element_normals
from .quality import characteristic_length, warpage_deg
from .layered_mesh import KIND_RIM, LayeredMesh
from .topology import directed_edges, edge_incidence

FACET_ANGLE_DEG = 1e-3      # elements joined across an edge this flat are one facet
PLANE_ANGLE_DEG = 1.0       # a new element's normal and warpage stay this close to its facet's
PLANE_TOL = 1e-4            # mm, a facet's nodes lie this close to its plane
CHAIN_TOL = 0.02            # mm, a boundary chain is re-cut straight where it is this straight
STRIP_ASPECT = 2.0          # a four-sided facet this many times longer than wide is a strip
GMSH_ATTEMPTS = 3           # Debian's Gmsh 4.8.4 now and then exits without a mesh
SHORT_FACTOR = 0.5          # a facet with an element shorter than this x size is re-meshed
MAX_ATTEMPTS = 8            # re-mesh passes, each keeping the facets the last one got wrong


def planar_facets(mesh):
    """Facet id per element (-1: not in a planar facet of two or more elements)."""
    el = mesh.elements
    a, _, owner, inverse = edge_incidence(el, mesh.n_nodes)
    count = np.bincount(inverse, minlength=len(a))
    if count.max(initial=0) > 2:
        raise AirbagFoldError("the mesh to re-mesh has edges shared by more than two elements")
    order = np.argsort(inverse, kind="stable")
    first = np.zeros(len(a) + 1, dtype=np.int64)
    np.cumsum(count, out=first[1:])
    two = np.flatnonzero(count == 2)
    e1, e2 = owner[order[first[two]]], owner[order[first[two] + 1]]
    normal = element_normals(mesh.positions, el)
    flat = np.einsum("ij,ij->i", normal[e1], normal[e2]) >= np.cos(np.radians(FACET_ANGLE_DEG))
    member = mesh.kind != KIND_RIM
    join = flat & (mesh.part[e1] == mesh.part[e2]) & (mesh.kind[e1] == mesh.kind[e2]) \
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


def _pieces(sheet, size):
    """Pieces per chain, and the facets that are four-sided strips (two long opposite
    sides, two ends no longer than the size) with their corners: the sides of a strip
    get one count (so rows of quads line up), its ends one piece each."""
    strips, sides = {}, []
    for f, loops in sheet.surfaces.items():
        if len(loops) != 1 or len(loops[0]) != 4:
            continue
        loop = loops[0]
        lengths = [sheet.chain_length(c) for c in loop]
        for k in (0, 1):
            ends = (lengths[k], lengths[k + 2])
            long = (lengths[k + 1], lengths[(k + 3) % 4])
            if max(ends) <= size and min(long) >= STRIP_ASPECT * max(ends):
                strips[f] = (abs(loop[k]), abs(loop[k + 2]))
                sides.append((abs(loop[k + 1]), abs(loop[(k + 3) % 4])))
                break
    parent = {}

    def root(x):
        while parent.setdefault(x, x) != x:
            x = parent[x]
        return x

    for c1, c2 in sides:
        parent[root(c1)] = root(c2)
    # a strip whose end is another strip's side is meshed freely
    for f, ends in list(strips.items()):
        if any(e in parent for e in ends):
            del strips[f]
    longest = {}
    for c in parent:
        longest[root(c)] = max(longest.get(root(c), 0.0), sheet.chain_length(c))
    pieces = {c + 1: max(1, int(round(sheet.chain_length(c + 1) / size)))
              for c in range(len(sheet.chains))}
    for c in parent:
        pieces[c] = max(1, int(round(longest[root(c)] / size)))
    for ends in strips.values():
        for e in ends:
            pieces[e] = 1
    fixed = set(parent) | {e for ends in strips.values() for e in ends}
    for c, chain in enumerate(sheet.chains, start=1):
        if (min(chain[0], chain[1]), max(chain[0], chain[1])) in sheet.outer:
            pieces[c] = 1                        # an edge of a kept element: no new node
            fixed.add(c)
    _even_boundaries(sheet, pieces, fixed, strips, size)
    return pieces, strips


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


def _geo_script(sheet, size, pieces, strips):
    """The Gmsh script of a sheet: every chain cut into its pieces (fixed segments), the
    facets as plane surfaces, strips transfinite.  Returns the script and the points'
    coordinates in Gmsh point order (1-based ids)."""
    lines = ["Mesh.Algorithm = 6;", "Mesh.RecombineAll = 1;",
             "Mesh.RecombinationAlgorithm = 1;",
             "Mesh.CharacteristicLengthExtendFromBoundary = 0;",
             f"Mesh.CharacteristicLengthMax = {size!r};",
             "Mesh.MshFileVersion = 2.2;"]
    point_of_node, points = {}, []

    def point(xy, node=None):
        if node is not None and node in point_of_node:
            return point_of_node[node]
        points.append(xy)
        pid = len(points)
        lines.append(f"Point({pid}) = {{{float(xy[0])!r}, {float(xy[1])!r}, 0, {size!r}}};")
        if node is not None:
            point_of_node[node] = pid
        return pid

    segments_of, line_id = {}, 0
    for cid, chain in enumerate(sheet.chains, start=1):
        xy = sheet.chain_points(cid, pieces[cid])
        ids = [point(xy[0], chain[0])] + [point(q) for q in xy[1:-1]] + [point(xy[-1], chain[-1])]
        segs = []
        for a, b in zip(ids[:-1], ids[1:]):
            line_id += 1
            lines.append(f"Line({line_id}) = {{{a}, {b}}};")
            segs.append(line_id)
        lines.append(f"Transfinite Curve{{{', '.join(map(str, segs))}}} = 2;")
        segments_of[cid] = segs
    loop_id = 0
    for f, loops in sheet.surfaces.items():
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
            loop = loops[0]
            corners = [point_of_node[sheet.chains[abs(c) - 1][0 if c > 0 else -1]] for c in loop]
            lines.append(f"Transfinite Surface{{{f + 1}}} = {{{', '.join(map(str, corners))}}};")
    node_of_point = np.full(len(points), -1, dtype=np.int64)
    for node, pid in point_of_node.items():
        node_of_point[pid - 1] = node
    return ("\n".join(lines) + "\n", np.array(points, dtype=float).reshape(-1, 2),
            node_of_point)


def _loop_area(sheet, loop):
    nodes = []
    for c in loop:
        chain = sheet.chains[abs(c) - 1]
        nodes.extend(chain[:-1] if c > 0 else chain[::-1][:-1])
    p = sheet.xy[nodes]
    return 0.5 * float(np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1]))


def _read_msh22(path):
    """Nodes (id -> xy) and surface elements (surface id, node ids) of a Gmsh 2.2 file."""
    with open(path) as handle:
        text = handle.read().split("$")
    nodes, elements = {}, []
    for block in text:
        if block.startswith("Nodes"):
            rows = block.split("\n")[2:]
            for row in rows:
                parts = row.split()
                if len(parts) == 4:
                    nodes[int(parts[0])] = (float(parts[1]), float(parts[2]))
        elif block.startswith("Elements"):
            for row in block.split("\n")[2:]:
                parts = row.split()
                if len(parts) < 3 or parts[1] not in ("2", "3"):
                    continue
                ntags = int(parts[2])
                elements.append((int(parts[3 + ntags - 1]),
                                 [int(p) for p in parts[3 + ntags:]]))
    return nodes, elements


def _run_gmsh(script, gmsh):
    with tempfile.TemporaryDirectory(prefix="airbagfold-remesh-") as folder:
        geo, msh = os.path.join(folder, "facets.geo"), os.path.join(folder, "facets.msh")
        with open(geo, "w") as handle:
            handle.write(script)
        reason = "no message"
        for _ in range(GMSH_ATTEMPTS):
            try:
                run = subprocess.run([gmsh, geo, "-2", "-nt", "1", "-o", msh],
                                     capture_output=True, text=True)
            except OSError as exc:
                raise AirbagFoldError(f"cannot run Gmsh as {gmsh!r} ({exc}); install Gmsh or "
                                      f"set its path in FEM's Gmsh preferences") from None
            if run.returncode == 0 and os.path.exists(msh):
                return _read_msh22(msh)
            reason = (run.stderr or run.stdout).strip().splitlines()[-1:] or ["no message"]
            reason = reason[0]
        raise AirbagFoldError(f"Gmsh made no facet mesh in {GMSH_ATTEMPTS} runs: {reason}")


def remesh_facets(mesh, size, gmsh="gmsh", short=SHORT_FACTOR):
    """The mesh with its refined planar facets (those holding an element whose
    characteristic length is below `short` x `size`) meshed anew at `size` mm, and a dict
    of what was done.  Other elements keep their nodes; new nodes carry the reference of
    their place.  A facet whose new mesh does not tile it (Gmsh can miss a boundary edge
    where a facet is much thinner than the size) is kept as it was, and the others meshed
    again."""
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
    for attempt in range(1, MAX_ATTEMPTS + 1):
        out, bad, info = _remesh_pass(mesh, facet, size, gmsh)
        if not len(bad):
            break
        facet = np.where(np.isin(facet, bad), -1, facet)
    else:                          # facets keep failing: leave the mesh as it was
        out, info = mesh.copy(), {"facets": 0, "strips": 0,
                                  "input_node": np.arange(mesh.n_nodes)}
    info.update(attempts=attempt, elements_before=mesh.n_elements,
                elements_after=out.n_elements)
    return out, info


def _remesh_pass(mesh, facet, size, gmsh):
    """One re-mesh of the given facets: (mesh, facets whose new mesh is wrong, info)."""
    el = mesh.elements
    n_facets = int(facet.max() + 1)
    facet_kind = np.zeros(n_facets, dtype=np.int8)
    facet_kind[facet[facet >= 0]] = mesh.kind[facet >= 0]
    kept = facet < 0
    fixed = np.zeros(mesh.n_nodes, dtype=bool)
    fixed[el[kept][el[kept] >= 0]] = True
    pairs, owner = directed_edges(el)
    a, _, _, inverse = edge_incidence(el, mesh.n_nodes)
    # facet on the other side of each half-edge (-2: none)
    other = np.full(len(pairs), -2, dtype=np.int64)
    order = np.argsort(inverse, kind="stable")
    count = np.bincount(inverse, minlength=len(a))
    first = np.zeros(len(a) + 1, dtype=np.int64)
    np.cumsum(count, out=first[1:])
    two = np.flatnonzero(count == 2)
    h1, h2 = order[first[two]], order[first[two] + 1]
    other[h1], other[h2] = facet[owner[h2]], facet[owner[h1]]
    mine = facet[owner]
    boundary = (mine >= 0) & (other != mine)
    # each facet's reference area, and the sign its elements have in the reference plane
    signed = _signed_areas(mesh.reference[:, :2], el)
    facet_area = np.bincount(facet[~kept], weights=signed[~kept], minlength=n_facets)
    new_pos, new_ref, new_el, new_facet = [], [], [], []
    n_next = mesh.n_nodes
    info = {"facets": n_facets, "strips": 0}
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
        pieces, strips = _pieces(sheet, size)
        info["strips"] += len(strips)
        script, point_xy, node_of_point = _geo_script(sheet, size, pieces, strips)
        nodes, elements = _run_gmsh(script, gmsh)
        # Gmsh writes its points back to 16 digits: match them to ours by distance
        gids = np.fromiter(nodes, dtype=np.int64, count=len(nodes))
        gxy = np.array([nodes[g] for g in gids.tolist()], dtype=float).reshape(-1, 2)
        dist, near = cKDTree(point_xy).query(gxy)
        at_point = dist <= 1e-9 * (1.0 + np.abs(gxy).max())
        gxy[at_point] = point_xy[near[at_point]]
        old = np.where(at_point, node_of_point[near], -1)
        index = np.full(gids.max() + 1, -1, dtype=np.int64)
        index[gids[old >= 0]] = old[old >= 0]
        used = np.zeros(len(index), dtype=bool)
        rows = np.full((len(elements), 4), -1, dtype=np.int64)
        for k, (_, ns) in enumerate(elements):
            rows[k, :len(ns)] = ns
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
        surface = np.array([sid - 1 for sid, _ in elements], dtype=np.int64)
        flat_rows, flat_surface = rows.ravel()[::-1], np.repeat(surface, 4)[::-1]
        node_facet[flat_rows[flat_rows >= 0]] = flat_surface[flat_rows >= 0]
        pos3 = _facet_positions(mesh, facet, ref3, node_facet[fresh_ids])
        new_pos.append(pos3)
        new_ref.append(ref3)
        new_el.append(np.where(rows >= 0, index[np.maximum(rows, 0)], -1))
        new_facet.append(np.array([sid - 1 for sid, _ in elements], dtype=np.int64))
    pos = np.vstack([mesh.positions] + new_pos)
    ref = np.vstack([mesh.reference] + new_ref)
    made = np.vstack(new_el) if new_el else np.zeros((0, 4), dtype=np.int64)
    made_facet = np.concatenate(new_facet) if new_facet else np.zeros(0, dtype=np.int64)
    # Gmsh orients each surface its own way: turn a facet's elements to the facet's
    # orientation, then its new elements must tile it: all turned alike, and its area
    area = _signed_areas(ref[:, :2], made)
    want = np.sign(facet_area)[made_facet]
    against = np.bincount(made_facet, weights=np.sign(area) != want, minlength=n_facets)
    total = np.bincount(made_facet, minlength=n_facets)
    turn = (2 * against > total)[made_facet]
    made = _reversed(made, turn)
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
    first_of = np.full(n_facets, -1, dtype=np.int64)
    inside = np.flatnonzero(~kept)
    first_of[facet[inside][::-1]] = inside[::-1]
    plane = element_normals(mesh.positions, el[first_of])
    made_normal = element_normals(pos, made)
    off_plane = np.einsum("ij,ij->i", made_normal, plane[made_facet]) < np.cos(
        np.radians(PLANE_ANGLE_DEG))
    warped = (made[:, 3] >= 0) & (np.nan_to_num(warpage_deg(pos, made)) > PLANE_ANGLE_DEG)
    bad[made_facet[off_plane | warped]] = True
    # and be coarser: a facet Gmsh meshes with more elements than it had stays as it was
    bad |= np.bincount(made_facet, minlength=n_facets) > np.bincount(facet[~kept],
                                                                       minlength=n_facets)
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


def _signed_areas(xy, el):
    """Signed areas in a plane (shoelace over the 3 or 4 nodes)."""
    ring = np.where(el >= 0, el, el[:, :1])
    x, y = xy[ring, 0], xy[ring, 1]
    return 0.5 * np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y, axis=1)


def _reversed(el, mask):
    """Elements with the node order of the masked ones reversed."""
    el = el.copy()
    tri = mask & (el[:, 3] < 0)
    quad = mask & (el[:, 3] >= 0)
    el[tri, :3] = el[tri][:, 2::-1]
    el[quad] = el[quad][:, ::-1]
    return el
