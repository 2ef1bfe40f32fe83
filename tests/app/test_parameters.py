"""One set of rules and defaults (core/parameters.py) behind the console API, plans and the
features; the API names of 0.1 still work, warning that they go."""
import json

import pytest

from freecad.airbagfold import api
from freecad.airbagfold.batch.plan import PlanError, parse_plan
from freecad.airbagfold.core.errors import AirbagFoldError
from freecad.airbagfold.core.parameters import (BAG, CHECK, COARSEN, FOLD, INFLATION, MESH,
                                               ROLL, TUCK, ZIGZAG)
from freecad.airbagfold.features.bag import Bag
from freecad.airbagfold.features.bag_mesh import BagMesh
from freecad.airbagfold.features.check import Check
from freecad.airbagfold.features.coarsen import Coarsen
from freecad.airbagfold.features.fold import Fold
from freecad.airbagfold.features.fold_sequence import Roll, Zigzag
from freecad.airbagfold.features.tuck import Tuck

FOLD_KEYS = {"point": [0, 0], "direction": [0, 1], "width": 4, "side": "right",
             "sense": "clockwise"}
PLAN = {"name": "p", "bag": {"outline": {"disc": {"diameter": 200}}}, "mesh": {"size": 20},
        "folds": [FOLD_KEYS], "coarsen": {}}
# where each group's parameters go in a plan: the keys and their path in messages
PLAN_PLACES = {"bag": (("bag",), "plan.bag"), "mesh": (("mesh",), "plan.mesh"),
               "fold": (("folds", 0), "plan.folds[0]"), "coarsen": (("coarsen",), "plan.coarsen"),
               "roll": (("folds", 0, "roll"), "plan.folds[0].roll"),
               "zigzag": (("folds", 0, "zigzag"), "plan.folds[0].zigzag"),
               "tuck": (("folds", 0, "tuck"), "plan.folds[0].tuck")}
# a roll's and a zigzag's own parameters (the first fold's are the Fold's, tested above)
ROLL_OWN = {name: ROLL[name] for name in ("turns", "length", "first_width", "margin")}
ZIGZAG_OWN = {name: ZIGZAG[name] for name in ("pitch", "count", "first_width")}
# a tuck's own (its line, side and clearance are the Fold's); a plan's tuck entry
TUCK_OWN = {name: TUCK[name] for name in ("width", "depth", "ramp", "bend_resolution",
                                          "inner")}
TUCK_KEYS = {"point": [0, 0], "direction": [0, 1], "side": "right"}
CANDIDATES = (0, -1, 1.5, 65, True, "4", "up", None, [1], [0, 0])


@pytest.fixture
def chain(doc):
    bag = api.add_bag(api.disc_outline(200, doc=doc))
    return bag, api.add_bag_mesh(bag, size=20)


def api_refusal(chain, group, name, value):
    bag, mesh = chain
    calls = {"bag": lambda: api.add_bag(bag.Outline, **{name: value}),
             "mesh": lambda: api.add_bag_mesh(bag, **{name: value}),
             "fold": lambda: api.add_fold(mesh, **{**FOLD_KEYS, name: value}),
             "coarsen": lambda: api.add_coarsen(mesh, **{name: value}),
             "roll": lambda: api.add_roll(mesh, **{**FOLD_KEYS, name: value}),
             "zigzag": lambda: api.add_zigzag(mesh, **{**FOLD_KEYS, name: value}),
             "tuck": lambda: api.add_tuck(mesh, **{**TUCK_KEYS, name: value})}
    with pytest.raises(AirbagFoldError) as refused:
        calls[group]()
    return str(refused.value)


def plan_refusal(group, name, value):
    plan = json.loads(json.dumps(PLAN))
    if group in ("roll", "zigzag"):
        plan["folds"][0][group] = {"pitch": 60} if group == "zigzag" else {}
    if group == "tuck":
        plan["folds"][0] = {**TUCK_KEYS, "tuck": {}}
    node = plan
    for key in PLAN_PLACES[group][0]:
        node = node[key]
    node[name] = value
    with pytest.raises(PlanError) as refused:
        parse_plan(plan)
    return str(refused.value)


@pytest.mark.parametrize("group, parameters", [("bag", BAG), ("mesh", MESH), ("fold", FOLD),
                                               ("coarsen", COARSEN), ("roll", ROLL_OWN),
                                               ("zigzag", ZIGZAG_OWN), ("tuck", TUCK_OWN)])
def test_the_api_and_a_plan_refuse_the_same_values_by_the_same_rule(doc, chain, group,
                                                                    parameters):
    place = PLAN_PLACES[group][1]
    count = len(doc.Objects)
    for name, parameter in parameters.items():
        # None gives no point or direction: the fold line comes from `line` then
        refused = [v for v in CANDIDATES if parameter.rule.problem(v, parameter.unit)
                   and not (v is None and parameter.default is None)]
        assert refused, name
        for value in refused:
            by_api = api_refusal(chain, group, name, value)
            by_plan = plan_refusal(group, name, value)
            rule = parameter.rule.problem(value, parameter.unit)
            assert by_api == f"{name} {rule}, got {value!r}"
            assert by_plan == f"{place}.{name}: {rule}, got {json.dumps(value)}"
    assert len(doc.Objects) == count            # nothing made of a refused value


