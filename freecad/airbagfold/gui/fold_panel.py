"""The fold task panel: edits every parameter of one Fold with units, takes the fold line
from a selected sketch line / straight edge / datum line, from two points picked in the 3D
view, or typed, and previews the folded result while values change.

Every change reaches the Fold as a console line through FreeCADGui.doCommand (so a macro
replays it); the whole edit is one transaction: OK commits it, Cancel aborts it and the
document is as it was. The Fold command creates the fold inside its transaction and opens
this panel on it; editing an existing fold (double-click) opens a transaction of its own.
"""
import math

import FreeCAD
import FreeCADGui
from pivy import coin
from PySide import QtCore, QtGui

from .. import icon_path
from ..core.parameters import FOLD
from ..features.base import LayeredMeshStore, covered_objects
from .command_base import console_ref
from .display import refresh_icon
from .fold_line_preview import FoldLinePreview
from .selection import selected_line

PREVIEW_DELAY_MS = 300  # typing in a field recomputes once the user pauses
SIDES = FOLD["side"].rule.choices
SENSES = FOLD["sense"].rule.choices


def quantity_box(unit, minimum, maximum, value, tooltip):
    box = FreeCADGui.UiLoader().createWidget("Gui::QuantitySpinBox")
    box.setProperty("unit", unit)
    box.setProperty("minimum", minimum)
    box.setProperty("maximum", maximum)
    box.setProperty("rawValue", value)
    box.setToolTip(tooltip)
    return box


def _angle_of(direction):
    return math.degrees(math.atan2(direction.y, direction.x))


def _direction_of(angle_deg):
    a = math.radians(angle_deg)
    # rounded so that 90 deg gives (0, 1) and not (6e-17, 1)
    return round(math.cos(a), 12) + 0.0, round(math.sin(a), 12) + 0.0


