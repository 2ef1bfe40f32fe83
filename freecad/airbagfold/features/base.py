"""Plumbing shared by the workbench's proxies."""
import os
import tempfile
from contextlib import contextmanager

import FreeCAD

from ..core.errors import AirbagFoldError
from ..core.geometry import element_areas
from ..core.layered_mesh import LayeredMesh
from ..core.mesh_ids import carry_ids
from ..core.report import layer_count
from ..adapters.femmesh_convert import to_femmesh
from . import restore_hooks


class Stateless:
    """Proxies keep their data in properties: nothing to serialise, for FreeCAD 0.20
    (__getstate__) and 1.x (dumps) alike."""

    def dumps(self):
        return None

    def loads(self, state):
        return None

    def __getstate__(self):
        return self.dumps()

    def __setstate__(self, state):
        return self.loads(state)


class FeatureProxy(Stateless):
    """Base proxy: property set-up that also runs on restore, so documents saved by an older
    version get the properties added since, with defaults."""

    Type = "AirbagFold::Feature"

    def __init__(self, obj):
        obj.Proxy = self
        self.add_properties(obj)

    def add_properties(self, obj):
        """Add missing properties; must be idempotent."""

    def onDocumentRestored(self, obj):
        self.add_properties(obj)
        restore_hooks.run(obj)


@contextmanager
def errors_named(obj):
    """Within it, an AirbagFoldError gets the object's label in front (once), so that the
    report view and the tree say which feature failed."""
    try:
        yield
    except AirbagFoldError as exc:
        message = str(exc)
        raise AirbagFoldError(message if message.startswith(f"{obj.Label}: ")
                              else f"{obj.Label}: {message}") from None


def add_property(obj, type_id, name, group, doc, default=None, read_only=False, hidden=False):
    """Add a property unless present; returns True when it was added."""
    if name in obj.PropertiesList:
        return False
    obj.addProperty(type_id, name, group, doc)
    if default is not None:
        setattr(obj, name, default)
    if read_only or hidden:
        obj.setEditorMode(name, (["ReadOnly"] if read_only else []) + (["Hidden"] if hidden else []))
    return True


def add_parameter_property(obj, type_id, parameter, group):
    """Add the property that holds a core.parameters Parameter, with its description and
    default (an enumeration gets the parameter's choices, an integer constraint its range);
    returns True when it was added."""
    name = parameter.feature_property
    if not add_property(obj, type_id, name, group, parameter.description):
        return False
    if type_id == "App::PropertyIntegerConstraint":
        setattr(obj, name, (parameter.default, parameter.rule.low, parameter.rule.high, 1))
        return True
    if type_id == "App::PropertyEnumeration":
        setattr(obj, name, list(parameter.rule.choices))      # the choices, then the value
    setattr(obj, name, parameter.default)
    return True


def property_value(obj, parameter):
    """The value of the property that holds `parameter`, by the parameter's rule: a bad value
    set in the property editor is refused naming the object and the property."""
    value = getattr(obj, parameter.feature_property)
    return parameter.check(getattr(value, "Value", value),     # a Quantity's number in mm
                           f"{obj.Label}.{parameter.feature_property}")


class LayeredMeshStore:
    """Keeps a feature's layered mesh in an App::PropertyFileIncluded (an .npz inside the
    FCStd), with an in-memory cache keyed by the stored file."""

    PROPERTY = "LayeredMeshFile"

    @classmethod
    def add_property(cls, obj):
        add_property(obj, "App::PropertyFileIncluded", cls.PROPERTY, "Airbag Fold",
                     "Layered mesh data: positions, reference positions, parts (npz)",
                     hidden=True)

    @classmethod
    def store(cls, obj, mesh):
        folder = tempfile.mkdtemp(prefix="airbagfold-")
        path = os.path.join(folder, f"{obj.Name}.npz")
        try:
            mesh.save(path)
            setattr(obj, cls.PROPERTY, path)
        finally:
            if os.path.exists(path):
                os.unlink(path)
            os.rmdir(folder)
        _remember(obj, cls._key(obj), mesh)

    @classmethod
    def _key(cls, obj):
        path = getattr(obj, cls.PROPERTY, "")
        try:
            return path, os.path.getmtime(path), os.path.getsize(path)
        except OSError:
            return path, None, None

    @classmethod
    def load(cls, obj):
        """The object's layered mesh, or None if it has none yet."""
        key = cls._key(obj)
        cached = _cache.get((obj.Document.Name, obj.Name))
        if cached and cached[0] == key:
            return cached[1]
        if not key[0] or key[1] is None:
            return None
        mesh = LayeredMesh.load(key[0])
        _remember(obj, key, mesh)
        return mesh

    @staticmethod
    def cached_documents():
        """Names of the documents whose meshes the cache holds."""
        return {document for document, _ in _cache}


class _ForgetClosed:
    """A document observer: a closed document's meshes (and a deleted object's) leave the
    cache, which would otherwise keep every mesh of the session in memory."""

    def slotDeletedDocument(self, doc):
        for key in [key for key in _cache if key[0] == doc.Name]:
            del _cache[key]

    def slotDeletedObject(self, obj):
        _cache.pop((obj.Document.Name, obj.Name), None)


_cache = {}
_observer = []          # the one _ForgetClosed, added to FreeCAD with the first mesh


def _remember(obj, key, mesh):
    if not _observer:
        _observer.append(_ForgetClosed())
        FreeCAD.addDocumentObserver(_observer[0])
    _cache[obj.Document.Name, obj.Name] = (key, mesh)


