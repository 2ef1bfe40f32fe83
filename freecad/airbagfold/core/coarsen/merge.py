"""Merges, the coarsening's main operation: a node a goes into a neighbour b of one of its
elements (an edge or a quad diagonal), every element of a taking b instead; elements
holding both shrink (a triangle or a quad split along a-b vanishes, a quad with a-b as a
side becomes a triangle).  Kept nodes keep position and reference.  Merges are worked in
passes of independent sets, all candidates of a pass tested at once (check_merges).
"""
from dataclasses import dataclass
from functools import partial

import numpy as np

from ..fidelity import SHARE_LEVELS
from ..layered_mesh import is_bend
from .elements import (NodeStars, bad_elements, corner_nodes, cyclic_nodes, shrink_rows,
                       touching)
from .features import feature_lines
from .metrics import element_metrics, length_and_aspect, per_candidate
from .surface import HeldPoints, held_points, nearness, renumbered
from .spec import (BEND_ASPECT, CANDIDATE_FACTOR, MAX_ASPECT, MAX_SIDE_FACTOR, MAX_WARPAGE,
                   METRIC_RTOL, MIN_JACOBIAN, NORMAL_COS, RESCUE_GAIN, RESCUE_JACOBIAN,
                   SLIVER_FACTOR, SPECK_CHEAPER, SPECK_FACTOR, SPECK_NORMAL_COS, SPECK_STRAIN,
                   SPECK_WARPAGE, STRONG_GAIN, STRONG_JACOBIAN, STRONG_WARPAGE)

MAX_PASSES = 60
TAIL_FRACTION = 0.002          # a round of merges before relocation ends at this few changes
UNDO_ROUNDS = 4                # undoing merges that break the edges, before a pass gives up


@dataclass(frozen=True)
class MergeTrial:
    """Candidate merges tried on their stars, a row per element of each candidate's star."""
    tests: dict                 # test name -> which candidates pass it
    candidate: np.ndarray       # per row, its candidate
    star_element: np.ndarray    # per row, the element it changes
    star_nodes: np.ndarray      # per row, (k, 4) that element's nodes, cyclic
    new_elements: np.ndarray    # per row, the element the merge makes of it
    alive: np.ndarray           # per row, False where the element vanishes
    held: HeldPoints            # the input nodes the new elements must stay near
    held_row: np.ndarray        # per held node, the row whose new element is nearest


def merge_passes(work, spec, frozen, dirty, settle, whole=None):
    """Merge passes until none merges, or (settle False) until a pass changes fewer than
    TAIL_FRACTION of the nodes; a candidate is tested again only when its neighbourhood
    changed (the nodes of the changed stars and the ring around them).  `whole`: whether
    the mesh is closed and consistently oriented (None: find out).  Returns the merged
    mesh, passes made and the nodes still to test."""
    tail = max(20, TAIL_FRACTION * work.n_nodes)
    # a pass keeps a whole mesh whole, so it need only judge the edges it changed
    if whole is None:
        whole = not bad_elements(work.elements, work.n_nodes).any()
    for passes in range(1, MAX_PASSES + 1):
        work, touched = merge_pass(work, spec, frozen | ~dirty, whole)
        if not touched.any():
            return work, passes, touched
        ring = touching(work.elements, touched)
        dirty = np.zeros(work.n_nodes, dtype=bool)
        dirty[corner_nodes(work.elements[ring]).ravel()] = True
        if not settle and touched.sum() < tail:
            break
    return work, passes, dirty


