"""Use FreeCAD as a library from its own Python interpreter (command line, tests).

Importing FreeCAD.so from plain Python does not put the Mod folders (Fem, Part, ...) on
sys.path nor FreeCAD's AdditionalPythonPackages (where set-up puts OpenMesh): add them.
Inside FreeCAD (GUI, freecadcmd) this is a no-op.
"""
import glob
import os
import sys

LIBDIR_CANDIDATES = ("/usr/lib/freecad-python3/lib", "/usr/lib/freecad/lib",
                     "/usr/local/lib/freecad/lib", "/opt/freecad/lib")


def _append(path):
    if os.path.isdir(path) and path not in sys.path:
        sys.path.append(path)


def ensure_freecad():
    """Import FreeCAD (finding its library folder if needed) and return the module."""
    if "FreeCAD" not in sys.modules:
        for libdir in (os.environ.get("FREECAD_LIBDIR", ""),) + LIBDIR_CANDIDATES:
            if libdir and os.path.isfile(os.path.join(libdir, "FreeCAD.so")):
                _append(libdir)
                break
        else:
            raise ImportError("FreeCAD.so not found; set FREECAD_LIBDIR or run 'make setup'")
    import FreeCAD
    resources = FreeCAD.getResourceDir()
    for mod in sorted(glob.glob(os.path.join(resources, "Mod", "*"))):
        _append(mod)
    _append(os.path.join(resources, "Ext"))
    _append(os.path.join(FreeCAD.getUserAppDataDir(), "AdditionalPythonPackages"))
    return FreeCAD
