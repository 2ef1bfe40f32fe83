"""The task panel of a Tuck: the Fold's panel (the line, picked, followed or typed; the
width, side, bend resolution and clearance; the live preview) without the sense, with a
box of the tuck's own Depth, Ramp and Inner.  Changes reach the Tuck as console lines in one
transaction, as the Fold's (fold_panel.py)."""
from PySide import QtCore, QtGui

from .. import icon_path
from ..core.parameters import TUCK
from .fold_panel import FoldTaskPanel, quantity_box

LABELS = {"depth": "Depth", "ramp": "Ramp"}


class TuckTaskPanel(FoldTaskPanel):
    """Task panel of one Tuck."""

    def _build(self):
        form = super()._build()
        obj = self.fold
        form.setObjectName("AirbagFoldTuckPanel")
        form.setWindowTitle(f"Tuck: {obj.Label}")
        form.setWindowIcon(QtGui.QIcon(icon_path("AirbagFold_Tuck")))
        box = QtGui.QGroupBox("Tuck")
        layout = QtGui.QFormLayout(box)
        self.tuck_widgets = {}
        for name, label in LABELS.items():
            parameter = TUCK[name]
            prop = parameter.feature_property
            widget = quantity_box("mm", 0.0, 1e5, float(parameter.default),
                                  obj.getDocumentationOfProperty(prop))
            QtCore.QObject.connect(widget, QtCore.SIGNAL("valueChanged(double)"),
                                   self._length_slot(prop, widget))
            self.tuck_widgets[prop] = widget
            layout.addRow(label, widget)
        self.inner = QtGui.QCheckBox("Into the flap of an earlier tuck")
        self.inner.setToolTip(obj.getDocumentationOfProperty("Inner"))
        self.inner.toggled.connect(lambda on: self._queue("Inner", repr(bool(on))))
        layout.addRow(self.inner)
        form.layout().insertWidget(2, box)          # after the line and the fold boxes
        return form

    def _length_slot(self, prop, widget):
        return lambda _value=None: self._queue(prop, repr(float(widget.property("rawValue"))))

    def _show_values(self):
        super()._show_values()
        for prop, widget in self.tuck_widgets.items():
            widget.blockSignals(True)
            widget.setProperty("rawValue", float(getattr(self.fold, prop).Value))
            widget.blockSignals(False)
        self.inner.blockSignals(True)
        self.inner.setChecked(bool(self.fold.Inner))
        self.inner.blockSignals(False)
