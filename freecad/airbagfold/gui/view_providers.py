"""View providers of the workbench's objects.

Module and class names are stored in saved documents: never rename them.
"""
import FreeCAD
import FreeCADGui

from .. import icon_path
from ..features.base import Stateless

# FEM's mesh display modes, most readable first: element edges, no node dots (which
# clutter a fine mesh); names may differ between FreeCAD releases.
MESH_DISPLAY_MODES = ("Faces & Wireframe", "Faces, Wireframe & Nodes", "Wireframe")
MESH_COLOUR = (0.80, 0.88, 1.00)  # light fabric blue: black element edges stand out on it


class ViewProviderProxy(Stateless):
    """Base: icon; serialisation comes from Stateless."""

    ICON = "AirbagFold"

    def __init__(self, vobj):
        vobj.Proxy = self
        # Replacing another proxy (FEM's) on an attached view provider does not call attach().
        self.attach(vobj)

    def attach(self, vobj):
        self.ViewObject = vobj
        self.Object = vobj.Object

    def getIcon(self):
        return icon_path(self.ICON)

    def updateData(self, obj, prop):
        return

    def onChanged(self, vobj, prop):
        return


class ViewProviderBag(ViewProviderProxy):
    """Bag: shows its outline sketches as children, hidden under it."""

    ICON = "AirbagFold_Bag"

    def claimChildren(self):
        obj = self.ViewObject.Object
        return [s for s in (obj.Outline, obj.BottomOutline) if s is not None]

    def updateData(self, obj, prop):
        if prop in ("Outline", "BottomOutline") and not _loading(obj):
            _hide(getattr(obj, prop))


class ViewProviderBagMesh(ViewProviderProxy):
    """BagMesh: FEM's C++ mesh view provider draws it; this proxy replaces FEM's Gmsh one,
    whose task panel would re-mesh with settings this feature drives itself."""

    ICON = "AirbagFold_BagMesh"

    def claimChildren(self):
        return []

    def setEdit(self, vobj, mode=0):
        return False

    def unsetEdit(self, vobj, mode=0):
        return False

    def doubleClicked(self, vobj):
        return True  # handled: nothing to edit yet (FEM's Gmsh panel must not open)

    def onChanged(self, vobj, prop):
        # Showing the mesh hides the bag it covers.
        if prop == "Visibility" and vobj.Visibility and not _loading(vobj.Object):
            _hide(_bag_of(vobj.Object))


class ViewProviderFold(ViewProviderBagMesh):
    """Fold result: drawn by FEM's mesh view provider; showing it hides its Base."""

    ICON = "AirbagFold_Fold"


def _bag_of(mesh):
    proxy = getattr(mesh, "Proxy", None)
    return proxy.bag(mesh) if hasattr(proxy, "bag") else None


def _loading(obj):
    """True while the document is restored or undone: keep the visibilities it brings."""
    doc = obj.Document
    return doc.Restoring or doc.Transacting


def _hide(obj):
    if obj is not None and getattr(obj, "ViewObject", None) is not None:
        obj.ViewObject.Visibility = False


def attach(obj, kind):
    """Give a new Bag, BagMesh or Fold object its view provider (called by the api when GuiUp)."""
    vobj = obj.ViewObject
    if vobj is None:
        return
    if kind == "Bag":
        ViewProviderBag(vobj)
        for sketch in (obj.Outline, obj.BottomOutline):
            _hide(sketch)
    elif kind in ("BagMesh", "Fold"):
        (ViewProviderBagMesh if kind == "BagMesh" else ViewProviderFold)(vobj)
        modes = vobj.listDisplayModes()
        mode = next((m for m in MESH_DISPLAY_MODES if m in modes), None)
        if mode:
            vobj.DisplayMode = mode
        vobj.ShapeColor = MESH_COLOUR
        _hide(_bag_of(obj))
    else:
        raise ValueError(f"unknown view provider kind {kind!r}")
