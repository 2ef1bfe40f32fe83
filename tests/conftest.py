"""Shared test set-up: paths for FreeCAD's interpreter, real FreeCAD documents, artifacts."""
import os
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ARTIFACTS = os.path.join(REPO, "tests", "artifacts")
for extra in (REPO, os.path.join(REPO, ".deps", "test")):
    if os.path.isdir(extra) and extra not in sys.path:
        sys.path.insert(0 if extra == REPO else len(sys.path), extra)
# FreeCAD names its user data folder (set-up put OpenMesh and the Mod link there); asking it,
# rather than assuming ~/.local/share/FreeCAD, keeps the suite true to XDG_DATA_HOME.
from freecad.airbagfold.adapters.freecad_env import ensure_freecad  # noqa: E402
FREECAD_USER_DIR = ensure_freecad().getUserAppDataDir()
sys.path.insert(0, os.path.join(REPO, "tests"))
# The GUI tests' helpers in tests/gui/freecad_gui.py assert for them: show values on failure.
pytest.register_assert_rewrite("freecad_gui")


@pytest.fixture(scope="session")
def freecad():
    """The real FreeCAD application module, with its Mod folders importable."""
    return ensure_freecad()


@pytest.fixture
def doc(freecad, request):
    document = freecad.newDocument("T_" + request.node.name[:40].replace("[", "_")
                                   .replace("]", "_").replace("-", "_"))
    name = document.Name
    yield document
    if name in freecad.listDocuments():
        freecad.closeDocument(name)


@pytest.fixture(scope="session")
def artifacts():
    os.makedirs(ARTIFACTS, exist_ok=True)
    return ARTIFACTS
