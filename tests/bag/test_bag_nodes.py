"""The recorder and player executables on a live (loopback) ROS graph: a publisher in another
process, clean SIGTERM, SIGKILL + reindex, unusable output directories, timed replay with
remapping."""

import os
import shutil
import signal
import sys
import time
from pathlib import Path

import rclpy
from bag_readers import rows_mcap_ros2, rows_pushlearn, rows_rosbags, sorted_rows
from bag_traffic import chatter, world_state
from conftest import installed_executable
from pushlearn_bag.reader import bag_info, read_messages
from pushlearn_bag.reindex import reindex
from pushlearn_bag.writer import BagWriter
from rclpy.executors import SingleThreadedExecutor
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import String

TRAFFIC = str(Path(__file__).with_name("bag_traffic.py"))


def _values(rows):
    """Rows without log times (those are receive times, unknown in advance)."""
    return sorted((topic, values) for topic, _, values in rows)


def _expected_values(count):
    rows = []
    for i in range(count):
        s, m = world_state(i), world_state(i).models[0]
        rows.append(("/world_state", (s.frame, s.run, s.header.stamp.sec,
                                      s.header.stamp.nanosec, s.header.frame_id, m.name, m.id,
                                      m.shape, m.scale.x, m.scale.y, m.scale.z,
                                      m.pose.position.x, m.pose.orientation.w)))
        rows.append(("/chatter", (f"message {i}",)))
    return sorted(rows)


def _start_recorder(start_process, *args):
    recorder = start_process([installed_executable("pushlearn_bag", "recorder"), *args],
                             name="recorder")
    assert recorder.wait_for_output("Recording to", timeout=20), recorder.output()
    return recorder


def test_recorded_bag_reads_identically_in_three_readers(start_process, tmp_path):
    bag = tmp_path / "live"
    recorder = _start_recorder(start_process, "-e", "^/(world_state|chatter)$", "-o", str(bag))
    traffic = start_process([sys.executable, TRAFFIC, "40", "200"], name="traffic")
    assert recorder.wait_for_output("Subscribed to topic '/chatter'", timeout=20)
    assert traffic.wait_for_output("published 40", timeout=30), traffic.output()
    time.sleep(0.5)
    recorder.proc.send_signal(signal.SIGTERM)
    assert recorder.proc.wait(timeout=15) == 0, recorder.output()
    assert "Traceback" not in recorder.output()

    ours = sorted_rows(rows_pushlearn(bag))
    assert _values(ours) == _expected_values(40)
    assert sorted_rows(rows_rosbags(bag)) == ours
    assert sorted_rows(rows_mcap_ros2(bag)) == ours
    info = bag_info(bag)
    assert {t.name: t.message_count for t in info.topics} == {"/world_state": 40,
                                                              "/chatter": 40}
    assert all(t.type_description_hash.startswith("RIHS01_") for t in info.topics)
    assert all(t.offered_qos_profiles[0]["reliability"] == "reliable" for t in info.topics)
    states = [m for m in read_messages(bag, ["/world_state"])]
    assert [m.message.header.stamp.nanosec for m in states] == [i * 10**6 for i in range(40)]
    log_times = [m.log_time_ns for m in states]
    # wall clock, never after the receive time (simulated time stays in the header)
    assert all(0 <= m.log_time_ns - m.publish_time_ns < 60 * 10**9 for m in states)
    assert log_times == sorted(log_times)
    assert abs(log_times[0] - time.time_ns()) < 120 * 10**9  # receive time, epoch clock


def test_sigkill_then_reindex_recovers_up_to_the_last_flush(start_process, tmp_path):
    bag = tmp_path / "killed"
    recorder = _start_recorder(start_process, "/world_state", "/chatter", "-o", str(bag),
                               "--ros-args", "-p", "flush_period_s:=0.5")
    traffic = start_process([sys.executable, TRAFFIC, "400", "100", "30", "2.0"],
                            name="traffic")
    assert traffic.wait_for_output("paused", timeout=30), traffic.output()
    time.sleep(2.5)  # the pause (2.0 s) outlasts a flush period; then 0.5 s of new traffic
    os.killpg(recorder.proc.pid, signal.SIGKILL)
    recorder.proc.wait(timeout=10)

    reindex(bag)
    messages = list(read_messages(bag))
    frames = [m.message.frame for m in messages if m.topic == "/world_state"]
    texts = [m.message.data for m in messages if m.topic == "/chatter"]
    assert frames == list(range(len(frames)))  # a gap-free prefix
    assert texts == [f"message {i}" for i in range(len(texts))]
    assert 30 <= len(frames) < 400 and 30 <= len(texts) < 400
    assert bag_info(bag).message_count == len(messages)
    assert len(rows_rosbags(bag)) == len(messages)


