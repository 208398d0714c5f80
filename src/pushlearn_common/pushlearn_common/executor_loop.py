"""How pushlearn's nodes set up the middleware, spin and stop (sim_node, model_node, the
experiment runners, the recorder; rclpy only, so that any node may import it).

The C++ EventsExecutor dispatches a message for a fraction of the Python executors' cost
(profiles: their wait-set rebuild was ~40% of sim_node's CPU, and 24% of a core of a
move_to_target_runner went into the MultiThreadedExecutor's wait-set rounds). Its spin()
without a timeout never runs timers in rclpy 7.1.6, so it is spun in slices of SPIN_TIMEOUT
seconds, until a future is done that SIGINT and SIGTERM complete.
"""

from __future__ import annotations

import os
import re
import signal
from collections.abc import Callable

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

from . import dds_profiles, starter_watch

SPIN_TIMEOUT = 0.1  # s per executor slice; a completed future ends a slice at once
# Fast DDS writes each message in the publishing thread instead of handing it to a sender
# thread: in the lock-step loop every publish is on the critical path, and the hand-over cost
# ~40 us of CPU per message (measured ping-pong: 63-68 vs 104-114 us per round trip).
PUBLICATION_MODE = ("RMW_FASTRTPS_PUBLICATION_MODE", "SYNCHRONOUS")


def use_middleware_defaults() -> str | None:
    """Set PUBLICATION_MODE (unless the environment has its own) and the Fast DDS profile
    of the lock-step nodes in the environment, before rclpy.init. The profile (the file says
    what each setting saves and why it changes no message: no matching of a process's own
    endpoints, one event-thread wake-up per 3 ms instead of one per sample sent to a
    reliable reader) is the one ``PUSHLEARN_DDS_INTEROP`` chooses, merged with a user's own
    ``FASTRTPS_DEFAULT_PROFILES_FILE`` (dds_profiles.configure, which also sets the
    discovery range the interop profile needs). Returns a note for the log, or None;
    raises dds_profiles.ProfileError (one line) when a setting cannot be used."""
    os.environ.setdefault(*PUBLICATION_MODE)
    return dds_profiles.configure(os.environ)


def stop_on_signals(name: str = "node") -> Future:
    """A future that SIGINT and SIGTERM complete. ``spin_until`` returns between two callbacks
    once it is done and the context goes down only after it, so no callback ever publishes
    or subscribes (the recorder's discovery) into a shut-down context (the EventsExecutor
    would log that as a fatal callback exception). The end of the script that started the
    node (``starter_watch``) sends SIGTERM too."""
    stop = Future()
    starter_watch.stop_with_starter(name)

    def complete(signum, frame):
        if not stop.done():
            stop.set_result(signum)

    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, complete)
    return stop


def spin_until(executor, stop: Future):
    """Spin ``executor`` until ``stop`` is done (spin_until_future_complete returns between
    two callbacks then; a timeout alone does not end it while callbacks keep coming)."""
    while not stop.done():
        executor.spin_until_future_complete(stop, timeout_sec=SPIN_TIMEOUT)


def init_error_text(err: Exception) -> str:
    """rcl's error of a failed rclpy.init (a params file that is no YAML, a bad --ros-args
    argument) without the C source locations it appends."""
    return re.sub(r",? at /\S+:\d+", "", str(err)).strip()


def init_or_report(logger_name: str, args=None) -> bool:
    """rclpy.init with pushlearn's own SIGINT / SIGTERM handling; False, after the one-line
    fatal ``cannot start:`` error, when the command line's arguments are refused."""
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except _rclpy.RCLError as err:
        rclpy.logging.get_logger(logger_name).fatal(f"cannot start: {init_error_text(err)}")
        return False
    return True


def run_node(create: Callable, startup_errors: tuple[type[Exception], ...], logger_name: str,
             args=None, *, describe: Callable[[Exception], str] = str,
             started: Callable | None = None, stopping: Callable | None = None) -> int:
    """A node's whole life as its ``main`` runs it: the middleware defaults, rclpy.init with
    pushlearn's own SIGINT / SIGTERM handling, ``create()``, the EventsExecutor spun until a
    signal, then ``destroy_node`` and shutdown. A startup error of ``startup_errors`` is
    logged as fatal (``describe(err)``) and ends it with 1, as is an rclpy.init that fails on
    the command line's arguments (a params file that is no YAML), else it returns 0.
    ``started(node)`` runs before the first spin, ``stopping(node)`` after the last (nothing
    spins any more)."""
    try:
        profile_note = use_middleware_defaults()
    except dds_profiles.ProfileError as err:
        rclpy.logging.get_logger(logger_name).fatal(f"cannot start: {err}")
        return 1
    if not init_or_report(logger_name, args):
        return 1
    if profile_note:
        rclpy.logging.get_logger(logger_name).info(profile_note)
    stop = stop_on_signals(logger_name)
    node = None
    try:
        try:
            node = create()
        except startup_errors as err:
            rclpy.logging.get_logger(logger_name).fatal(f"cannot start: {describe(err)}")
            return 1
        executor = EventsExecutor()
        executor.add_node(node)
        if started is not None:
            started(node)
        spin_until(executor, stop)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            if stopping is not None:
                stopping(node)
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
