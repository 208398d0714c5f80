"""BagWriter and the offline reader: what rosbag2 Jazzy writes, read back identically by
rosbags, mcap-ros2-support and pushlearn_bag; reindex after a crash; bag info text."""

import shutil

import pytest
import yaml
from bag_readers import rows_mcap_ros2, rows_pushlearn, rows_rosbags, sorted_rows
from bag_traffic import chatter, world_state
from mcap.reader import make_reader
from pushlearn_bag.definitions import full_definition, type_hash
from pushlearn_bag.qos import profiles_to_yaml
from pushlearn_bag.reader import (
    UnfinishedBagError,
    bag_info,
    format_bag_info,
    format_file_size,
    read_messages,
    read_raw,
)
from pushlearn_bag.reindex import reindex
from pushlearn_bag.writer import BagWriter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message

T0 = 1_700_000_000_000_000_000
QOS = profiles_to_yaml([QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)])
STATE, STRING = "pushlearn_msgs/msg/WorldState", "std_msgs/msg/String"


def _write_bag(bag_dir, count, compression="zstd", **kwargs):
    writer = BagWriter(bag_dir, compression=compression, **kwargs)
    writer.add_topic("/world_state", STATE, QOS)
    writer.add_topic("/chatter", STRING, QOS)
    for i in range(count):
        writer.write("/world_state", serialize_message(world_state(i)), T0 + i * 10_000_000)
        writer.write("/chatter", serialize_message(chatter(i)), T0 + i * 10_000_000 + 1)
    return writer


def _expected_rows(count):
    rows = []
    for i in range(count):
        s = world_state(i)
        m = s.models[0]
        rows.append(("/world_state", T0 + i * 10_000_000, (
            s.frame, s.run, s.header.stamp.sec, s.header.stamp.nanosec, s.header.frame_id,
            m.name, m.id, m.shape, m.scale.x, m.scale.y, m.scale.z, m.pose.position.x,
            m.pose.orientation.w)))
        rows.append(("/chatter", T0 + i * 10_000_000 + 1, (f"message {i}",)))
    return rows


@pytest.mark.parametrize("compression", ["zstd", "lz4", "none"])
def test_three_readers_see_identical_values(tmp_path, compression):
    bag = tmp_path / "bag"
    _write_bag(bag, 25, compression).close()
    expected = _expected_rows(25)
    assert sorted_rows(rows_pushlearn(bag)) == expected
    assert sorted_rows(rows_rosbags(bag)) == expected
    assert sorted_rows(rows_mcap_ros2(bag)) == expected


def test_mcap_file_is_what_rosbag2_writes(tmp_path):
    bag = tmp_path / "run1"
    _write_bag(bag, 3).close()
    with open(bag / "run1_0.mcap", "rb") as stream:
        reader = make_reader(stream)
        header, summary = reader.get_header(), reader.get_summary()
        metadata = list(reader.iter_metadata())
    assert header.profile == "ros2" and header.library.startswith("pushlearn_bag")
    schemas = {s.name: s for s in summary.schemas.values()}
    assert set(schemas) == {STATE, STRING}
    assert all(s.encoding == "ros2msg" for s in schemas.values())
    assert schemas[STATE].data.decode() == full_definition(STATE)
    channels = {c.topic: c for c in summary.channels.values()}
    assert channels["/chatter"].message_encoding == "cdr"
    assert channels["/chatter"].metadata == {"offered_qos_profiles": QOS,
                                             "topic_type_hash": type_hash(STRING)}
    assert summary.statistics.message_count == 6
    assert summary.chunk_indexes and all(c.compression == "zstd"
                                         for c in summary.chunk_indexes)
    (record,) = [m for m in metadata if m.name == "rosbag2"][-1:]
    info = yaml.safe_load(record.metadata["serialized_metadata"])
    assert info["version"] == 9 and info["message_count"] == 6


