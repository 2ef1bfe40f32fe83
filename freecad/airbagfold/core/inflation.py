"""The paper's inflated-volume measure: the bag inflated quasi-statically from its
reference (flat) positions by a pressure against tension-only edge springs, once with the
springs' rest lengths from the reference and once from the folded mesh. The ratio of the
two volumes says how much of its volume the folded fabric would give at inflation (the
paper: 48.1 / 48.8 L for its folder, 39 / 48.8 L for SAFE EDITOR): compressed fabric
(rest lengths shorter) holds the bag smaller, stretched fabric lets it grow.

Equilibrium minimises  sum_e k_e / 2 max(l_e - L_e, 0)^2 - p V(x)  over the node
positions x, by damped Newton steps (Levenberg-Marquardt on the sparse 3n x 3n Hessian:
springs' exact Hessians where taut, the volume's own, a damping that shrinks while
steps are accepted). Fabric is tension-only: a slack edge keeps SLACK_SHARE of the stiffness only, so that the
wrinkling modes of slack fabric do not leave the Newton steps undetermined. The start is a
pillow: each panel node moved off its panel by a height growing with its distance from the
rim, so that the springs are taut from the first step.
"""
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu
from scipy.spatial import cKDTree

from .errors import AirbagFoldError
from .geometry import enclosed_volume
from .layered_mesh import PART_BOTTOM, PART_RIM
from .topology import unique_edges


SLACK_SHARE = 0.01        # a slack edge's stiffness, of a taut one's
PILLOW = 0.5              # start: panel height off the rim per mm of distance from it (halving)


@dataclass(frozen=True)
class InflationSpec:
    pressure: float = 0.005           # MPa (5 kPa: fabric strained some 1 % on a 640 mm disc)
    membrane_stiffness: float = 90.0  # N/mm, E t of the fabric (300 MPa x 0.3 mm)
    tolerance: float = 1e-6           # converged when |residual| <= this x |pressure load|
    max_steps: int = 200
    # 10 mm demo: 46 steps flat, 200 (unconverged) folded (benchmarks/inflation_benchmark.py)


def _triangles(elements):
    tri = elements[:, :3]
    quad = elements[:, 3] >= 0
    return np.concatenate([tri, elements[quad][:, [0, 2, 3]]])


def _volume_gradient_hessian(x, tri, n):
    """dV/dx (n, 3) and the sparse Hessian of the enclosed volume (3n x 3n)."""
    a, b, c = x[tri[:, 0]], x[tri[:, 1]], x[tri[:, 2]]
    grad = np.zeros((n, 3))
    np.add.at(grad, tri[:, 0], np.cross(b, c) / 6.0)
    np.add.at(grad, tri[:, 1], np.cross(c, a) / 6.0)
    np.add.at(grad, tri[:, 2], np.cross(a, b) / 6.0)
    rows, cols, vals = [], [], []
    # V = sum a . (b x c) / 6 = eps_rst a_r b_s c_t / 6: for each cyclic pair (x_i, x_j)
    # with x_k the third, d2V / dx_i,r dx_j,s = eps_rst x_k,t / 6 (and its transpose)
    for i, j, k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        xk = x[tri[:, k]] / 6.0
        for r in range(3):
            for s in range(3):
                if r == s:
                    continue
                # [v]_x[r, s] = -eps_rst v_t: d2V/dxi_r dxj_s = eps_{r s t} x_k,t / 6
                t = 3 - r - s
                sign = 1.0 if (r, s, t) in ((0, 1, 2), (1, 2, 0), (2, 0, 1)) else -1.0
                v = sign * xk[:, t]
                rows += [3 * tri[:, i] + r, 3 * tri[:, j] + s]
                cols += [3 * tri[:, j] + s, 3 * tri[:, i] + r]
                vals += [v, v]
    hess = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(3 * n, 3 * n))
    return grad, hess


def _springs(x, a, b, rest, k):
    """Energy, gradient (n, 3) and sparse Hessian of the tension-only edge springs."""
    n = len(x)
    d = x[b] - x[a]
    length = np.linalg.norm(d, axis=1)
    u = d / np.maximum(length, 1e-300)[:, None]
    stretch = length - rest
    # tension-only, but for a slack edge's SLACK_SHARE of the stiffness: without it the
    # wrinkling modes of slack fabric have no stiffness at all and Newton's steps wander
    k = np.where(stretch > 0, k, SLACK_SHARE * k)
    energy = 0.5 * float((k * stretch ** 2).sum())
    force = k * stretch
    grad = np.zeros((n, 3))
    np.add.at(grad, b, force[:, None] * u)
    np.add.at(grad, a, -force[:, None] * u)
    # k (u u^T + (l - L) / l (I - u u^T)), the transverse part dropped where slack (it
    # would be negative: a compressed edge buckles sideways)
    ratio = np.maximum(stretch / np.maximum(length, 1e-300), 0.0)
    block = k[:, None, None] * (u[:, :, None] * u[:, None, :] * (1 - ratio)[:, None, None]
                                + ratio[:, None, None] * np.eye(3)[None])
    rows, cols, vals = [], [], []
    for p, q, sgn in ((a, a, 1.0), (b, b, 1.0), (a, b, -1.0), (b, a, -1.0)):
        r = (3 * p[:, None, None] + np.arange(3)[None, :, None]).repeat(3, axis=2)
        c = (3 * q[:, None, None] + np.arange(3)[None, None, :]).repeat(3, axis=1)
        rows.append(r.ravel())
        cols.append(c.ravel())
        vals.append(sgn * block.ravel())
    hess = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(3 * n, 3 * n))
    return energy, grad, hess


