"""A short-lived hidden node for graph queries and one-shot endpoints, like ros2cli's
daemon-less DirectNode: it spins for --spin-time so discovery can complete."""

import os
import signal
import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.expand_topic_name import expand_topic_name
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions
from rclpy.topic_or_service_is_hidden import topic_or_service_is_hidden
from rclpy.validate_full_topic_name import validate_full_topic_name

from pushlearn_cli.errors import CliError
from pushlearn_cli.graph_names import HIDDEN_NODE_PREFIX

# Graph queries answer once discovery has settled: at least ANNOUNCEMENT_WAIT since start
# and nothing new (node, topic, service, or publisher/subscription of a topic) for
# SETTLE_PERIOD. Without a daemon a new participant hears of the others mostly through their
# periodic announcements (Fast DDS: every 3 s); measured against a 4-node graph on 2 loaded
# cores, the graph stopped changing 0.15-3.7 s after start, with gaps of up to 2.7 s
# between two changes; with 3.5 s and 1 s here, 1 of 20 `service list` runs still missed the
# 11 services of one node. --spin-time bounds the whole wait; an answer cut off by it is
# reported on stderr as possibly partial.
DEFAULT_SPIN_TIME = 10.0
ANNOUNCEMENT_WAIT = 4.0
SETTLE_PERIOD = 1.5
NAMED_ENTITY_WAIT = 3.5
POLL_PERIOD = 0.05


def _positive_float(text):
    value = float(text)
    if not value > 0:
        raise ValueError(text)
    return value


def add_spin_time_argument(parser):
    """ros2cli's --spin-time and --no-daemon (there is no daemon: accepted, changes nothing)."""
    parser.add_argument(
        "--spin-time", type=_positive_float, default=DEFAULT_SPIN_TIME, metavar="SECONDS",
        help=f"Longest time in seconds to wait for discovery to settle (default: "
             f"{DEFAULT_SPIN_TIME:g}; the answer comes after at least {ANNOUNCEMENT_WAIT:g} s, "
             f"once nothing new was discovered for {SETTLE_PERIOD:g} s)")
    parser.add_argument("--no-daemon", action="store_true",
                        help="Do not spawn nor use an already running daemon (there is none: "
                             "accepted for compatibility, changes nothing)")


def spin_for(node, seconds):
    """Process the node's callbacks (and discovery) for `seconds`."""
    deadline = time.monotonic() + seconds
    while (remaining := deadline - time.monotonic()) > 0:
        rclpy.spin_once(node, timeout_sec=min(remaining, POLL_PERIOD))


def graph_snapshot(node):
    """Everything graph queries report, as a comparable tuple: node names, topics with their
    types and publisher/subscription counts, services with their types."""
    topics = sorted(node.get_topic_names_and_types())
    return (tuple(sorted(node.get_node_names_and_namespaces())),
            tuple((name, tuple(types), node.count_publishers(name),
                   node.count_subscribers(name)) for name, types in topics),
            tuple((name, tuple(types))
                  for name, types in sorted(node.get_service_names_and_types())))


def wait_for_discovery(node, spin_time, done=None):
    """Spin until the graph has settled (ANNOUNCEMENT_WAIT passed and nothing changed for
    SETTLE_PERIOD), until done() holds, or for at most `spin_time` s. Returns
    True when it settled (or done() held), False when `spin_time` cut it off."""
    start = time.monotonic()
    snapshot, changed_at = graph_snapshot(node), start
    while True:
        now = time.monotonic()
        if done is not None and done():
            return True
        if now - changed_at >= SETTLE_PERIOD and now - start >= ANNOUNCEMENT_WAIT:
            return True
        if now - start >= spin_time:
            return False
        spin_for(node, POLL_PERIOD)
        current = graph_snapshot(node)
        if current != snapshot:
            snapshot, changed_at = current, time.monotonic()


class CliNode:
    """Context manager: rclpy initialised, a node (hidden `_ros2cli_<role>_<pid>` unless
    `name` is given) and, when `spin_time` > 0, discovery waited for on entry until it
    settles (at most `spin_time` s, see wait_for_discovery); node destroyed and rclpy shut
    down on exit. `use_sim_time`: the node's clock follows /clock (ros2cli's -s)."""

    def __init__(self, role, spin_time=0.0, name=None, keep_running_on_sigint=False,
                 use_sim_time=False):
        self.name = name or f"{HIDDEN_NODE_PREFIX}ros2cli_{role}_{os.getpid()}"
        self.spin_time = spin_time
        self.use_sim_time = use_sim_time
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
            self.node = rclpy.create_node(
                self.name, start_parameter_services=False, enable_rosout=False,
                parameter_overrides=[Parameter("use_sim_time", value=self.use_sim_time)])
        except Exception:
            if rclpy.ok():
                raise
            # A SIGINT/SIGTERM shut rclpy down while the node was being created.
            raise ExternalShutdownException() from None
        if self.spin_time > 0 and not wait_for_discovery(self.node, self.spin_time):
            print(f"WARNING: discovery had not settled after --spin-time {self.spin_time:g} "
                  "s: the answer may be partial", file=sys.stderr, flush=True)
        return self.node

    def __exit__(self, exc_type, exc, traceback):
        # A Ctrl-C shuts the context down under a running spin: rclpy then raises RCLError
        # ("the given context is not valid") instead of ExternalShutdownException.
        shut_down_by_signal = exc_type is not None and not rclpy.ok()
        self.node.destroy_node()
        rclpy.try_shutdown()
        if shut_down_by_signal and issubclass(exc_type, Exception):
            raise ExternalShutdownException() from exc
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
        raise CliError(f"invalid name '{name}': {error}") from None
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
                       "pass the type explicitly")
    return types[0]


def discovered_topic_type(node, topic, timeout):
    """The single type of `topic`, for echo and hz without a type: discovery is waited for
    (until the topic is known or the graph has settled, at most `timeout` s) before the
    "does not appear to be published yet" warning, then the topic up to `timeout` s."""
    def known():
        return bool(dict(node.get_topic_names_and_types()).get(topic))

    started = time.monotonic()
    wait_for_discovery(node, min(timeout, DEFAULT_SPIN_TIME), done=known)
    if not known():
        print(f"WARNING: topic [{topic}] does not appear to be published yet",
              file=sys.stderr, flush=True)
    return wait_for_topic_type(node, topic, max(0.0, timeout - (time.monotonic() - started)))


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
