"""Save, close and reopen a document; compare a mesh feature node for node."""
import numpy as np

from freecad.airbagfold import api


def assert_reopens_identical(freecad, doc, obj, path):
    """The reopened object has the same layered mesh and FemMesh, without a recompute."""
    original = api.layered_mesh(obj).copy()
    doc.saveAs(path)
    name = obj.Name
    freecad.closeDocument(doc.Name)
    reopened = freecad.openDocument(path)
    try:
        again = reopened.getObject(name)
        assert "Touched" not in again.State and "Invalid" not in again.State
        restored = api.layered_mesh(again)
        for field in ("positions", "reference", "elements", "part", "kind"):
            assert np.array_equal(getattr(restored, field), getattr(original, field))
        fem = again.FemMesh
        assert fem.NodeCount == original.n_nodes and fem.FaceCount == original.n_elements
        assert np.allclose(np.array([tuple(fem.Nodes[i + 1]) for i in range(fem.NodeCount)]),
                           original.positions)
    finally:
        freecad.closeDocument(reopened.Name)
