"""Shell mesh of a bag's shape through FreeCAD FEM's Gmsh tools (real Gmsh)."""
import os
import shutil
import tempfile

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


def gmsh_binary():
    """The Gmsh executable FEM's preferences name, else the one on PATH (what FEM uses
    with its standard location)."""
    prefs = FreeCAD.ParamGet("User parameter:BaseApp/Preferences/Mod/Fem/Gmsh")
    if not prefs.GetBool("UseStandardGmshLocation", True):
        path = prefs.GetString("gmshBinaryPath", "")
        if path:
            return path
    return shutil.which("gmsh") or "gmsh"


GMSH_ATTEMPTS = 6   # Debian's Gmsh 4.8.4 now and then segfaults at random on a bag outline


def run_gmsh(gmsh_obj):
    """Run Gmsh on the object's current settings; returns the FemMesh it made."""
    from femmesh.gmshtools import GmshTools
    reason = "no message"
    for attempt in range(1, GMSH_ATTEMPTS + 1):
        tools = GmshTools(gmsh_obj)
        try:
            error = tools.create_mesh()
        except RuntimeError as exc:        # FEM could not read the mesh file Gmsh should write
            reason = str(exc)
            FreeCAD.Console.PrintWarning(f"Gmsh run {attempt} wrote no mesh ({reason})\n")
            continue
        finally:
            _remove_temporary_folder(getattr(tools, "working_dir", None))
        fem = gmsh_obj.FemMesh
        if fem is not None and fem.FaceCount > 0:
            if error and error.strip():
                FreeCAD.Console.PrintLog(f"Gmsh: {error.strip()}\n")
            return fem
        reason = error.strip() or "an empty mesh"
    raise AirbagFoldError(f"Gmsh made no mesh in {GMSH_ATTEMPTS} runs: {reason}")


def _remove_temporary_folder(folder):
    """Remove the working folder of one FEM Gmsh run where FEM's working-directory setting
    is its default, a new temporary folder per run (FEM leaves each behind: the geometry
    and the mesh file, tens of MB at production size); folders the user chose stay."""
    try:
        from femsolver import settings
        temporary = settings.get_dir_setting() == settings.DirSetting.TEMPORARY
    except (ImportError, AttributeError):
        return
    if not (temporary and folder and os.path.basename(folder).startswith("fcfem_")):
        return
    if os.path.dirname(os.path.abspath(folder)) == os.path.abspath(tempfile.gettempdir()):
        shutil.rmtree(folder, ignore_errors=True)
