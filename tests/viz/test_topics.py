"""pushlearn_viz.topics: the bridge's ``topics`` parameter."""

import pytest
from pushlearn_viz.topics import GRAPH_TOPICS, QOS_KINDS, RelayedTopic, relayed_topics


def test_the_graph_topics_have_their_types_and_qos():
    topics = relayed_topics(list(GRAPH_TOPICS))
    assert [t.name for t in topics] == list(GRAPH_TOPICS)
    assert all(t.qos in QOS_KINDS for t in topics)
    assert RelayedTopic("world_state", "pushlearn_msgs/msg/WorldState", "stream") in topics
    assert RelayedTopic("scene_markers", "visualization_msgs/msg/MarkerArray",
                        "latched") in topics


def test_other_topics_need_a_message_type():
    assert relayed_topics(["/clock:rosgraph_msgs/Clock", "world_state:pushlearn_msgs/msg/X"]) \
        == [RelayedTopic("/clock", "rosgraph_msgs/msg/Clock", "volatile"),
            RelayedTopic("world_state", "pushlearn_msgs/msg/X", "stream")]


@pytest.mark.parametrize("entries, expected", [
    (["clock"], "'clock' is none of world_state"),
    ([":std_msgs/msg/String"], "empty topic name"),
    (["x:std_srvs/srv/Trigger"], "is not a message type"),
    (["x:not a type"], "not a ROS 2 interface type name"),
    (["world_state", "world_state"], "named more than once: world_state"),
])
def test_bad_entries_are_refused_with_one_line(entries, expected):
    with pytest.raises(ValueError, match=expected) as err:
        relayed_topics(entries)
    assert "\n" not in str(err.value)
