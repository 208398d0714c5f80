"""Verified reads and a reindex that cannot lose data: damaged chunks, unfinished and empty
files, random bytes, a full disk, single .mcap files, malformed metadata.yaml."""

import errno
import shutil

import pytest
from bag_traffic import chatter, world_state
from mcap.exceptions import EndOfFile
from mcap.records import Channel, Chunk, Message
from mcap.stream_reader import StreamReader, breakup_chunk
from pushlearn_bag.reader import (
    DamagedBagError,
    ReadReport,
    UnfinishedBagError,
    bag_info,
    format_bag_info,
    read_raw,
)
from pushlearn_bag.reindex import reindex
from pushlearn_bag.storage import NotABagFileError, scan_file
from pushlearn_bag.writer import BagWriter
from pushlearn_cli.main import main as ros2_main
from rclpy.serialization import serialize_message

from pushlearn_bag import reindex as reindex_module
from pushlearn_common import files as files_module

T0 = 1_700_000_000_000_000_000
COUNT = 1500  # messages per topic: ~40 chunks of 16 KiB


def write_bag(bag_dir, count=COUNT, chunk_size=16 * 1024, close=True):
    writer = BagWriter(bag_dir, chunk_size=chunk_size, flush_period_s=3600)
    writer.add_topic("/world_state", "pushlearn_msgs/msg/WorldState", "")
    writer.add_topic("/chatter", "std_msgs/msg/String", "")
    for i in range(count):
        writer.write("/world_state", serialize_message(world_state(i)), T0 + i * 10_000_000)
        writer.write("/chatter", serialize_message(chatter(i)), T0 + i * 10_000_000 + 1)
    if close:
        writer.close()
    return writer


def flip_inside_a_chunk(mcap_file, fraction=1 / 3):
    """Flip two bytes in the compressed data of the chunk at (or first after) ``fraction``
    of the file; returns that chunk's number."""
    scan = scan_file(mcap_file)
    target = int(mcap_file.stat().st_size * fraction)
    chunk = next(c for c in scan.chunks if target < c.offset + c.length)
    position = chunk.offset + chunk.length // 2  # well inside the compressed records
    data = bytearray(mcap_file.read_bytes())
    data[position] ^= 0xFF
    data[position + 1] ^= 0xFF
    mcap_file.write_bytes(bytes(data))
    return chunk.number


def _records_until_the_end(stream):
    try:
        yield from StreamReader(stream, emit_chunks=True).records
    except EndOfFile:
        return


def intact_messages(mcap_file):
    """(topic, log time, bytes) of every message in a chunk whose CRC holds, read with the
    mcap package alone (independent of pushlearn_bag.storage); an unfinished file is read up
    to its end."""
    channels, out = {}, []
    with open(mcap_file, "rb") as stream:
        for record in _records_until_the_end(stream):
            if isinstance(record, Channel):
                channels[record.id] = record.topic
            if not isinstance(record, Chunk):
                continue
            try:
                inner = breakup_chunk(record, validate_crc=True)
            except Exception:  # noqa: BLE001 - a damaged chunk, whatever the error
                continue
            for item in inner:
                if isinstance(item, Channel):
                    channels[item.id] = item.topic
            out += [(channels[m.channel_id], m.log_time, m.data) for m in inner
                    if isinstance(m, Message)]
    return sorted(out)


def test_damaged_chunk_stops_the_read_and_is_named(tmp_path):
    bag = tmp_path / "bag"
    write_bag(bag)
    number = flip_inside_a_chunk(bag / "bag_0.mcap")
    with pytest.raises(DamagedBagError, match=f"chunk {number} at byte") as error:
        list(read_raw(bag))
    (chunk,) = error.value.chunks
    assert chunk.number == number and chunk.message_count > 0
    assert chunk.damage in ("CRC mismatch",) or chunk.damage.startswith("unreadable")
    assert T0 <= chunk.start_ns <= chunk.end_ns <= T0 + COUNT * 10_000_000


def test_skip_damaged_yields_exactly_the_intact_messages(tmp_path):
    bag = tmp_path / "bag"
    write_bag(bag)
    flip_inside_a_chunk(bag / "bag_0.mcap")
    report = ReadReport()
    ours = [(m.topic, m.log_time_ns, m.data) for m in
            read_raw(bag, skip_damaged=True, report=report)]
    expected = intact_messages(bag / "bag_0.mcap")
    assert sorted(ours) == expected
    assert [t for _, t, _ in ours] == sorted(t for _, t, _ in ours)  # log-time order
    assert len(expected) + report.skipped_messages == 2 * COUNT
    assert 0 < report.skipped_messages < 2 * COUNT


