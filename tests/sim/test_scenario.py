"""Scenario files: the shipped worlds hold Table 5.1's objects; bad files name file and field."""

import copy
import math

import numpy as np
import pytest
import yaml
from pushlearn_sim.physics import ScenarioError, load_scenario, parse_scenario, shipped_scenarios

THESIS = {
    "ground": {"friction": 1.0},
    "objects": [
        {"name": "actuator", "id": 0, "shape": "sphere", "size": [0.025], "mass": 10.0,
         "friction": 0.01, "start": {"x": 0.0, "y": 0.0}},
        {"name": "blue", "id": 1, "shape": "box", "size": [0.5, 0.1, 0.1], "mass": 1.0,
         "friction": 0.9, "spinning_friction": 0.045, "start": {"x": 0.0, "y": 0.25}},
    ],
}


def _error(data, source="thesis.yaml"):
    with pytest.raises(ScenarioError) as err:
        parse_scenario(data, source)
    return str(err.value)


def _with(path, value=None, delete=False):
    data = copy.deepcopy(THESIS)
    *parents, last = path
    target = data
    for key in parents:
        target = target[key]
    if delete:
        del target[last]
    else:
        target[last] = value
    return data


def test_shipped_thesis_world_is_table_5_1():
    scenario = load_scenario("thesis")
    assert scenario.names == ("actuator", "blue")
    actuator, blue = scenario.objects
    assert (actuator.shape, actuator.size, actuator.mass, actuator.friction) == (
        "sphere", (0.025,), 10.0, 0.01)
    assert (actuator.start_x, actuator.start_y, actuator.half_height) == (0.0, 0.0, 0.025)
    assert (blue.shape, blue.size, blue.mass, blue.friction) == ("box", (0.5, 0.1, 0.1), 1.0, 0.9)
    assert (blue.start_x, blue.start_y, blue.start_yaw, blue.half_height) == (0.0, 0.25, 0.0, 0.05)
    assert blue.scale == (0.5, 0.1, 0.1) and actuator.scale == (0.025, 0.025, 0.025)
    assert scenario.ground_friction == 1.0 and scenario.gravity == -9.81
    assert load_scenario("thesis.yaml") == scenario


def test_two_blocks_adds_the_red_block_of_section_5_2_5():
    scenario = load_scenario("two_blocks")
    red = scenario.objects[scenario.names.index("red")]
    assert (red.size, red.mass, red.friction, red.start_x, red.start_y) == (
        (0.3, 0.3, 0.1), 1.0, 0.9, -0.6, 0.35)
    assert scenario.names[:2] == ("actuator", "blue")


@pytest.mark.parametrize("name, second, pose", [("object_object", "red", (0.0, 0.55)),
                                                ("object_object_blue", "blue_2", (0.2, 0.45))])
def test_object_object_scenarios_put_a_second_block_behind_the_blue_one(name, second, pose):
    """Issue 17: the blue block at its thesis start, a second block behind it (+y), and
    a central push of 150 frames drives the blue block into it (blue-block contact named)."""
    from pushlearn_sim.physics import World

    scenario = load_scenario(name)
    assert scenario.names == ("actuator", "blue", second)
    obj = scenario.objects[2]
    assert (obj.start_x, obj.start_y) == pose and obj.mass == 1.0
    with World(scenario) as world:
        start = world.snapshot().positions[2].copy()
        contacts = set()
        for _ in range(150):
            world.step(0.0, 0.5)
            contacts |= {frozenset((c.object_a, c.object_b)) for c in world.snapshot().contacts}
        moved = world.snapshot().positions[2] - start
    assert frozenset(("blue", second)) in contacts
    assert float(np.hypot(moved[0], moved[1])) > 0.05


def test_shipped_scenarios_are_listed_and_load():
    names = shipped_scenarios()
    assert {"thesis", "two_blocks", "many_objects", "object_object",
            "object_object_blue"} <= set(names)
    many = load_scenario("many_objects")
    assert len(many.objects) == 25 and len(set(many.names)) == 25