class FoldTaskPanel:
    """Task panel of one Fold. `FoldTaskPanel.active` is the open one (or None)."""

    active = None

    def __init__(self, fold):
        self.fold = fold
        self.doc = fold.Document
        self.name = fold.Name
        self.ref = console_ref(fold)
        # The Fold command opened the transaction and created the fold in it: join it.
        self.joined = self.doc.HasPendingTransaction
        if not self.joined:
            self.doc.openTransaction(f"Edit {fold.Label}")
        self.visibility = {o.Name: o.ViewObject.Visibility
                           for o in [fold] + self._upstream() if o.ViewObject is not None}
        self.pending = {}         # property name -> console expression of its new value
        self.picked = []          # points picked in the 3D view (two make the line)
        self.pick_callback = None
        self.timer = QtCore.QTimer()
        self.timer.setSingleShot(True)
        self.timer.setInterval(PREVIEW_DELAY_MS)
        self.timer.timeout.connect(self.apply)
        view = FreeCADGui.getDocument(self.doc.Name).ActiveView
        self.view = view if hasattr(view, "getSceneGraph") else None  # a 3D view
        self.form = self._build()
        self.preview = FoldLinePreview(self.view) if self.view is not None else None
        self.pick_points.setEnabled(self.view is not None)
        self._show_values()
        self._show_status()
        FoldTaskPanel.active = self

    # -- widgets ---------------------------------------------------------------------------

    def _build(self):
        obj = self.fold
        form = QtGui.QWidget()
        form.setObjectName("AirbagFoldFoldPanel")
        form.setWindowTitle(f"Fold: {obj.Label}")
        form.setWindowIcon(QtGui.QIcon(icon_path("AirbagFold_Fold")))
        layout = QtGui.QVBoxLayout(form)

        line_box = QtGui.QGroupBox("Fold line")
        line_layout = QtGui.QFormLayout(line_box)
        self.base_label = QtGui.QLabel(obj.Base.Label if obj.Base else "(none)")
        line_layout.addRow("Folds", self.base_label)
        self.source_label = QtGui.QLabel()
        self.source_label.setWordWrap(True)
        line_layout.addRow("Follows", self.source_label)
        buttons = QtGui.QGridLayout()
        self.use_selection = QtGui.QPushButton("From selection")
        self.use_selection.setToolTip("Make the fold follow the selected sketch line, "
                                      "straight edge or datum line")
        self.pick_points = QtGui.QPushButton(QtGui.QIcon(icon_path("AirbagFold_PickPoints")),
                                             "Pick 2 points")
        self.pick_points.setToolTip("Click two points in the 3D view: the fold line runs "
                                    "from the first to the second")
        self.pick_points.setCheckable(True)
        self.unlink = QtGui.QPushButton("Type it")
        self.unlink.setToolTip("Stop following geometry; type the point and angle")
        buttons.addWidget(self.use_selection, 0, 0)
        buttons.addWidget(self.pick_points, 0, 1)
        buttons.addWidget(self.unlink, 1, 0)
        line_layout.addRow(buttons)
        self.point_x = quantity_box("mm", -1e7, 1e7, 0.0, "X of a point of the fold line")
        self.point_y = quantity_box("mm", -1e7, 1e7, 0.0, "Y of a point of the fold line")
        self.angle = quantity_box("deg", -360.0, 360.0, 90.0,
                                  "Direction of the fold line, from +X towards +Y")
        line_layout.addRow("Point X", self.point_x)
        line_layout.addRow("Point Y", self.point_y)
        line_layout.addRow("Direction", self.angle)
        layout.addWidget(line_box)

        fold_box = QtGui.QGroupBox("Fold")
        fold_layout = QtGui.QFormLayout(fold_box)
        self.width = quantity_box("mm", 0.0, 1e5, FOLD["width"].default,
                                  obj.getDocumentationOfProperty("Width"))
        self.side = QtGui.QComboBox()
        self.side.addItems(list(SIDES))
        self.side.setToolTip(obj.getDocumentationOfProperty("Side"))
        self.sense = QtGui.QComboBox()
        self.sense.addItems(list(SENSES))
        self.sense.setToolTip(obj.getDocumentationOfProperty("Sense")
                              if "Sense" in obj.PropertiesList else "")
        self.bend_resolution = QtGui.QSpinBox()
        self.bend_resolution.setRange(FOLD["bend_resolution"].rule.low,
                                      FOLD["bend_resolution"].rule.high)
        self.bend_resolution.setToolTip(obj.getDocumentationOfProperty("BendResolution"))
        self.clearance = quantity_box("mm", 0.0, 1e4, FOLD["clearance"].default,
                                      obj.getDocumentationOfProperty("Clearance"))
        fold_layout.addRow("Width", self.width)
        fold_layout.addRow("Moving side", self.side)
        fold_layout.addRow("Sense", self.sense)
        fold_layout.addRow("Bend resolution", self.bend_resolution)
        fold_layout.addRow("Clearance", self.clearance)
        self.relax = QtGui.QCheckBox("Relax strained fabric")
        self.relax.setToolTip(obj.getDocumentationOfProperty("Relax")
                              if "Relax" in obj.PropertiesList else "")
        self.relax.setVisible("Relax" in obj.PropertiesList)
        fold_layout.addRow(self.relax)
        # a Tuck has no sense (each group turns its own way)
        for widget in (self.sense, fold_layout.labelForField(self.sense)):
            widget.setVisible("Sense" in obj.PropertiesList)
        layout.addWidget(fold_box)

        self.live = QtGui.QCheckBox("Live preview")
        self.live.setChecked(True)
        self.live.setToolTip("Recompute the fold and the folds after it while values change")
        layout.addWidget(self.live)
        self.status = QtGui.QLabel()
        self.status.setWordWrap(True)
        self.status.setObjectName("AirbagFoldFoldStatus")
        layout.addWidget(self.status)

        for box, slot in ((self.point_x, self._point_changed), (self.point_y, self._point_changed),
                          (self.angle, self._angle_changed), (self.width, self._width_changed),
                          (self.clearance, self._clearance_changed)):
            QtCore.QObject.connect(box, QtCore.SIGNAL("valueChanged(double)"), slot)
        self.side.currentIndexChanged.connect(self._side_changed)
        self.sense.currentIndexChanged.connect(self._sense_changed)
        self.bend_resolution.valueChanged.connect(self._bend_resolution_changed)
        self.relax.toggled.connect(self._relax_changed)
        self.use_selection.clicked.connect(self.follow_selection)
        self.pick_points.toggled.connect(self._pick_toggled)
        self.unlink.clicked.connect(self.type_line)
        self.live.toggled.connect(lambda on: on and self.apply())
        return form

    def _show_values(self):
        """Widgets from the fold's current values, without queueing changes."""
        obj = self.fold
        widgets = (self.point_x, self.point_y, self.angle, self.width, self.side, self.sense,
                   self.bend_resolution, self.clearance, self.relax)
        for w in widgets:
            w.blockSignals(True)
        self.point_x.setProperty("rawValue", obj.Point.x)
        self.point_y.setProperty("rawValue", obj.Point.y)
        self.angle.setProperty("rawValue", _angle_of(obj.Direction))
        self.width.setProperty("rawValue", float(obj.Width.Value))
        self.side.setCurrentIndex(list(SIDES).index(obj.Side))
        if "Sense" in obj.PropertiesList:
            self.sense.setCurrentIndex(list(SENSES).index(obj.Sense))
        self.bend_resolution.setValue(int(obj.BendResolution))
        self.clearance.setProperty("rawValue", float(obj.Clearance.Value))
        self.relax.setChecked(bool(getattr(obj, "Relax", True)))
        for w in widgets:
            w.blockSignals(False)
        self._show_source(obj.LineSource)

    def _show_source(self, source):
        linked = bool(source)
        if linked:
            sub = next((s for s in source[1] if s), "")
            self.source_label.setText(f"{source[0].Label}{'.' + sub if sub else ''}")
        else:
            self.source_label.setText("typed point and direction")
        for w in (self.point_x, self.point_y, self.angle):
            w.setEnabled(not linked)  # the linked geometry gives them
        self.unlink.setEnabled(linked)

    def _show_status(self):
        obj = self.fold
        failed = "Invalid" in obj.State
        refresh_icon(obj)
        if failed:
            self.status.setStyleSheet("color: #c00000; font-weight: bold")
            self.status.setText(obj.getStatusString())
        elif "Touched" in obj.State or LayeredMeshStore.load(obj) is None:
            self.status.setStyleSheet("")
            self.status.setText("Not computed yet")
        else:
            self.status.setStyleSheet("color: #006000")
            self.status.setText(f"{obj.LayerCount} layers, area change {obj.AreaChange:+.4f} %, "
                                f"{obj.NodeCount} nodes, {obj.FoldSeconds:.2f} s")
        self._draw_line(failed)

    def _draw_line(self, failed=False):
        base = LayeredMeshStore.load(self.fold.Base) if self.fold.Base else None
        if base is None or self.preview is None:
            return
        lo, hi = base.positions.min(axis=0), base.positions.max(axis=0)
        x, y = self.point_x.property("rawValue"), self.point_y.property("rawValue")
        self.preview.update(tuple(lo) + tuple(hi), (x, y),
                            _direction_of(self.angle.property("rawValue")),
                            SIDES[self.side.currentIndex()], failed, self._later_lines())

    def _later_lines(self):
        """Points of the fold lines drawn after the first (a Roll's, a Zigzag's): none."""
        return ()

    # -- changes ---------------------------------------------------------------------------

    def _queue(self, prop, expression):
        self.pending[prop] = expression
        self._draw_line("Invalid" in self.fold.State)
        self.timer.start()

    def _point_changed(self, _value=None):
        x, y = self.point_x.property("rawValue"), self.point_y.property("rawValue")
        self._queue("Point", f"App.Vector({x!r}, {y!r}, 0)")

    def _angle_changed(self, _value=None):
        dx, dy = _direction_of(self.angle.property("rawValue"))
        self._queue("Direction", f"App.Vector({dx!r}, {dy!r}, 0)")

    def _width_changed(self, _value=None):
        self._queue("Width", repr(float(self.width.property("rawValue"))))

    def _clearance_changed(self, _value=None):
        self._queue("Clearance", repr(float(self.clearance.property("rawValue"))))

    def _side_changed(self, index):
        self._queue("Side", repr(SIDES[index]))

    def _sense_changed(self, index):
        self._queue("Sense", repr(SENSES[index]))

    def _bend_resolution_changed(self, value):
        self._queue("BendResolution", repr(int(value)))

    def _relax_changed(self, on):
        self._queue("Relax", repr(bool(on)))

    def set_line(self, point, direction):
        """Typed fold line (point and direction in XY); stops following geometry."""
        angle = math.degrees(math.atan2(direction[1], direction[0]))
        if self.fold.LineSource or "LineSource" in self.pending:
            self._queue("LineSource", "None")
        self._show_source(None)
        for box, value in ((self.point_x, point[0]), (self.point_y, point[1]),
                           (self.angle, angle)):
            box.blockSignals(True)
            box.setProperty("rawValue", float(value))
            box.blockSignals(False)
        self._point_changed()
        self._angle_changed()

    def type_line(self):
        self.set_line((self.point_x.property("rawValue"), self.point_y.property("rawValue")),
                      _direction_of(self.angle.property("rawValue")))

    def follow(self, obj, subname=""):
        """Make the fold follow a sketch line, straight edge or datum line."""
        self._queue("LineSource", f"({console_ref(obj)}, [{subname!r}])" if subname
                    else f"({console_ref(obj)}, [])")
        self._show_source((obj, [subname]))
        self.apply()

    def follow_selection(self):
        line = selected_line()
        if line is None:
            FreeCAD.Console.PrintWarning("Fold: select a sketch line, a straight edge or a "
                                         "datum line first\n")
            return False
        self.follow(*line)
        return True

    # -- picking two points ----------------------------------------------------------------

    def _pick_toggled(self, on):
        if on and self.pick_callback is None:
            self.picked = []
            self.pick_callback = self.view.addEventCallbackPivy(
                coin.SoMouseButtonEvent.getClassTypeId(), self._on_click)
            self.status.setText("Click the first point of the fold line")
        elif not on:
            self._stop_picking()

    def _stop_picking(self):
        if self.pick_callback is not None:
            self.view.removeEventCallbackPivy(coin.SoMouseButtonEvent.getClassTypeId(),
                                              self.pick_callback)
            self.pick_callback = None
        if self.pick_points.isChecked():
            self.pick_points.blockSignals(True)
            self.pick_points.setChecked(False)
            self.pick_points.blockSignals(False)

    def _on_click(self, callback):
        event = callback.getEvent()
        if (event.getButton() != coin.SoMouseButtonEvent.BUTTON1
                or event.getState() != coin.SoButtonEvent.DOWN):
            return
        callback.setHandled()  # a pick, not a selection
        x, y = event.getPosition().getValue()
        self.pick_at(int(x), int(y))

    def pick_at(self, x, y):
        """A click at view pixel (x, y) (origin bottom left, as Coin gives it): the point of
        the bag under it, else the point in the view's focal plane, projected on XY."""
        info = self.view.getObjectInfo((x, y))
        p = self.view.getPoint(x, y)
        if info and "x" in info:
            # Coin picks mesh edges and nodes within a few pixels of the cursor and reports
            # the point on them: keep only its depth along the click's ray
            hit = FreeCAD.Vector(float(info["x"]), float(info["y"]), float(info["z"]))
            ray = self.view.getViewDirection()
            p = p + ray * ((hit - p).dot(ray) / ray.dot(ray))
        point = (p.x, p.y)
        self.picked.append(point)
        if len(self.picked) == 1:
            self.status.setText(f"First point ({point[0]:.1f}, {point[1]:.1f}) mm; click the "
                                "second")
            return
        (x0, y0), (x1, y1) = self.picked[:2]
        self._stop_picking()
        if math.hypot(x1 - x0, y1 - y0) < 1e-6:
            self.status.setText("The two points coincide: pick again")
            self.picked = []
            return
        self.set_line((x0, y0), (x1 - x0, y1 - y0))
        self.apply()

    # -- document --------------------------------------------------------------------------

    def _upstream(self):
        return covered_objects(self.fold)

    def apply(self):
        """Send the queued changes to the fold as console lines; recompute if live."""
        self.timer.stop()
        for prop, expression in self.pending.items():
            FreeCADGui.doCommand(f"{self.ref}.{prop} = {expression}")
        self.pending = {}
        if self.live.isChecked():
            FreeCADGui.doCommand(f"App.getDocument({self.doc.Name!r}).recompute()")
            if self.fold.LineSource:
                self._show_values()  # the linked line may have moved Point and Direction
        self._show_status()

    def accept(self):
        self._stop_picking()
        self.apply()
        if not self.live.isChecked():
            FreeCADGui.doCommand(f"App.getDocument({self.doc.Name!r}).recompute()")
        self._close()
        self.doc.commitTransaction()
        if "Invalid" in self.fold.State:
            FreeCAD.Console.PrintError(f"{self.fold.Label}: {self.fold.getStatusString()}\n")
        return True

    def reject(self):
        self._stop_picking()
        self.timer.stop()
        self.pending = {}
        # Abort before resetEdit: leaving edit mode commits the transaction it was opened in.
        self.doc.abortTransaction()
        self._close()
        for name, visible in self.visibility.items():
            obj = self.doc.getObject(name)
            if obj is not None and obj.ViewObject is not None:
                obj.ViewObject.Visibility = visible
        if any("Touched" in o.State for o in self.doc.Objects):
            self.doc.recompute()
        return True

    def _close(self):
        if self.preview is not None:
            self.preview.remove()
            self.preview = None
        FoldTaskPanel.active = None
        FreeCADGui.getDocument(self.doc.Name).resetEdit()

    def getStandardButtons(self):
        return int(QtGui.QDialogButtonBox.Ok | QtGui.QDialogButtonBox.Cancel)
