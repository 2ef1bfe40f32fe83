"""Re-mesh of a folded bag's planar facets in reference space, through Gmsh.

Each planar facet a fold leaves is a polygon in the reference (unfolded) plane of its
panel, mapped into 3D piecewise affinely by the input elements.  Meshing every facet anew
in the reference plane, with its boundary chains as Gmsh curves shared by the facets on
either side, and placing each new node at the input's image of its reference point,
gives a mesh of the input's surface: the same creases, area and clearance, and every
node's reference exact.  (A border that curves in the reference is re-cut straight to
sheet.CHAIN_TOL; a node within that of it is placed by its own facet's map, extended.)
What changes is the discretisation: the slivers and fans that the fold's conforming cut
leaves give way to elements of the target size, and a bend row that is a four-sided
strip becomes one row of quads (a transfinite surface).

Elements outside every planar facet of two or more elements (the rim strip, curved
transient elements) are kept with their nodes, which bound the facets next to them as
fixed Gmsh points; so are the nodes where three facets meet and the ends of every
straight piece of a facet's boundary.  Core writes the Gmsh scripts and reads the meshes
back as arrays; running Gmsh is the caller's (remesh_facets takes the mesher).
"""
from .driver import remesh_facets
from .facets import planar_facets
from .readback import PlanarMesh

__all__ = ["PlanarMesh", "planar_facets", "remesh_facets"]