def test_scenario_from_a_file_path(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text(yaml.safe_dump(THESIS))
    scenario = load_scenario(str(path))
    assert scenario.name == "mine" and scenario.source == "mine.yaml"


@pytest.mark.parametrize("data, message", [
    (_with(["objects", 1, "size", 0], -0.5),
     "thesis.yaml: objects[1].size[0] must be in [0.001, 10] m, got -0.5"),
    (_with(["objects", 1, "size", 2], 0),
     "thesis.yaml: objects[1].size[2] must be in [0.001, 10] m, got 0"),
    (_with(["objects", 1, "mass"], delete=True), "thesis.yaml: objects[1].mass is missing"),
    (_with(["objects", 0, "start", "y"], delete=True),
     "thesis.yaml: objects[0].start.y is missing"),
    (_with(["objects", 1, "friction"], -0.1),
     "thesis.yaml: objects[1].friction must be in [0, 10], got -0.1"),
    (_with(["objects", 1, "mass"], 0.0),
     "thesis.yaml: objects[1].mass must be in [0.001, 1000] kg, got 0"),
    (_with(["objects", 1, "mass"], True), "thesis.yaml: objects[1].mass must be a number"),
    (_with(["objects", 1, "mass"], float("nan")),
     "thesis.yaml: objects[1].mass must be in [0.001, 1000] kg, got nan"),
    (_with(["objects", 1, "shape"], "cone"), "thesis.yaml: objects[1].shape must be one of"),
    (_with(["objects", 1, "size"], [0.5, 0.1]),
     "thesis.yaml: objects[1].size must be a list of 3 numbers"),
    (_with(["objects", 1, "id"], -1),
     "thesis.yaml: objects[1].id must be an integer in [0, 4294967295], got -1"),
    (_with(["objects", 1, "id"], 0), "thesis.yaml: objects[1].id 0 repeats objects[0]"),
    (_with(["objects", 1, "name"], "actuator"),
     "thesis.yaml: objects[1].name 'actuator' repeats objects[0]"),
    (_with(["objects", 0, "name"], "ball"),
     "thesis.yaml: objects must contain an object named 'actuator'"),
    (_with(["objects", 1, "colour"], [1, 0, 0, 1]),
     "thesis.yaml: objects[1].colour is not a known field"),
    (_with(["objects", 1, "color"], [2, 0, 0, 1]),
     "thesis.yaml: objects[1].color[0] must be in [0, 1], got 2"),
    (_with(["objects"], []), "thesis.yaml: objects must be a non-empty list"),
    (_with(["objects"], delete=True), "thesis.yaml: objects is missing"),
    (_with(["ground", "friction"], -1.0),
     "thesis.yaml: ground.friction must be in [0, 10], got -1"),
    (["not", "a", "mapping"], "thesis.yaml: the top level must be a mapping"),
    # the plausibility bounds of pushlearn_common.plausibility (issue 13)
    (_with(["objects", 1, "start", "x"], 1e300),
     "thesis.yaml: objects[1].start.x must be in [-10, 10] m, got 1e+300"),
    (_with(["objects", 1, "start", "y"], -10.5),
     "thesis.yaml: objects[1].start.y must be in [-10, 10] m, got -10.5"),
    (_with(["objects", 1, "start", "yaw"], 7.0),
     "thesis.yaml: objects[1].start.yaw must be in [-6.28319, 6.28319] rad, got 7"),
    (_with(["gravity"], 1e300), "thesis.yaml: gravity must be in [-100, 0] m/s^2, got 1e+300"),
    (_with(["gravity"], 9.81), "thesis.yaml: gravity must be in [-100, 0] m/s^2, got 9.81"),
    (_with(["objects", 1, "mass"], 1e300),
     "thesis.yaml: objects[1].mass must be in [0.001, 1000] kg, got 1e+300"),
    (_with(["objects", 1, "size", 0], 11.0),
     "thesis.yaml: objects[1].size[0] must be in [0.001, 10] m, got 11"),
    (_with(["objects", 0, "size", 0], 1e-4),
     "thesis.yaml: objects[0].size[0] must be in [0.001, 10] m, got 0.0001"),
    (_with(["objects", 1, "spinning_friction"], 20),
     "thesis.yaml: objects[1].spinning_friction must be in [0, 10], got 20"),
    (_with(["objects", 1, "id"], 5_000_000_000),
     "thesis.yaml: objects[1].id must be an integer in [0, 4294967295], got 5000000000"),
    (_with(["objects", 1, "id"], 1.0),
     "thesis.yaml: objects[1].id must be an integer in [0, 4294967295], got 1.0"),
])
def test_bad_scenarios_name_the_file_and_the_field(data, message):
    assert _error(data).startswith(message)


def test_the_actuator_must_be_a_moving_sphere():
    data = _with(["objects", 0, "shape"], "box")
    data["objects"][0]["size"] = [0.1, 0.1, 0.1]
    assert "objects[0] (the actuator) must be a non-static sphere" in _error(data)


def test_unreadable_and_unknown_files(tmp_path):
    broken = tmp_path / "broken.yaml"
    broken.write_text("objects: [unclosed\n")
    with pytest.raises(ScenarioError, match=r"^broken.yaml: is not valid YAML"):
        load_scenario(str(broken))
    with pytest.raises(ScenarioError, match=r"no such scenario file \(shipped scenarios: .*thesis"):
        load_scenario("no_such_world")


def _second_box(x, y, yaw=0.0, size=(0.5, 0.1, 0.1)):
    data = copy.deepcopy(THESIS)
    data["objects"].append({"name": "red", "id": 2, "shape": "box", "size": list(size),
                            "mass": 1.0, "friction": 0.9, "start": {"x": x, "y": y, "yaw": yaw}})
    return data


@pytest.mark.parametrize("data, message", [
    (_second_box(0.0, 0.25), "thesis.yaml: objects[2].start puts 'red' 0.1 m into 'blue' "
                             "(objects[1]); objects must not overlap at their start poses"),
    (_second_box(0.3, 0.25, size=(0.2, 0.1, 0.1)), "puts 'red' 0.05 m into 'blue'"),
    # blue's near face at y = 0.01, the actuator's radius 0.025
    (_with(["objects", 1, "start", "y"], 0.06), "puts 'blue' 0.015 m into 'actuator'"),
])
def test_objects_overlapping_at_their_start_poses_are_refused(data, message):
    assert message in _error(data)


def test_turned_boxes_overlap_where_their_rectangles_do():
    # red at (0.28, 0.4) spans y 0.35 ... 0.45 unturned, clear of blue (y 0.2 ... 0.3);
    # turned by 90° it spans x 0.23 ... 0.33 and y 0.15 ... 0.65: 0.02 m into blue (x <= 0.25)
    assert len(parse_scenario(_second_box(0.28, 0.4), "thesis.yaml").objects) == 3
    assert "puts 'red' 0.02 m into 'blue'" in _error(_second_box(0.28, 0.4, yaw=math.pi / 2))
    # touching faces (a grid of cubes side by side) are allowed
    assert len(parse_scenario(_second_box(0.5, 0.25), "thesis.yaml").objects) == 3


def test_values_at_the_bounds_are_accepted():
    data = _with(["objects", 1, "start", "x"], 10.0)
    data["gravity"] = 0.0
    data["objects"][1]["mass"] = 1000.0
    data["objects"][1]["id"] = 2**32 - 1
    data["objects"][1]["static"] = True
    scenario = parse_scenario(data, "thesis.yaml")
    assert (scenario.objects[1].start_x, scenario.objects[1].id) == (10.0, 2**32 - 1)
    static_massless = _with(["objects", 1, "mass"], 0.0)
    static_massless["objects"][1]["static"] = True
    assert parse_scenario(static_massless, "thesis.yaml").objects[1].mass == 0.0
