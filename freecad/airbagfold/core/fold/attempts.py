"""The attempt ladder, fold(): the paper folds the layers "while taking care to avoid mesh
self-penetrations" (section 4).  Every attempt (mapping, area correction, element kinds) is
searched for self-intersections, holds of the connectors and their variants are tried in
turn, the best result that does not penetrate is kept, and the fold is refused, with the
reason, when none is left (docs/method.md, "The attempt ladder").
"""
from dataclasses import replace

import numpy as np

from ..errors import AirbagFoldError
from ..fidelity import strain_cost
from ..geometry import element_areas, element_side_strains
from ..layered_mesh import KIND_BEND, KIND_FLAT, KIND_TRANSIENT
from ..report import edge_strain
from ..topology import element_any
from .area_correction import area_change, keep_area, signed_area_change
from .axis import across_and_up, axis_base, line_nodes
from .element_kinds import folded_mesh
from .mapping import Attempt, FoldTask, fold_cut
from .patch_relaxation import relax_patches
from .penetration import near_line, penetrates, penetrating_pairs
from .spec import (ACROSS, AREA_KEPT, CONNECTOR_PULLS, KEPT_SHARE_PULLS, KEPT_SHARE_STEPS,
                   MAX_AREA_CHANGE, MAX_STRETCH, NESTED, OUTERMOST_GAIN, OUTERMOST_PULLS,
                   RELAX_PAIRS)


def fold(mesh, spec, check_penetration=True):
    """Fold `mesh` (a LayeredMesh) by `spec` (a FoldSpec); returns the new LayeredMesh.

    Every result is checked for self-intersection; holds of the connectors are tried in
    turn, then (where an attempt left only a few pairs overlapping) the strained fabric
    relaxed, and a fold that still penetrates, or that would change the fabric area by more
    than MAX_AREA_CHANGE, is refused (docs/method.md, "The attempt ladder").

    Where the moving side stands higher than the fabric it lands on, the axis is first set
    so that the two meet the width apart (see axis.axis_base); should that fold penetrate
    or lose area, the axis goes half the width above everything in reach.
    """
    spec.validate()
    clear_task = FoldTask(mesh, spec, axis_base(mesh, spec, False), _edge_scale(mesh))
    if not check_penetration:
        return _fold_at(clear_task, check_penetration, True)[0]
    tight_base = axis_base(mesh, spec, True)
    if tight_base >= clear_task.axis_base - 1e-9:
        return _fold_at(clear_task, check_penetration, True)[0]
    # the tight axis without the last resorts (relaxed retries, area shares): should it
    # not keep the area, the clear axis gets them, so that a refusal costs one ladder of them
    try:
        tight = _fold_at(replace(clear_task, axis_base=tight_base), check_penetration, False)
        if tight[1] > MAX_AREA_CHANGE:
            tight = None
    except AirbagFoldError:
        tight = None
    if tight is not None and tight[1] <= AREA_KEPT:
        return tight[0]
    try:
        clear = _fold_at(clear_task, check_penetration, True)
    except AirbagFoldError:
        if tight is None:
            raise
        return tight[0]
    if tight is not None and tight[1] < clear[1]:
        return tight[0]
    return clear[0]


def _fold_with(task, attempt):
    """One attempt at the fold: the mapping (mapping.py), the strained fabric relaxed if
    the spec asks for it, the area restored by the attempt's share, the elements' kinds.
    Returns the folded mesh (None when the attempt rolls and no bend can roll), whether
    any fabric was found not to cross the line, and the relative area change."""
    folded = fold_cut(task, attempt)
    if folded is None:
        return None, False, None
    if task.spec.relax:
        folded = replace(folded, positions=relax_patches(folded, task.element_size))
    change = None
    if attempt.area_share:
        positions, rho, change = keep_area(folded, task.element_size, attempt.joined,
                                           attempt.area_share)
        folded = replace(folded, positions=positions, rho=rho)
        if attempt.area_share < 1.0:
            change = None                    # measured on the mesh below
    out = folded_mesh(folded, attempt.joined)
    if change is None or attempt.joined:
        change = area_change(out)            # (splitting a warped quad changes its area)
    return out, folded.found_unbent, change


