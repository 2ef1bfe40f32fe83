"""The task panel of a Roll or a Zigzag: the Fold's panel for its first fold (the line,
width, side, sense, ...) with a box of the sequence's own parameters (Turns, RollLength,
FirstWidth, Margin; Pitch, Count, FirstWidth), and every fold line of its last recompute
in the preview.  Changes reach the feature as console lines in one transaction, as the
Fold's (fold_panel.py)."""
from PySide import QtCore, QtGui

from .. import icon_path
from .fold_panel import FoldTaskPanel, quantity_box

LABELS = {"turns": "Turns", "length": "Length to roll", "first_width": "First width",
          "margin": "Margin", "pitch": "Pitch", "count": "Folds"}
ICONS = {"Roll": "AirbagFold_Roll", "Zigzag": "AirbagFold_Zigzag"}


class SequenceTaskPanel(FoldTaskPanel):
    """Task panel of one Roll or Zigzag."""

    def _build(self):
        form = super()._build()
        obj = self.fold
        kind = obj.Proxy.GROUP
        form.setObjectName(f"AirbagFold{kind}Panel")
        form.setWindowTitle(f"{kind}: {obj.Label}")
        form.setWindowIcon(QtGui.QIcon(icon_path(ICONS[kind])))
        box = QtGui.QGroupBox(kind)
        layout = QtGui.QFormLayout(box)
        self.sequence_widgets = {}
        for name in obj.Proxy.TYPES:
            parameter = obj.Proxy.PARAMETERS[name]
            prop = parameter.feature_property
            tip = obj.getDocumentationOfProperty(prop)
            if parameter.unit == "mm":
                widget = quantity_box("mm", 0.0, 1e5, float(parameter.default), tip)
                QtCore.QObject.connect(widget, QtCore.SIGNAL("valueChanged(double)"),
                                       self._length_slot(prop, widget))
            else:
                widget = QtGui.QSpinBox()
                widget.setRange(parameter.rule.low, parameter.rule.high)
                widget.setToolTip(tip)
                widget.valueChanged.connect(self._count_slot(prop))
            self.sequence_widgets[prop] = widget
            layout.addRow(LABELS[name], widget)
        form.layout().insertWidget(2, box)          # after the line and the fold boxes
        return form

    def _length_slot(self, prop, widget):
        return lambda _value=None: self._queue(prop, repr(float(widget.property("rawValue"))))

    def _count_slot(self, prop):
        return lambda value: self._queue(prop, repr(int(value)))

    def _show_values(self):
        super()._show_values()
        for prop, widget in self.sequence_widgets.items():
            widget.blockSignals(True)
            value = getattr(self.fold, prop)
            if isinstance(widget, QtGui.QSpinBox):
                widget.setValue(int(value))
            else:
                widget.setProperty("rawValue", float(getattr(value, "Value", value)))
            widget.blockSignals(False)

    def _show_status(self):
        super()._show_status()
        obj = self.fold
        if "Invalid" not in obj.State and "Touched" not in obj.State and obj.FoldPoints:
            self.status.setText(f"{len(obj.FoldPoints)} folds: " + self.status.text())

    def _later_lines(self):
        """A point of each fold line after the first, from the last recompute."""
        obj = self.fold
        if "Invalid" in obj.State:
            return []
        return [(p.x, p.y) for p in obj.FoldPoints[1:]]
