"""Finding the planar facets, the facet re-mesh's first step: a fold moves flat fabric
rigidly and bends it along chords, so its result is a set of planar facets (connected
elements of one part and kind in one plane, a transient patch counted with the fabric it
lies in: flat layers, chord rows of bends, in-plane patches) joined along straight creases.
"""
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ..errors import AirbagFoldError
from ..geometry import element_normals, element_vector_areas
from ..layered_mesh import KIND_RIM, kind_family
from ..topology import directed_edges, edge_incidence, stable_argsort

FACET_ANGLE_DEG = 1e-3      # elements joined across an edge this flat are one facet
PLANE_TOL = 1e-4            # mm, a facet's nodes lie this close to its plane
SHORT_RINGS = 1             # rings of nodes around a short element re-meshed with it
STRAINED_RINGS = 2          # and kept around a strained one (three keep the demo's
                            # strained shares at 10 mm but make 1.23 x its flat count)
LARGEST_SURFACE = 4000      # elements; Gmsh's Blossom took 14.8 s for one of 21,000


def twin_half_edges(elements, n_nodes):
    """Half-edges (node pairs in element order) and their elements, and the two half-edges
    h1[i], h2[i] of each edge that two elements share."""
    pairs, owner = directed_edges(elements)
    a, _, _, inverse = edge_incidence(elements, n_nodes)
    count = np.bincount(inverse, minlength=len(a))
    if count.max(initial=0) > 2:
        raise AirbagFoldError("the mesh to re-mesh has edges shared by more than two elements")
    order = stable_argsort(inverse)
    first = np.zeros(len(a) + 1, dtype=np.int64)
    np.cumsum(count, out=first[1:])
    two = first[np.flatnonzero(count == 2)]
    return pairs, owner, order[two], order[two + 1]


def planar_facets(mesh, twins=None):
    """Facet id per element (-1: not in a planar facet of two or more elements); `twins`:
    the mesh's twin_half_edges, if known."""
    el = mesh.elements
    _, owner, h1, h2 = twins or twin_half_edges(el, mesh.n_nodes)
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


def ringed(mesh, mask, rings):
    """The elements within `rings` rings of nodes of the `mask` ones."""
    corners = np.where(mesh.elements >= 0, mesh.elements, mesh.elements[:, :1])
    for _ in range(rings):
        node = np.zeros(mesh.n_nodes, dtype=bool)
        node[corners[mask].ravel()] = True
        mask = node[corners].any(axis=1)
    return mask


def refined_regions(mesh, facet, short, strained, size, twins=None):
    """Facet ids per element (-1: kept) of the refined regions: the elements of refined
    planar facets (`facet`, holding a `short` element) within SHORT_RINGS of a short one
    or beyond STRAINED_RINGS of a `strained` one (its strain over the fidelity share's
    least level), each connected piece of a facet's of two or more elements a facet of
    its own.  Strained fabric away from the refinement keeps its mesh: elements of the
    target size made across it would carry its strain over more fabric.  So does a piece
    that would have more than LARGEST_SURFACE elements of `size` mm, away from the short
    ones: Blossom's time grows much faster than a surface's elements.  `twins`: the
    mesh's twin_half_edges, if known."""
    refined = np.zeros(max(int(facet.max()), 0) + 1, dtype=bool)
    refined[facet[short & (facet >= 0)]] = True
    in_refined = (facet >= 0) & refined[np.maximum(facet, 0)]
    near = ringed(mesh, short & (facet >= 0), SHORT_RINGS)
    wanted = in_refined & (near | ~ringed(mesh, strained, STRAINED_RINGS))
    label = _pieces(mesh, np.where(wanted, facet, -1), twins)
    if not (label >= 0).any():
        return label
    area = np.abs(element_vector_areas(mesh.reference, mesh.elements)[:, 2])
    expected = np.bincount(label[label >= 0], weights=area[label >= 0]) / size ** 2
    large = (label >= 0) & (expected[np.maximum(label, 0)] > LARGEST_SURFACE)
    if large.any():
        label = _pieces(mesh, np.where(wanted & (near | ~large), facet, -1), twins)
    return label


def _pieces(mesh, label, twins=None):
    """The connected pieces (across shared sides) of the elements of each label, those of
    two or more elements numbered from 0, -1 elsewhere."""
    el = mesh.elements
    _, owner, h1, h2 = twins or twin_half_edges(el, mesh.n_nodes)
    e1, e2 = owner[h1], owner[h2]
    join = (label[e1] == label[e2]) & (label[e1] >= 0)
    m = len(el)
    graph = coo_matrix((np.ones(join.sum()), (e1[join], e2[join])), shape=(m, m))
    _, piece = connected_components(graph, directed=False)
    count = np.bincount(piece, minlength=m)
    member = (label >= 0) & (count[piece] >= 2)
    out = np.full(m, -1, dtype=np.int64)
    out[member] = np.unique(piece[member], return_inverse=True)[1]
    return out


@dataclass(frozen=True)
class FacetBorders:
    """The facets one pass of the re-mesh meshes anew, and their borders as half-edges."""
    label: np.ndarray           # per element, its facet (-1: kept as it is)
    count: int                  # facets
    kept: np.ndarray            # per element, True outside every facet
    half_edges: np.ndarray      # (h, 2) node pairs in element order
    half_owner: np.ndarray      # per half-edge, its element
    facet_of_half: np.ndarray   # per half-edge, its element's facet
    across: np.ndarray          # per half-edge, the facet on its other side (-2: none)
    border: np.ndarray          # per half-edge, True on a facet's border
    signed_area: np.ndarray     # per facet, its reference area, with the sign its
                                # elements have in the reference plane


def facet_borders(mesh, facet, twins=None):
    """The FacetBorders of facet ids per element (-1: kept); `twins`: the mesh's
    twin_half_edges, if known (every pass of a re-mesh has the same)."""
    el = mesh.elements
    n_facets = int(facet.max() + 1)
    kept = facet < 0
    pairs, owner, h1, h2 = twins or twin_half_edges(el, mesh.n_nodes)
    other = np.full(len(pairs), -2, dtype=np.int64)
    other[h1], other[h2] = facet[owner[h2]], facet[owner[h1]]
    mine = facet[owner]
    boundary = (mine >= 0) & (other != mine)
    signed = element_vector_areas(mesh.reference, el)[:, 2]
    facet_area = np.bincount(facet[~kept], weights=signed[~kept], minlength=n_facets)
    return FacetBorders(facet, n_facets, kept, pairs, owner, mine, other, boundary, facet_area)
