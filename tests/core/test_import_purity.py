"""The core and the writers run in plain Python: no FreeCAD, no Qt; the core runs no
process."""
import subprocess
import sys

from conftest import REPO


def test_core_and_io_import_without_freecad_or_qt():
    code = ("import sys\n"
            "import freecad.airbagfold.core.layered_mesh, freecad.airbagfold.core.topology\n"
            "import freecad.airbagfold.core.geometry, freecad.airbagfold.core.quality\n"
            "import freecad.airbagfold.core.bag_assembly, freecad.airbagfold.core.report\n"
            "import freecad.airbagfold.io.lsdyna, freecad.airbagfold.batch.plan\n"
            "import freecad.airbagfold.core.fold, freecad.airbagfold.core.cut\n"
            "import freecad.airbagfold.core.rolling, freecad.airbagfold.core.intersect\n"
            "import freecad.airbagfold.core.relax, freecad.airbagfold.core.coarsen\n"
            "import freecad.airbagfold.core.check, freecad.airbagfold.core.relocate\n"
            "import freecad.airbagfold.core.strip_collapse, freecad.airbagfold.io.formats\n"
            "import freecad.airbagfold.io.lsdyna_inflation, freecad.airbagfold.io.pamcrash\n"
            "import freecad.airbagfold.io.radioss, freecad.airbagfold.io.abaqus\n"
            "import freecad.airbagfold.io.nastran, freecad.airbagfold.io.vtk\n"
            "import freecad.airbagfold.io.render, freecad.airbagfold.batch.paper\n"
            "bad = [m for m in sys.modules if m.split('.')[0] in "
            "('FreeCAD', 'FreeCADGui', 'Part', 'Fem', 'PySide', 'PySide2', 'PyQt5')]\n")
    _assert_nothing_bad(code)


def test_core_runs_no_process():
    """Every core module imports without subprocess (Gmsh runs outside the core, in
    meshing/; the core takes its meshes as arrays)."""
    code = ("import importlib, pkgutil, sys\n"
            "import freecad.airbagfold.core as core\n"
            "for found in pkgutil.walk_packages(core.__path__, core.__name__ + '.'):\n"
            "    importlib.import_module(found.name)\n"
            "bad = [m for m in ('subprocess', 'freecad.airbagfold.meshing') if m in sys.modules]\n")
    _assert_nothing_bad(code)


def _assert_nothing_bad(code):
    """code, which names what it finds loaded in `bad`, finds nothing: run by this
    interpreter in a process of its own, the repository its only path."""
    script = code + "print(bad); sys.exit(1 if bad else 0)\n"
    result = subprocess.run([sys.executable, "-c", script], cwd=REPO, capture_output=True,
                            text=True, env={"PYTHONPATH": REPO, "PATH": "/usr/bin:/bin"})
    assert result.returncode == 0, result.stdout + result.stderr
