"""A short-lived hidden node for graph queries and one-shot endpoints, like ros2cli's
daemon-less DirectNode: it spins for --spin-time so discovery can complete."""

import os
import signal
import time

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.expand_topic_name import expand_topic_name
from rclpy.signals import SignalHandlerOptions
from rclpy.topic_or_service_is_hidden import topic_or_service_is_hidden
from rclpy.validate_full_topic_name import validate_full_topic_name

from pushlearn_cli.errors import USAGE_ERROR, CliError

DEFAULT_SPIN_TIME = 0.5
# Daemon-less discovery of a process by a new one takes up to one participant announcement
# period (3 s) on a loaded machine with Fast DDS shared memory. After --spin-time, graph
# queries keep spinning while the graph is still changing (up to MAX_DISCOVERY_TIME), or
# while no other node is known at all (up to EMPTY_GRAPH_WAIT); a topic or service the user
# named is waited for up to NAMED_ENTITY_WAIT.
MAX_DISCOVERY_TIME = 1.5
EMPTY_GRAPH_WAIT = 3.5
NAMED_ENTITY_WAIT = 3.5
QUIET_PERIOD = 0.3
HIDDEN_NODE_PREFIX = "_"


def add_spin_time_argument(parser):
    parser.add_argument(
        "--spin-time", type=float, default=DEFAULT_SPIN_TIME, metavar="SECONDS",
        help=f"Spin time in seconds to wait for discovery (default: {DEFAULT_SPIN_TIME}; "
             f"extended up to {MAX_DISCOVERY_TIME} s while the graph is still changing and "
             f"up to {EMPTY_GRAPH_WAIT} s while no other node is known)")


def spin_for(node, seconds):
    """Process the node's callbacks (and discovery) for `seconds`."""
    deadline = time.monotonic() + seconds
    while (remaining := deadline - time.monotonic()) > 0:
        rclpy.spin_once(node, timeout_sec=min(remaining, 0.05))


def graph_snapshot(node):
    """Everything graph queries report: (nodes, topics, services) as comparable tuples."""
    return (tuple(sorted(node.get_node_names_and_namespaces())),
            tuple((name, tuple(types)) for name, types in sorted(node.get_topic_names_and_types())),
            tuple((name, tuple(types))
                  for name, types in sorted(node.get_service_names_and_types())))


def wait_for_discovery(node, spin_time):
    """Spin `spin_time` seconds, then on until another node is known and the graph has not
    changed for QUIET_PERIOD (at most MAX_DISCOVERY_TIME in all, EMPTY_GRAPH_WAIT while no
    other node is known)."""
    start = time.monotonic()
    spin_for(node, spin_time)
    snapshot, changed_at = graph_snapshot(node), time.monotonic()
    while True:
        elapsed = time.monotonic() - start
        others = [name for name, _ in snapshot[0] if name != node.get_name()]
        if others and (time.monotonic() - changed_at >= QUIET_PERIOD
                       or elapsed >= MAX_DISCOVERY_TIME):
            return
        if not others and elapsed >= EMPTY_GRAPH_WAIT:
            return
        spin_for(node, 0.05)
        current = graph_snapshot(node)
        if current != snapshot:
            snapshot, changed_at = current, time.monotonic()


class CliNode:
    """Context manager: rclpy initialised, a node (hidden `_ros2cli_<role>_<pid>` unless
    `name` is given) spun for `spin_time` seconds on entry; node destroyed and rclpy shut
    down on exit."""

    def __init__(self, role, spin_time=0.0, name=None, keep_running_on_sigint=False):
        self.name = name or f"{HIDDEN_NODE_PREFIX}ros2cli_{role}_{os.getpid()}"
        self.spin_time = spin_time
        # rclpy's own SIGINT handler shuts the context down, after which nothing (e.g. a
        # goal cancel request) can be sent any more; without it Ctrl-C only raises
        # KeyboardInterrupt.
        self.signal_handlers = (SignalHandlerOptions.NO if keep_running_on_sigint
                                else SignalHandlerOptions.ALL)
        self.node = None

    def __enter__(self):
        rclpy.init(args=[], signal_handler_options=self.signal_handlers)
        if self.signal_handlers == SignalHandlerOptions.NO:
            # Also where the shell started us with SIGINT ignored (a background job).
            signal.signal(signal.SIGINT, signal.default_int_handler)
            signal.signal(signal.SIGTERM, signal.default_int_handler)
        try:
            self.node = rclpy.create_node(self.name, start_parameter_services=False,
                                          enable_rosout=False)
        except Exception:
            if rclpy.ok():
                raise
            # A SIGINT/SIGTERM shut rclpy down while the node was being created.
            raise ExternalShutdownException() from None
        if self.spin_time > 0:
            wait_for_discovery(self.node, self.spin_time)
        return self.node

    def __exit__(self, *exc_info):
        self.node.destroy_node()
        rclpy.try_shutdown()
        return False


def topic_names_and_types(node, include_hidden=False):
    """[(name, [types])] of the topics in the graph, sorted by name."""
    return sorted((name, types) for name, types in node.get_topic_names_and_types()
                  if include_hidden or not topic_or_service_is_hidden(name))


def service_names_and_types(node, include_hidden=False):
    """[(name, [types])] of the services in the graph, sorted by name."""
    return sorted((name, types) for name, types in node.get_service_names_and_types()
                  if include_hidden or not topic_or_service_is_hidden(name))


def expand_name(node, name):
    """`name` made absolute against the node's namespace; CliError when invalid."""
    try:
        expanded = expand_topic_name(name, node.get_name(), node.get_namespace())
        validate_full_topic_name(expanded)
    except Exception as error:  # rclpy raises several exception types for invalid names
        raise CliError(f"invalid name '{name}': {error}", USAGE_ERROR) from None
    return expanded


def wait_for_types(node, list_names_and_types, name, timeout):
    """The types of `name` in list_names_and_types() (e.g. node.get_topic_names_and_types),
    spinning up to `timeout` s for it to be discovered; None when it never appears."""
    deadline = time.monotonic() + timeout
    while True:
        types = dict(list_names_and_types()).get(name)
        if types or time.monotonic() >= deadline:
            return types or None
        rclpy.spin_once(node, timeout_sec=0.05)


def wait_for_topic_type(node, topic, timeout):
    """The single type of `topic`, waiting up to `timeout` s for it to be discovered."""
    types = wait_for_types(node, node.get_topic_names_and_types, topic, timeout)
    if types is None:
        raise CliError(f"topic '{topic}' does not appear to be published yet: could not "
                       "determine its type (pass the type, or start its publisher)")
    if len(types) > 1:
        raise CliError(f"topic '{topic}' has more than one type: [{', '.join(types)}]; "
                       "pass the type explicitly", USAGE_ERROR)
    return types[0]


def spin_until_done(node, future, deadline, what):
    """Spin until `future` completes and return its result; CliError naming `what` when
    time.monotonic() passes `deadline` (None: no limit) or the future failed."""
    while not future.done():
        if deadline is not None and time.monotonic() > deadline:
            raise CliError(f"Timed out {what}")
        rclpy.spin_once(node, timeout_sec=0.1)
    if future.exception() is not None:
        raise CliError(f"Exception while {what}: {future.exception()!r}")
    return future.result()
