"""Save, close and reopen a document; compare a mesh feature node for node."""
from contextlib import contextmanager

import numpy as np

from freecad.airbagfold import api


@contextmanager
def reopened(freecad, doc, obj, path):
    """Save `doc` to `path`, close it, reopen it and yield `obj` as reopened, checked to be
    neither touched nor invalid (no recompute); the reopened document is closed after."""
    doc.saveAs(path)
    name = obj.Name
    freecad.closeDocument(doc.Name)
    document = freecad.openDocument(path)
    try:
        again = document.getObject(name)
        assert "Touched" not in again.State and "Invalid" not in again.State
        yield again
    finally:
        freecad.closeDocument(document.Name)


def assert_reopens_identical(freecad, doc, obj, path):
    """The reopened object has the same layered mesh and FemMesh, without a recompute."""
    original = api.layered_mesh(obj).copy()
    with reopened(freecad, doc, obj, path) as again:
        restored = api.layered_mesh(again)
        for field in ("positions", "reference", "elements", "part", "kind"):
            assert np.array_equal(getattr(restored, field), getattr(original, field))
        fem = again.FemMesh
        assert fem.NodeCount == original.n_nodes and fem.FaceCount == original.n_elements
        assert np.allclose(np.array([tuple(fem.Nodes[i + 1]) for i in range(fem.NodeCount)]),
                           original.positions)
