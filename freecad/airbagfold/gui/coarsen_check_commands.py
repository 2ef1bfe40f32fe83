"""Where version 0.1 kept the Coarsen and Check view providers: documents it saved in the
GUI name this module in GuiDocument.xml, so it stays as an alias (the commands are in
commands.py, the classes in view_providers.py)."""
from .view_providers import ViewProviderCheck, ViewProviderCoarsen  # noqa: F401
