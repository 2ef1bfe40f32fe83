"""How the workbench's objects show in the GUI: hidden when a result covers them, their
tree icons asked for again when their state changes."""


def is_restoring(obj):
    """True while the object's document is restored or undone: keep the visibilities it
    brings."""
    doc = obj.Document
    return doc.Restoring or doc.Transacting


def hide(obj):
    """Hide an object in the 3D view (no-op for None or an object without a view)."""
    if obj is not None and getattr(obj, "ViewObject", None) is not None:
        obj.ViewObject.Visibility = False


def refresh_icon(obj):
    """Have the tree ask for the icon again (a fold's icon shows its error state)."""
    vobj = getattr(obj, "ViewObject", None)
    if vobj is not None and hasattr(vobj, "signalChangeIcon"):
        vobj.signalChangeIcon()