def test_metadata_yaml_is_version_9_with_matching_qos(tmp_path):
    bag = tmp_path / "run2"
    _write_bag(bag, 4).close()
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    assert info["relative_file_paths"] == ["run2_0.mcap"]
    assert info["message_count"] == 8
    assert info["starting_time"]["nanoseconds_since_epoch"] == T0
    assert info["duration"]["nanoseconds"] == 3 * 10_000_000 + 1
    assert info["files"] == [{"path": "run2_0.mcap",
                              "starting_time": {"nanoseconds_since_epoch": T0},
                              "duration": {"nanoseconds": 3 * 10_000_000 + 1},
                              "message_count": 8}]
    assert info["compression_format"] == "" and info["compression_mode"] == ""
    topics = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    chatter_meta = topics["/chatter"]["topic_metadata"]
    assert topics["/chatter"]["message_count"] == 4
    assert chatter_meta["type"] == STRING and chatter_meta["serialization_format"] == "cdr"
    assert chatter_meta["offered_qos_profiles"] == yaml.safe_load(QOS)
    assert chatter_meta["type_description_hash"] == type_hash(STRING)


def test_publish_time_is_the_log_time_unless_the_send_time_is_given(tmp_path):
    bag = tmp_path / "stamps"
    writer = _write_bag(bag, 3)
    writer.write("/chatter", serialize_message(chatter(9)), T0 + 10**9, T0 + 10**9 - 5000)
    writer.close()
    raws = list(read_raw(bag))
    assert [r.publish_time_ns for r in raws[:-1]] == [r.log_time_ns for r in raws[:-1]]
    assert raws[-1].publish_time_ns == T0 + 10**9 - 5000
    states = [m.message for m in read_messages(bag, ["/world_state"])]
    assert [s.header.stamp.sec for s in states] == [1000] * 3  # simulated time stays


def test_action_feedback_topics_read_back_in_rosbags_and_pushlearn(tmp_path):
    from pushlearn_msgs.action import MoveToTarget

    bag = tmp_path / "feedback"
    with BagWriter(bag) as writer:
        writer.add_topic("/move_to_target/_action/feedback",
                         "pushlearn_msgs/action/MoveToTarget_FeedbackMessage", QOS)
        for i in range(3):
            message = MoveToTarget.Impl.FeedbackMessage()
            message.goal_id.uuid[0] = i
            message.feedback.frame, message.feedback.position_error = i, 0.5 * i
            writer.write("/move_to_target/_action/feedback", serialize_message(message),
                         T0 + i)
    ours = [(m.message.goal_id.uuid[0], m.message.feedback.frame,
             m.message.feedback.position_error) for m in read_messages(bag)]
    assert ours == [(0, 0, 0.0), (1, 1, 0.5), (2, 2, 1.0)]
    from rosbags.highlevel import AnyReader

    with AnyReader([bag]) as reader:
        theirs = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()]
    assert [(int(m.goal_id.uuid[0]), m.feedback.frame, m.feedback.position_error)
            for m in theirs] == ours


def test_read_messages_filters_topics_and_deserialises(tmp_path):
    bag = tmp_path / "filter"
    _write_bag(bag, 5).close()
    messages = list(read_messages(bag, topics=["/chatter"]))
    assert [m.message.data for m in messages] == [f"message {i}" for i in range(5)]
    assert {m.type_name for m in messages} == {STRING}


def test_reindex_recovers_everything_up_to_the_last_flush(tmp_path):
    bag = tmp_path / "crashed"
    writer = _write_bag(bag, 40, chunk_size=1 << 24, flush_period_s=3600)
    writer.flush()
    for i in range(40, 60):  # still in the chunk in memory when the process dies
        writer.write("/chatter", serialize_message(chatter(i)), T0 + i * 10_000_000)
    killed = tmp_path / "killed"
    shutil.copytree(bag, killed)  # the files as a SIGKILL would leave them
    writer.close()
    with pytest.raises(UnfinishedBagError, match="reindex"):
        list(read_raw(killed))
    for name in ("metadata.yaml",):
        assert (killed / name).is_file()
    original = (killed / "crashed_0.mcap").read_bytes()
    result = reindex(killed)
    assert result.message_count == 80 and result.repaired
    assert (killed / "crashed_0.mcap").read_bytes() == original  # never rewritten
    assert result.storage_file == killed / "crashed_0.repaired.mcap"
    expected = _expected_rows(40)
    assert sorted_rows(rows_pushlearn(killed)) == expected
    assert sorted_rows(rows_rosbags(killed)) == expected
    assert sorted_rows(rows_mcap_ros2(killed)) == expected
    assert bag_info(killed).message_count == 80


