"""Bad files (issue 6, "Bad input"): scenario and parameter files with missing fields, wrong
types, negative sizes, values beyond the plausibility bounds or overlapping objects (issue 13)
refuse to start with a message naming the field (and, for scenario
files, the file); snapshot files that are truncated, of another format version, of another
model type or with a broken state give a clear error and leave the running model as it
was."""

import copy
import io
import json
import zipfile

import numpy as np
import pytest
import rclpy
import yaml
from conftest import installed_executable
from hypothesis import given, settings
from hypothesis import strategies as st
from model_state import assert_same_state
from pushlearn_models.conversions import action_to_msg, world_to_msg
from pushlearn_models.core.registry import create_model
from pushlearn_models.core.snapshot import SnapshotError
from pushlearn_models.core.state import Action
from pushlearn_models.evaluation.inprocess import make_world, world_state
from pushlearn_models.model_node import ModelNode
from pushlearn_sim.physics import ScenarioError, parse_scenario
from pushlearn_sim.physics.scenario import resolve_scenario_path
from rclpy.serialization import serialize_message

from pushlearn_msgs.srv import Snapshot

THESIS = yaml.safe_load(resolve_scenario_path("thesis").read_text())
OBJECT_FIELDS = ("name", "id", "shape", "size", "mass", "friction", "start")
WRONG_TYPES = ("ten", [1, 2], {"x": 1}, None, True)
IMPLAUSIBLE_FIELDS = ("start.x", "start.y", "start.yaw", "mass", "friction", "size", "id")
IMPLAUSIBLE_VALUES = (1e300, -1e300, 1e6, 5_000_000_000, -12.0)

mutations = st.one_of(
    st.tuples(st.just("missing"), st.integers(0, 1), st.sampled_from(OBJECT_FIELDS)),
    st.tuples(st.just("missing start"), st.integers(0, 1), st.sampled_from(("x", "y"))),
    st.tuples(st.just("wrong type"), st.integers(0, 1),
              st.sampled_from(("id", "mass", "friction", "size", "start", "name")),
              st.sampled_from(WRONG_TYPES)),
    st.tuples(st.just("negative size"), st.integers(0, 1), st.integers(0, 2),
              st.floats(-1e6, 0.0)),
    st.tuples(st.just("no objects"), st.sampled_from(([], None, "blue", {}))),
    # beyond the plausibility bounds of pushlearn_common.plausibility (issue 13)
    st.tuples(st.just("implausible"), st.integers(0, 1), st.sampled_from(IMPLAUSIBLE_FIELDS),
              st.sampled_from(IMPLAUSIBLE_VALUES)),
    st.tuples(st.just("implausible gravity"), st.sampled_from((1e300, -1e300, 9.81, -1000.0))),
    st.tuples(st.just("overlap"), st.floats(-0.2, 0.2), st.floats(-0.04, 0.04)),
)


def mutate(data, mutation):
    """(bad scenario data, field path the error must name)."""
    bad = copy.deepcopy(data)
    kind = mutation[0]
    if kind == "no objects":
        bad["objects"] = mutation[1]
        return bad, "objects"
    if kind == "implausible gravity":
        bad["gravity"] = mutation[1]
        return bad, "gravity"
    if kind == "overlap":  # a copy of blue (another name and id) within its footprint
        twin = copy.deepcopy(bad["objects"][1])
        twin.update(name="twin", id=2, start={"x": mutation[1], "y": 0.25 + mutation[2]})
        bad["objects"].append(twin)
        return bad, "objects[2].start puts 'twin'"
    index = mutation[1]
    obj = bad["objects"][index]
    field = f"objects[{index}]"
    if kind == "implausible":
        name, value = mutation[2], mutation[3]
        if name.startswith("start."):
            obj["start"][name[6:]] = value
        elif name == "size":
            obj["size"][0], name = value, "size[0]"
        else:
            obj[name] = value
        return bad, f"{field}.{name}"
    if kind == "missing":
        del obj[mutation[2]]
        return bad, f"{field}.{mutation[2]}"
    if kind == "missing start":
        del obj["start"][mutation[2]]
        return bad, f"{field}.start.{mutation[2]}"
    if kind == "wrong type":
        name, value = mutation[2], mutation[3]
        if name == "name" and isinstance(value, str):
            value = ""  # a string is a name; an empty one is not
        obj[name] = value
        return bad, f"{field}.{name}"
    size = obj["size"]
    axis = min(mutation[2], len(size) - 1)
    size[axis] = mutation[3]
    return bad, f"{field}.size[{axis}]"