def merge_pass(work, spec, skip, whole=False):
    """One pass of independent merges of the nodes not in skip; returns the merged mesh
    and the nodes whose neighbourhood changed.  `whole`: the mesh is closed and
    consistently oriented (bad_elements finds nothing)."""
    el, n_nodes = work.elements, work.n_nodes
    none = np.zeros(n_nodes, dtype=bool)
    cand = _candidates(work, spec, skip)
    if not len(cand):
        return work, none
    # the candidates' stars and feature lines from the elements at their nodes alone:
    # whole for those nodes, and a pass's few candidates need no more of a large mesh
    at = np.zeros(n_nodes, dtype=bool)
    at[cand.ravel()] = True
    near = touching(el, at)
    trial = check_merges(work, cand, NodeStars.of(el, n_nodes, near),
                         feature_lines(el[near], work.groups()[near], n_nodes), spec)
    ok = np.logical_and.reduce(list(trial.tests.values()))
    ci, nodes_of_star = trial.candidate, trial.star_nodes
    win = _independent(ok, ci, nodes_of_star, n_nodes)
    for _ in range(UNDO_ROUNDS):
        if not len(win):
            return work, none
        chosen = np.zeros(len(cand), dtype=bool)
        chosen[win] = True
        rows = chosen[ci]
        out = el.copy()
        keep = np.ones(len(el), dtype=bool)
        changed = trial.star_element[rows]
        keep[changed[~trial.alive[rows]]] = False
        out[changed[trial.alive[rows]]] = trial.new_elements[rows & trial.alive]
        out = out[keep]
        # the winners' new elements hold the input nodes near them
        holder = work.holder.copy()
        held = chosen[trial.held.candidate] & (trial.held_row >= 0)
        holder[trial.held.node[held]] = trial.star_element[trial.held_row[held]]
        holder = renumbered(holder, keep)
        touched = np.zeros(n_nodes, dtype=bool)
        touched[nodes_of_star[rows].ravel()] = True
        bad = bad_elements(out, n_nodes, near=touched if whole else None)
        if not bad.any():
            return (work.with_elements(out, work.part[keep], work.kind[keep], holder),
                    touched)
        bad_nodes = np.zeros(n_nodes, dtype=bool)
        corners = out[bad]
        bad_nodes[corners[corners >= 0]] = True
        star_bad = np.zeros(len(cand), dtype=bool)
        np.logical_or.at(star_bad, ci, bad_nodes[nodes_of_star].any(axis=1))
        win = win[~star_bad[win]]
    return work, none


def _candidates(work, spec, frozen):
    """(a, b) merge candidates along the sides and quad diagonals of the elements that
    need it (shorter than half the target or of poor aspect ratio), shortest first."""
    pos, ref, el = work.positions, work.reference, work.elements
    el = el[touching(el, ~frozen)]                       # only where a node may merge
    length, aspect = length_and_aspect(pos, el)
    needy = (length < 0.5 * spec.target_size) | (aspect > MAX_ASPECT)
    el = el[needy]
    tri = el[:, 3] < 0
    c4 = cyclic_nodes(el)
    pairs = [c4[:, [k, (k + 1) % 4]] for k in range(4)]
    quads = np.flatnonzero(~tri)
    pairs += [el[quads][:, [0, 2]], el[quads][:, [1, 3]]]
    ab = np.concatenate(pairs)
    ab = ab[ab[:, 0] != ab[:, 1]]
    ab = np.concatenate([ab, ab[:, ::-1]])
    length = np.linalg.norm(ref[ab[:, 0]] - ref[ab[:, 1]], axis=1)
    keep = (length < CANDIDATE_FACTOR * spec.target_size) & ~frozen[ab[:, 0]]
    ab, length = ab[keep], length[keep]
    key = ab[:, 0] * np.int64(work.n_nodes) + ab[:, 1]
    _, first = np.unique(key, return_index=True)
    ab, length = ab[first], length[first]
    return ab[np.argsort(length, kind="stable")]


