"""Command-line handling of the recorder and player (no ROS graph needed)."""

import re

import pytest
from pushlearn_bag.cli_args import split_ros_args

from pushlearn_bag import player, recorder


def test_split_ros_args_keeps_bare_remaps_for_the_program():
    own, ros = split_ros_args(["bag", "--remap", "/a:=/b", "--ros-args", "-p", "x:=1",
                               "--", "--loop", "--ros-args", "-r", "__node:=n"])
    assert own == ["bag", "--remap", "/a:=/b", "--loop"]
    assert ros == ["--ros-args", "-p", "x:=1", "-r", "__node:=n"]
    assert split_ros_args(["-a"]) == (["-a"], [])


def test_recorder_arguments():
    args = recorder.parse_args(["chatter", "/world_state", "-o", "out", "--compression", "lz4"])
    assert args.topics == ["/chatter", "/world_state"]
    assert args.output == "out" and args.compression == "lz4" and args.storage == "mcap"
    assert recorder.parse_args(["-a"]).all
    for bad in ([], ["-e", "("], ["-a", "-s", "sqlite3"], ["-a", "--compression", "gzip"]):
        with pytest.raises(SystemExit):
            recorder.parse_args(bad)


def test_default_bag_name_is_rosbag2s():
    assert re.fullmatch(r"rosbag2_\d{4}_\d\d_\d\d-\d\d_\d\d_\d\d", recorder.default_bag_name())


def test_topic_selection():
    explicit = recorder.TopicSelection(["/chatter", "/x/_action/feedback"])
    assert explicit.wants("/chatter") and explicit.wants("/x/_action/feedback")
    assert not explicit.wants("/other")
    everything = recorder.TopicSelection(record_all=True, exclude_regex="^/rosout$")
    assert everything.wants("/world_state") and not everything.wants("/rosout")
    assert not everything.wants("/x/_action/feedback")  # hidden
    hidden_too = recorder.TopicSelection(record_all=True, include_hidden=True)
    assert hidden_too.wants("/x/_action/feedback")
    regex = recorder.TopicSelection(regex="state")
    assert regex.wants("/world_state") and not regex.wants("/chatter")


def test_player_arguments_and_remaps():
    args = player.parse_args(["bag", "--rate", "2", "--clock", "--loop", "--remap",
                              "/a:=/b", "c:=d", "--topics", "a"])
    assert args.rate == 2.0 and args.clock == 40.0 and args.loop
    assert args.remap == {"/a": "/b", "/c": "/d"} and args.topics == ["/a"]
    assert player.parse_args(["bag"]).clock == 0.0
    for bad in (["bag", "--rate", "0"], ["bag", "--remap", "nonsense"], ["bag", "-d", "-1"]):
        with pytest.raises(SystemExit):
            player.parse_args(bad)


def test_playback_qos_follows_the_recorded_offers():
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

    latched = player.playback_qos([{"reliability": "reliable",
                                    "durability": "transient_local"}])
    assert latched.reliability == ReliabilityPolicy.RELIABLE
    assert latched.durability == DurabilityPolicy.TRANSIENT_LOCAL
    mixed = player.playback_qos([{"reliability": "reliable", "durability": "volatile"},
                                 {"reliability": "best_effort", "durability": "volatile"}])
    assert mixed.reliability == ReliabilityPolicy.BEST_EFFORT
    assert mixed.durability == DurabilityPolicy.VOLATILE