def given_defaults(obj, parameters):
    """{name: (default, the feature's value)} of every parameter with a default."""
    found = {}
    for name, parameter in parameters.items():
        if parameter.default is not None:
            value = getattr(obj, parameter.feature_property)
            found[name] = (parameter.default, getattr(value, "Value", value))
    return found


def test_every_default_is_what_the_feature_gets_when_not_given(doc, chain):
    bag, mesh = chain
    fold = api.add_fold(mesh, (0, 0), (0, 1))
    made = {"bag": (bag, BAG), "mesh": (api.add_bag_mesh(bag), MESH), "fold": (fold, FOLD),
            "coarsen": (api.add_coarsen(fold), COARSEN), "check": (api.add_check(fold), CHECK),
            "inflation": (api.add_check(fold, name="Inflation"), INFLATION),
            "roll": (api.add_roll(mesh, (0, 0), (0, 1)), ROLL),
            "zigzag": (api.add_zigzag(mesh, (0, 0), (0, 1)), ZIGZAG),
            "tuck": (api.add_tuck(mesh, (0, 0), (0, 1)), TUCK)}
    # the proxies' own property defaults too (an object made without the API)
    bare = {"bag": (doc.addObject("Part::FeaturePython", "BareBag"), Bag, BAG),
            "mesh": (doc.addObject("Fem::FemMeshObjectPython", "BareMesh"), BagMesh, MESH),
            "fold": (doc.addObject("Fem::FemMeshObjectPython", "BareFold"), Fold, FOLD),
            "coarsen": (doc.addObject("Fem::FemMeshObjectPython", "BareCoarsen"), Coarsen,
                        COARSEN),
            "check": (doc.addObject("App::FeaturePython", "BareCheck"), Check, CHECK),
            "inflation": (doc.addObject("App::FeaturePython", "BareInflation"), Check,
                          INFLATION),
            "roll": (doc.addObject("Fem::FemMeshObjectPython", "BareRoll"), Roll, ROLL),
            "zigzag": (doc.addObject("Fem::FemMeshObjectPython", "BareZigzag"), Zigzag,
                       ZIGZAG),
            "tuck": (doc.addObject("Fem::FemMeshObjectPython", "BareTuck"), Tuck, TUCK)}
    for group, (obj, parameters) in made.items():
        for name, (default, value) in given_defaults(obj, parameters).items():
            assert value == default, (group, name)
    for group, (obj, proxy, parameters) in bare.items():
        proxy(obj)
        for name, (default, value) in given_defaults(obj, parameters).items():
            assert value == default, (group, name)
    parsed = parse_plan(PLAN)
    assert parsed["bag"]["gap"] == BAG["gap"].default
    assert {k: parsed["mesh"][k] for k in ("elements", "max_elements")} == {
        k: MESH[k].default for k in ("elements", "max_elements")}
    # a plan leaves out what it does not give: the API's defaults above apply
    assert set(parsed["folds"][0]) == set(FOLD_KEYS) and parsed["coarsen"] == {}


def test_the_features_check_their_properties_by_the_same_rules(doc, chain):
    bag, mesh = chain
    fold = api.add_fold(mesh, (40, 0), (0, 1))
    check = api.add_check(mesh)
    fold.Clearance = 0
    check.PoissonRatio = 0.7
    doc.recompute()
    assert fold.getStatusString() == "Fold.Clearance: must be greater than 0 mm, got 0.0"
    assert check.getStatusString() == "Check.PoissonRatio: must be from 0 to below 0.5, got 0.7"


def test_the_names_of_0_1_still_work_and_warn(doc):
    outline = api.disc_outline(200, doc=doc)
    with pytest.warns(DeprecationWarning, match="api.make_bag is deprecated and goes in 0.3: "
                                                "use api.add_bag"):
        bag = api.make_bag(outline, gap=0.5)
    with pytest.warns(DeprecationWarning, match="use api.add_bag_mesh"):
        mesh = api.make_bag_mesh(bag, size=20)
    with pytest.warns(DeprecationWarning, match="use api.add_check"):
        check = api.make_check(mesh)
    assert (bag.Gap.Value, mesh.ElementSize.Value) == (0.5, 20.0)
    assert isinstance(check.Proxy, Check) and check.Base == mesh
    doc.recompute()
    with pytest.warns(DeprecationWarning, match="use api.require_valid"):
        assert api.check(mesh) is mesh
    fold = api.add_fold(mesh, (40, 0), (0, 1))
    with pytest.warns(DeprecationWarning), pytest.raises(AirbagFoldError,
                                                         match="Fold: needs a recompute"):
        api.check(fold)
    assert api.make_bag.__name__ == "make_bag" and "make_bag" in api.__all__
