"""Airbag Fold GUI: commands and view providers (imports FreeCADGui)."""