def is_mesh_feature(obj):
    """A BagMesh, Fold or Coarsen: any object holding a layered mesh."""
    return LayeredMeshStore.PROPERTY in getattr(obj, "PropertiesList", ())


def mesh_to_export(objects):
    """The object to export among `objects`: the one with a layered mesh that no other of
    them is built from."""
    candidates = [o for o in objects if is_mesh_feature(o)]
    if not candidates:
        labels = ", ".join(o.Label for o in objects) or "nothing"
        raise AirbagFoldError(f"select a BagMesh, Fold or Coarsen to export (got {labels})")
    last = [o for o in candidates
            if not any(o in other.OutListRecursive for other in candidates if other is not o)]
    if len(last) != 1:
        raise AirbagFoldError("select one mesh to export, got "
                              + ", ".join(o.Label for o in last))
    return last[0]


def covered_objects(mesh):
    """What a mesh feature covers in the 3D view, nearest first: what its proxy's bag()
    names (its Base), that one's, ... down to the Bag."""
    chain, seen = [], {mesh.Name}
    current = _covered_by(mesh)
    while current is not None and current.Name not in seen:
        chain.append(current)
        seen.add(current.Name)
        current = _covered_by(current)
    return chain


def _covered_by(obj):
    proxy = getattr(obj, "Proxy", None)
    return proxy.bag(obj) if hasattr(proxy, "bag") else None


# The proxy types of a flat bag's mesh, where a chain of folds starts: Gmsh's or imported.
FLAT_BAG_TYPES = ("AirbagFold::BagMesh", "AirbagFold::ImportedBag")


def upstream_bag_mesh(obj):
    """The flat bag mesh (a BagMesh or an ImportedBag) `obj` (a mesh feature) is folded
    from, `obj` itself if it is one; or None."""
    for item in [obj] + list(obj.OutListRecursive):
        if getattr(getattr(item, "Proxy", None), "Type", "") in FLAT_BAG_TYPES:
            return item
    return None


def base_mesh(obj):
    """The layered mesh of obj.Base; an error naming obj when there is none."""
    if obj.Base is None:
        raise AirbagFoldError(f"{obj.Label}: no Base mesh is linked")
    mesh = LayeredMeshStore.load(obj.Base)
    if mesh is None:
        raise AirbagFoldError(f"{obj.Label}: the Base '{obj.Base.Label}' has no mesh")
    return mesh


# the figures every mesh result shows (store_mesh_result sets them): name, type, tooltip
RESULT_PROPERTIES = (
    ("AreaChange", "App::PropertyFloat", "Fabric area change against the unfolded bag, percent"),
    ("LayerCount", "App::PropertyInteger", "Distinct heights of flat layers"),
    ("Extent", "App::PropertyVector", "Size of the folded package along X, Y, Z (mm)"),
    ("NodeCount", "App::PropertyInteger", "Nodes"),
    ("ElementCount", "App::PropertyInteger", "Shell elements"))


def add_result_properties(obj):
    """The read-only Result properties store_mesh_result fills."""
    for name, type_id, doc in RESULT_PROPERTIES:
        add_property(obj, type_id, name, "Result", doc, read_only=True)


def store_mesh_result(obj, mesh):
    """A mesh feature's result: its layered data, its FemMesh and the figures every mesh
    result shows (AreaChange %, LayerCount, Extent mm, NodeCount, ElementCount).  When its
    Base carries the ids of an imported mesh, the result carries them on (mesh_ids.py)."""
    base = getattr(obj, "Base", None)
    base = LayeredMeshStore.load(base) if base is not None else None
    if base is not None and base.ids is not None and mesh.ids is None:
        mesh = mesh.with_ids(carry_ids(mesh, base))
    LayeredMeshStore.store(obj, mesh)
    obj.FemMesh = to_femmesh(mesh)
    area = element_areas(mesh.positions, mesh.elements).sum()
    ref = element_areas(mesh.reference, mesh.elements).sum()
    obj.AreaChange = float(100.0 * (area - ref) / ref)
    obj.LayerCount = layer_count(mesh)
    lo, hi = mesh.positions.min(axis=0), mesh.positions.max(axis=0)
    obj.Extent = FreeCAD.Vector(*(hi - lo))
    obj.NodeCount = mesh.n_nodes
    obj.ElementCount = mesh.n_elements


_stage_listeners = []


@contextmanager
def stage_listener(listen):
    """Within it, stage messages of long work go to listen(text) (a plan run's progress)
    instead of FreeCAD's console."""
    _stage_listeners.append(listen)
    try:
        yield
    finally:
        _stage_listeners.remove(listen)


def progress_lines(label):
    """A progress(message) callback for long work: each line, prefixed by `label`, to the
    stage listener if one is set, else to FreeCAD's console (the report view).  A
    recompute runs FreeCAD's own progress bar, one step per object, so a feature cannot
    drive one of its own."""
    def report(message):
        text = f"{label}: {message}"
        if _stage_listeners:
            _stage_listeners[-1](text)
        else:
            FreeCAD.Console.PrintMessage(f"Airbag Fold: {text}\n")
    return report


def stage_messages(label):
    """A progress(fraction, message) callback for long work that reports each stage (as
    progress_lines does, with the fraction done)."""
    line = progress_lines(label)
    return lambda fraction, message: line(f"{message} ({fraction:.0%})")
