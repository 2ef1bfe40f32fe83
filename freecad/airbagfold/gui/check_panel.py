"""Task panel of a Check: its figures in a table, a histogram of element sizes and time
steps (matplotlib, drawn off-screen to a PNG and shown in the panel), and the offending
elements highlighted in the 3D view on the Base mesh."""
import os
import tempfile

import FreeCADGui
from PySide import QtCore, QtGui

from ..core.check import element_figures
from ..core.vents import open_vents
from ..features.base import LayeredMeshStore
from ..features.check import stored_report
from ..io.render import render_png

HIGHLIGHT = (1.0, 0.15, 0.1)     # offending elements in red on the fabric blue


def table_rows(report):
    """(figure, value) rows of the table, in the order an engineer reads them."""
    q = report["quality"]
    strain = report["edge_strain"]

    def pct(v):
        return "-" if v is None else f"{v:.4g} %"

    def worst(key, how, unit=""):
        """The figure and the deck id of its element (reports before 0.3 have none)."""
        entry = q[key]
        at = f", element {entry['element_id']}" if "element_id" in entry else ""
        return f"{entry[how]:.4g}{unit}{at}"

    return [
        ("Elements / nodes", f"{report['elements']} / {report['nodes']}"),
        ("Area change", f"{report['area_change_percent']:.4f} %"),
        ("Edge strain, panels (max)", pct(strain["flat"]["max_percent"])),
        ("Edge strain, rim (max)", pct(strain["rim"]["max_percent"])),
        ("Edge strain, bends (max)", pct(strain["bend"]["max_percent"])),
        ("Edge strain, transient patches (max)", pct(strain["transient"]["max_percent"])),
        ("Edge strain, transient bends (max)", pct(strain["transient bend"]["max_percent"])),
        ("Self-intersections", str(report["self_intersections"])),
        ("Least clearance", "-" if report["clearance_mm"] is None
         else f"{report['clearance_mm']:.4g} mm"),
        ("Least characteristic length", worst("characteristic_length", "min", " mm")),
        ("Largest aspect ratio", worst("aspect_ratio", "max")),
        ("Largest quad warpage", worst("warpage_deg", "max", " deg")),
        ("Least scaled Jacobian", worst("jacobian", "min")),
        ("Explicit time step (least)", f"{report['min_time_step_s']:.4g} s"),
        ("Package extent X, Y, Z", " x ".join(f"{v:.1f}" for v in report["extent_mm"]) + " mm"),
        ("Layers", str(report["layers"])),
        ("Offending elements", str(report["offending_elements"])),
        ("Worst offending (element ids)", ", ".join(
            map(str, report.get("offending_element_ids", [])[:8])) or "-"),
        ("Vent holes (open)", str(report.get("vents", 0))),
    ] + _fidelity_rows(report.get("fidelity")) + _readiness_rows(
        report.get("solver_readiness")) + _inflation_rows(report.get("inflated_volume"))


def _fidelity_rows(fidelity):
    """Signed strain as the analyst judges a fold: stretch apart, the fabric's shares."""
    if not fidelity:
        return []
    shares = fidelity["fabric_area_share_percent"]
    return [("Largest stretch", f"{fidelity['stretch_max_percent']:.4g} %"),
            ("99th percentile |strain|", f"{fidelity['abs_p99_percent']:.4g} %"),
            ("Fabric with an edge > 1 % / > 5 %",
             f"{shares['over_1_percent']:.3g} % / {shares['over_5_percent']:.3g} % of the area"),
            ("Fabric stretched > 1 %", f"{shares['stretched_over_1_percent']:.3g} % of the area")]


def _readiness_rows(ready):
    """The time step the mesh forces against the flat bag's, and the mass scaling cost."""
    if not ready:
        return []
    return [("Time step, flat bag", f"{ready['flat_time_step_s']:.4g} s"),
            ("Elements below the flat bag's", str(ready["elements_below_flat"])),
            ("Mass scaling to it adds", f"{ready['added_mass_percent']:.3g} % of the mass")]