def test_info_verify_lists_the_damaged_chunk_and_exits_1(tmp_path, capsys):
    bag = tmp_path / "bag"
    write_bag(bag)
    assert ros2_main(["bag", "info", "--verify", str(bag)]) == 0
    assert "0 damaged (0 messages)" in capsys.readouterr().out
    number = flip_inside_a_chunk(bag / "bag_0.mcap")
    assert ros2_main(["bag", "info", "--verify", str(bag)]) == 1
    out = capsys.readouterr().out
    (line,) = [x for x in out.splitlines() if x.startswith("damaged:")]
    assert f"chunk {number} at byte" in line and "log time 1700000" in line
    assert "1 damaged (" in out


def test_reindex_of_a_damaged_closed_bag_leaves_the_file_byte_identical(tmp_path, capsys):
    bag = tmp_path / "bag"
    writer = write_bag(bag, close=False)
    writer.custom_data["pushlearn.frames_missing"] = "0"  # what the recorder adds
    writer.close()
    flip_inside_a_chunk(bag / "bag_0.mcap")
    before = (bag / "bag_0.mcap").read_bytes()
    assert ros2_main(["bag", "reindex", str(bag)]) == 0
    captured = capsys.readouterr()
    assert "warning: damaged chunk" in captured.err
    assert (bag / "bag_0.mcap").read_bytes() == before
    assert sorted(p.name for p in bag.iterdir()) == ["bag_0.mcap", "metadata.yaml"]
    readable = len(intact_messages(bag / "bag_0.mcap"))
    assert bag_info(bag).message_count == readable
    assert bag_info(bag).custom_data == {"pushlearn.frames_missing": "0"}  # kept
    assert f"{readable} messages in bag_0.mcap" in captured.out


@pytest.mark.parametrize("content", [b"", bytes(range(256)) * 400, b"PK\x03\x04zipzipzip",
                                     b"SQLite format 3\x00" + bytes(5000)],
                         ids=["empty", "random", "zip", "sqlite"])
