# Old-style Mod entry point: FreeCAD executes this file at start-up. All code lives in the
# package freecad/airbagfold; this registers the self-test for `freecadcmd -t` and the
# File > Export entries.
import FreeCAD

FreeCAD.__unit_test__ += ["freecad.airbagfold.selftest"]

# File > Export entries for the solver formats (the writers are plain Python and numpy).
from freecad.airbagfold.io.formats import EXPORT_FILTERS as _AIRBAGFOLD_FILTERS  # noqa: E402

for _filter in _AIRBAGFOLD_FILTERS:
    FreeCAD.addExportType(f"Airbag Fold {_filter}", "freecad.airbagfold.export")
