"""The paper's inflated-volume measure: the bag inflated quasi-statically from its
reference (flat) positions by a pressure against tension-only edge springs, once with the
springs' rest lengths from the reference and once from the folded mesh. The ratio of the
two volumes says how much of its volume the folded fabric would give at inflation (the
paper: 48.1 / 48.8 L for its folder, 39 / 48.8 L for SAFE EDITOR): compressed fabric
(rest lengths shorter) holds the bag smaller, stretched fabric lets it grow.

Equilibrium minimises  sum_e k_e / 2 (l_e - L_e)^2 - p V(x)  over the node positions x
(inflation_energy.py: k_e the fabric's where taut, SLACK_SHARE of it where slack), by
Newton steps with a line search on the energy. Each step solves the Newton system by
conjugate gradients on the exact Hessian, preconditioned by a factorisation of the Hessian
made positive definite (the springs' blocks positive across slack edges, a diagonal shift
grown until every pivot is positive); the factorisation is kept while it lets the
conjugate gradients converge in a few iterations, so most steps near equilibrium factor
nothing. A direction of negative curvature (fabric about to wrinkle) ends the conjugate
gradients early with a descent direction. The start is a pillow: each panel node moved
off its panel by a height growing with its distance from the rim, so that the springs are
taut from the first step.
"""
import time
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from .errors import AirbagFoldError
from .inflation_energy import InflationEnergy, PositiveFactor, truncated_cg
from .layered_mesh import PART_BOTTOM, PART_RIM
from .topology import unique_edges


PILLOW = 0.5              # start: panel height off the rim per mm of distance from it (halving)
CG_ITERATIONS = 30        # at most, per Newton step
REFACTOR_AFTER = 10       # conjugate-gradient iterations past which the next step factors anew
ARMIJO = 1e-4             # the share of the slope a step's energy must fall by
ROUNDOFF = 1e-12          # relative: energy changes below it are rounding, not a rise
FIRST_SHIFT = 1e-3        # a solve's first factorisation: its Hessian is seldom positive definite
PROGRESS_EVERY = 5        # Newton steps between progress messages


@dataclass(frozen=True)
class InflationSpec:
    # MPa: 22.5 kPa inflates the flat 640 mm disc (10 mm mesh) to the paper's 48.8 L
    pressure: float = 0.0225
    membrane_stiffness: float = 90.0  # N/mm, E t of the fabric (300 MPa x 0.3 mm)
    tolerance: float = 1e-6           # converged when |residual| <= this x |pressure load|
    max_steps: int = 200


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


def _relative_residual(grad, volume_grad, pressure):
    """|dE/dx| over |the pressure load p dV/dx|."""
    return float(np.linalg.norm(grad) / max(pressure * np.linalg.norm(volume_grad), 1e-300))


def _step_length(bag, x, delta, energy, slope):
    """The first of 1, 1/2, 1/4, ... along which the energy falls by ARMIJO of the slope or,
    near equilibrium where the energy no longer resolves the step, does not rise beyond
    rounding; None below 1e-8."""
    noise = ROUNDOFF * abs(energy)
    t = 1.0
    while t >= 1e-8:
        if bag.energy(x + t * delta) <= energy + ARMIJO * t * slope + noise:
            return t
        t *= 0.5
    return None


def _silent(message):
    pass


def inflate(mesh, rest_lengths, spec=InflationSpec(), start=None, progress=_silent):
    """The bag inflated from its reference with springs of the given rest lengths (one per
    unique edge, topology.unique_edges order): (volume mm^3, relative residual, Newton
    steps, positions). `start`: positions to start from (default the pillow); `progress`
    gets a line every PROGRESS_EVERY Newton steps."""
    edges, _ = unique_edges(mesh.elements, mesh.n_nodes)
    bag = InflationEnergy(mesh.elements, mesh.n_nodes, edges, rest_lengths,
                          spec.membrane_stiffness, spec.pressure)
    x = _pillow(mesh) if start is None else start.copy()
    energy, grad, volume_grad, hessian, positive = bag.derivatives(x)
    factor, relative_shift = None, FIRST_SHIFT
    for step in range(spec.max_steps + 1):
        residual = _relative_residual(grad, volume_grad, spec.pressure)
        if residual <= spec.tolerance or step == spec.max_steps:
            break
        if step and step % PROGRESS_EVERY == 0:
            progress(f"Newton step {step}, residual {residual:.2g} "
                     f"(converged at {spec.tolerance:g}), volume {bag.volume(x) / 1e6:.4f} L")
        if factor is None:
            factor = PositiveFactor(lambda shift: bag.hessian(positive, shift),
                                    bag.diagonal_scale(positive), relative_shift)
            relative_shift = factor.relative_shift / 10.0
        # inexact Newton: the linear residual asked for shrinks with the nonlinear one
        delta, iterations, converged = truncated_cg(
            bag.hessian(hessian, factor.shift), -bag.to_pattern_order(grad), factor.solve,
            min(0.1, np.sqrt(residual)), CG_ITERATIONS)
        if iterations > REFACTOR_AFTER or not converged:
            factor = None
        delta = bag.from_pattern_order(delta)
        t = _step_length(bag, x, delta, energy, float(np.vdot(grad, delta)))
        if t is None:                          # no descent left along the direction
            break
        x = x + t * delta
        energy, grad, volume_grad, hessian, positive = bag.derivatives(x)
    return bag.volume(x), residual, step, x


def inflated_volume_ratio(mesh, spec=InflationSpec(), progress=_silent):
    """The paper's measure of a folded mesh: its bag inflated with rest lengths from the
    folded mesh over the same with rest lengths from the reference. A dict: both volumes
    (litres), the ratio, each solve's relative residual and steps, the seconds taken.
    `progress` gets a line as each solve starts and every few Newton steps."""
    started = time.perf_counter()
    edges, _ = unique_edges(mesh.elements, mesh.n_nodes)
    a, b = edges[:, 0], edges[:, 1]
    reference = np.linalg.norm(mesh.reference[a] - mesh.reference[b], axis=1)
    folded = np.linalg.norm(mesh.positions[a] - mesh.positions[b], axis=1)
    progress(f"inflating the bag ({mesh.n_elements} elements) with rest lengths from the "
             "reference")
    v_ref, r_ref, s_ref, inflated = inflate(mesh, reference, spec, progress=progress)
    if np.allclose(folded, reference, rtol=1e-12, atol=0.0):     # an unfolded bag
        v_fold, r_fold, s_fold = v_ref, r_ref, s_ref
    else:
        # from the reference solve's equilibrium: the folded fabric's is near it
        progress("inflating the bag with rest lengths from the folded mesh")
        v_fold, r_fold, s_fold, _ = inflate(mesh, folded, spec, start=inflated,
                                            progress=progress)
    return {"reference_litres": v_ref / 1e6, "folded_litres": v_fold / 1e6,
            "ratio": v_fold / v_ref, "residuals": [r_ref, r_fold], "steps": [s_ref, s_fold],
            "converged": max(r_ref, r_fold) <= spec.tolerance, "tolerance": spec.tolerance,
            "pressure_MPa": spec.pressure, "seconds": time.perf_counter() - started}