def _pillow(mesh):
    """Start: panel nodes moved apart (top up, bottom down) by a height that grows with
    their reference distance from the rim; rim nodes stay."""
    x = mesh.reference.copy()
    rim_nodes = np.unique(mesh.elements[mesh.part == PART_RIM])
    rim_nodes = rim_nodes[rim_nodes >= 0]
    if not len(rim_nodes):
        raise AirbagFoldError("the bag has no rim strip to inflate from")
    distance, _ = cKDTree(x[rim_nodes, :2]).query(x[:, :2])
    far = max(float(distance.max()), 1e-9)
    height = PILLOW * distance * (1.0 - 0.5 * distance / far)
    bottom = np.zeros(mesh.n_nodes, dtype=bool)
    el = mesh.elements[mesh.part == PART_BOTTOM]
    bottom[el[el >= 0]] = True
    middle = 0.5 * (x[:, 2].min() + x[:, 2].max())
    x[:, 2] = middle + np.where(bottom, -height, height) + (x[:, 2] - middle)
    return x


def inflate(mesh, rest_lengths, spec=InflationSpec(), start=None):
    """The bag inflated from its reference with springs of the given rest lengths (one per
    unique edge, topology.unique_edges order): (volume mm^3, relative residual, steps,
    positions). `start`: positions to start from (default the pillow)."""
    edges, _ = unique_edges(mesh.elements, mesh.n_nodes)
    a, b = edges[:, 0], edges[:, 1]
    n = mesh.n_nodes
    tri = _triangles(mesh.elements)
    # springs: E t x (the edge's share of area) / L^2, about E t for a square's sides
    k = spec.membrane_stiffness * np.ones(len(a))
    x = _pillow(mesh) if start is None else start.copy()

    def total(y):
        e, g, h = _springs(y, a, b, rest_lengths, k)
        gv, hv = _volume_gradient_hessian(y, tri, n)
        volume = enclosed_volume(y, mesh.elements)
        return e - spec.pressure * volume, g - spec.pressure * gv, h - spec.pressure * hv, gv

    energy, grad, hess, gv = total(x)
    damping = 1.0
    residual = np.inf
    for step in range(1, spec.max_steps + 1):
        load = spec.pressure * np.linalg.norm(gv)
        residual = float(np.linalg.norm(grad) / max(load, 1e-300))
        if residual <= spec.tolerance:
            return enclosed_volume(x, mesh.elements), residual, step - 1, x
        scale = hess.diagonal()
        scale = np.where(scale > 0, scale, np.abs(scale).max() * 1e-6 + 1e-12)
        while True:
            matrix = (hess + sp.diags(damping * scale)).tocsc()
            try:
                delta = splu(matrix, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                             options={"SymmetricMode": True}).solve(
                    -grad.ravel()).reshape(-1, 3)
            except RuntimeError:
                damping *= 10.0
                continue
            trial = x + delta
            t_energy, t_grad, t_hess, t_gv = total(trial)
            if t_energy < energy:
                x, energy, grad, hess, gv = trial, t_energy, t_grad, t_hess, t_gv
                damping = max(damping / 4.0, 1e-9)
                break
            damping *= 4.0
            if damping > 1e12:
                return enclosed_volume(x, mesh.elements), residual, step, x
    return enclosed_volume(x, mesh.elements), residual, spec.max_steps, x


def inflated_volume_ratio(mesh, spec=InflationSpec()):
    """The paper's measure of a folded mesh: its bag inflated with rest lengths from the
    folded mesh over the same with rest lengths from the reference. A dict: both volumes
    (litres), the ratio, each solve's relative residual and steps."""
    edges, _ = unique_edges(mesh.elements, mesh.n_nodes)
    a, b = edges[:, 0], edges[:, 1]
    reference = np.linalg.norm(mesh.reference[a] - mesh.reference[b], axis=1)
    folded = np.linalg.norm(mesh.positions[a] - mesh.positions[b], axis=1)
    v_ref, r_ref, s_ref, inflated = inflate(mesh, reference, spec)
    if np.allclose(folded, reference, rtol=1e-12, atol=0.0):     # an unfolded bag
        v_fold, r_fold, s_fold = v_ref, r_ref, s_ref
    else:
        # from the reference solve's equilibrium: the folded fabric's is near it
        v_fold, r_fold, s_fold, _ = inflate(mesh, folded, spec, start=inflated)
    return {"reference_litres": v_ref / 1e6, "folded_litres": v_fold / 1e6,
            "ratio": v_fold / v_ref, "residuals": [r_ref, r_fold], "steps": [s_ref, s_fold],
            "pressure_MPa": spec.pressure}
