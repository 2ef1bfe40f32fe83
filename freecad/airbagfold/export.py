"""FreeCAD's File > Export for the solver formats (registered in Init.py).

FreeCAD calls export(objects, filename) with the selected objects; the format comes from
the file name's extension.  The one object written is the selected one that holds a
layered mesh (a BagMesh, a Fold or a Coarsen), the last in its chain when several are.
"""
import FreeCAD

from .core.errors import AirbagFoldError
from .features.base import LayeredMeshStore


def has_layered_mesh(obj):
    return LayeredMeshStore.PROPERTY in getattr(obj, "PropertiesList", ())


def mesh_object(objects):
    """The object to export among `objects`: the one with a layered mesh that no other of
    them is built from."""
    candidates = [o for o in objects if has_layered_mesh(o)]
    if not candidates:
        labels = ", ".join(o.Label for o in objects) or "nothing"
        raise AirbagFoldError(f"select a BagMesh, Fold or Coarsen to export (got {labels})")
    last = [o for o in candidates
            if not any(o in other.OutListRecursive for other in candidates if other is not o)]
    if len(last) != 1:
        raise AirbagFoldError("select one mesh to export, got "
                              + ", ".join(o.Label for o in last))
    return last[0]


def export(objects, filename, *_options):
    """Entry point of FreeCAD's export: write the selected mesh to `filename`."""
    from . import api
    try:
        obj = mesh_object(objects)
        api.export(obj, filename)
    except AirbagFoldError as error:
        FreeCAD.Console.PrintError(f"Airbag Fold export: {error}\n")
        raise
    FreeCAD.Console.PrintMessage(f"Airbag Fold: wrote {obj.Label} to {filename}\n")
