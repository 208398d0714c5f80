"""QoS profiles as rosbag2 Jazzy stores them (bag format version 9).

Each topic stores the QoS profiles its publishers offered, as a YAML list of mappings with
policy names in lower case (`history: keep_last`, `reliability: reliable`, ...) and durations as
`{sec, nsec}`; an infinite duration is 9223372036 s 854775807 ns (RMW_DURATION_INFINITE). The MCAP
channel holds this YAML as a string, metadata.yaml holds the same list as YAML nodes.
"""

import yaml
from rclpy.duration import Duration
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
)

_NS_PER_S = 1_000_000_000
_POLICIES = {
    "history": HistoryPolicy,
    "reliability": ReliabilityPolicy,
    "durability": DurabilityPolicy,
    "liveliness": LivelinessPolicy,
}
_DURATIONS = ("deadline", "lifespan", "liveliness_lease_duration")


def _duration_dict(duration):
    nanoseconds = duration.nanoseconds
    return {"sec": nanoseconds // _NS_PER_S, "nsec": nanoseconds % _NS_PER_S}


def profile_to_dict(profile):
    """One rclpy QoSProfile as the mapping rosbag2 v9 writes (key order as rosbag2's)."""
    return {
        "history": profile.history.short_key,
        "depth": int(profile.depth),
        "reliability": profile.reliability.short_key,
        "durability": profile.durability.short_key,
        "deadline": _duration_dict(profile.deadline),
        "lifespan": _duration_dict(profile.lifespan),
        "liveliness": profile.liveliness.short_key,
        "liveliness_lease_duration": _duration_dict(profile.liveliness_lease_duration),
        "avoid_ros_namespace_conventions": bool(profile.avoid_ros_namespace_conventions),
    }


def profiles_to_yaml(profiles):
    """The `offered_qos_profiles` string of a channel for a list of rclpy QoSProfiles."""
    if not profiles:
        return ""
    return dump_profiles([profile_to_dict(p) for p in profiles])


def dump_profiles(dicts):
    """YAML text of a list of QoS mappings, block style, key order kept."""
    return yaml.safe_dump(dicts, default_flow_style=False, sort_keys=False).rstrip("\n")


def parse_profiles(text):
    """The list of QoS mappings in an `offered_qos_profiles` string ('' -> [])."""
    if not text or not text.strip():
        return []
    loaded = yaml.safe_load(text)
    if not isinstance(loaded, list) or not all(isinstance(p, dict) for p in loaded):
        raise ValueError(f"offered_qos_profiles is not a list of mappings: {text[:80]!r}")
    return loaded


def _policy(enum, value):
    if isinstance(value, int):
        return enum(value)
    for member in enum:
        if member.short_key == str(value).lower():
            return member
    raise ValueError(f"unknown {enum.__name__} {value!r}")


def dict_to_profile(mapping):
    """An rclpy QoSProfile from a stored mapping (v9 names or the integer values of v8)."""
    kwargs = {key: _policy(enum, mapping[key]) for key, enum in _POLICIES.items() if key in mapping}
    for key in _DURATIONS:
        if key in mapping:
            value = mapping[key]
            kwargs[key] = Duration(seconds=int(value["sec"]), nanoseconds=int(value["nsec"]))
    kwargs["depth"] = int(mapping.get("depth", 0))
    kwargs["avoid_ros_namespace_conventions"] = bool(
        mapping.get("avoid_ros_namespace_conventions", False))
    return QoSProfile(**kwargs)


def subscription_profile(offered, depth):
    """QoS for a recording subscription that matches every offering publisher (rosbag2's
    adaptation): reliable only if all publishers are reliable, transient-local only if all are
    transient-local; keep-last with a generous `depth` so no message is dropped."""
    reliable = bool(offered) and all(
        p.reliability == ReliabilityPolicy.RELIABLE for p in offered)
    transient = bool(offered) and all(
        p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in offered)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if transient else DurabilityPolicy.VOLATILE,
    )