def test_unusable_output_directory_is_a_clear_error(start_process, tmp_path):
    (tmp_path / "plain_file").write_text("")
    existing = tmp_path / "existing"
    existing.mkdir()
    outputs = (tmp_path / "plain_file" / "bag", existing)
    recorders = [start_process([installed_executable("pushlearn_bag", "recorder"), "-a",
                                "-o", str(output)], name="recorder") for output in outputs]
    for output, recorder in zip(outputs, recorders, strict=True):
        assert recorder.proc.wait(timeout=30) == 1
        errors = [line for line in recorder.output().splitlines()
                  if line.startswith("[recorder] error:")]
        assert len(errors) == 1 and str(output) in errors[0], recorder.output()
        assert "Traceback" not in recorder.output()


def test_full_disk_is_a_clear_error_and_the_bag_stays_recoverable(start_process, tmp_path):
    bag = tmp_path / "full"
    limited = ["bash", "-c", 'ulimit -f 64; exec "$0" "$@"',  # files end at 64 KiB: EFBIG
               installed_executable("pushlearn_bag", "recorder"), "/world_state", "/chatter",
               "-o", str(bag), "--compression", "none", "--ros-args", "-p",
               "flush_period_s:=0.2"]
    recorder = start_process(limited, name="recorder")
    start_process([sys.executable, TRAFFIC, "3000", "500"], name="traffic")
    assert recorder.proc.wait(timeout=60) == 1, recorder.output()
    errors = [line for line in recorder.output().splitlines()
              if line.startswith("[recorder] error:")]
    assert errors == [f"[recorder] error: cannot write bag '{bag}': File too large"]
    assert "Traceback" not in recorder.output()
    assert "FATAL" not in recorder.output() and "Error occurred at" not in recorder.output()
    reindex(bag)
    frames = [m.message.frame for m in read_messages(bag, ["/world_state"])]
    assert frames == list(range(len(frames))) and frames


def test_bad_parameters_are_a_clear_error(start_process, tmp_path):
    parameters = ("queue_depth:=0", "flush_period_s:=-1", "queue_depth:=0.5")
    recorders = [start_process([installed_executable("pushlearn_bag", "recorder"), "-a",
                                "-o", str(tmp_path / f"bag{i}"), "--ros-args", "-p", parameter],
                               name="recorder") for i, parameter in enumerate(parameters)]
    for parameter, recorder in zip(parameters, recorders, strict=True):
        assert recorder.proc.wait(timeout=30) == 1
        errors = [line for line in recorder.output().splitlines()
                  if line.startswith("[recorder] error:")]
        assert len(errors) == 1 and parameter.split(":=")[0] in errors[0], recorder.output()


def test_recorder_needs_something_to_record(start_process):
    recorder = start_process([installed_executable("pushlearn_bag", "recorder")],
                             name="recorder")
    assert recorder.proc.wait(timeout=20) == 2
    assert "need to specify one of --all, --regex or topics" in recorder.output()


def _write_chatter_bag(bag, count, spacing_ns):
    t0 = 1_700_000_000_000_000_000
    with BagWriter(bag) as writer:
        writer.add_topic("/chatter", "std_msgs/msg/String", "")
        for i in range(count):
            writer.write("/chatter", serialize_message(chatter(i)), t0 + i * spacing_ns)
    return t0


def _spin_until_exit(executor, player, timeout):
    """Spin the listener until the player exits (at most ``timeout`` s), then 0.5 s more for
    the last messages."""
    deadline = time.monotonic() + timeout
    while player.proc.poll() is None and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    end = time.monotonic() + 0.5
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.05)


def test_player_republishes_with_timing_remap_and_clock(start_process, tmp_path, ros_domain):
    from rosgraph_msgs.msg import Clock

    bag = tmp_path / "replay"
    t0 = _write_chatter_bag(bag, 10, 100_000_000)  # 0.9 s of bag time
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node("bag_test_listener", context=context)
        received, clocks = [], []
        node.create_subscription(String, "/replayed",
                                 lambda m: received.append((time.monotonic(), m.data)), 100)
        node.create_subscription(Clock, "/clock", lambda m: clocks.append(
            m.clock.sec * 10**9 + m.clock.nanosec), 100)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        player = start_process([installed_executable("pushlearn_bag", "player"), str(bag),
                                "--remap", "/chatter:=/replayed", "--wait-for-subscribers",
                                "--clock", "20"], name="player")
        _spin_until_exit(executor, player, 30)
        assert player.proc.returncode == 0, player.output()
    finally:
        rclpy.try_shutdown(context=context)
    assert [data for _, data in received] == [f"message {i}" for i in range(10)]
    assert received[-1][0] - received[0][0] >= 0.7  # played no faster than recorded
    assert clocks and all(t0 <= c <= t0 + 10**9 for c in clocks)
    assert clocks == sorted(clocks)


