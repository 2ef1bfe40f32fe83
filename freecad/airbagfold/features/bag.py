"""Bag: the closed two-layer shell of a flat airbag, from one or two outline sketches."""

from ..adapters import bag_shape
from ..core.errors import AirbagFoldError
from ..core.limits import check_gap
from ..core.parameters import BAG
from .base import (FeatureProxy, add_parameter_property, add_property, errors_named,
                   property_value)


class Bag(FeatureProxy):
    Type = "AirbagFold::Bag"

    def add_properties(self, obj):
        add_property(obj, "App::PropertyLink", "Outline", "Bag",
                     "Closed sketch in the XY plane: the outline of the top panel, and of "
                     "both panels when BottomOutline is empty")
        add_property(obj, "App::PropertyLink", "BottomOutline", "Bag",
                     "Optional closed sketch: the bottom panel's outline when it differs")
        add_parameter_property(obj, "App::PropertyLength", BAG["gap"], "Bag")
        add_property(obj, "App::PropertyArea", "FabricArea", "Result",
                     "Area of both panels and the rim strip", read_only=True)

    def execute(self, obj):
        if obj.Outline is None:
            raise AirbagFoldError(f"{obj.Label}: no Outline sketch is set")
        gap = property_value(obj, BAG["gap"])
        top = bag_shape.outline_wire(obj.Outline)
        bottom = bag_shape.outline_wire(obj.BottomOutline) if obj.BottomOutline else top
        with errors_named(obj):
            check_gap(gap, min(bag_shape.wire_extent(top), bag_shape.wire_extent(bottom)))
        shell = bag_shape.bag_shell(top, bottom, gap)
        obj.Shape = shell
        obj.FabricArea = shell.Area