@settings(max_examples=200, deadline=None)
@given(mutation=mutations)
def test_bad_scenarios_are_refused_naming_the_file_and_the_field(mutation):
    bad, field = mutate(THESIS, mutation)
    with pytest.raises(ScenarioError) as error:
        parse_scenario(bad, "/scenarios/bad.yaml")
    message = str(error.value)
    assert message.startswith("/scenarios/bad.yaml: "), message
    assert field in message, (field, message)


def test_the_unmutated_scenario_is_accepted():
    assert len(parse_scenario(copy.deepcopy(THESIS), "thesis.yaml").objects) == 2


def params_file(tmp_path, node, **params):
    path = tmp_path / f"{node}_params.yaml"
    path.write_text(yaml.safe_dump({node: {"ros__parameters": params}}))
    return str(path)


@pytest.mark.parametrize("package, executable, node, params, field", [
    ("pushlearn_sim", "sim_node", "sim", {"steps_per_frame": "ten"}, "steps_per_frame"),
    ("pushlearn_sim", "sim_node", "sim", {"max_speed": -1.0}, "max_speed"),
    ("pushlearn_sim", "sim_node", "sim", {"physics_step": 1.0e300},
     "physics_step must be in [1e-05, 0.1] s, got 1e+300"),
    ("pushlearn_sim", "sim_node", "sim", {"steps_per_frame": 100_000_000},
     "steps_per_frame must be an integer in [1, 1000], got 100000000"),
    ("pushlearn_models", "model_node", "model", {"max_jump": -1.0}, "jump limits"),
    ("pushlearn_models", "model_node", "model", {"frame_budget": "fast"}, "frame_budget"),
])
def test_bad_parameter_files_refuse_to_start_naming_the_field(start_process, tmp_path, package,
                                                              executable, node, params, field):
    args = [installed_executable(package, executable), "--ros-args", "--params-file",
            params_file(tmp_path, node, **params)]
    proc = start_process(args, name=executable)
    assert proc.proc.wait(timeout=30) != 0
    output = proc.output()
    assert output.count("cannot start:") == 1 and field in output, output
    assert "Traceback" not in output, output


# ---------------------------------------------------------------------- snapshots
@pytest.fixture(scope="module")
def trained():
    """A gating model after 30 frames of a push, and its snapshot bytes."""
    model = create_model("gating")
    world = make_world("thesis")
    try:
        previous = world_state(world)
        for _ in range(30):
            world.step(0.0, 0.5)
            current = world_state(world)
            model.learn(previous, Action(0.0, 0.5), current)
            previous = current
    finally:
        world.close()
    return model


def rewrite_header(data: bytes, **changes) -> bytes:
    """The snapshot ``data`` with header fields replaced."""
    with np.load(io.BytesIO(data), allow_pickle=False) as archive:
        members = {name: archive[name] for name in archive.files}
    header = json.loads(members["header"].tobytes().decode())
    header.update(changes)
    members["header"] = np.frombuffer(json.dumps(header).encode(), dtype=np.uint8)
    out = io.BytesIO()
    np.savez_compressed(out, **members)
    return out.getvalue()


