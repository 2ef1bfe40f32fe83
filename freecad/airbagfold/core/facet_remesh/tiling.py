"""The check of a pass's new elements (mapping): turned to their facet's orientation (Gmsh
orients each surface its own way), quads with a bad corner split, and the facets whose
new elements do not tile them found (Gmsh can miss a boundary edge where a facet is much
thinner than the size), so that the driver keeps those as they were.
"""
from dataclasses import replace

import numpy as np

from ..geometry import element_vector_areas
from ..topology import directed_edges, flip_elements, stable_argsort
from .facets import PLANE_TOL
from .sheet import CHAIN_TOL

FLAT_CORNER_SIN = 0.02      # a quad corner this close to 180 deg splits it into triangles
GROWTH = 1.0                # a re-meshed facet may have this many times its elements, plus 2
                            # (more would mean Gmsh made it finer than the fold left it)


def checked(mesh, borders, remeshed):
    """The new elements (RemeshedFacets) turned and split, and the ids of the facets
    (FacetBorders) whose new elements are wrong: not all turned alike, not of the
    facet's area, overlapping, off its plane, with a bad corner in 3D, or finer."""
    pos, ref = remeshed.positions, remeshed.reference
    made, made_facet = _split_reflex(remeshed.elements, remeshed.facet,
                                     ref[np.where(remeshed.elements >= 0, remeshed.elements,
                                                  remeshed.elements[:, :1])][..., :2])
    made, bad = _turned(mesh, borders, ref, made, made_facet)
    bad |= _overlapping(mesh, borders, len(pos), made, made_facet)
    plane = _facet_normals(mesh, borders)
    bad |= _off_plane(mesh, borders, pos, made, made_facet, plane)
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
    before = np.bincount(borders.label[~borders.kept], minlength=borders.count)
    bad |= np.bincount(made_facet, minlength=borders.count) > GROWTH * before + 2
    return replace(remeshed, elements=made, facet=made_facet), np.flatnonzero(bad)


def _turned(mesh, borders, ref, made, made_facet):
    """The new elements turned to their facet's orientation (Gmsh orients each surface
    its own way), and per facet whether they fail to tile it: all turned alike, and its
    area."""
    n_facets = borders.count
    area = element_vector_areas(ref, made)[:, 2]
    want = np.sign(borders.signed_area)[made_facet]
    against = np.bincount(made_facet, weights=np.sign(area) != want, minlength=n_facets)
    total = np.bincount(made_facet, minlength=n_facets)
    turn = (2 * against > total)[made_facet]
    made = flip_elements(made, turn)
    area = np.where(turn, -area, area)
    wrong = np.bincount(made_facet, weights=np.sign(area) != want, minlength=n_facets)
    tiled = np.bincount(made_facet, weights=np.abs(area), minlength=n_facets)
    # straightened chains move a facet's border by up to CHAIN_TOL
    border = borders.half_edges[borders.border]
    half = mesh.reference[border[:, 1], :2] - mesh.reference[border[:, 0], :2]
    perimeter = np.bincount(borders.facet_of_half[borders.border],
                            weights=np.hypot(half[:, 0], half[:, 1]), minlength=n_facets)
    slack = CHAIN_TOL * perimeter + 1e-9 * (1 + np.abs(borders.signed_area))
    return made, (np.abs(tiled - np.abs(borders.signed_area)) > slack) | (wrong > 0)


def _overlapping(mesh, borders, n_nodes, made, made_facet):
    """Per facet, whether its new elements overlap anything: a half-edge twice in one
    direction (kept elements included)."""
    kept = borders.kept
    both = np.vstack([mesh.elements[kept], made])
    half_edges, half_owner = directed_edges(both)
    key = half_edges[:, 0] * np.int64(n_nodes) + half_edges[:, 1]
    order = stable_argsort(key)                  # by radix: runs of equal half-edges
    ordered = key[order]
    start = np.flatnonzero(np.concatenate([[True], ordered[1:] != ordered[:-1]]))
    count = np.diff(np.append(start, len(key)))
    twice = np.empty(len(key), dtype=bool)
    twice[order] = np.repeat(count > 1, count)
    owner_facet = np.concatenate([np.full(kept.sum(), -1), made_facet])[half_owner]
    out = np.zeros(borders.count, dtype=bool)
    out[owner_facet[twice & (owner_facet >= 0)]] = True
    return out


def _facet_normals(mesh, borders):
    """Per facet, its unit normal from its elements' summed vector areas (a sliver's own
    normal is noise)."""
    kept = borders.kept
    vector = element_vector_areas(mesh.positions, mesh.elements[~kept])
    plane = np.stack([np.bincount(borders.label[~kept], weights=vector[:, k],
                                  minlength=borders.count) for k in range(3)],
                     axis=1).astype(float)
    plane /= np.maximum(np.linalg.norm(plane, axis=1), 1e-300)[:, None]
    return plane


def _off_plane(mesh, borders, pos, made, made_facet, plane):
    """Per facet, whether a new element leaves its plane (a node Gmsh puts within
    CHAIN_TOL of a curved border may fall in the facet beside it)."""
    kept = borders.kept
    anchor = np.zeros((borders.count, 3))
    anchor[borders.label[~kept]] = mesh.positions[mesh.elements[~kept, 0]]
    corners = np.where(made >= 0, made, made[:, :1])
    height = np.abs(np.einsum("ijk,ik->ij", pos[corners] - anchor[made_facet][:, None],
                              plane[made_facet]))
    out = np.zeros(borders.count, dtype=bool)
    out[made_facet[height.max(axis=1) > 10 * PLANE_TOL]] = True
    return out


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
