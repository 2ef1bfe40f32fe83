"""Shell mesh of a bag's shape through FreeCAD FEM's Gmsh tools (real Gmsh)."""
import FreeCAD

from .core.errors import AirbagFoldError


def gmsh_source_property(gmsh_obj):
    """Name of the FEM Gmsh object's link to the shape to mesh ('Part' in 0.20/0.21,
    'Shape' in 1.x)."""
    for name in ("Shape", "Part"):
        if name in gmsh_obj.PropertiesList and \
                gmsh_obj.getTypeIdOfProperty(name).startswith("App::PropertyLink"):
            return name
    raise AirbagFoldError("this FreeCAD's FEM Gmsh object has no link to a shape")


def gmsh_settings(size, quads):
    """FEM Gmsh properties for a first-order 2D shell mesh of the given size (mm).

    Frontal with Blossom recombination gives all-quad panels of even size on airbag
    outlines; Frontal alone gives well-shaped triangles.
    """
    settings = {"CharacteristicLengthMax": size, "CharacteristicLengthMin": 0.0,
                "ElementDimension": "2D", "ElementOrder": "1st", "Algorithm2D": "Frontal",
                "RecombineAll": bool(quads)}
    if quads:
        settings["RecombinationAlgorithm"] = "Blossom"
    return settings


def configure(gmsh_obj, size, quads):
    """Apply gmsh_settings, touching only properties whose value changes."""
    for name, value in gmsh_settings(size, quads).items():
        current = getattr(gmsh_obj, name)
        current = getattr(current, "Value", current)
        if current != value:
            setattr(gmsh_obj, name, value)


def run_gmsh(gmsh_obj):
    """Run Gmsh on the object's current settings; returns the FemMesh it made."""
    from femmesh.gmshtools import GmshTools
    tools = GmshTools(gmsh_obj)
    error = tools.create_mesh()
    fem = gmsh_obj.FemMesh
    if fem is None or fem.FaceCount == 0:
        raise AirbagFoldError(f"Gmsh made no mesh: {error.strip() or 'no message'}")
    if error and error.strip():
        FreeCAD.Console.PrintLog(f"Gmsh: {error.strip()}\n")
    return fem