def _fold_at(task, check_penetration, last_resort):
    """fold() with the axis half the width beyond `task.axis_base`; without the last
    resorts (relaxed retries, area shares) unless `last_resort`.  Returns the folded mesh
    and its relative area change (abs)."""
    mesh, spec, h = task.mesh, task.spec, task.element_size
    holds = [(True, CONNECTOR_PULLS[0])] + [(False, pull) for pull in CONNECTOR_PULLS]
    good, last = [], None
    fewest = np.inf               # intersecting pairs of the least penetrating attempt
    # fabric that does not cross the line turns rigidly; should every such fold penetrate,
    # the same attempts with it wrapped into the bend like the rest; and should none of
    # those keep the area, all of them again with earlier bends joined (docs/method.md,
    # "The attempt ladder")
    for unbent_rigid, joined in ((True, 0), (False, 0), (True, NESTED), (False, NESTED),
                                 (True, ACROSS), (False, ACROSS)):
        if any(change <= AREA_KEPT for _, change in good):
            break
        if not unbent_rigid and not any_unbent:
            continue
        if unbent_rigid:
            any_unbent = False
        for roll, connector_pull in holds:
            out, found_unbent, change = _fold_with(
                task, Attempt(connector_pull, roll, unbent_rigid, joined))
            any_unbent |= found_unbent
            if out is None:
                continue                      # nothing to roll: the same as holding
            last = out
            pairs = penetrates(out, mesh, spec, h, RELAX_PAIRS + 1) if check_penetration else 0
            fewest = min(fewest, pairs)
            if pairs:
                continue                      # one intersecting pair is enough to reject
            good.append((out, change))
            if not roll and change <= AREA_KEPT:
                break                         # else a stiffer hold may keep the area
    # relaxing the strained fabric on its surfaces often undoes a local overlap where the
    # line crosses an earlier bend obliquely (a few pairs), never a wholesale one
    relaxed = (check_penetration and not spec.relax and last_resort
               and fewest <= RELAX_PAIRS)
    relaxed_task = replace(task, spec=replace(spec, relax=True))
    if relaxed and not any(change <= AREA_KEPT for _, change in good):
        # all attempts again, relaxed
        try:
            good.append(_fold_at(relaxed_task, check_penetration, False))
        except AirbagFoldError:
            pass
    if last_resort and not any(change <= AREA_KEPT for _, change in good):
        # last resort: the holds with as much of the area restored as they take without
        # penetrating (a full correction pushes fabric into what made it penetrate; better
        # a fold that loses some area than none), relaxed too: relaxed, a larger share may
        # go in without overlap
        shares, first = _kept_share(task, check_penetration)
        good += shares
        last = first if last is None else last
        if relaxed and not any(change <= AREA_KEPT for _, change in good):
            good += _kept_share(relaxed_task, check_penetration)[0]
    if good and check_penetration:
        # a result that stretches the fabric several times over is no fold (a package on
        # the moving side inside the fabric the bend takes, which cannot bend with it)
        stretch = [_stretch(out, mesh) for out, _ in good]
        if min(stretch) > MAX_STRETCH:
            raise AirbagFoldError(
                f"the fold would stretch the fabric by {100 * min(stretch):.0f} % (more than "
                f"{100 * MAX_STRETCH:g} %); "
                + (_package_hint(mesh, spec) or "try a larger width or another fold line"))
        good = [g for g, e in zip(good, stretch) if e <= MAX_STRETCH]
    if good:
        chosen = good[0] if len(good) == 1 else _best(good)   # rolling or holding bends
        out, change = _tension_free(task, check_penetration, chosen)
        if last_resort and change > MAX_AREA_CHANGE:
            raise AirbagFoldError(
                f"the fold would change the fabric area by {100 * signed_area_change(out):+.2f}"
                f" % (more than {100 * MAX_AREA_CHANGE:g} %): the fabric cannot follow where "
                f"the line crosses earlier folds; try another line or a larger width")
        return out, change
    if last is None:
        raise AirbagFoldError("the fold found no way to bend the fabric at this line; try "
                              "a larger width or another fold line")
    pairs = penetrating_pairs(last, mesh, stationary_candidates=near_line(last, spec, h))
    where = last.positions[last.elements[pairs[0, 0], :3]].mean(axis=0)
    raise AirbagFoldError(
        f"the fold would make the fabric penetrate itself ({len(pairs)} element pairs "
        f"intersect, the first near ({where[0]:.1f}, {where[1]:.1f}, {where[2]:.1f}) mm); "
        + (_package_hint(mesh, spec) or "try a larger width or another fold line"))


def _tension_free(task, check_penetration, chosen):
    """`chosen` (a (mesh, area change) pair), or the tension-free attempt's pair if it
    strains clearly less fabric: its
    connectors held on their outermost layer's rate (rate_field.outermost_rate), so that
    no layer is stretched to meet an inner one; the first of OUTERMOST_PULLS that keeps
    the area, does not penetrate and passes MAX_STRETCH is kept if it leaves at most
    OUTERMOST_GAIN of `chosen`'s strain cost."""
    for pull in OUTERMOST_PULLS:
        out, _, change = _fold_with(task, Attempt(pull, outermost=True))
        if out is None or change > AREA_KEPT or _stretch(out, task.mesh) > MAX_STRETCH:
            continue
        if check_penetration and penetrates(out, task.mesh, task.spec, task.element_size):
            continue
        return (out, change) if strain_cost(out) <= OUTERMOST_GAIN * strain_cost(chosen[0]) \
            else chosen
    return chosen


