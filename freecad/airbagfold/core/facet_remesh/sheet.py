"""One panel's facet boundaries as a planar straight-line graph in its reference plane
(Sheet): chains of nodes from corner to corner, shared by the facets on either side, and
each facet's loops of them; the facet re-mesh cuts the chains into pieces (pieces) and
writes them as Gmsh curves (geo).  A chain that curves in the reference is re-cut
straight to CHAIN_TOL.
"""
from functools import cached_property

import numpy as np

CHAIN_TOL = 0.02            # mm, a boundary chain is re-cut straight where it is this straight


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


class Sheet:
    """One panel's facets as a planar straight-line graph in its reference plane: chains
    (node id runs from corner to corner along facet boundaries) and, per facet, its loops
    as lists of signed chains."""

    def __init__(self, xy, fixed, half_edges, facet_of_half_edge, outer, memo=None):
        self.xy = xy
        self.outer = outer            # undirected edges with no facet on their far side
        self.chains = []              # node id sequences, corner to corner
        self.surfaces = {}            # facet -> list of loops, each a list of signed chains
        # what depends on a chain's nodes alone, kept across the passes of a re-mesh
        # (xy is the same): its straight cuts, its points for a count of pieces
        self.memo = {} if memo is None else memo
        self._areas = {}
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
            cuts = self.memo.get(("cuts", tuple(chain)))
            if cuts is None:
                cuts = self.memo[("cuts", tuple(chain))] = _straight_pieces(self.xy, chain)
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

    @cached_property
    def _chain_lengths(self):
        """Every chain's length, at once (the re-mesh asks for them chain by chain)."""
        nodes = np.concatenate(self.chains) if self.chains else np.zeros(0, dtype=np.int64)
        count = np.array([len(c) for c in self.chains], dtype=np.int64)
        step = np.hypot(*np.diff(self.xy[nodes], axis=0).T)
        start = np.cumsum(count) - count
        step = np.concatenate([step, [0.0]])
        step[np.cumsum(count)[:-1] - 1] = 0.0          # no step from one chain to the next
        return np.add.reduceat(step, start) if len(start) else step[:0]

    def chain_length(self, cid):
        return float(self._chain_lengths[abs(cid) - 1])

    def chain_points(self, cid, pieces):
        """`pieces + 1` points at equal arc length along a chain (its ends included), on its
        edges."""
        chain = self.chains[abs(cid) - 1]
        if pieces == 1:
            return self.xy[[chain[0], chain[-1]]]
        key = ("points", tuple(chain), pieces)
        known = self.memo.get(key)
        if known is None:
            known = self.memo[key] = self._chain_points(chain, pieces)
        return known

    def _chain_points(self, chain, pieces):
        p = self.xy[chain]
        run = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
        at = np.linspace(0.0, run[-1], pieces + 1)
        k = np.clip(np.searchsorted(run, at, side="right") - 1, 0, len(p) - 2)
        t = ((at - run[k]) / np.maximum(run[k + 1] - run[k], 1e-300))[:, None]
        return p[k] * (1 - t) + p[k + 1] * t

    def signed_chain(self, cid):
        """The nodes of chain |cid|, in the direction its sign says."""
        chain = self.chains[abs(cid) - 1]
        return chain if cid > 0 else chain[::-1]

    def loop_nodes(self, loop):
        """The nodes around a loop of signed chains, each once."""
        return [n for c in loop for n in self.signed_chain(c)[:-1]]

    def loop_area(self, loop):
        """A loop's signed area in the reference plane (positive anticlockwise)."""
        key = tuple(loop)
        if key not in self._areas:
            p = self.xy[self.loop_nodes(loop)]
            self._areas[key] = 0.5 * float(np.sum(p[:, 0] * np.roll(p[:, 1], -1)
                                                  - np.roll(p[:, 0], -1) * p[:, 1]))
        return self._areas[key]