def check_merges(work, cand, stars, lines, spec):
    """Which candidate merges (a, b) pass the metric, geometry, shape and feature tests,
    and the star of each (for the independent-set choice and for applying the winners).

    A merge is accepted only if its new elements
    - keep the fabric metric: the star's area error against its reference area changes
      by at most METRIC_RTOL of the star's reference area and no side strain grows
      (merges inside a flat layer and along a bend's chord lines change nothing, since a
      fold maps both isometrically; merges across chord lines would shorten the chord by
      1 - cos of half the chord angle, 7.6 % at 4 rows per half turn, so bend rows are
      kept);
    - stay within the geometric tolerance of the input nodes (the removed node and the
      input nodes its star holds, surface.py), keep their normals, turn no more than
      180 / bend_rows degrees against each other where they meet at the kept node, and
      keep or improve the star's worst shape (characteristic length; aspect ratio,
      warpage and scaled Jacobian unless within good limits) with sides no longer than
      MAX_SIDE_FACTOR x the target; in a bend, a merge along a chord line (every new
      element in the plane of the one it came from) may make elements up to BEND_ASPECT
      long, since a row 1.5-3 mm wide is meant to be long along the line, and a merge
      that raises a sliver star's least length by a quarter may trade aspect ratio (up to
      BEND_ASPECT) and scaled Jacobian (down to RESCUE_JACOBIAN) for it, and one that
      raises it STRONG_GAIN times (a speck that would set the time step) any aspect
      ratio, a Jacobian down to STRONG_JACOBIAN, warpage up to STRONG_WARPAGE and an area
      change of the tolerance squared; a star holding a speck (an element shorter than
      SPECK_FACTOR x the target) takes those where its least length grows by a quarter
      or the mass that mass scaling would add over it falls SPECK_CHEAPER times, with
      more area change, strain, turn and warpage (see the code);
    - keep feature lines (features.FeatureLines.allow)."""
    pos, ref, el = work.positions, work.reference, work.elements
    a, b = cand[:, 0], cand[:, 1]
    ci, e = stars.rows(a, np.arange(len(cand)))
    old = cyclic_nodes(el[e])
    new4 = np.where(old == a[ci][:, None], b[ci][:, None], old)
    new_el, alive = shrink_rows(new4)
    per = partial(per_candidate, n_candidates=len(cand))
    tests = {"feature": lines.allow(a, b)}

    live = np.flatnonzero(alive)
    ne, nci = new_el[live], ci[live]
    m_new = element_metrics(pos, ref, ne)
    star_el, star_of = np.unique(e, return_inverse=True)     # the old stars' elements once
    m_old = element_metrics(pos, ref, el[star_el]).take(star_of)

    err_old = per(m_old.area_error, ci, np.add, 0.0)
    err_new = per(m_new.area_error, nci, np.add, 0.0)
    ref_old = per(m_old.ref_area, ci, np.add, 0.0)
    # shape: the star's worst element does not get worse, no side beyond the limit
    cl_new = per(m_new.length, nci, np.minimum, np.inf)
    cl_old = per(m_old.length, ci, np.minimum, np.inf)
    # a merge that multiplies a sliver star's least length (a speck a few hundredths of a
    # millimetre across, which would set the time step) may change the area by what a
    # surface within the tolerance can, and leave any shape short of an inverted corner
    strong = (cl_old < SLIVER_FACTOR * spec.target_size) & (cl_new >= STRONG_GAIN * cl_old)
    # a star holding a speck (where a fold crosses an earlier bend: curved, strained
    # fabric that no metric-keeping merge clears) may, where a merge raises its least
    # length by a quarter, take the strong merge's shapes, a surface within the
    # tolerance (tolerance x the new star's longest side of area), SPECK_STRAIN more
    # strain where strained already, normals turned up to SPECK_NORMAL_COS and quads
    # warped up to SPECK_WARPAGE; so may one that makes what mass scaling to a sliver's
    # time step adds over the star SPECK_CHEAPER times less (a star holding two specks,
    # or a long needle: its mass, not its least length, is what the solver pays for)
    # with its least length falling by no more than half
    has_speck = cl_old < SPECK_FACTOR * spec.target_size
    sliver = SLIVER_FACTOR * spec.target_size
    cheaper = (has_speck & (cl_new >= 0.5 * cl_old)
               & (SPECK_CHEAPER * per(scaling_mass(m_new, sliver), nci, np.add, 0.0)
                  <= per(scaling_mass(m_old, sliver), ci, np.add, 0.0)))
    speck = (has_speck & (cl_new >= RESCUE_GAIN * cl_old)) | cheaper
    strong |= speck
    longest = per(m_new.ref_side, nci, np.maximum, 0.0)
    tests["area"] = np.abs(err_new - err_old) <= np.where(
        speck, np.maximum(METRIC_RTOL * ref_old, spec.tolerance * longest),
        np.where(strong, np.maximum(METRIC_RTOL * ref_old, spec.tolerance ** 2),
                 METRIC_RTOL * ref_old)) + 1e-12
    # (more strain only where the star is strained past the fidelity share's least level
    # already, so that the shares of strained fabric do not grow)
    worst_old = per(m_old.worst_strain, ci, np.maximum, 0.0)
    strained = worst_old >= 0.01 * SHARE_LEVELS[0]
    tests["strain"] = (per(m_new.worst_strain, nci, np.maximum, 0.0)
                       <= worst_old + METRIC_RTOL + np.where(speck & strained, SPECK_STRAIN, 0.0))
    tests["length"] = (cl_new >= cl_old * (1 - 1e-9)) | cheaper
    # a merge that eases a sliver (the star's least length grows by a quarter) may trade
    # some shape for it: the time step is what a sliver costs
    rescue = (cl_old < SLIVER_FACTOR * spec.target_size) & (cl_new >= RESCUE_GAIN * cl_old)
    # a bend's elements are long along its rows by nature: where the whole star is bend
    # and every new element stays in the plane of the element it came from (the merge
    # runs along a chord line), they may grow up to BEND_ASPECT; so may a sliver's rescue
    turn_all = np.minimum(np.einsum("ij,ij->i", m_new.normal, m_old.normal[live]),
                          np.einsum("ij,ij->i", m_new.ref_normal, m_old.ref_normal[live]))
    on_chord = ((per(turn_all, nci, np.minimum, 1.0) >= 1 - 1e-9)
                & (per(~is_bend(work.kind)[e], ci, np.maximum, 0.0) == 0))
    limit = np.where(strong, np.inf, np.where(on_chord | rescue, BEND_ASPECT, MAX_ASPECT))
    tests["aspect"] = (per(m_new.aspect, nci, np.maximum, 0.0)
                       <= np.maximum(per(m_old.aspect, ci, np.maximum, 0.0), limit))
    tests["warpage"] = (per(m_new.warpage, nci, np.maximum, 0.0)
                        <= np.maximum(per(m_old.warpage, ci, np.maximum, 0.0),
                                      np.where(speck, SPECK_WARPAGE,
                                               np.where(strong, STRONG_WARPAGE, MAX_WARPAGE)))
                        + 1e-9)
    tests["jacobian"] = (per(m_new.jacobian, nci, np.minimum, np.inf)
                         >= np.minimum(per(m_old.jacobian, ci, np.minimum, np.inf),
                                       np.where(strong, STRONG_JACOBIAN,
                                                np.where(rescue, RESCUE_JACOBIAN,
                                                         MIN_JACOBIAN))) - 1e-9)
    tests["side"] = (per(m_new.ref_side, nci, np.maximum, 0.0)
                     <= MAX_SIDE_FACTOR * spec.target_size)
    # normals kept (current and reference): no element folds over or turns
    turn = np.einsum("ij,ij->i", m_new.normal, m_old.normal[live])
    turn_ref = np.einsum("ij,ij->i", m_new.ref_normal, m_old.ref_normal[live])
    bad = (turn < np.where(speck[nci], SPECK_NORMAL_COS, NORMAL_COS)) | (turn_ref < NORMAL_COS)
    tests["normal"] = per(bad.astype(float), nci, np.maximum, 0.0) == 0
    # the new elements of a star turn no more than a bend row does
    tests["rows"] = _star_turn_ok(m_new.normal, nci, len(cand), np.pi / spec.bend_rows)
    # geometric tolerance: the removed node, and the input nodes the old star held,
    # lie within it of the new elements (surface: worked out for the candidates that
    # pass every other test only, the distances being the dearest test)
    passing = np.logical_and.reduce(list(tests.values()))
    rest = passing[nci]
    rows = passing[ci]
    passed = np.flatnonzero(passing)
    held = held_points(work.holder, len(el), e[rows], ci[rows], a[passed], passed)
    near = nearness(pos, work.origin, ne[rest], nci[rest], held, len(cand))
    tests["tolerance"] = passing & (near.worst <= spec.tolerance)
    held_row = np.where(near.row >= 0, live[np.flatnonzero(rest)][np.maximum(near.row, 0)], -1)
    return MergeTrial(tests, ci, e, old, new_el, alive, held, held_row)


