import json

import pytest

from freecad.airbagfold.batch.plan import PlanError, load_plan, parse_plan

SEED = {"name": "seed_disc", "bag": {"outline": {"disc": {"diameter": 640}}, "gap": 0.4},
        "mesh": {"size": 10, "elements": "quad"}, "folds": [], "export": ["k"]}


def test_seed_plan_and_defaults():
    plan = parse_plan(SEED)
    assert plan["bag"]["outline"] == {"disc": {"diameter": 640.0}}
    assert plan["bag"]["bottom_outline"] is None
    minimal = parse_plan({"name": "r", "bag": {"outline": {"rectangle": {"width": 3,
                                                                         "height": 2}}},
                          "mesh": {"size": 1}})
    assert minimal["bag"]["gap"] == 0.4 and minimal["mesh"]["elements"] == "quad"
    assert minimal["export"] == ["k"] and minimal["folds"] == []


def with_change(path, value):
    plan = json.loads(json.dumps(SEED))
    node = plan
    for key in path[:-1]:
        node = node[key]
    if value is KeyError:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return plan


@pytest.mark.parametrize("path, value, message", [
    (("colour",), "red", "plan: unknown key 'colour'"),
    (("bag", "gap"), -0.4, r"plan.bag.gap: must be greater than 0 mm, got -0.4"),
    (("bag", "gap"), "0.4", r'plan.bag.gap: must be a number, got "0.4"'),
    (("bag", "gap"), True, "plan.bag.gap: must be a number, got true"),
    (("mesh", "size"), 0, "plan.mesh.size: must be greater than 0 mm, got 0"),
    (("mesh", "elements"), "hex", 'plan.mesh.elements: must be one of quad, tria, got "hex"'),
    (("mesh",), KeyError, "plan: missing key 'mesh'"),
    (("bag", "outline"), {"disc": {"diameter": 640}, "rectangle": {}}, "plan.bag.outline"),
    (("bag", "outline"), {"ellipse": {"a": 1}}, "unknown outline kind 'ellipse'"),
    (("bag", "outline"), {"disc": {"radius": 3}}, "plan.bag.outline.disc: unknown key 'radius'"),
    (("bag", "outline"), {"polygon": {"points": [[0, 0], [1, 0]]}}, "at least 3"),
    (("bag", "outline"), {"polygon": {"points": [[0, 0], [1, 0], [1]]}},
     r"plan.bag.outline.polygon.points\[2\]: must be two finite numbers, got \[1\]"),
    (("bag", "outline"), {"sketch": {"file": "nowhere.FCStd"}}, "file 'nowhere.FCStd' not found"),
    (("export",), ["k", "pdf"],
     r'plan.export\[1\]: must be one of k, pc, rad, inp, bdf, vtu, got "pdf"'),
    (("export_options",), {"node_ofset": 5}, r"plan.export_options: unknown export option "
     r"'node_ofset'"),
    (("export_options",), {"node_offset": -1}, r"plan.export_options: node_offset must be a "
     r"whole number >= 0, got -1"),
    (("export_options",), {"units": ["in", "lb", "s"]}, r"plan.export_options: units"),
    (("export_options",), [1], r"plan.export_options: expected an object"),
    (("name",), "../evil", "must be a file name"),
    (("folds",), [{"point": [0, 0], "direction": [0, 0], "width": 4, "side": "left",
                   "sense": "clockwise"}],
     r"plan.folds\[0\].direction: must be two numbers, not both 0, got \[0, 0\]"),
    (("folds",), [{"point": [0, 0], "direction": [0, 1], "width": 4, "side": "up",
                   "sense": "clockwise"}],
     r'plan.folds\[0\].side: must be one of left, right, got "up"'),
    (("folds",), [{"point": [0, 0], "direction": [0, 1], "width": 4, "side": "left",
                   "sense": "clockwise", "relax": "yes"}],
     r'plan.folds\[0\].relax: must be true or false, got "yes"'),
    (("coarsen",), {"remesh": 1}, "plan.coarsen.remesh: must be true or false, got 1"),
])
def test_bad_plans_name_the_offending_value(path, value, message):
    with pytest.raises(PlanError, match=message):
        parse_plan(with_change(path, value), base_dir="/nonexistent")


