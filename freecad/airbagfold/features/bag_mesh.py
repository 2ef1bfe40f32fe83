"""BagMesh: the FE shell mesh of a Bag, through FreeCAD FEM's Gmsh tooling.

The object is FEM's own Gmsh mesh object (so FEM's view provider shows it and its Gmsh
settings stay available) driven by this proxy: ElementSize and ElementType set the Gmsh
run; the result is the closed layered mesh, kept both as the FemMesh and as layered data.
"""
from ..adapters import gmsh_mesher
from ..core.bag_assembly import assemble_bag
from ..core.errors import AirbagFoldError
from ..core.geometry import element_areas
from ..core.limits import estimated_elements
from ..core.parameters import MESH
from ..adapters.femmesh_convert import femmesh_faces, to_femmesh
from .base import (FeatureProxy, LayeredMeshStore, add_parameter_property, add_property,
                   property_value)

# FEM Gmsh properties this proxy sets itself: hidden so that nobody edits them in vain.
DRIVEN_GMSH_PROPERTIES = ("CharacteristicLengthMax", "CharacteristicLengthMin",
                          "ElementDimension", "ElementOrder", "RecombineAll")


class BagMesh(FeatureProxy):
    Type = "AirbagFold::BagMesh"

    def add_properties(self, obj):
        add_parameter_property(obj, "App::PropertyLength", MESH["size"], "Airbag Fold")
        add_parameter_property(obj, "App::PropertyEnumeration", MESH["elements"], "Airbag Fold")
        LayeredMeshStore.add_property(obj)
        add_parameter_property(obj, "App::PropertyInteger", MESH["max_elements"],
                               "Airbag Fold")
        add_property(obj, "App::PropertyInteger", "NodeCount", "Result", "Nodes",
                     read_only=True)
        add_property(obj, "App::PropertyInteger", "ElementCount", "Result", "Shell elements",
                     read_only=True)
        add_property(obj, "App::PropertyArea", "MeshArea", "Result",
                     "Area of all shell elements", read_only=True)
        for name in DRIVEN_GMSH_PROPERTIES:
            if name in obj.PropertiesList:
                obj.setEditorMode(name, 2)

    def bag(self, obj):
        return getattr(obj, gmsh_mesher.gmsh_source_property(obj))

    def execute(self, obj):
        bag = self.bag(obj)
        if bag is None:
            raise AirbagFoldError(f"{obj.Label}: no Bag is linked")
        if bag.Shape.isNull():
            raise AirbagFoldError(f"{obj.Label}: the Bag '{bag.Label}' has no shape")
        size = property_value(obj, MESH["size"])
        limit = property_value(obj, MESH["max_elements"])
        box = bag.Shape.BoundBox
        extent = min(box.XLength, box.YLength)
        if size > extent:
            raise AirbagFoldError(f"{obj.Label}: ElementSize {size:g} mm is larger than the "
                                  f"bag ({extent:g} mm across)")
        estimate = estimated_elements(bag.Shape.Area, bag.Outline.Shape.Length, size,
                                      obj.ElementType)
        if limit and estimate > limit:
            raise AirbagFoldError(
                f"{obj.Label}: ElementSize {size:g} mm gives about {estimate:,.0f} elements, "
                f"above the limit of {limit:,} (raise ElementLimit, or the plan's "
                "mesh.max_elements, to mesh it anyway)")
        gap = float(bag.Gap.Value)
        quads = obj.ElementType == "quad"
        gmsh_mesher.configure(obj, size, quads)
        fem = gmsh_mesher.run_gmsh(obj)
        positions, elements, _ = femmesh_faces(fem)
        mesh = assemble_bag(positions, elements, gap, size, triangles_only=not quads)
        LayeredMeshStore.store(obj, mesh)
        obj.FemMesh = to_femmesh(mesh)
        obj.NodeCount = mesh.n_nodes
        obj.ElementCount = mesh.n_elements
        obj.MeshArea = float(element_areas(mesh.positions, mesh.elements).sum())
