"""Pure parts of pushlearn_cli: type-name resolution, QoS matching, rate statistics, the
`ros2 run` command line, `ros2 bag` option translation and `topic echo --field`."""

import argparse

import pytest
from pushlearn_cli.errors import RUNTIME_ERROR, USAGE_ERROR, CliError
from pushlearn_cli.interface_types import import_interface
from pushlearn_cli.qos import add_qos_arguments, matching_subscription_profile
from pushlearn_cli.rate_statistics import RateStatistics, format_statistics
from pushlearn_cli.verbs import bag
from pushlearn_cli.verbs.run import command_line, parse_run_arguments
from pushlearn_cli.verbs.topic_echo import format_value, select_field
from rclpy.qos import QoSDurabilityPolicy, QoSProfile, QoSReliabilityPolicy
from std_msgs.msg import String
from std_srvs.srv import Trigger

from pushlearn_msgs.action import MoveToTarget
from pushlearn_msgs.msg import WorldState


def test_type_names_long_and_short_forms():
    assert import_interface("pushlearn_msgs/msg/WorldState", "msg") is WorldState
    assert import_interface("pushlearn_msgs/WorldState", "msg") is WorldState
    assert import_interface("std_srvs/Trigger", "srv") is Trigger
    assert import_interface("pushlearn_msgs/action/MoveToTarget", "action") is MoveToTarget


@pytest.mark.parametrize("name, kind, fragment", [
    ("WorldState", "msg", "invalid msg type"),
    ("pushlearn_msgs/srv/WorldState", "msg", "invalid msg type"),
    ("a/b/c/d", "msg", "invalid msg type"),
    ("no_such_pkg/msg/X", "msg", "no interface package 'no_such_pkg'"),
    ("std_msgs/msg/Strin", "msg", "has no msg 'Strin'"),
    ("pushlearn_msgs/action/WorldState", "action", "has no action 'WorldState'"),
])
def test_bad_type_names_are_errors_with_status_1(name, kind, fragment):
    with pytest.raises(CliError) as error:
        import_interface(name, kind)
    assert error.value.status == RUNTIME_ERROR  # as ros2cli's RuntimeError
    assert fragment in str(error.value)


def _qos_args(*argv):
    parser = argparse.ArgumentParser()
    add_qos_arguments(parser, "subscribe", "sensor_data")
    return parser.parse_args(list(argv))


def _offered(reliability, durability):
    return QoSProfile(depth=10, reliability=reliability, durability=durability)


RELIABLE, BEST_EFFORT = QoSReliabilityPolicy.RELIABLE, QoSReliabilityPolicy.BEST_EFFORT
LATCHED, VOLATILE = QoSDurabilityPolicy.TRANSIENT_LOCAL, QoSDurabilityPolicy.VOLATILE


def test_subscription_matches_all_reliable_latched_publishers():
    profile, warnings = matching_subscription_profile(
        _qos_args(), [_offered(RELIABLE, LATCHED), _offered(RELIABLE, LATCHED)])
    assert (profile.reliability, profile.durability, warnings) == (RELIABLE, LATCHED, [])
    assert profile.depth == 5  # sensor_data preset


def test_mixed_publishers_fall_back_with_warnings():
    profile, warnings = matching_subscription_profile(
        _qos_args(), [_offered(RELIABLE, LATCHED), _offered(BEST_EFFORT, VOLATILE)])
    assert (profile.reliability, profile.durability) == (BEST_EFFORT, VOLATILE)
    assert len(warnings) == 2


def test_explicit_qos_options_win_and_no_publishers_keep_the_preset():
    profile, _ = matching_subscription_profile(
        _qos_args("--qos-reliability", "best_effort", "--qos-depth", "3"),
        [_offered(RELIABLE, VOLATILE)])
    assert (profile.reliability, profile.depth) == (BEST_EFFORT, 3)
    profile, _ = matching_subscription_profile(_qos_args(), [])
    assert (profile.reliability, profile.durability) == (BEST_EFFORT, VOLATILE)