def test_load_plan_errors(tmp_path):
    with pytest.raises(PlanError, match="not found"):
        load_plan(str(tmp_path / "missing.json"))
    broken = tmp_path / "broken.json"
    broken.write_text('{"name": ')
    with pytest.raises(PlanError, match="not valid JSON"):
        load_plan(str(broken))


def test_sketch_file_is_resolved_relative_to_the_plan(tmp_path):
    (tmp_path / "outline.FCStd").write_bytes(b"PK")
    plan_file = tmp_path / "p.json"
    plan_file.write_text(json.dumps(with_change(("bag", "outline"),
                                                {"sketch": {"file": "outline.FCStd"}})))
    plan = load_plan(str(plan_file))
    assert plan["bag"]["outline"]["sketch"] == {"file": str(tmp_path / "outline.FCStd"),
                                                "name": "Sketch"}


def test_inflation_only_with_lsdyna_alone():
    plan = with_change(("export_options",), {"inflation": True, "node_offset": 7})
    assert parse_plan(plan, base_dir="/nonexistent")["export_options"] == {
        "inflation": True, "node_offset": 7}
    plan["export"] = ["k", "pc"]
    with pytest.raises(PlanError, match=r"plan.export_options.inflation: inflation decks are "
                       r"LS-DYNA only, but the plan also exports pc"):
        parse_plan(plan, base_dir="/nonexistent")


def test_coarsen_keys_pass_through():
    plan = parse_plan(dict(SEED, coarsen={"bend_rows": 2, "remesh": False}))
    assert plan["coarsen"] == {"bend_rows": 2, "remesh": False}


def test_a_folded_plan_coarsens_unless_told_not_to():
    fold = {"point": [100, 0], "direction": [0, 1], "width": 4, "side": "right",
            "sense": "clockwise"}
    assert parse_plan(dict(SEED, folds=[fold]))["coarsen"] == {}
    assert parse_plan(dict(SEED, folds=[fold], coarsen=False))["coarsen"] is None
    assert parse_plan(dict(SEED, folds=[fold], coarsen=True))["coarsen"] == {}
    assert parse_plan(dict(SEED))["coarsen"] is None           # a flat bag: nothing to do


FIRST = {"point": [260, 0], "direction": [0, 1], "width": 4, "side": "right",
         "sense": "clockwise"}


def test_a_fold_entry_makes_a_roll_or_a_zigzag():
    plan = parse_plan(dict(SEED, folds=[dict(FIRST, roll={"turns": 5, "margin": 3}),
                                        dict(FIRST, zigzag={"pitch": 65}), FIRST]))
    roll, zigzag, fold = plan["folds"]
    assert roll["roll"] == {"turns": 5, "margin": 3.0} and roll["width"] == 4.0
    assert zigzag["zigzag"] == {"pitch": 65.0} and "roll" not in zigzag
    assert "roll" not in fold and "zigzag" not in fold


@pytest.mark.parametrize("entry, message", [
    (dict(FIRST, roll={"turn": 3}),
     r"plan.folds\[0\].roll: unknown key 'turn' \(allowed: first_width, length, margin, "
     r"turns\)"),
    (dict(FIRST, roll={"turns": 0}),
     r"plan.folds\[0\].roll.turns: must be a whole number from 1 to 32, got 0"),
    (dict(FIRST, roll=3), r"plan.folds\[0\].roll: expected an object, got 3"),
    (dict(FIRST, zigzag={"count": 3}), r"plan.folds\[0\].zigzag: missing key 'pitch'"),
    (dict(FIRST, zigzag={"pitch": -1}),
     r"plan.folds\[0\].zigzag.pitch: must be greater than 0 mm, got -1"),
    (dict(FIRST, roll={}, zigzag={"pitch": 60}), r"plan.folds\[0\]: unknown key 'zigzag'"),
    # a tuck entry gives its line and side, its own keys in "tuck" (no sense, no width)
    (dict(FIRST, tuck={}), r"plan.folds\[0\]: unknown key 'sense' \(allowed: clearance, "
                           r"direction, point, side, tuck\)"),
])
def test_bad_roll_and_zigzag_keys_are_named(entry, message):
    with pytest.raises(PlanError, match=message):
        parse_plan(dict(SEED, folds=[entry]))