def test_reindex_stops_at_a_cut_off_chunk(tmp_path):
    bag = tmp_path / "cut"
    writer = _write_bag(bag, 10, chunk_size=1 << 24, flush_period_s=3600)
    writer.flush()
    size_after_first_chunk = (bag / "cut_0.mcap").stat().st_size
    for i in range(10, 20):
        writer.write("/chatter", serialize_message(chatter(i)), T0 + i * 10_000_000)
    writer.flush()
    writer.close()
    mcap_file = bag / "cut_0.mcap"
    data = mcap_file.read_bytes()
    mcap_file.write_bytes(data[: size_after_first_chunk + 40])  # half of the second chunk
    reindex(bag)
    assert sorted_rows(rows_pushlearn(bag)) == _expected_rows(10)


def test_reindex_of_a_clean_bag_keeps_its_content(tmp_path):
    bag = tmp_path / "clean"
    _write_bag(bag, 6).close()
    before = sorted_rows(rows_pushlearn(bag))
    reindex(bag)
    assert sorted_rows(rows_pushlearn(bag)) == before
    assert sorted_rows(rows_rosbags(bag)) == before


def test_writer_rejects_bad_use(tmp_path):
    with pytest.raises(ValueError):
        BagWriter(tmp_path / "a", compression="gzip")
    writer = BagWriter(tmp_path / "b")
    with pytest.raises(KeyError):
        writer.write("/nope", b"\x00\x01\x00\x00", T0)
    writer.add_topic("/chatter", STRING, QOS)
    assert writer.add_topic("/chatter", STRING, QOS) is True
    with pytest.raises(ValueError):
        writer.add_topic("/chatter", STATE, QOS)
    with pytest.raises(ValueError):
        writer.add_topic("/other", STRING, "history: keep_last")
    assert writer.add_topic("/unknown", "no_such_pkg/msg/Thing", "") is False
    writer.close()
    writer.close()
    with pytest.raises(RuntimeError):
        writer.write("/chatter", b"", T0)
    with pytest.raises(FileExistsError):
        BagWriter(tmp_path / "b")


def test_unwritable_directory_raises_permission_error(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        if (locked / "probe").exists() or _can_write(locked):
            pytest.skip("running with privileges that ignore directory permissions")
        with pytest.raises(PermissionError):
            BagWriter(locked / "bag")
    finally:
        locked.chmod(0o700)


def test_output_below_a_file_raises_os_error(tmp_path):
    (tmp_path / "plain_file").write_text("")
    with pytest.raises(OSError):
        BagWriter(tmp_path / "plain_file" / "bag")


def _can_write(directory):
    try:
        (directory / "probe").write_text("")
    except PermissionError:
        return False
    (directory / "probe").unlink()
    return True


def test_format_bag_info_has_the_ros2_bag_info_layout(tmp_path):
    bag = tmp_path / "infobag"
    _write_bag(bag, 101).close()
    info = bag_info(bag)
    assert info.message_count == 202 and info.files == ["infobag_0.mcap"]
    lines = format_bag_info(info).split("\n")
    assert lines[0] == ""
    assert lines[1] == "Files:             infobag_0.mcap"
    assert lines[2].startswith("Bag size:          ") and lines[2].endswith("KiB")
    assert lines[3] == "Storage id:        mcap"
    assert lines[4].startswith("ROS Distro:        ")
    assert lines[5] == "Duration:          1.000s"
    assert lines[6].startswith("Start:             ") and lines[6].endswith(
        "(1700000000.000)")
    assert lines[7].endswith("(1700000001.000)")
    assert lines[8] == "Messages:          202"
    assert lines[9] == ("Topic information: Topic: /world_state | Type: "
                        "pushlearn_msgs/msg/WorldState | Count: 101 | "
                        "Serialization Format: cdr")
    assert lines[10] == (" " * 19 + "Topic: /chatter | Type: std_msgs/msg/String | "
                         "Count: 101 | Serialization Format: cdr")


def test_format_file_size():
    assert format_file_size(512) == "512 B"
    assert format_file_size(1536) == "1.5 KiB"
    assert format_file_size(3 * 1024**3) == "3.0 GiB"


def test_missing_bag_gives_clear_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        bag_info(tmp_path / "nothing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(FileNotFoundError):
        list(read_raw(tmp_path / "empty"))
    with pytest.raises(FileNotFoundError):
        reindex(tmp_path / "empty")
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "metadata.yaml").write_text("rosbag2_bagfile_information: [\n")
    with pytest.raises(ValueError, match="malformed YAML at line 2") as error:
        bag_info(tmp_path / "bad")
    assert "\n" not in str(error.value)
