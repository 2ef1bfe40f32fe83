"""Rolling of earlier bends that lie parallel to a new fold line, on its folded flat.

Such a bend is a U joining two layers at different heights; the new fold gives those
layers different offsets (outer layers need more fabric in the bend), here across the U.
Tying the two layers together would strain the flats between; a U rolls instead, like a
tank tread: its shape stays, the fabric runs through it by sigma = pi (rho_b - rho_a) / 2
(half the difference of the two layers' offsets), so both layers keep their own,
isometric, offsets.  Fabric within sigma of the U enters it, some of the U's fabric leaves
it; the mesh is cut along the material lines that will lie on the U's vertices.
"""
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from .layered_mesh import is_bend

PARALLEL_POINTS = 0.25        # at most this share of a parallel U's nodes are distinct (t, z)


@dataclass
class RollingBend:
    elements: np.ndarray      # element indices of the U
    nodes: np.ndarray         # node indices of the U
    t_end: float              # t of both end lines
    z_a: float                # lower end height
    z_b: float                # upper end height
    bulge: float              # +1 if the U bulges toward +t, else -1
    vertex_s: np.ndarray      # arc length of the cross-section polygon's vertices
    vertex_t: np.ndarray
    vertex_z: np.ndarray
    vertex_phi: np.ndarray    # angle of each vertex about the U's centre
    v_range: tuple
    ends: tuple = ()          # mean rho of the a and b end lines, set after rho

    def set_rho(self, v, z, rho, tol):
        """Record the mean rho of both end lines: the layers' offsets the U reconciles.
        The U rolls by one amount along its length (a varying roll twists it at the rims
        that close its ends)."""
        self.ends = tuple(float(rho[self.nodes[np.abs(z[self.nodes] - height) < tol]].mean())
                          for height in (self.z_a, self.z_b))

    def sigma(self, v):
        """Rolling along the path (a -> b): half the difference of the two offsets."""
        rho_a, rho_b = self.ends
        return np.full(np.shape(v), self.bulge * np.pi * (rho_b - rho_a) / 2.0)

    def rho_mid(self, v):
        return np.full(np.shape(v), 0.5 * sum(self.ends))

    @property
    def max_sigma(self):
        return float(abs(self.sigma(0.0)))

    @property
    def length(self):
        return float(self.vertex_s[-1])

    @property
    def z_mid(self):
        return 0.5 * (self.z_a + self.z_b)

    def path_parameter(self, t, z):
        """Arc length along a-flat (<= 0), the U (0..length) and b-flat (>= length)."""
        dt = (t - self.t_end) * self.bulge
        flat = dt <= 0
        a_side = z < self.z_mid
        phi = np.arctan2(z - self.z_mid, np.maximum(dt, 0.0))
        on_u = np.interp(phi, self.vertex_phi, self.vertex_s)
        return np.where(flat, np.where(a_side, dt, self.length - dt), on_u)

    def path_point(self, s):
        """(t, z) of the pre-fold path at arc length s (flats extended straight)."""
        t_u = np.interp(s, self.vertex_s, self.vertex_t)
        z_u = np.interp(s, self.vertex_s, self.vertex_z)
        t = np.where(s <= 0, self.t_end + self.bulge * s,
                     np.where(s >= self.length, self.t_end - self.bulge * (s - self.length), t_u))
        z = np.where(s <= 0, self.z_a, np.where(s >= self.length, self.z_b, z_u))
        return t, z


def find_rolling_bends(mesh, t, v, flat_from, tolerance):
    """Bends of earlier folds lying wholly on the folded flat (t > flat_from), parallel to
    the fold line, with a clean U cross-section."""
    el, kind, x = mesh.elements, mesh.kind, mesh.positions
    z = x[:, 2]
    safe = np.maximum(el, 0)
    valid = el >= 0
    candidate = is_bend(kind) & np.where(valid, t[safe] > flat_from, True).all(axis=1)
    if not candidate.any():
        return []
    idx = np.flatnonzero(candidate)
    ce = el[idx]
    # elements of one U share nodes: components over an element-node incidence graph
    rows = np.repeat(np.arange(len(idx)), 4)[ce.ravel() >= 0]
    cols = ce.ravel()[ce.ravel() >= 0]
    incidence = sp.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(len(idx), mesh.n_nodes))
    count, labels = connected_components(incidence @ incidence.T, directed=False)
    bends = []
    for c in range(count):
        members = idx[labels == c]
        nodes = np.unique(el[members][el[members] >= 0])
        bend = _describe(el[members], nodes, t, v, z, tolerance)
        if bend is not None:
            bend.elements = members
            bends.append(bend)
    return bends


