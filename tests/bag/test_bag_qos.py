"""pushlearn_bag.qos: QoS profiles in rosbag2 v9 form and the recording subscription's QoS."""

import pytest
from pushlearn_bag.qos import (
    dict_to_profile,
    parse_profiles,
    profile_to_dict,
    profiles_to_yaml,
    subscription_profile,
)
from rclpy.duration import Duration
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
)

INFINITE_NS = 9223372036854775807


def test_profile_to_dict_uses_v9_names_and_sec_nsec_durations():
    profile = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=7,
                         reliability=ReliabilityPolicy.BEST_EFFORT,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL,
                         deadline=Duration(nanoseconds=INFINITE_NS),
                         lifespan=Duration(seconds=2, nanoseconds=5),
                         liveliness=LivelinessPolicy.AUTOMATIC)
    assert profile_to_dict(profile) == {
        "history": "keep_last", "depth": 7, "reliability": "best_effort",
        "durability": "transient_local",
        "deadline": {"sec": 9223372036, "nsec": 854775807},
        "lifespan": {"sec": 2, "nsec": 5},
        "liveliness": "automatic",
        "liveliness_lease_duration": {"sec": 0, "nsec": 0},
        "avoid_ros_namespace_conventions": False,
    }


def test_yaml_round_trip_keeps_every_policy():
    profile = QoSProfile(depth=3, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE,
                         liveliness=LivelinessPolicy.MANUAL_BY_TOPIC,
                         liveliness_lease_duration=Duration(seconds=1))
    text = profiles_to_yaml([profile, profile])
    assert text.startswith("- history: keep_last\n  depth: 3\n  reliability: reliable\n")
    parsed = parse_profiles(text)
    assert len(parsed) == 2
    back = dict_to_profile(parsed[0])
    assert back == profile


def test_v8_integer_policies_are_understood():
    back = dict_to_profile({"history": 1, "depth": 5, "reliability": 2, "durability": 1,
                            "deadline": {"sec": 0, "nsec": 0}})
    assert back.history == HistoryPolicy.KEEP_LAST
    assert back.reliability == ReliabilityPolicy.BEST_EFFORT
    assert back.durability == DurabilityPolicy.TRANSIENT_LOCAL


def test_empty_and_malformed_profile_text():
    assert profiles_to_yaml([]) == ""
    assert parse_profiles("") == [] and parse_profiles("  \n") == []
    with pytest.raises(ValueError):
        parse_profiles("history: keep_last")  # a mapping, not a list
    with pytest.raises(ValueError):
        dict_to_profile({"reliability": "sometimes"})


def test_subscription_matches_the_weakest_publisher():
    reliable = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
    best_effort = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT,
                             durability=DurabilityPolicy.VOLATILE)
    both_reliable = subscription_profile([reliable, reliable], depth=500)
    assert both_reliable.reliability == ReliabilityPolicy.RELIABLE
    assert both_reliable.durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert both_reliable.depth == 500 and both_reliable.history == HistoryPolicy.KEEP_LAST
    mixed = subscription_profile([reliable, best_effort], depth=500)
    assert mixed.reliability == ReliabilityPolicy.BEST_EFFORT
    assert mixed.durability == DurabilityPolicy.VOLATILE
