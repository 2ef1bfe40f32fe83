"""Checks written apart from the code under test: an LS-DYNA deck read through dynakw (a
published keyword parser), and closedness, orientation and area computed from scratch."""
import math
from collections import Counter

import numpy as np


def read_deck(path):
    """Nodes {id: xyz}, shells {id: (pid, [n1..n4])}, parts {pid: title}, reference {id: xyz}."""
    from dynakw import DynaKeywordReader, KeywordType
    nodes, shells, parts = {}, {}, {}
    with DynaKeywordReader(path) as deck:
        for kw in deck.find_keywords(KeywordType.NODE):
            c = kw.cards["Card 1"]
            for nid, x, y, z in zip(c["NID"], c["X"], c["Y"], c["Z"]):
                nodes[int(nid)] = (float(x), float(y), float(z))
        for kw in deck.find_keywords(KeywordType.ELEMENT_SHELL):
            c = kw.cards["Card 1"]
            for row in zip(c["EID"], c["PID"], c["N1"], c["N2"], c["N3"], c["N4"]):
                shells[int(row[0])] = (int(row[1]), [int(v) for v in row[2:]])
        for kw in deck.find_keywords(KeywordType.PART):
            heading = kw.cards["Card 1"]
            for pid, title in zip(heading["PID"], heading["HEADING"]):
                parts[int(pid)] = str(title).strip()
    reference = _raw_reference_geometry(path)
    return nodes, shells, parts, reference


def _raw_reference_geometry(path):
    """*AIRBAG_REFERENCE_GEOMETRY cards (I8, 3E16), which dynakw keeps as raw text."""
    ref, inside = {}, False
    with open(path) as handle:
        for line in handle:
            if line.startswith("*"):
                inside = line.strip().upper() == "*AIRBAG_REFERENCE_GEOMETRY"
                continue
            if inside and not line.startswith("$") and line.strip():
                ref[int(line[0:8])] = tuple(float(line[8 + 16 * k:24 + 16 * k]) for k in range(3))
    return ref


def polygon_of(shell_nodes):
    """Node ids of a shell, a repeated n3 == n4 meaning a triangle."""
    n1, n2, n3, n4 = shell_nodes
    return [n1, n2, n3] if n4 == n3 or n4 == 0 else [n1, n2, n3, n4]


def edge_counts(polygons):
    """How many polygons use each edge, (undirected Counter, directed Counter)."""
    undirected, directed = Counter(), Counter()
    for poly in polygons:
        for a, b in zip(poly, poly[1:] + poly[:1]):
            undirected[frozenset((a, b))] += 1
            directed[(a, b)] += 1
    return undirected, directed


def edge_check(polygons):
    """(open or over-shared edge count, same-direction edge count) of a polygon soup."""
    undirected, directed = edge_counts(polygons)
    bad = sum(1 for count in undirected.values() if count != 2)
    flipped = sum(1 for count in directed.values() if count > 1)
    return bad, flipped


def polygon_area(points):
    """Area of a (possibly non-planar) polygon as a fan of triangles."""
    total = 0.0
    p0 = np.asarray(points[0])
    for a, b in zip(points[1:-1], points[2:]):
        total += 0.5 * np.linalg.norm(np.cross(np.asarray(a) - p0, np.asarray(b) - p0))
    return total


def signed_volume(nodes, polygons):
    vol = 0.0
    for poly in polygons:
        p0 = np.asarray(nodes[poly[0]])
        for a, b in zip(poly[1:-1], poly[2:]):
            vol += np.dot(p0, np.cross(nodes[a], nodes[b])) / 6.0
    return vol


def characteristic_length(points):
    sides = [math.dist(a, b) for a, b in zip(points, points[1:] + points[:1])]
    return polygon_area(points) / max(sides)


def open_loops(polygons):
    """The open boundary of a polygon soup as loops: a list of node-id sets, each the
    nodes of a chain of edges used by one polygon only (joined where they share a node)."""
    undirected, _ = edge_counts(polygons)
    neighbours = {}
    for edge, count in undirected.items():
        if count == 1:
            a, b = tuple(edge)
            neighbours.setdefault(a, set()).add(b)
            neighbours.setdefault(b, set()).add(a)
    loops, seen = [], set()
    for start in neighbours:
        if start in seen:
            continue
        loop, todo = set(), [start]
        while todo:
            node = todo.pop()
            if node not in loop:
                loop.add(node)
                todo.extend(neighbours[node] - loop)
        seen |= loop
        loops.append(loop)
    return loops


def over_shared_edges(polygons):
    """Edges used by more than two polygons, and edges two polygons run the same way."""
    undirected, directed = edge_counts(polygons)
    return (sum(1 for count in undirected.values() if count > 2),
            sum(1 for count in directed.values() if count > 1))