def test_player_rejects_a_missing_bag(start_process, tmp_path):
    player = start_process([installed_executable("pushlearn_bag", "player"),
                            str(tmp_path / "none")], name="player")
    assert player.proc.wait(timeout=20) == 1
    assert "cannot open bag" in player.output()


def _play_and_listen(start_process, bag, *options):
    """Run the player on ``bag`` with a listener on /chatter; (exit status, received data,
    player output)."""
    context = rclpy.Context()
    rclpy.init(context=context)
    received = []
    try:
        node = rclpy.create_node("bag_test_listener", context=context)
        node.create_subscription(String, "/chatter", lambda m: received.append(m.data), 5000)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        player = start_process([installed_executable("pushlearn_bag", "player"), str(bag),
                                *options], name="player")
        _spin_until_exit(executor, player, 60)
    finally:
        rclpy.try_shutdown(context=context)
    return player.proc.returncode, received, player.output()


def test_player_refuses_a_damaged_bag_and_skips_only_damaged_chunks(start_process, tmp_path,
                                                                     ros_domain):
    from test_bag_integrity import flip_inside_a_chunk, intact_messages

    bag = tmp_path / "damaged"
    # 600 messages (fewer than the player's 1,000-deep reliable history, so none is
    # overwritten before the listener has it), 1 ms apart, in ~25 chunks
    with BagWriter(bag, chunk_size=1024) as writer:
        writer.add_topic("/chatter", "std_msgs/msg/String", "")
        for i in range(600):
            writer.write("/chatter", serialize_message(chatter(i)),
                         1_700_000_000 * 10**9 + i * 10**6)
    number = flip_inside_a_chunk(bag / "damaged_0.mcap")
    status, received, output = _play_and_listen(start_process, bag)
    assert status == 1 and received == [], output
    assert f"damaged chunk {number} at byte" in output and "Traceback" not in output
    status, received, output = _play_and_listen(start_process, bag, "--skip-damaged",
                                                "--wait-for-subscribers")
    assert status == 0, output
    expected = [deserialize_message(data, String).data
                for _, _, data in intact_messages(bag / "damaged_0.mcap")]
    assert received == expected
    skipped = 600 - len(expected)
    assert skipped > 0 and f"{skipped} messages of 1 damaged chunk(s) skipped" in output


def test_player_plays_an_unfinished_bag_and_names_an_empty_one(start_process, tmp_path,
                                                               ros_domain):
    bag = tmp_path / "unfinished"
    writer = BagWriter(bag, flush_period_s=3600)
    writer.add_topic("/chatter", "std_msgs/msg/String", "")
    for i in range(30):
        writer.write("/chatter", serialize_message(chatter(i)), 1_700_000_000 * 10**9 + i)
    writer.flush()
    killed = tmp_path / "killed"
    shutil.copytree(bag, killed)
    writer.close()
    status, received, output = _play_and_listen(start_process, killed / "unfinished_0.mcap",
                                                "--wait-for-subscribers")
    assert status == 0 and received == [f"message {i}" for i in range(30)], output
    assert "is unfinished" in output and "30 readable messages" in output
    empty = tmp_path / "empty"
    BagWriter(empty).close()
    player = start_process([installed_executable("pushlearn_bag", "player"), str(empty)],
                           name="player")
    assert player.proc.wait(timeout=30) == 0
    assert "holds no messages" in player.output() and "Traceback" not in player.output()


def test_recorder_counts_frames_missing_from_world_state(start_process, tmp_path, ros_domain):
    """Frames 0, 1, 2, 5, 6 and, after a reset, 3 of run 8 (published with gaps, as a
    realtime graph that drops samples would leave them): 2 + 3 frames missing, in the last
    log line and in `ros2 bag info`."""
    from pushlearn_bag.reader import format_bag_info
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    bag = tmp_path / "gaps"
    recorder = _start_recorder(start_process, "/world_state", "-o", str(bag))
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node("gap_publisher", context=context)
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        publisher = node.create_publisher(type(world_state(0)), "/world_state", qos)
        assert recorder.wait_for_output("Subscribed to topic '/world_state'", timeout=30)
        deadline = time.monotonic() + 30
        while publisher.get_subscription_count() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)
        for run, frame in ((7, 0), (7, 1), (7, 2), (7, 5), (7, 6), (8, 3)):
            msg = world_state(frame)
            msg.run = run
            publisher.publish(msg)
        assert publisher.wait_for_all_acked(rclpy.duration.Duration(seconds=10))
    finally:
        rclpy.try_shutdown(context=context)
    recorder.proc.send_signal(signal.SIGINT)
    assert recorder.proc.wait(timeout=20) == 0, recorder.output()
    assert "/world_state: 5 frames missing (gaps in the frame counter), 0 samples" \
        in recorder.output()
    assert ("Missing frames:    5 of /world_state (gaps in the frame counter), 0 samples "
            "reported lost by the middleware") in format_bag_info(bag_info(bag))