def test_reindex_refuses_what_is_no_bag_with_one_line(tmp_path, capsys, content):
    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "bag_0.mcap").write_bytes(content)
    assert ros2_main(["bag", "reindex", str(bag)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("ros2: error: cannot reindex bag"), err
    assert "empty" in err or "not an MCAP file" in err
    assert (bag / "bag_0.mcap").read_bytes() == content
    assert [p.name for p in bag.iterdir()] == ["bag_0.mcap"]


def test_foreign_mcap_without_ros2_content_is_refused(tmp_path):
    from mcap.writer import Writer

    path = tmp_path / "foreign.mcap"
    with open(path, "wb") as stream:
        writer = Writer(stream)
        writer.start(profile="", library="other")
        schema = writer.register_schema("pose", "jsonschema", b"{}")
        channel = writer.register_channel("/pose", "json", schema)
        writer.add_message(channel, 1, b"{}", 1)
        writer.finish()
    with pytest.raises(NotABagFileError, match="without ROS 2 content"):
        reindex(path)


class _FullDisk:
    """A file object that takes ``room`` bytes, then fails like a full disk."""

    def __init__(self, stream, room):
        self._stream, self._room = stream, room

    def write(self, data):
        if len(data) > self._room:
            raise OSError(errno.ENOSPC, "No space left on device")
        self._room -= len(data)
        return self._stream.write(data)

    def __getattr__(self, name):
        return getattr(self._stream, name)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self._stream.close()


def _full_disk_open(room):
    def opener(path, mode="r", *args, **kwargs):
        stream = open(path, mode, *args, **kwargs)
        return _FullDisk(stream, room) if "w" in mode or "x" in mode else stream

    return opener


@pytest.mark.parametrize("room", [0, 5000])
def test_full_disk_during_repair_leaves_the_bag_untouched(tmp_path, monkeypatch, room):
    killed = tmp_path / "killed"
    writer = write_bag(killed, close=False)
    writer.flush()
    originals = {p.name: p.read_bytes() for p in killed.iterdir()}
    monkeypatch.setattr(reindex_module, "open", _full_disk_open(room), raising=False)
    with pytest.raises(OSError, match="No space left"):
        reindex(killed)
    assert {p.name: p.read_bytes() for p in killed.iterdir()} == originals  # no leftovers
    writer.close()


def test_full_disk_while_writing_metadata_leaves_the_old_one(tmp_path, monkeypatch, capsys):
    bag = tmp_path / "bag"
    write_bag(bag)
    originals = {p.name: p.read_bytes() for p in bag.iterdir()}
    monkeypatch.setattr(files_module, "open", _full_disk_open(0), raising=False)
    assert ros2_main(["bag", "reindex", str(bag)]) == 1
    assert capsys.readouterr().err == \
        f"ros2: error: cannot reindex bag '{bag}': No space left on device\n"
    assert {p.name: p.read_bytes() for p in bag.iterdir()} == originals


def test_unfinished_bag_is_named_by_info_and_read_when_allowed(tmp_path, capsys):
    bag = tmp_path / "bag"
    writer = write_bag(bag, close=False)
    writer.flush()
    killed = tmp_path / "killed"
    shutil.copytree(bag, killed)  # what a SIGKILL leaves
    writer.close()
    readable = len(intact_messages(killed / "bag_0.mcap"))
    assert readable == 2 * COUNT  # everything was flushed
    with pytest.raises(UnfinishedBagError, match="ros2 bag reindex"):
        list(read_raw(killed))
    report = ReadReport()
    assert len(list(read_raw(killed, allow_unfinished=True, report=report))) == readable
    assert report.unfinished == [(killed / "bag_0.mcap", readable)]
    assert ros2_main(["bag", "info", str(killed)]) == 0
    out = capsys.readouterr().out
    assert (f"unfinished: {readable} messages readable in bag_0.mcap, run `ros2 bag "
            "reindex`") in out
    assert f"Messages:          {readable}\n" in out


def test_repaired_copy_holds_every_message_and_the_original_stays(tmp_path):
    bag = tmp_path / "bag"
    writer = write_bag(bag, close=False)
    writer.flush()
    killed = tmp_path / "killed"
    shutil.copytree(bag, killed)
    writer.close()
    original = (killed / "bag_0.mcap").read_bytes()
    result = reindex(killed)
    assert result.repaired and result.message_count == 2 * COUNT
    assert (killed / "bag_0.mcap").read_bytes() == original
    assert sorted(p.name for p in killed.iterdir()) == [
        "bag_0.mcap", "bag_0.repaired.mcap", "metadata.yaml"]
    assert intact_messages(killed / "bag_0.repaired.mcap") == \
        intact_messages(bag / "bag_0.mcap")
    assert bag_info(killed).unfinished == []
    again = reindex(killed)  # uses the repaired copy, writes nothing new
    assert not again.repaired and again.storage_file.name == "bag_0.repaired.mcap"


def test_a_single_mcap_file_is_a_bag(tmp_path, capsys):
    bag = tmp_path / "bag"
    write_bag(bag, count=20)
    mcap_file = bag / "bag_0.mcap"
    info = bag_info(mcap_file)
    assert info.message_count == 40 and info.files == ["bag_0.mcap"]
    assert {t.name: t.message_count for t in info.topics} == {"/world_state": 20,
                                                              "/chatter": 20}
    assert format_bag_info(info) == format_bag_info(bag_info(bag)).replace(
        format_bag_info(bag_info(bag)).split("\n")[4], format_bag_info(info).split("\n")[4])
    assert len(list(read_raw(mcap_file))) == 40
    assert ros2_main(["bag", "info", str(mcap_file)]) == 0
    assert "Messages:          40" in capsys.readouterr().out
    assert reindex(mcap_file).message_count == 40


def test_malformed_metadata_is_a_one_line_error(tmp_path, capsys):
    bag = tmp_path / "bag"
    write_bag(bag, count=5)
    for text in ("rosbag2_bagfile_information: {duration: [", "- just a list\n",
                 "rosbag2_bagfile_information: {duration: 3}\n"):
        (bag / "metadata.yaml").write_text(text)
        assert ros2_main(["bag", "info", str(bag)]) == 1
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "metadata" in err, err


def test_garbled_record_framing_resumes_at_the_next_indexed_chunk(tmp_path):
    bag = tmp_path / "bag"
    write_bag(bag)
    mcap_file = bag / "bag_0.mcap"
    chunk = scan_file(mcap_file).chunks[4]
    data = bytearray(mcap_file.read_bytes())
    data[chunk.offset] = 0xFF  # no such opcode: the walk loses the record framing here
    mcap_file.write_bytes(bytes(data))
    scan = scan_file(mcap_file)
    (lost,) = scan.damaged
    assert (lost.offset, lost.message_count) == (chunk.offset, chunk.message_count)
    assert lost.damage == "unreadable (garbled record framing)"
    assert scan.garbled_at == chunk.offset
    report = ReadReport()
    ours = sorted((m.topic, m.log_time_ns, m.data)
                  for m in read_raw(bag, skip_damaged=True, report=report))
    assert len(ours) == 2 * COUNT - chunk.message_count == scan.message_count
    assert report.skipped_messages == chunk.message_count