def _inflation_rows(measured):
    """The inflated-volume measure's rows, when the Check measured it."""
    if not measured:
        return []
    state = "converged" if measured["converged"] else "not converged"
    return [("Inflated volume, folded / reference",
             f"{measured['folded_litres']:.2f} / {measured['reference_litres']:.2f} L "
             f"(ratio {measured['ratio']:.4f})"),
            ("Inflation residual", f"{max(measured['residuals']):.2g} ({state})")]


def histogram_png(mesh, spec, path):
    """Histograms of the characteristic length and the time step, written to path."""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    per = element_figures(open_vents(mesh)[0], spec)       # as exported: vents open
    fig = Figure(figsize=(6.0, 2.6), dpi=90)
    for k, (key, label, scale) in enumerate((
            ("characteristic_length", "characteristic length (mm)", 1.0),
            ("time_step", "time step (us)", 1e6))):
        ax = fig.add_subplot(1, 2, k + 1)
        values = per[key] * scale
        ax.hist(values, bins=40, color="#4a7ab5")
        ax.set_yscale("log")
        ax.set_xlabel(label)
        ax.set_ylabel("elements")
    fig.tight_layout()
    fig.savefig(path)
    return path


def highlight(check_obj, on=True):
    """Colour the offending elements of the Check's Base mesh in its 3D view."""
    base = check_obj.Base
    vobj = getattr(base, "ViewObject", None)
    if vobj is None:
        return 0
    ids = list(check_obj.OffendingElements) if on else []
    try:    # FEM's mesh view provider sets element colours (reading them back is not
        vobj.ElementColor = {i: HIGHLIGHT for i in ids}     # implemented in 0.20)
    except (AttributeError, TypeError):
        return 0
    return len(ids)


class CheckTaskPanel:
    def __init__(self, obj):
        self.obj = obj
        self.form = QtGui.QWidget()
        self.form.setWindowTitle(f"Check: {obj.Label}")
        layout = QtGui.QVBoxLayout(self.form)
        report = stored_report(obj)
        rows = table_rows(report) if report else [("Report", "recompute the Check")]
        self.table = QtGui.QTableWidget(len(rows), 2, self.form)
        self.table.setObjectName("CheckTable")
        self.table.setHorizontalHeaderLabels(["Figure", "Value"])
        for r, (name, value) in enumerate(rows):
            for c, text in enumerate((name, value)):
                item = QtGui.QTableWidgetItem(text)
                item.setFlags(item.flags() & ~QtCore.Qt.ItemIsEditable)
                self.table.setItem(r, c, item)
        self.table.resizeColumnsToContents()
        self.table.setMinimumHeight(300)         # the figures first: a dozen rows in view
        layout.addWidget(self.table)
        pictures = QtGui.QTabWidget(self.form)
        self.plot = QtGui.QLabel(self.form)
        self.plot.setObjectName("CheckHistogram")
        self.png = None
        mesh = LayeredMeshStore.load(obj.Base) if obj.Base is not None else None
        if mesh is not None:
            folder = tempfile.mkdtemp(prefix="airbagfold-check-")
            self.png = histogram_png(mesh, obj.Proxy.spec(obj),
                                     os.path.join(folder, "histogram.png"))
            self.plot.setPixmap(QtGui.QPixmap(self.png))
        # where the fabric is strained: blue compression, red stretch (as the plan's pictures)
        self.strain = QtGui.QLabel(self.form)
        self.strain.setObjectName("CheckStrainPicture")
        self.strain_png = None
        if mesh is not None:
            self.strain_png = render_png(mesh, os.path.join(folder, "strain.png"),
                                         title=obj.Base.Label, z_scale=5.0,
                                         size_px=(900, 640), colour_by="strain")
            self.strain.setPixmap(QtGui.QPixmap(self.strain_png).scaledToWidth(
                540, QtCore.Qt.SmoothTransformation))
        pictures.addTab(self.strain, "Signed strain")
        pictures.addTab(self.plot, "Sizes and time steps")
        layout.addWidget(pictures)
        self.highlighted = highlight(obj, True)

    def _close(self):
        highlight(self.obj, False)
        FreeCADGui.Control.closeDialog()
        FreeCADGui.ActiveDocument.resetEdit()

    def accept(self):
        self._close()
        return True

    def reject(self):
        self._close()
        return True

    def getStandardButtons(self):
        return int(QtGui.QDialogButtonBox.Close)
