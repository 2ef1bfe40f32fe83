"""The parameters' rules: what each refuses, in which words, and what it returns."""
import json

import numpy as np
import pytest

from freecad.airbagfold.core.errors import AirbagFoldError
from freecad.airbagfold.core.parameters import BAG, CHECK, COARSEN, FOLD, GROUPS, MESH


@pytest.mark.parametrize("parameter, value, message", [
    (FOLD["width"], 0, "width must be greater than 0 mm, got 0"),
    (FOLD["width"], "4", "width must be a number, got '4'"),
    (FOLD["width"], True, "width must be a number, got True"),
    (FOLD["width"], float("nan"), "width must be a finite number, got nan"),
    (COARSEN["target_size"], -1, "target_size must be 0 mm or more, got -1"),
    (CHECK["nu"], 0.5, "nu must be from 0 to below 0.5, got 0.5"),
    (FOLD["bend_resolution"], 65, "bend_resolution must be a whole number from 1 to 64, got 65"),
    (FOLD["bend_resolution"], 2.0, "bend_resolution must be a whole number from 1 to 64, "
                                   "got 2.0"),
    (MESH["max_elements"], -1, "max_elements must be a whole number >= 0, got -1"),
    (FOLD["side"], "up", "side must be one of left, right, got 'up'"),
    (COARSEN["remesh"], 1, "remesh must be true or false, got 1"),
    (FOLD["point"], (1, 2, 3), r"point must be two finite numbers, got (1, 2, 3)"),
    (FOLD["direction"], (0, 0), "direction must be two numbers, not both 0, got (0, 0)")])
def test_a_refused_value_is_named_with_its_rule(parameter, value, message):
    with pytest.raises(AirbagFoldError) as refused:
        parameter.check(value)
    assert str(refused.value) == message


def test_a_place_and_a_way_of_showing_the_value_can_be_given():
    class Refused(AirbagFoldError):
        pass
    with pytest.raises(Refused) as refused:
        FOLD["width"].check(0, "plan.folds[0].width", show=json.dumps, error=Refused)
    assert str(refused.value) == "plan.folds[0].width: must be greater than 0 mm, got 0"
    with pytest.raises(AirbagFoldError, match=r'^plan.folds\[0\].relax: must be true or false, '
                                              r'got "yes"$'):
        FOLD["relax"].check("yes", "plan.folds[0].relax", show=json.dumps)


def test_accepted_values_are_normalised():
    assert BAG["gap"].check(1) == 1.0 and type(BAG["gap"].check(1)) is float
    assert type(FOLD["bend_resolution"].check(np.int64(8))) is int
    assert FOLD["point"].check((np.float64(1), 2)) == [1.0, 2.0]
    assert MESH["elements"].check("tria") == "tria"


def test_every_default_keeps_its_own_rule_and_names_are_unique():
    for group in GROUPS.values():
        for name, parameter in group.items():
            assert name == parameter.name and parameter.description
            if parameter.default is not None:
                assert parameter.check(parameter.default) == parameter.default
        properties = [p.feature_property for p in group.values() if p.feature_property]
        assert len(properties) == len(set(properties))
