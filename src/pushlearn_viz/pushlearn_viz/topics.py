"""Which ROS topics the bridge relays, with which type and subscription QoS (no rclpy).

An entry of the ``topics`` parameter is ``name`` (one of the graph's topics in
``GRAPH_TOPICS``) or ``name:pkg/msg/Type`` (any other topic, volatile QoS).
"""

from __future__ import annotations

from typing import NamedTuple

from pushlearn_bag.definitions import split_type_name

# How each kind of topic is subscribed: "stream" (reliable, keep last 1000: the lock-step
# world states and predictions, as their publishers offer them), "latched" (reliable,
# transient local, depth 1: scene_markers), "volatile" (reliable, depth 10).
QOS_KINDS = ("stream", "latched", "volatile")
GRAPH_TOPICS = {
    "world_state": ("pushlearn_msgs/msg/WorldState", "stream"),
    "prediction": ("pushlearn_msgs/msg/WorldState", "stream"),
    "scene_markers": ("visualization_msgs/msg/MarkerArray", "latched"),
    "prediction_markers": ("visualization_msgs/msg/MarkerArray", "volatile"),
    "model_status": ("std_msgs/msg/String", "volatile"),
}


class RelayedTopic(NamedTuple):
    name: str  # as given, relative names resolved in the node's namespace by rclpy
    type_name: str  # pkg/msg/Type
    qos: str  # one of QOS_KINDS


def relayed_topics(entries) -> list[RelayedTopic]:
    """The ``topics`` parameter's entries as RelayedTopic; ValueError (one line) for an
    unknown topic without a type, a malformed type or a topic named twice."""
    topics = []
    for entry in entries:
        name, _, type_name = (part.strip() for part in entry.partition(":"))
        if not name:
            raise ValueError(f"topics: empty topic name in {entry!r}")
        if type_name:
            package, namespace, message = split_type_name(type_name)
            if namespace != "msg":
                raise ValueError(f"topics: {type_name!r} is not a message type")
            topics.append(RelayedTopic(name, f"{package}/msg/{message}",
                                       GRAPH_TOPICS.get(name, (None, "volatile"))[1]))
        elif name in GRAPH_TOPICS:
            topics.append(RelayedTopic(name, *GRAPH_TOPICS[name]))
        else:
            raise ValueError(f"topics: {name!r} is none of {', '.join(GRAPH_TOPICS)}; "
                             "give its type as name:pkg/msg/Type")
    names = [topic.name for topic in topics]
    twice = sorted({name for name in names if names.count(name) > 1})
    if twice:
        raise ValueError(f"topics: named more than once: {', '.join(twice)}")
    return topics
