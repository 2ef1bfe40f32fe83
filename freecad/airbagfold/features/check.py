"""Check: the FE check of the mesh of its Base (a BagMesh, Fold or Coarsen) against its
reference geometry, as read-only properties; the task panel shows them with a histogram
and the view highlights the offending elements.

The full report (a JSON string) and the offending element ids are kept in hidden
properties, so a reopened document shows them without a recompute.
"""
import json
import time

import FreeCAD
import numpy as np

from ..core.check import CheckSpec, check_mesh
from ..core.inflation import InflationSpec, inflated_volume_ratio
from ..core.parameters import CHECK, INFLATION
from ..core.quality_limits import ResultLimits, flat_time_step, solver_readiness
from .base import (FeatureProxy, LayeredMeshStore, add_parameter_property, add_property,
                   base_mesh, errors_named, progress_lines, property_value,
                   upstream_bag_mesh)

# (property, type, documentation, figure getter)
RESULTS = (
    ("AreaChange", "App::PropertyFloat", "Fabric area change against the reference, percent",
     lambda f: f["area_change_percent"]),
    ("StrainPanels", "App::PropertyFloat", "Largest edge strain of flat panel edges, percent",
     lambda f: f["edge_strain"]["flat"]["max_percent"]),
    ("StrainRim", "App::PropertyFloat", "Largest edge strain of rim edges, percent",
     lambda f: f["edge_strain"]["rim"]["max_percent"]),
    ("StrainBends", "App::PropertyFloat", "Largest edge strain of bend edges, percent",
     lambda f: f["edge_strain"]["bend"]["max_percent"]),
    ("StrainTransient", "App::PropertyFloat",
     "Largest edge strain of transient-patch edges, percent",
     lambda f: f["edge_strain"]["transient"]["max_percent"]),
    ("StrainTransientBends", "App::PropertyFloat",
     "Largest edge strain of transient bend edges (bend fabric near a joint its bend "
     "crosses, or an earlier bend a bend takes in), percent; -1: none",
     lambda f: f["edge_strain"]["transient bend"]["max_percent"]),
    ("MaxStretch", "App::PropertyFloat",
     "Largest edge stretch (l - l_ref) / l_ref over all edges, percent: a stretched element "
     "starts the solver run under tension", lambda f: f["fidelity"]["stretch_max_percent"]),
    ("StrainP99", "App::PropertyFloat",
     "99th percentile of |edge strain| over all edges, percent",
     lambda f: f["fidelity"]["abs_p99_percent"]),
    ("StrainedShare1", "App::PropertyFloat",
     "Share of the fabric (reference area) in elements with an edge strained over 1 %, "
     "percent", lambda f: f["fidelity"]["fabric_area_share_percent"]["over_1_percent"]),
    ("StrainedShare5", "App::PropertyFloat",
     "Share of the fabric (reference area) in elements with an edge strained over 5 %, "
     "percent", lambda f: f["fidelity"]["fabric_area_share_percent"]["over_5_percent"]),
    ("StretchedShare1", "App::PropertyFloat",
     "Share of the fabric (reference area) in elements with an edge stretched over 1 %, "
     "percent", lambda f: f["fidelity"]["fabric_area_share_percent"]
     ["stretched_over_1_percent"]),
    ("FlatTimeStep", "App::PropertyFloat",
     "Least shell time step of the flat bag (the BagMesh upstream; its rim strip sets it), "
     "s; -1: no BagMesh upstream", lambda f: _ready(f, "flat_time_step_s")),
    ("ElementsBelowFlatTimeStep", "App::PropertyInteger",
     "Elements whose time step is below the flat bag's", lambda f: _ready(
         f, "elements_below_flat")),
    ("AddedMass", "App::PropertyFloat",
     "Mass that mass scaling to the flat bag's time step would add, percent of the bag's",
     lambda f: _ready(f, "added_mass_percent")),
    ("SelfIntersections", "App::PropertyInteger", "Pairs of elements that intersect",
     lambda f: f["self_intersections"]),
    ("Clearance", "App::PropertyFloat",
     "Least distance between nodes far apart on the fabric (mm; -1: no such pair)",
     lambda f: f["clearance_mm"]),
    ("MinCharacteristicLength", "App::PropertyFloat",
     "Least characteristic length, area / longest side (mm)",
     lambda f: f["quality"]["characteristic_length"]["min"]),
    ("MaxAspectRatio", "App::PropertyFloat", "Largest aspect ratio",
     lambda f: f["quality"]["aspect_ratio"]["max"]),
    ("MaxWarpage", "App::PropertyFloat", "Largest quad warpage (deg)",
     lambda f: f["quality"]["warpage_deg"]["max"]),
    ("MinJacobian", "App::PropertyFloat", "Least scaled Jacobian",
     lambda f: f["quality"]["jacobian"]["min"]),
    ("MinTimeStep", "App::PropertyFloat", "Explicit shell time step, L / c (s)",
     lambda f: f["min_time_step_s"]),
    ("LayerCount", "App::PropertyInteger", "Distinct heights of flat layers",
     lambda f: f["layers"]),
    ("OffendingCount", "App::PropertyInteger", "Elements beyond a quality limit or "
     "intersecting", lambda f: f["offending_elements"]),
    ("ElementCount", "App::PropertyInteger", "Shell elements", lambda f: f["elements"]),
    ("InflatedVolume", "App::PropertyFloat", "The paper's measure: litres the bag holds "
     "inflated with rest lengths from this mesh (-1: not measured)",
     lambda f: _inflated(f, "folded_litres")),
    ("InflatedVolumeReference", "App::PropertyFloat", "Litres the same bag holds inflated "
     "with rest lengths from the reference (-1: not measured)",
     lambda f: _inflated(f, "reference_litres")),
    ("InflatedVolumeRatio", "App::PropertyFloat", "InflatedVolume over "
     "InflatedVolumeReference (the paper: 0.986 for its folder; -1: not measured)",
     lambda f: _inflated(f, "ratio")),
    ("InflationResidual", "App::PropertyFloat", "The inflation solves' largest relative "
     "residual (converged at 1e-6; -1: not measured)",
     lambda f: None if "inflated_volume" not in f else max(f["inflated_volume"]["residuals"])),
    ("CheckSeconds", "App::PropertyFloat", "Time the last check took (s)",
     lambda f: f["check_seconds"]),
)


