"""pushlearn_bag.definitions: complete ros2msg definitions and RIHS01 hashes, as rosbag2's
LocalMessageDefinitionSource builds them."""

import json
from pathlib import Path

import pytest
from pushlearn_bag.definitions import (
    SEPARATOR,
    DefinitionNotFoundError,
    dependencies,
    full_definition,
    split_type_name,
    type_hash,
)

from pushlearn_bag import definitions


def _sections(text):
    """[(type or None for the root, body), ...] of a ros2msg definition."""
    parts = text.split(f"\n{SEPARATOR}\n")
    result = [(None, parts[0])]
    for part in parts[1:]:
        header, _, body = part.partition("\n")
        assert header.startswith("MSG: ")
        result.append((header[len("MSG: "):], body))
    return result


def _share_file(package, relative):
    for share in definitions.share_directories(package):
        if (share / relative).is_file():
            return share / relative
    raise AssertionError(f"{package}/{relative} not installed")


def test_split_type_name_accepts_both_forms_and_rejects_garbage():
    assert split_type_name("std_msgs/msg/Header") == ("std_msgs", "msg", "Header")
    assert split_type_name("std_msgs/Header") == ("std_msgs", "msg", "Header")
    assert split_type_name("p/action/X_Feedback") == ("p", "action", "X_Feedback")
    for bad in ("Header", "a/b/c/d", "std_msgs/", "1pkg/Type", ""):
        with pytest.raises(ValueError):
            split_type_name(bad)


def test_dependencies_follow_rosbag2_parsing_rules():
    text = ("# comment line with Words\nuint8 SHAPE=1\nstd_msgs/Header header\n"
            "Contact[] contacts\ngeometry_msgs/Point[<=3] points\nstring<=5 bounded\n"
            "float64[3] xyz\nfloat64 w 1\n")
    assert dependencies(text, "pkg") == ["geometry_msgs/Point", "pkg/Contact",
                                         "std_msgs/Header"]


def test_world_state_definition_has_every_dependency_once_after_the_msg_text():
    text = full_definition("pushlearn_msgs/msg/WorldState")
    sections = _sections(text)
    msg_file = _share_file("pushlearn_msgs", "msg/WorldState.msg").read_text()
    assert sections[0][1] == msg_file
    names = [name for name, _ in sections[1:]]
    assert len(names) == len(set(names))
    assert set(names) == {
        "pushlearn_msgs/Contact", "pushlearn_msgs/ModelState", "geometry_msgs/Point",
        "geometry_msgs/Vector3", "geometry_msgs/Pose", "geometry_msgs/Quaternion",
        "std_msgs/Header", "builtin_interfaces/Time"}
    # depth-first in sorted order: Vector3 (applied_velocity), Contact (and its Point; its
    # Vector3 is listed already) before ModelState
    assert names[:4] == ["geometry_msgs/Vector3", "pushlearn_msgs/Contact",
                         "geometry_msgs/Point", "pushlearn_msgs/ModelState"]
    assert names.index("geometry_msgs/Quaternion") == names.index("geometry_msgs/Pose") + 1
    bodies = dict(sections[1:])
    assert bodies["builtin_interfaces/Time"] == _share_file(
        "builtin_interfaces", "msg/Time.msg").read_text()


def test_action_feedback_message_definition_is_derived_from_the_action_file():
    sections = dict(_sections(full_definition(
        "pushlearn_msgs/action/MoveToTarget_FeedbackMessage")))
    assert sections[None] == ("unique_identifier_msgs/UUID goal_id\n"
                              "pushlearn_msgs/action/MoveToTarget_Feedback feedback\n")
    feedback = sections["pushlearn_msgs/action/MoveToTarget_Feedback"]
    assert feedback.split() == ["uint32", "frame", "float64", "position_error", "float64",
                                "orientation_error"]
    assert "uint8[16] uuid" in sections["unique_identifier_msgs/UUID"]


def test_service_parts_are_split_at_the_separator():
    request = full_definition("pushlearn_msgs/srv/SetPose_Request")
    response = full_definition("pushlearn_msgs/srv/SetPose_Response")
    assert "string name" in request and "geometry_msgs/Pose pose" in request
    assert "bool success" in response and "pose" not in response.split("\n")[0]


def test_type_hash_is_the_installed_rihs01_hash():
    description = json.loads(_share_file("std_msgs", "msg/String.json").read_text())
    expected = next(h["hash_string"] for h in description["type_hashes"]
                    if h["type_name"] == "std_msgs/msg/String")
    assert type_hash("std_msgs/msg/String") == expected
    assert expected.startswith("RIHS01_") and len(expected) == 7 + 64
    derived = type_hash("pushlearn_msgs/action/MoveToTarget_FeedbackMessage")
    assert derived.startswith("RIHS01_") and derived != type_hash(
        "pushlearn_msgs/action/MoveToTarget_Feedback")


def test_unknown_types_raise_a_clear_error():
    with pytest.raises(DefinitionNotFoundError):
        full_definition("no_such_pkg/msg/Nothing")
    with pytest.raises(DefinitionNotFoundError):
        full_definition("pushlearn_msgs/msg/NoSuchType")
    assert type_hash("no_such_pkg/msg/Nothing") == ""


def test_share_directories_end_with_the_interpreter_prefix():
    import sys
    assert definitions.share_directories("x")[-1] == Path(sys.prefix) / "share" / "x"
