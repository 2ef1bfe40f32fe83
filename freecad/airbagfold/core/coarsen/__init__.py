"""Coarsening of a folded bag's mesh: remove the refinement a fold leaves where it is not
needed (slivers next to the fold's conforming cut, dense nodes along bends) while keeping
geometry, fabric metric and topology.

First (spec.remesh, the default) the planar facets that the folds refined are meshed anew
in the reference plane (facet_remesh).  Then, on the result: strips of thin quads
collapse whole (strips); nodes merge into neighbours in passes of independent sets
(merge), judged against the limits in spec, with slivers relocated between rounds
(relocate, and smoothing for specks on curved fabric: the ways a node's position and
reference change, to the exact reference of its new material point); a sliver's
triangle pair flips its diagonal (flips); pairs of triangles join into quads (joining);
and a result that intersects itself is coarsened again with the offending nodes held
(driver).  Every input node no longer where it was is held by an element, and each
change keeps the input nodes it touches within the tolerance (surface).
A flat element left strained (its star spanned a transient patch) becomes one.
OpenMesh's decimater collapses edges one at a time through a heap, turns a collapsed quad
side into a triangle without a way back and knows nothing of reference positions or
feature lines; this numpy version keeps those rules and tests all candidates of a pass
at once.
"""
from .driver import coarsen
from .spec import DEFAULT_BEND_ROWS, DEFAULT_TOLERANCE, CoarsenSpec

__all__ = ["CoarsenSpec", "DEFAULT_BEND_ROWS", "DEFAULT_TOLERANCE", "coarsen"]