def _describe(elements, nodes, t, v, z, tol):
    # parallel to the line: a cylinder along v, so its nodes share a few cross-section
    # points (t, z), the polygon's vertices and the odd point on a chord
    key = np.round(np.stack([t[nodes], z[nodes]], axis=1) / (100 * tol)).astype(np.int64)
    _, first = np.unique(key, axis=0, return_index=True)
    if len(first) > PARALLEL_POINTS * len(nodes) + 8:
        return None
    z_a, z_b = float(z[nodes].min()), float(z[nodes].max())
    ends_a = nodes[np.abs(z[nodes] - z_a) < tol]
    ends_b = nodes[np.abs(z[nodes] - z_b) < tol]
    t_end = float(np.mean(t[ends_a]))
    if np.ptp(t[ends_a]) > 10 * tol or np.abs(t[ends_b] - t_end).max() > 10 * tol:
        return None
    z_mid = 0.5 * (z_a + z_b)
    mid = nodes[np.abs(z[nodes] - z_mid) < 0.25 * (z_b - z_a)]
    if len(mid) == 0:
        return None
    bulge = 1.0 if np.mean(t[mid]) > t_end else -1.0
    vt, vz = t[nodes][first], z[nodes][first]
    phi = np.arctan2(vz - z_mid, (vt - t_end) * bulge)
    order = np.argsort(phi)
    vt, vz, phi = vt[order], vz[order], phi[order]
    if phi[0] > -np.pi / 2 + 1e-3 or phi[-1] < np.pi / 2 - 1e-3:
        return None                       # not a whole half turn from end to end
    seg = np.hypot(np.diff(vt), np.diff(vz))
    return RollingBend(elements=np.zeros(0, dtype=np.int64), nodes=nodes, t_end=t_end,
                       z_a=z_a, z_b=z_b, bulge=bulge,
                       vertex_s=np.concatenate([[0.0], np.cumsum(seg)]), vertex_t=vt,
                       vertex_z=vz, vertex_phi=phi,
                       v_range=(float(v[nodes].min()), float(v[nodes].max())))


def corner_vertices(bend):
    """Indices of the polygon's true corners (where the direction turns), ends included."""
    d = np.stack([np.diff(bend.vertex_t), np.diff(bend.vertex_z)], axis=1)
    d /= np.maximum(np.linalg.norm(d, axis=1), 1e-300)[:, None]
    turn = np.abs(d[1:, 0] * d[:-1, 1] - d[1:, 1] * d[:-1, 0]) > 1e-6
    return np.concatenate([[0], np.flatnonzero(turn) + 1, [len(bend.vertex_s) - 1]])


def zone_nodes(bend, t, v, z, margin, tol):
    """Nodes that ride on the bend's path: its own, and its flats' within |sigma| + margin."""
    reach = bend.max_sigma + margin
    dt = (t - bend.t_end) * bend.bulge
    in_v = (v >= bend.v_range[0] - margin) & (v <= bend.v_range[1] + margin)
    on_flat = ((np.abs(z - bend.z_a) < tol) | (np.abs(z - bend.z_b) < tol)) & \
        (dt <= tol) & (dt >= -reach)
    # on the U: between its chords' midpoints and its vertices, about its centre
    radius = np.hypot(np.maximum(dt, 0.0), z - bend.z_mid)
    vr = np.hypot((bend.vertex_t - bend.t_end) * bend.bulge, bend.vertex_z - bend.z_mid)
    mt = 0.5 * (bend.vertex_t[1:] + bend.vertex_t[:-1])
    mz = 0.5 * (bend.vertex_z[1:] + bend.vertex_z[:-1])
    mr = np.hypot((mt - bend.t_end) * bend.bulge, mz - bend.z_mid)
    on_u = (dt > tol) & (radius >= mr.min() - tol) & (radius <= vr.max() + tol)
    zone = in_v & (on_flat | on_u)
    zone[bend.nodes] = True
    return zone
