"""`ros2 topic list|info|type|find|echo|hz|bw|delay|pub`."""

import time

from pushlearn_cli.errors import CliError
from pushlearn_cli.graph import (
    NAMED_ENTITY_WAIT,
    CliNode,
    add_spin_time_argument,
    expand_name,
    spin_for,
    wait_for_types,
)
from pushlearn_cli.verbs import Verb
from pushlearn_cli.verbs.named_entities import TOPICS, find_verb, list_verb, type_verb
from pushlearn_cli.verbs.topic_bw import BW
from pushlearn_cli.verbs.topic_delay import DELAY
from pushlearn_cli.verbs.topic_echo import ECHO
from pushlearn_cli.verbs.topic_hz import HZ
from pushlearn_cli.verbs.topic_pub import PUB


def _add_info_arguments(parser):
    parser.add_argument("topic_name", help="Name of the ROS topic to get info (e.g. '/chatter')")
    parser.add_argument("-v", "--verbose", action="store_true",
                        help="Prints detailed information like the node name, node namespace, "
                             "topic type, GUID and QoS Profile of the publishers and "
                             "subscribers to this topic")
    add_spin_time_argument(parser)


UNKNOWN_NODE_NAME = "_NODE_NAME_UNKNOWN_"


def _endpoints_with_node_names(node, topic):
    """Publishers and subscriptions of `topic`, waiting (up to NAMED_ENTITY_WAIT) until the
    node names of all of them have been discovered too (they arrive after the endpoints)."""
    deadline = time.monotonic() + NAMED_ENTITY_WAIT
    while True:
        publishers = node.get_publishers_info_by_topic(topic)
        subscriptions = node.get_subscriptions_info_by_topic(topic)
        named = all(info.node_name != UNKNOWN_NODE_NAME for info in publishers + subscriptions)
        if named or time.monotonic() >= deadline:
            return publishers, subscriptions
        spin_for(node, 0.05)


def _info_main(args):
    with CliNode("topic_info", args.spin_time) as node:
        topic = expand_name(node, args.topic_name)
        types = wait_for_types(node, node.get_topic_names_and_types, topic,
                               min(args.spin_time, NAMED_ENTITY_WAIT))
        if types is None:
            raise CliError(f"Unknown topic '{topic}'")
        publishers, subscriptions = _endpoints_with_node_names(node, topic)
    end = "\n\n" if args.verbose else "\n"
    print(f"Type: {types[0] if len(types) == 1 else types}", end=end)
    print(f"Publisher count: {len(publishers)}", end=end)
    if args.verbose:
        for info in publishers:
            print(info, end=end)
    print(f"Subscription count: {len(subscriptions)}", end=end)
    if args.verbose:
        for info in subscriptions:
            print(info, end=end)
    return 0


VERBS = {
    "bw": BW,
    "delay": DELAY,
    "echo": ECHO,
    "find": find_verb(TOPICS),
    "hz": HZ,
    "info": Verb("Print information about a topic", _add_info_arguments, _info_main),
    "list": list_verb(TOPICS),
    "pub": PUB,
    "type": type_verb(TOPICS),
}