# the check parameters: (property type, property group)
PROPERTIES = {"E": ("App::PropertyFloat", "Fabric"), "rho": ("App::PropertyFloat", "Fabric"),
              "nu": ("App::PropertyFloat", "Fabric"),
              "clearance_separation": ("App::PropertyLength", "Check")}


# the inflated-volume measure's parameters, in their own group
INFLATION_PROPERTIES = {"measure_inflation": "App::PropertyBool", "pressure": "App::PropertyFloat"}


def _inflated(figures, key):
    measured = figures.get("inflated_volume")
    return None if measured is None else measured[key]


def _ready(figures, key):
    ready = figures.get("solver_readiness")
    return None if ready is None else ready[key]


class Check(FeatureProxy):
    Type = "AirbagFold::Check"

    def add_properties(self, obj):
        add_property(obj, "App::PropertyLink", "Base", "Check",
                     "The mesh to check: a BagMesh, Fold or Coarsen")
        for name, (type_id, group) in PROPERTIES.items():
            add_parameter_property(obj, type_id, CHECK[name], group)
        for name, type_id in INFLATION_PROPERTIES.items():
            add_parameter_property(obj, type_id, INFLATION[name], "Inflation")
        for name, kind, doc, _ in RESULTS:
            add_property(obj, kind, name, "Result", doc, read_only=True)
        add_property(obj, "App::PropertyVector", "Extent", "Result",
                     "Size of the package along X, Y, Z (mm)", read_only=True)
        add_property(obj, "App::PropertyString", "ReportJson", "Result",
                     "The whole report (JSON)", read_only=True, hidden=True)
        add_property(obj, "App::PropertyIntegerList", "OffendingElements", "Result",
                     "Ids (1-based, as in the FEM mesh and the deck) of the offending "
                     "elements", read_only=True, hidden=True)

    def spec(self, obj):
        return CheckSpec(**{name: property_value(obj, CHECK[name]) for name in PROPERTIES})

    def inflation_spec(self, obj):
        """The InflationSpec to measure with, or None when MeasureInflation is off."""
        if not property_value(obj, INFLATION["measure_inflation"]):
            return None
        return InflationSpec(pressure=property_value(obj, INFLATION["pressure"]))

    def execute(self, obj):
        mesh = base_mesh(obj)
        spec = self.spec(obj)
        started = time.perf_counter()
        with errors_named(obj):
            figures, _, offending = check_mesh(mesh, spec)
        bag_mesh = upstream_bag_mesh(obj.Base)
        if bag_mesh is not None:
            limits = ResultLimits(E=spec.E, rho=spec.rho, nu=spec.nu)
            dt_flat = flat_time_step(LayeredMeshStore.load(bag_mesh), limits)
            figures["solver_readiness"] = solver_readiness(mesh, dt_flat, limits)
            added = figures["solver_readiness"]["added_mass_percent"]
            coarse = getattr(getattr(obj.Base, "Proxy", None), "Type", "") == "AirbagFold::Coarsen"
            if added > limits.added_mass_percent and not coarse:
                FreeCAD.Console.PrintWarning(
                    f"{obj.Label}: mass scaling to the flat bag's time step {dt_flat:.3g} s "
                    f"would add {added:.3g} % of the mass (limit {limits.added_mass_percent:g} "
                    f"%); a Coarsen after {obj.Base.Label} removes most of the short "
                    "elements\n")
        inflation = self.inflation_spec(obj)
        if inflation is not None:
            with errors_named(obj):
                measured = inflated_volume_ratio(mesh, inflation, progress_lines(obj.Label))
            figures["inflated_volume"] = measured
            if not measured["converged"]:
                FreeCAD.Console.PrintWarning(
                    f"{obj.Label}: the inflation solves stopped at a residual of "
                    f"{max(measured['residuals']):.2g} (converged at {inflation.tolerance:g}): "
                    "the inflated volumes are not settled\n")
        figures["check_seconds"] = time.perf_counter() - started
        for name, _, _, get in RESULTS:
            value = get(figures)
            setattr(obj, name, value if value is not None else -1)
        obj.Extent = FreeCAD.Vector(*figures["extent_mm"])
        obj.OffendingElements = (np.flatnonzero(offending) + 1).tolist()
        obj.ReportJson = json.dumps(figures)


def stored_report(obj):
    """The report a Check object keeps (a dict), or None before its first recompute."""
    text = getattr(obj, "ReportJson", "")
    return json.loads(text) if text else None
