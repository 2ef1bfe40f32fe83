# Old-style Mod entry point: the workbench lives in the freecad.airbagfold package.
import freecad.airbagfold.init_gui  # noqa: F401