def middle_of_largest_member(archive: bytes) -> int:
    """The offset of the middle byte of the archive's largest member's stored data (a byte
    in a zip header's extra field, such as the file's middle byte can be, is read by no one)."""
    with zipfile.ZipFile(io.BytesIO(archive)) as zipped:
        info = max(zipped.infolist(), key=lambda i: i.compress_size)
    start = info.header_offset
    name_length = int.from_bytes(archive[start + 26:start + 28], "little")
    extra_length = int.from_bytes(archive[start + 28:start + 30], "little")
    return start + 30 + name_length + extra_length + info.compress_size // 2


def bad_snapshots(good: bytes) -> dict[str, tuple[bytes, str]]:
    """name -> (file content, text the error must contain)."""
    flipped = bytearray(good)
    flipped[middle_of_largest_member(good)] ^= 0xFF
    return {
        "truncated": (good[: len(good) // 2], "truncated or corrupt"),
        "empty": (b"", "truncated or corrupt"),
        "corrupted byte": (bytes(flipped), "truncated or corrupt"),
        "not a zip": (b"pushlearn" * 100, "truncated or corrupt"),
        "wrong version": (rewrite_header(good, version=99), "format version 99"),
        "other model type": (rewrite_header(good, model_type="interaction"),
                             "holds a 'interaction' model, expected 'gating'"),
        "other format": (rewrite_header(good, format="other"), "is not a pushlearn snapshot"),
        "broken state": (rewrite_header(good, state={"aitms": 3}),
                         "invalid gating model state"),
    }


@pytest.fixture(scope="module")
def snapshot_cases(trained, tmp_path_factory):
    directory = tmp_path_factory.mktemp("snapshots")
    good = directory / "good.npz"
    trained.save(good)
    cases = {}
    for name, (content, text) in bad_snapshots(good.read_bytes()).items():
        path = directory / (name.replace(" ", "_") + ".npz")
        path.write_bytes(content)
        cases[name] = (path, text)
    return good, cases


CASES = ["truncated", "empty", "corrupted byte", "not a zip", "wrong version",
         "other model type", "other format", "broken state"]


@pytest.mark.parametrize("case", CASES)
def test_bad_snapshot_is_a_clear_error(snapshot_cases, trained, case):
    """A SnapshotError naming the file, also for a readable current-version file whose state
    does not fit the model."""
    good, cases = snapshot_cases
    path, text = cases[case]
    with pytest.raises(SnapshotError) as error:
        type(trained).load(path)
    assert text in str(error.value), str(error.value)
    assert str(path) in str(error.value), str(error.value)
    assert_same_state(type(trained).load(good).state_dict(), trained.state_dict())


@pytest.fixture
def node_with_model(ros_domain):
    """An in-process model node that has learned a few frames of a push."""
    rclpy.init()
    node = ModelNode()
    world = make_world("thesis")
    try:
        for _ in range(8):
            msg = world_to_msg(world_state(world))
            node.on_world(msg)
            node.on_command(serialize_message(action_to_msg(Action(0.0, 0.5), msg.frame)))
            world.step(0.0, 0.5)
        assert node.counts["learned"] == 7
        yield node
    finally:
        world.close()
        node.destroy_node()
        rclpy.try_shutdown()


@pytest.mark.parametrize("case", CASES)
def test_load_model_service_refuses_a_bad_snapshot_and_keeps_the_running_model(
        snapshot_cases, node_with_model, case):
    node = node_with_model
    path, text = snapshot_cases[1][case]
    running = node.model
    state = running.state_dict()
    response = node.on_load(Snapshot.Request(path=str(path)), Snapshot.Response())
    assert not response.success and "load failed" in response.message and text in \
        response.message, response.message
    assert node.model is running
    assert_same_state(node.model.state_dict(), state)
    assert json.loads(response.node_counts) == running.node_counts()


def test_snapshot_archive_without_header_is_refused(tmp_path):
    path = tmp_path / "plain.npz"
    np.savez(path, weights=np.zeros(3))
    with zipfile.ZipFile(path) as archive:
        assert "header.npy" not in archive.namelist()
    with pytest.raises(SnapshotError, match="no header"):
        create_model("gating").load(path)
