"""Strip collapse: a strip of thin quads (a sliver column next to a conforming cut, or next
to a mesh line) removed at once, so that the quads on both sides stay quads.

A ring is a chain of element sides, each opposite the previous one in a quad: the short
sides across a strip.  Collapsing every side of a ring together (each removed node merged
into the node across the strip, on the side that stays) makes each quad of the strip
vanish, and a triangle where the ring ends vanishes too; the elements beside the strip
keep their node count.  A ring is traced while the side opposite is short; it must close
or end in triangles, else the quad where it stops would become a triangle.
"""
import numpy as np

from .topology import stable_argsort


def _sides(el, n_nodes):
    """Cyclic nodes (a triangle's first node repeated as its fourth), the next node of
    every side and the undirected key of every side (-1 for a triangle's missing
    fourth), as (m, 4) arrays."""
    c4 = np.where(el[:, 3:4] >= 0, el, np.concatenate([el[:, :3], el[:, :1]], axis=1))
    nxt = np.roll(c4, -1, axis=1)
    tri = el[:, 3] < 0
    nxt[tri, 2] = el[tri, 0]
    key = np.minimum(c4, nxt) * np.int64(n_nodes) + np.maximum(c4, nxt)
    key[tri, 3] = -1
    return c4, nxt, key


def _across(key, rows):
    """The element across every side (-1 if none) and that side's place in the element
    across, as (m, 4) arrays, found among the elements `rows` (increasing ids; elsewhere
    -1): right for every element whose neighbours are all in rows."""
    flat = key[rows].ravel()
    order = stable_argsort(flat + 1)              # -1 (no side) first
    k = flat[order]
    # each entry's place in the (m, 4) table
    place = (rows[:, None] * 4 + np.arange(4)).ravel()[order]
    across = np.full(key.size, -1, dtype=np.int64)
    across_side = np.full(key.size, -1, dtype=np.int64)
    pair = np.flatnonzero((k[1:] == k[:-1]) & (k[1:] >= 0))
    across[place[pair]] = place[pair + 1] // 4
    across[place[pair + 1]] = place[pair] // 4
    across_side[place[pair]] = place[pair + 1] % 4
    across_side[place[pair + 1]] = place[pair] % 4
    return across.reshape(key.shape), across_side.reshape(key.shape)


def strip_rings(pos, ref, el, short, is_sliver, frozen, start_side=None):
    """Rings to collapse: lists of (removed node, kept node) merges.  short: the reference
    length below which a side counts as short; is_sliver: quads whose presence makes a ring
    worth collapsing; start_side: per element, the side of a start quad to collapse (-1:
    its shortest)."""
    n = len(pos)
    c4, nxt, key = _sides(el, n)
    ref_len = np.linalg.norm(ref[nxt] - ref[c4], axis=2)
    # a ring walks from elements with a short side only: their neighbours are among the
    # elements at their nodes
    node = np.zeros(n, dtype=bool)
    node[c4[(ref_len <= short).any(axis=1)].ravel()] = True
    across, across_side = _across(key, np.flatnonzero(node[c4].any(axis=1)))
    quad = el[:, 3] >= 0
    # a side whose key its element has twice (degenerate) cannot carry a ring
    repeated = (key[:, :, None] == key[:, None, :]).sum(axis=2) != 1
    # the walk reads single entries: flat Python lists are much faster at that than
    # arrays (entry 4 e + k: side k of element e; across: 4 x the element across + its side)
    short_side = (ref_len <= short).ravel().tolist()
    across_f = np.where(across >= 0, 4 * across + across_side, -1).ravel().tolist()
    repeated = repeated.ravel().tolist()
    triangle = (~quad).tolist()
    first_short = np.argmin(ref_len, axis=1)
    used_el = [False] * len(el)
    rings = []
    for start in np.flatnonzero(is_sliver & quad).tolist():
        if used_el[start]:
            continue
        k0 = int(first_short[start])
        if start_side is not None and start_side[start] >= 0:
            k0 = int(start_side[start])
            if not short_side[4 * start + k0]:
                continue
        if not short_side[4 * start + (k0 + 2) % 4]:
            continue
        # walk both ways from the start quad's short side pair
        chain, ok = [start], True
        ends = []
        for first_side in (k0, (k0 + 2) % 4):
            e, k = start, first_side
            while True:
                there = across_f[4 * e + k]
                other = there >> 2 if there >= 0 else -1
                if other < 0 or other == start:
                    ends.append("closed" if other == start else "open")
                    break
                if triangle[other]:
                    ends.append(("triangle", other))
                    break
                side = there & 3
                if repeated[there]:
                    ok = False
                    break
                opp = (side + 2) % 4
                if not short_side[4 * other + opp] or used_el[other]:
                    ends.append("long")
                    break
                chain.append(other)
                e, k = other, opp
                if len(chain) > 4 * len(el):
                    ok = False
                    break
            if not ok or (ends and ends[-1] == "closed"):
                break
        if not ok or any(end in ("open", "long") for end in ends):
            continue
        rings.append((chain, k0))
        for e in chain:
            used_el[e] = True
    return rings, c4



def ring_merges(el, c4, chain, k0, keep_side):
    """(removed, kept) node pairs collapsing the ring: in the start quad the short sides
    are k0 and k0 + 2; keep_side 0 keeps the nodes of the long side k0 + 1 (the second
    node of side k0), 1 those of side k0 + 3."""
    start = chain[0]
    q = c4[start]
    a, b = q[k0], q[(k0 + 1) % 4]          # side k0 runs a -> b
    kept, removed = (b, a) if keep_side == 0 else (a, b)
    target = {int(removed): int(kept)}
    # sweep the chain in order (from the start quad one way, then the other): in every
    # quad the node beside a removed node along a long side is removed into the node
    # beside the kept one
    for _ in range(2):
        for e in chain:
            row = [int(x) for x in c4[e]]
            for i in range(4):
                x, y = row[i], row[(i + 1) % 4]
                u, w = row[(i + 3) % 4], row[(i + 2) % 4]     # u beside x, w beside y
                if target.get(x) == y and u not in target and w not in target and u != w:
                    target[u] = w
                elif target.get(y) == x and w not in target and u not in target and u != w:
                    target[w] = u
    return target