def _kept_share(task, check_penetration):
    """Folds for when every hold penetrates with its area restored: each hold of
    KEPT_SHARE_PULLS (nested bends joined or not) with the largest share of its area defect
    restored that does not penetrate, found by bisection; a hold that penetrates with none
    restored is dropped (restoring area only pushes fabric further).  The softest hold,
    nothing restored, comes first: the fold as it was before the area correction.
    Returns the (mesh, area change) pairs found and the first mesh tried."""
    def try_share(pull, joined, share):
        out, _, change = _fold_with(task, Attempt(pull, joined=joined, area_share=share))
        ok = not (check_penetration
                  and penetrates(out, task.mesh, task.spec, task.element_size) > 0)
        return out, change, ok
    good, first = [], None
    for joined in (0, NESTED):
        for pull in KEPT_SHARE_PULLS:
            out, change, ok = try_share(pull, joined, 0.0)
            first = out if first is None else first
            if not ok:
                continue
            best = (out, change)
            lo, hi = 0.0, 1.0               # (all of it penetrated in fold()'s holds)
            for _ in range(KEPT_SHARE_STEPS):
                if best[1] <= AREA_KEPT:
                    break
                mid = 0.5 * (lo + hi)
                out, change, ok = try_share(pull, joined, mid)
                if ok:
                    lo, best = mid, (out, change)
                else:
                    hi = mid
            good.append(best)
            if best[1] <= AREA_KEPT:
                return good, first
    return good, first


def _best(candidates):
    """Of folds that do not penetrate, (mesh, area change) pairs: the one that strains the
    fabric least among those that keep the area (within AREA_KEPT), else the one that keeps
    the area best; the pair."""
    kept = [c for c in candidates if c[1] <= AREA_KEPT]
    if kept:
        return min(kept, key=lambda c: edge_strain(c[0])["transient"]["p99_percent"] or 0.0)
    return min(candidates, key=lambda c: c[1])


def _edge_scale(mesh):
    """A typical element size: the square root of the median element area."""
    if mesh.n_elements == 0:
        return 0.0
    # a median: an even sample of some ten thousand elements gives it as well as all
    sample = mesh.elements[::max(1, mesh.n_elements // 10000)]
    return float(np.sqrt(np.median(element_areas(mesh.positions, sample))))


def _stretch(mesh, before):
    """The largest side strain of the panel fabric the fold moved (`before`: the mesh it
    folded) that lies flat or in a bend of its own (flat, transient, bend elements; the rim
    strip and transient bends left out)."""
    n = before.n_nodes
    moved = np.ones(mesh.n_nodes, dtype=bool)          # the cut's new nodes are moved
    moved[:n] = (mesh.positions[:n] != before.positions).any(axis=1)
    el = mesh.elements[element_any(moved, mesh.elements)
                       & ((mesh.kind == KIND_FLAT) | (mesh.kind == KIND_TRANSIENT)
                          | (mesh.kind == KIND_BEND))]
    if not len(el):
        return 0.0
    return float(element_side_strains(mesh.positions, mesh.reference, el).max())


def _package_hint(mesh, spec):
    """Advice for a fold whose moving side carries a package (fabric standing higher than
    the layers crossing the line, e.g. the roll an earlier fold made) inside the fabric the
    new bend takes: the package turns rigidly and cannot bend with it.  '' otherwise."""
    t, z, eps = across_and_up(mesh, spec)
    at_line = line_nodes(mesh.elements, t, eps)
    if not len(at_line):
        return ""
    top = float(z[at_line].max())
    package = (t > eps) & (z > top + 0.5 * spec.width)
    if not package.any():
        return ""
    near = float(t[package].min())
    base = axis_base(mesh, spec, True)
    takes = np.pi * (base + 0.5 * spec.width - top) * spec.chord_factor
    if near >= takes:
        return ""
    return (f"fabric standing {float(z[package].max()) - top:.1f} mm above the layers at the "
            f"line lies {near:.1f} mm beyond it, inside the {takes:.1f} mm the bend takes "
            f"there, and cannot bend with it: move the line about {takes - near:.1f} mm "
            f"farther from that fabric, or fold with a smaller width")
