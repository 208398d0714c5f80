"""The shared parameter helper: strict ROS types, checked values, errors naming the
parameter and the parameter files."""

import pytest
import rclpy
from pushlearn_models.parameters import (
    NON_NEGATIVE,
    ParameterError,
    convert,
    declare,
    one_of,
    parameter_files,
)
from rclpy.context import Context
from rclpy.node import Node


@pytest.mark.parametrize("value, kind, is_list, expected", [
    (0.5, float, False, 0.5),
    (1, float, False, None),  # ROS: an integer is no double
    (True, int, False, None),
    (3, int, False, 3),
    ("fast", float, False, None),
    (True, bool, False, True),
    ([0.0, 0.5], float, True, [0.0, 0.5]),
    ([0], float, True, None),
    (None, float, True, []),
    ("[0.0]", float, True, None),
    (["a", "b"], str, True, ["a", "b"]),
])
def test_convert_is_strict(value, kind, is_list, expected):
    assert convert(value, kind, is_list) == expected


def test_parameter_files_are_read_from_the_command_line():
    argv = ["model_node", "--ros-args", "--params-file", "a.yaml", "-p", "x:=1",
            "--params-file", "/tmp/b.yaml"]
    assert parameter_files(argv) == ["a.yaml", "/tmp/b.yaml"]
    assert parameter_files(["model_node", "--params-file"]) == []


@pytest.fixture
def node_with(monkeypatch):
    contexts, nodes = [], []

    def make(*overrides, files=()):
        argv = ["node", "--ros-args"] + [a for o in overrides for a in ("-p", o)]
        monkeypatch.setattr("sys.argv", argv + [a for f in files for a in ("--params-file",
                                                                           f)])
        context = Context()
        rclpy.init(args=argv, context=context)
        contexts.append(context)
        nodes.append(Node("parameter_test", context=context))
        return nodes[-1]

    yield make
    for node in nodes:
        node.destroy_node()
    for context in contexts:
        rclpy.try_shutdown(context=context)


def test_declare_returns_defaults_and_overrides(node_with):
    node = node_with("budget:=0.02", "offsets:=[0.1, -0.2]")
    assert declare(node, "budget", 0.01, require=NON_NEGATIVE) == 0.02
    assert declare(node, "offsets", [], kind=float) == [0.1, -0.2]
    assert declare(node, "empty", [], kind=float) == []
    assert declare(node, "name", "gating", require=one_of(["gating", "interaction"])) == "gating"


@pytest.mark.parametrize("override, default, require, message", [
    ("budget:=fast", 0.01, None, "parameter budget must be a double (with a decimal point, "
     "e.g. 1.0), got 'fast'"),
    ("budget:=1", 0.01, None, "parameter budget must be a double"),
    ("budget:=-0.5", 0.01, NON_NEGATIVE, "parameter budget must be finite and >= 0, got -0.5"),
    ("budget:=.nan", 0.01, NON_NEGATIVE, "parameter budget must be finite and >= 0"),
    ("budget:=[1.0]", 0.01, None, "parameter budget must be a double"),
])
def test_declare_refuses_wrong_types_and_values(node_with, override, default, require,
                                                message):
    node = node_with(override)
    with pytest.raises(ParameterError) as error:
        declare(node, "budget", default, require=require)
    assert str(error.value).startswith(message), str(error.value)


def test_the_error_names_the_parameter_files(node_with):
    node = node_with("budget:=fast", files=["/tmp/model_params.yaml"])
    with pytest.raises(ParameterError, match=r"parameter budget \(parameter files: "
                       r"/tmp/model_params.yaml\) must be a double"):
        declare(node, "budget", 0.01)
