"""FreeCAD's File > Export for the solver formats (registered in Init.py by this module's
name; its filters are io.formats.EXPORT_FILTERS).

FreeCAD calls export(objects, filename) with the selected objects; the format comes from
the file name's extension.  The one object written is the selected one that holds a
layered mesh (a BagMesh, a Fold or a Coarsen), the last in its chain when several are.
"""
import FreeCAD

from . import api
from .core.errors import AirbagFoldError
from .features.base import mesh_to_export


def export(objects, filename, *_options):
    """Entry point of FreeCAD's export: write the selected mesh to `filename`."""
    try:
        obj = mesh_to_export(objects)
        api.export(obj, filename)
    except AirbagFoldError as error:
        FreeCAD.Console.PrintError(f"Airbag Fold export: {error}\n")
        raise
    FreeCAD.Console.PrintMessage(f"Airbag Fold: wrote {obj.Label} to {filename}\n")