def test_rate_statistics_of_known_intervals():
    stats = RateStatistics(window_size=10)
    for t_ms in (0, 100, 200, 300, 500):  # arrival times; intervals 100, 100, 100, 200 ms
        stats.add(1_000_000_000 + t_ms * 1_000_000)
    rate, min_s, max_s, std_s, window = stats.statistics()
    assert rate == pytest.approx(1 / 0.125)
    assert (min_s, max_s, window) == (pytest.approx(0.1), pytest.approx(0.2), 4)
    assert std_s == pytest.approx(0.0433013, rel=1e-5)  # sqrt(mean((x - 0.125)^2))
    assert format_statistics((rate, min_s, max_s, std_s, window)) == (
        "average rate: 8.000\n\tmin: 0.100s max: 0.200s std dev: 0.04330s window: 4")


def test_rate_statistics_window_reports_and_reset():
    stats = RateStatistics(window_size=2)
    assert stats.report() is None
    for t_ns in (10, 20, 40, 80):
        stats.add(t_ns)
    assert list(stats.intervals) == [20, 40]
    assert stats.report() is None  # the first report only starts the once-per-second clock
    stats.add(1_000_000_080)
    assert stats.report()[4] == 2
    assert stats.report() is None  # nothing new for a second
    assert stats.add(0) is True and stats.statistics() is None
    with pytest.raises(ValueError):
        RateStatistics(window_size=0)


def test_run_arguments_are_forwarded_untouched():
    argv = ["--prefix", "nice -n 5", "pkg", "exe", "-h", "--ros-args", "-r", "a:=b"]
    assert parse_run_arguments(argv) == (["nice", "-n", "5"], "pkg", "exe",
                                         ["-h", "--ros-args", "-r", "a:=b"])
    assert parse_run_arguments(["-h"]) is None
    assert command_line([], "/x/lib/p/node.py", ["-v"])[1:] == ["/x/lib/p/node.py", "-v"]
    assert command_line(["gdb"], "/x/lib/p/node", []) == ["gdb", "/x/lib/p/node"]
    for bad in (["pkg"], ["--verbose", "pkg", "exe"]):
        with pytest.raises(CliError) as error:
            parse_run_arguments(bad)
        assert error.value.status == USAGE_ERROR


def _bag_args(verb, *argv):
    parser = argparse.ArgumentParser()
    bag.VERBS[verb].add_arguments(parser)
    return parser.parse_args(list(argv))


def test_bag_record_options_translate_to_the_recorder():
    assert bag.recorder_arguments(_bag_args("record", "-a", "-o", "out")) == [
        "-a", "-o", "out", "-s", "mcap"]
    assert bag.recorder_arguments(_bag_args(
        "record", "/a", "/b", "-e", "^/w", "--compression-format", "lz4")) == [
        "-e", "^/w", "-s", "mcap", "--compression", "lz4", "/a", "/b"]
    assert bag.recorder_arguments(_bag_args(
        "record", "--topics", "/a", "--storage-preset-profile", "fastwrite")) == [
        "-s", "mcap", "--compression", "none", "/a"]


def test_bag_play_options_translate_to_the_player():
    assert bag.player_arguments(_bag_args(
        "play", "b", "-r", "2", "--clock", "-l", "--remap", "/a:=/x", "/b:=/y")) == [
        "b", "--rate", "2.0", "--loop", "--clock", "40.0", "--remap", "/a:=/x", "/b:=/y"]
    assert bag.player_arguments(_bag_args("play", "b", "--clock", "100", "--topics", "/a")) == [
        "b", "--rate", "1.0", "--clock", "100.0", "--topics", "/a"]
    for argv in (("b", "--remap", "/a"), ("b", "-r", "0"), ("b", "--delay", "-1")):
        with pytest.raises(CliError):
            bag.player_arguments(_bag_args("play", *argv))


def test_echo_field_selection_and_formatting():
    args = argparse.Namespace(full_length=False, truncate_length=128, no_arr=False,
                              no_str=False, flow_style=False)
    world = WorldState(frame=7)
    world.header.frame_id = "world"
    assert select_field(world, "header.frame_id") == "world"
    assert format_value(select_field(world, "frame"), args) == "7\n"
    assert format_value(select_field(world, "header.stamp"), args) == "sec: 0\nnanosec: 0\n"
    assert format_value(String(data="a: b"), args) == "data: 'a: b'\n"
    with pytest.raises(CliError, match="Invalid field 'header.nope'"):
        select_field(world, "header.nope")
