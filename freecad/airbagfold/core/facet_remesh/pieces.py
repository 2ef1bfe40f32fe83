"""Boundary discretisation for the facet re-mesh: every chain of a sheet cut into pieces of
about the target size (ends shared by the facets on either side), a thin four-sided facet
made a strip of one row of quads (its sides as many pieces each), and every freely meshed
facet given an even count of boundary pieces, so that Gmsh's recombination can make it
all quads.
"""
from dataclasses import dataclass

import numpy as np

STRIP_WIDTH = 0.5           # a facet narrower than this x size may be meshed as a strip
STRIP_COS = np.cos(np.radians(30.0))   # a strip's sides run this close to its axis


@dataclass(frozen=True)
class ChainPieces:
    pieces: dict                # chain id -> how many pieces it is cut into
    strips: dict                # facet meshed as a strip -> its 4 corner nodes


def _strip_sides(sheet, loop, size):
    """A thin facet's loop as a strip: (side, end, side, end) runs of signed chains and the
    4 corner nodes where they meet, or None.  A strip is narrower than STRIP_WIDTH x size;
    its two sides are chains running along its principal axis, one each way, and its two
    ends the chains between them, each no longer than the size.  What the loop's nodes
    give is kept in the sheet's memo, for the passes after."""
    key = ("strip", size, tuple(tuple(sheet.signed_chain(c)) for c in loop))
    if key not in sheet.memo:
        sheet.memo[key] = _strip_runs(sheet, loop, size)
    found = sheet.memo[key]
    if found is None:
        return None
    runs, corners = found
    return [[loop[i] for i in r] for r in runs], corners


def _strip_runs(sheet, loop, size):
    """_strip_sides's runs as indices into the loop, and the corners; or None."""
    p = sheet.xy[sheet.loop_nodes(loop)]
    lengths = np.array([sheet.chain_length(c) for c in loop])
    area = abs(sheet.loop_area(loop))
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
    corners = [sheet.signed_chain(loop[r[0]])[0] for r in runs]
    return runs, corners


def chain_key(chain):
    """A chain's nodes, the same either way round: what a later pass knows it by."""
    return min(tuple(chain), tuple(chain[::-1]))


def settled_pieces(sheet, cut):
    """The pieces of every chain of a sheet by chain_key, for the passes after."""
    return {chain_key(chain): cut.pieces[c] for c, chain in enumerate(sheet.chains, start=1)}


def chain_pieces(sheet, size, free=(), settled=None):
    """The sheet's chains cut into pieces of about `size`, and the facets meshed as strips:
    a thin facet (not in `free`) whose two sides get the same count of pieces (so that its
    row of quads lines up: a transfinite surface) and whose ends have as many chains
    each, one piece per chain.  A chain in `settled` (an earlier pass's settled_pieces)
    keeps its pieces, and only the facets with a chain not in it are evened, so that a
    facet away from the last pass's failures keeps its boundary and its mesh."""
    settled = settled or {}
    pieces, fresh = {}, set()
    for c, chain in enumerate(sheet.chains, start=1):
        known = settled.get(chain_key(chain))
        if known is None:
            fresh.add(c)
        pieces[c] = known or max(1, int(round(sheet.chain_length(c) / size)))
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
    touched = {f for f, loops in sheet.surfaces.items()
               if any(abs(c) in fresh for lp in loops for c in lp)}
    _even_boundaries(sheet, pieces, locked, strips, size, touched)
    return ChainPieces(pieces, strips)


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


def _even_boundaries(sheet, pieces, fixed, strips, size, touched):
    """Give every freely meshed facet of `touched` an even number of boundary nodes, so
    that Gmsh's Blossom recombination can make it all quads: along a spanning forest of
    those facets joined by free chains, an odd facet adds or drops a piece on the chain
    to its parent (a tree's root may stay odd: one triangle)."""
    free = [f for f in sheet.surfaces if f not in strips and f in touched]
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

