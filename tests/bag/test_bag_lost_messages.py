"""The recorder counts messages of ``sequence_topics`` that never reached the bag, by the gaps
in their publisher's sequence numbers: a live recorder process, a publisher in the test process
over DDS. The loss is made for real: the recorder runs with ``queue_depth:=1`` and is stopped
(SIGSTOP) while a burst is published, so all but the newest of the burst are replaced in its
queue before it takes them."""

import os
import signal
import time

import rclpy
from conftest import installed_executable
from pushlearn_bag.metadata import SEQUENCE_ACCOUNTING_PREFIX
from pushlearn_bag.reader import bag_info, read_messages
from rclpy.duration import Duration
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from pushlearn_msgs.msg import ActuatorCommand, WorldState

WRITER_QOS = QoSProfile(depth=100, history=HistoryPolicy.KEEP_LAST,
                        reliability=ReliabilityPolicy.RELIABLE)
BURST = 20
COMMAND_FRAMES = (0, 3, 7, 8)
ACKED = Duration(seconds=30)  # generous: a loaded 2-core machine


def _missing(frames_sent, frames_recorded):
    """Messages sent after the first one recorded (the accounting's start) and not in the
    bag."""
    return len([f for f in frames_sent if f >= frames_recorded[0]]) - len(frames_recorded)


def _wait(condition, timeout, what):
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.05)


def test_messages_dropped_before_the_bag_are_counted_exactly(start_process, tmp_path,
                                                             ros_domain):
    bag = tmp_path / "lossy"
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node("lossy_model", context=context)
        predictions = node.create_publisher(WorldState, "/prediction", WRITER_QOS)
        commands = node.create_publisher(ActuatorCommand, "/actuator_command", WRITER_QOS)
        recorder = start_process([installed_executable("pushlearn_bag", "recorder"),
                                  "/prediction", "/actuator_command", "-o", str(bag),
                                  "--ros-args", "-p", "queue_depth:=1"], name="recorder")
        for topic in ("/prediction", "/actuator_command"):
            assert recorder.wait_for_output(f"Subscribed to topic '{topic}' (sequence",
                                            timeout=60), recorder.output()
        _wait(lambda: predictions.get_subscription_count() and
              commands.get_subscription_count(), 60, "the recorder's subscriptions")

        # Commands with holes in their frame numbers, each delivered before the next: holes
        # in frame numbers are no loss (and a command replaced unread in the queue would be
        # counted, as it is missing).
        for frame in COMMAND_FRAMES:
            commands.publish(ActuatorCommand(frame=frame))
            assert commands.wait_for_all_acked(ACKED)
            time.sleep(0.2)  # taken (every 0.05 s) before the next replaces it in the queue
        predictions.publish(WorldState(frame=0))
        assert predictions.wait_for_all_acked(ACKED)
        time.sleep(0.5)

        os.kill(recorder.proc.pid, signal.SIGSTOP)
        try:
            for frame in range(1, BURST + 1):
                predictions.publish(WorldState(frame=frame))
        finally:
            os.kill(recorder.proc.pid, signal.SIGCONT)
        assert predictions.wait_for_all_acked(ACKED)
        predictions.publish(WorldState(frame=BURST + 1))  # the end of the stream
        assert predictions.wait_for_all_acked(ACKED)
        time.sleep(0.5)
        recorder.proc.send_signal(signal.SIGTERM)
        assert recorder.proc.wait(timeout=30) == 0, recorder.output()
    finally:
        rclpy.try_shutdown(context=context)

    output = recorder.output()
    assert "Traceback" not in output
    recorded = [m.message.frame for m in read_messages(bag, ["/prediction"])]
    assert recorded[-1] == BURST + 1, recorded  # in order: the end is never replaced
    missing = _missing(range(BURST + 2), recorded)
    assert missing >= 1, f"nothing was dropped: {recorded}"
    recorded_commands = [m.message.frame for m in read_messages(bag, ["/actuator_command"])]
    missing_commands = _missing(COMMAND_FRAMES, recorded_commands)
    custom = bag_info(bag).custom_data
    assert custom[f"{SEQUENCE_ACCOUNTING_PREFIX}/prediction"] == str(missing)
    assert custom[f"{SEQUENCE_ACCOUNTING_PREFIX}/actuator_command"] == str(missing_commands)
    stopped = [line for line in output.splitlines() if "Recording stopped" in line]
    assert len(stopped) == 1, output
    assert (f"/prediction: {missing} messages missing (gaps in the publisher's sequence "
            "numbers)") in stopped[0]
    assert f"/actuator_command: {missing_commands} messages missing" in stopped[0]
    print(f"predictions recorded {recorded}, {missing} missing; commands recorded "
          f"{recorded_commands}, {missing_commands} missing")