def scaling_mass(metrics, length):
    """Per element, the mass (as reference area) that mass scaling to the time step of
    an element `length` mm long adds to it: 0 where it is not shorter."""
    short = np.minimum(length / np.maximum(metrics.length, 1e-300), 1e150)
    return metrics.ref_area * np.maximum(short ** 2 - 1.0, 0.0)


def _star_turn_ok(normals, nci, n_cand, limit):
    """The largest angle between any two new elements of one star is below limit x 2 (a
    star spans at most two rows of a bend)."""
    if len(nci) == 0:
        return np.ones(n_cand, dtype=bool)
    mean = np.zeros((n_cand, 3))
    np.add.at(mean, nci, normals)
    mean /= np.maximum(np.linalg.norm(mean, axis=1), 1e-300)[:, None]
    cos = np.einsum("ij,ij->i", normals, mean[nci])
    worst = np.ones(n_cand)
    np.minimum.at(worst, nci, cos)
    return worst >= np.cos(limit) - 1e-9


def _independent(ok, ci, nodes_of_star, n_nodes):
    """Winners among the passing candidates: each has the best priority (lowest index) at
    every node of its star, so winners' stars share no node."""
    idx = np.flatnonzero(ok)
    if not len(idx):
        return idx
    rows = ok[ci]
    owner = ci[rows]
    nodes = nodes_of_star[rows]
    best = np.full(n_nodes, np.iinfo(np.int64).max)
    np.minimum.at(best, nodes.ravel(), np.repeat(owner, 4))
    lost = np.zeros(len(ok), dtype=bool)
    np.logical_or.at(lost, owner, (best[nodes] != owner[:, None]).any(axis=1))
    return idx[~lost[idx]]
