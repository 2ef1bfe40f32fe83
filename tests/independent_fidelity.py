"""Fold fidelity judged on a written LS-DYNA deck against its *AIRBAG_REFERENCE_GEOMETRY,
as an analyst would, written apart from the code under test (plain Python over the deck
that independent.read_deck returns): signed edge strain, stretch and compression apart,
the share of reference fabric area strained, element area change."""
import math


def _polygon(shell_nodes):
    n1, n2, n3, n4 = shell_nodes
    return [n1, n2, n3] if n4 in (n3, 0) else [n1, n2, n3, n4]


def _area(points):
    total, p0 = 0.0, points[0]
    for a, b in zip(points[1:-1], points[2:]):
        u = [a[k] - p0[k] for k in range(3)]
        v = [b[k] - p0[k] for k in range(3)]
        c = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
        total += 0.5 * math.sqrt(sum(x * x for x in c))
    return total


def _percentile(values, q):
    """Linear-interpolation percentile (numpy's default), from scratch."""
    if not values:
        return None
    s = sorted(values)
    pos = (len(s) - 1) * q / 100.0
    lo = int(math.floor(pos))
    hi = min(lo + 1, len(s) - 1)
    return s[lo] + (s[hi] - s[lo]) * (pos - lo)


def deck_fidelity(deck):
    """Figures of a deck (nodes, shells, parts, reference): strains in percent.

    stretch_max / compression_max (most negative) and abs_p99 over all edges, and the same
    for the rim part's edges; share_over_1 / share_over_5: percent of the reference area in
    elements with an edge |strain| above 1 % / 5 %; stretched_share_over_1: with an edge
    stretched above 1 %; area_change_p99: 99th percentile of |element area change|."""
    nodes, shells, parts, reference = deck
    rim_parts = {pid for pid, title in parts.items() if title.lower() == "rim"}
    edge_strain, edge_is_rim, element_edges = {}, {}, {}
    ref_area, area_change = {}, []
    for eid, (pid, conn) in shells.items():
        poly = _polygon(conn)
        keys = []
        for a, b in zip(poly, poly[1:] + poly[:1]):
            key = (min(a, b), max(a, b))
            keys.append(key)
            if key not in edge_strain:
                ref = math.dist(reference[a], reference[b])
                edge_strain[key] = (math.dist(nodes[a], nodes[b]) - ref) / ref
                edge_is_rim[key] = False
            edge_is_rim[key] = edge_is_rim[key] or pid in rim_parts
        element_edges[eid] = keys
        r = _area([reference[n] for n in poly])
        ref_area[eid] = r
        area_change.append(abs(_area([nodes[n] for n in poly]) - r) / r)
    strains = list(edge_strain.values())
    rim = [e for key, e in edge_strain.items() if edge_is_rim[key]]
    total = sum(ref_area.values())

    def share(test):
        return 100.0 * sum(ref_area[eid] for eid, keys in element_edges.items()
                           if any(test(edge_strain[k]) for k in keys)) / total

    return {"stretch_max": 100.0 * max(strains), "compression_max": 100.0 * min(strains),
            "abs_p99": 100.0 * _percentile([abs(e) for e in strains], 99),
            "rim_stretch_max": 100.0 * max(rim) if rim else 0.0,
            "share_over_1": share(lambda e: abs(e) > 0.01),
            "share_over_5": share(lambda e: abs(e) > 0.05),
            "stretched_share_over_1": share(lambda e: e > 0.01),
            "area_change_p99": 100.0 * _percentile(area_change, 99)}
