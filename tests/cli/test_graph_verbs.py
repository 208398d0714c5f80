"""The introspection verbs against tests/cli/probe_node.py in another process (`node info`,
`topic type|find`, `service type|find`, `action list|info`, `param list|get`, `doctor`) and
against the installed interfaces and manifests (`interface list|show`, `pkg xml`,
`daemon status|stop`)."""

import os

import pytest
from ament_index_python.packages import get_package_share_directory
from pushlearn_cli.main import main
from ros2_helpers import run_ros2, start_probe


def ok(*argv):
    result = run_ros2(*argv, timeout=60)
    assert result.returncode == 0 and result.stderr == "", (argv, result)
    return result.stdout


def test_introspection_verbs_against_a_live_node(ros_domain, start_process):
    start_probe(start_process)
    info = ok("node", "info", "/probe")
    assert info.startswith("/probe\n  Subscribers:\n    /probe/inbox: std_msgs/msg/String\n"
                           "  Publishers:\n"), info
    assert "    /probe/chatter: std_msgs/msg/String\n" in info
    assert "  Service Servers:\n" in info
    assert "    /probe/trigger: std_srvs/srv/Trigger\n" in info
    assert "    /probe/get_parameters: rcl_interfaces/srv/GetParameters\n" in info
    assert info.endswith("  Service Clients:\n\n  Action Servers:\n"
                         "    /probe/move: pushlearn_msgs/action/MoveToTarget\n"
                         "  Action Clients:\n\n"), info
    assert "_action" not in info  # hidden action topics and services
    assert "/probe/move/_action/status" in ok("node", "info", "/probe", "--include-hidden")
    unknown = run_ros2("node", "info", "/nobody", "--spin-time", "4")
    assert unknown.returncode == 1 and "Unable to find node '/nobody'" in unknown.stderr

    assert ok("topic", "type", "/probe/chatter") == "std_msgs/msg/String\n"
    assert run_ros2("topic", "type", "/absent", "--spin-time", "4").returncode == 1
    assert ok("topic", "find", "std_msgs/msg/String") == "/probe/chatter\n/probe/inbox\n"
    assert ok("topic", "find", "std_msgs/String", "-c") == "2\n"
    assert ok("service", "type", "/probe/trigger") == "std_srvs/srv/Trigger\n"
    assert ok("service", "find", "std_srvs/srv/Trigger") == "/probe/trigger\n"

    assert ok("action", "list") == "/probe/move\n"
    assert ok("action", "list", "-t") == "/probe/move [pushlearn_msgs/action/MoveToTarget]\n"
    assert ok("action", "info", "/probe/move", "-t") == (
        "Action: /probe/move\nAction clients: 0\nAction servers: 1\n"
        "    /probe [pushlearn_msgs/action/MoveToTarget]\n")
    assert ok("action", "info", "/probe/move", "-c") == (
        "Action: /probe/move\nAction clients: 0\nAction servers: 1\n")

    parameters = ok("param", "list", "/probe").splitlines()
    assert {"  greeting", "  use_sim_time"} <= set(parameters), parameters
    assert ok("param", "list").startswith("/probe:\n  ")
    assert ok("param", "get", "/probe", "greeting") == "String value is: hello: probe\n"
    assert ok("param", "get", "/probe", "use_sim_time") == "Boolean value is: False\n"
    assert ok("param", "get", "/probe", "greeting", "--hide-type") == "hello: probe\n"
    unset = run_ros2("param", "get", "/probe", "no_such_parameter")
    assert unset.returncode == 1 and "Parameter not set." in unset.stderr

    report = ok("doctor").splitlines()
    assert f"ROS_DOMAIN_ID                 : {ros_domain}" in report, report
    assert "ROS_AUTOMATIC_DISCOVERY_RANGE : LOCALHOST" in report
    assert "middleware name               : rmw_fastrtps_cpp" in report
    assert "number of nodes               : 1" in report


def installed_text(package, kind, name):
    path = os.path.join(get_package_share_directory(package), kind, f"{name}.{kind}")
    with open(path, encoding="utf-8") as handle:
        return handle.read()


def test_interface_list_and_show_read_the_installed_definitions(capsys):
    assert main(["interface", "list"]) == 0
    listed = capsys.readouterr().out.splitlines()
    for section, entry in (("Messages:", "    pushlearn_msgs/msg/WorldState"),
                           ("Services:", "    pushlearn_msgs/srv/StartRun"),
                           ("Actions:", "    pushlearn_msgs/action/MoveToTarget")):
        assert listed.index(section) < listed.index(entry), section
    assert main(["interface", "list", "-a"]) == 0
    actions = capsys.readouterr().out.splitlines()
    assert actions[0] == "Actions:" and "    pushlearn_msgs/action/MoveToTarget" in actions
    assert all(line.split("/")[1] == "action" for line in actions[1:])

    # A definition without message fields is printed as installed.
    assert main(["interface", "show", "std_srvs/srv/Trigger"]) == 0
    assert capsys.readouterr().out.splitlines() == \
        installed_text("std_srvs", "srv", "Trigger").splitlines()
    assert main(["interface", "show", "std_srvs/Trigger", "--no-comments"]) == 0
    assert capsys.readouterr().out == "---\nbool success\nstring message\n"
    # Fields of a message type are followed by its definition, a tab deeper, uncommented.
    assert main(["interface", "show", "geometry_msgs/PoseStamped"]) == 0
    shown = capsys.readouterr().out
    own = installed_text("geometry_msgs", "msg", "PoseStamped").splitlines()
    assert [line for line in shown.splitlines() if not line.startswith("\t")] == own
    assert ("std_msgs/Header header\n\tbuiltin_interfaces/Time stamp\n\t\tint32 sec\n"
            "\t\tuint32 nanosec\n\tstring frame_id\n") in shown
    assert "\tQuaternion orientation\n\t\tfloat64 x 0\n" in shown
    assert main(["interface", "show", "std_msgs/msg/Nope"]) == 1
    assert "Unknown interface 'std_msgs/msg/Nope'" in capsys.readouterr().err


@pytest.mark.parametrize("argv, expected", [
    (("pkg", "xml", "pushlearn_cli", "-t", "name"), "pushlearn_cli\n"),
    (("daemon", "status"), "The daemon is not running\n"),
    (("daemon", "stop"), "The daemon is not running\n"),
])
def test_pkg_xml_tag_and_daemon_answers(argv, expected, capsys):
    assert main(list(argv)) == 0
    assert capsys.readouterr().out == expected


def test_pkg_xml_prints_the_installed_manifest(capsys):
    assert main(["pkg", "xml", "pushlearn_msgs"]) == 0
    path = os.path.join(get_package_share_directory("pushlearn_msgs"), "package.xml")
    with open(path, encoding="utf-8") as handle:
        assert capsys.readouterr().out == handle.read()
    assert main(["pkg", "xml", "pushlearn_msgs", "-t", "no_such_tag"]) == 1
    assert "No 'no_such_tag' tag" in capsys.readouterr().err
