"""Shell mesh of a bag's shape through FreeCAD FEM's Gmsh tools (real Gmsh)."""
import os
import re
import shutil
import tempfile

import FreeCAD

from ..core.errors import AirbagFoldError
from ..meshing import gmsh_process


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


PREFERENCES = "User parameter:BaseApp/Preferences/Mod/AirbagFold"


def gmsh_command():
    """The Gmsh to run: an executable FEM's preferences name (the user chose it there), else
    the workbench's choice (its preference 'Gmsh': 'pypi' or 'system'; $AIRBAGFOLD_GMSH
    before it), else PyPI's (gmsh_process.DEFAULT_CHOICE)."""
    prefs = FreeCAD.ParamGet("User parameter:BaseApp/Preferences/Mod/Fem/Gmsh")
    if not prefs.GetBool("UseStandardGmshLocation", True):
        path = prefs.GetString("gmshBinaryPath", "")
        if path:
            return gmsh_process.GmshCommand((path,), path)
    choice = os.environ.get("AIRBAGFOLD_GMSH") or \
        FreeCAD.ParamGet(PREFERENCES).GetString("Gmsh", "")
    return gmsh_process.gmsh_command(choice or None)


GMSH_ATTEMPTS = gmsh_process.DEFAULT_ATTEMPTS
_THREADS = re.compile(r"^General\.NumThreads\s*=.*$", re.MULTILINE)


def with_threads(script, threads=1):
    """FEM's Gmsh script with its thread count set (FEM asks for one per processor)."""
    return _THREADS.sub(f"General.NumThreads = {threads};", script)


def run_gmsh(gmsh_obj, timeout=gmsh_process.DEFAULT_TIMEOUT):
    """Run Gmsh on the object's current settings; returns the FemMesh it made.

    FEM writes the geometry and the Gmsh script and reads the mesh back; Gmsh itself runs
    through gmsh_process (own process group, time limit, retries), on one thread: FEM asks
    for one per processor, and threads make the mesh differ from run to run."""
    from femmesh.gmshtools import GmshError, GmshTools
    command = gmsh_command()
    tools = GmshTools(gmsh_obj)
    try:
        try:
            tools.update_mesh_data()
            tools.get_tmp_file_paths()
            tools.write_gmsh_input_files()
        except GmshError as exc:
            raise AirbagFoldError(f"FEM could not write the Gmsh input: {exc}") from None
        with open(tools.temp_file_geo, encoding="utf-8") as handle:
            script = handle.read()
        with open(tools.temp_file_geo, "w", encoding="utf-8") as handle:
            handle.write(with_threads(script))
        job = gmsh_process.GmshRun(("-", tools.temp_file_geo), tools.temp_file_mesh, timeout,
                                   GMSH_ATTEMPTS, tools.working_dir)
        text = gmsh_process.run(command, job, on_retry=lambda k, why: FreeCAD.Console.PrintWarning(
            f"Gmsh run {k} made no mesh ({why}); trying again\n"))
        FreeCAD.Console.PrintLog(f"Gmsh ({command.name}): {text.strip()[-2000:]}\n")
        tools.error = False
        tools.read_and_set_new_mesh()
    finally:
        _remove_temporary_folder(getattr(tools, "working_dir", None))
    fem = gmsh_obj.FemMesh
    if fem is None or fem.FaceCount == 0:
        raise AirbagFoldError(f"Gmsh ({command.name}) made an empty mesh")
    return fem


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
