"""Reading rosbag2 MCAP bags offline (no running ROS graph needed).

    read_raw(bag_dir, topics=None)      -> Iterator[RawMessage]  (serialised CDR bytes)
    read_messages(bag_dir, topics=None) -> Iterator[BagMessage]  (deserialised rclpy messages)
    bag_info(bag_dir) -> BagInfo;  format_bag_info(info) -> str  (`ros2 bag info` layout)
    reindex(bag_dir)                    rebuild summary + metadata.yaml of a crashed recording

Messages come in log-time (receive-time) order.
"""

import importlib
import os
import struct
import time
import zlib
from dataclasses import dataclass, field
from pathlib import Path

from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import Writer

from pushlearn_bag.definitions import split_type_name
from pushlearn_bag.metadata import (
    METADATA_FILENAME,
    SERIALIZATION_FORMAT,
    STORAGE_IDENTIFIER,
    BagMetadata,
    TopicRecord,
    load_metadata,
)
from pushlearn_bag.writer import COMPRESSIONS, DEFAULT_CHUNK_SIZE, LIBRARY, PROFILE

MCAP_MAGIC = b"\x89MCAP0\r\n"


@dataclass(frozen=True)
class RawMessage:
    """One stored message: topic, type, times in ns since the epoch and CDR bytes."""

    topic: str
    type_name: str
    log_time_ns: int
    publish_time_ns: int
    data: bytes


@dataclass(frozen=True)
class BagMessage:
    """One stored message, deserialised into its rclpy message class."""

    topic: str
    type_name: str
    log_time_ns: int
    publish_time_ns: int
    message: object


@dataclass
class TopicInfo:
    name: str
    type_name: str
    message_count: int
    serialization_format: str = SERIALIZATION_FORMAT
    offered_qos_profiles: list = field(default_factory=list)
    type_description_hash: str = ""


@dataclass
class BagInfo:
    """What `ros2 bag info` shows about a bag."""

    path: Path
    files: list[str]
    size_bytes: int
    storage_identifier: str
    ros_distro: str
    starting_time_ns: int
    duration_ns: int
    message_count: int
    topics: list[TopicInfo]

    @property
    def end_time_ns(self):
        return self.starting_time_ns + self.duration_ns


# ---------------------------------------------------------------------- files and types
def bag_files(bag_dir):
    """The MCAP files of a bag directory (from metadata.yaml, else every *.mcap in it)."""
    bag_dir = Path(bag_dir)
    if not bag_dir.is_dir():
        raise FileNotFoundError(f"no such bag directory: {bag_dir}")
    if (bag_dir / METADATA_FILENAME).is_file():
        names = load_metadata(bag_dir).get("relative_file_paths") or []
        files = [bag_dir / name for name in names]
    else:
        files = sorted(bag_dir.glob("*.mcap"))
    missing = [str(f) for f in files if not f.is_file()]
    if missing or not files:
        raise FileNotFoundError(f"{bag_dir}: missing storage file(s) {missing or '*.mcap'}")
    return files


def message_class(type_name):
    """The rclpy message class of 'pkg/msg/Type' (also 'pkg/srv/X_Request',
    'pkg/action/X_FeedbackMessage', ...); ImportError/AttributeError if not installed."""
    package, namespace, name = split_type_name(type_name)
    module = importlib.import_module(f"{package}.{namespace}")
    if hasattr(module, name):
        return getattr(module, name)
    parts = name.split("_")
    for end in range(len(parts) - 1, 0, -1):
        base = getattr(module, "_".join(parts[:end]), None)
        if base is not None:
            defining = importlib.import_module(base.__module__)
            if hasattr(defining, name):
                return getattr(defining, name)
    raise AttributeError(f"no message class {type_name} in {package}.{namespace}")


# ---------------------------------------------------------------------- messages
class UnfinishedBagError(ValueError):
    """An MCAP file has no footer: its writer died before closing it (reindex repairs it)."""


def _check_finished(stream, path):
    stream.seek(-len(MCAP_MAGIC), os.SEEK_END)
    if stream.read(len(MCAP_MAGIC)) != MCAP_MAGIC:
        raise UnfinishedBagError(f"{path} was not closed cleanly (no MCAP footer); "
                                 "run reindex on the bag first")
    stream.seek(0)


def read_raw(bag_dir, topics=None):
    """Iterate the serialised messages of a bag (optionally only `topics`) in log-time order.
    Raises UnfinishedBagError for a file whose writer was killed (see reindex)."""
    wanted = None if topics is None else list(topics)
    for path in bag_files(bag_dir):
        with open(path, "rb") as stream:
            _check_finished(stream, path)
            reader = make_reader(stream)
            for schema, channel, message in reader.iter_messages(topics=wanted,
                                                                  log_time_order=True):
                yield RawMessage(channel.topic, schema.name if schema else "",
                                 message.log_time, message.publish_time, message.data)


def read_messages(bag_dir, topics=None):
    """Iterate a bag's messages deserialised with rclpy.serialization, by log time."""
    from rclpy.serialization import deserialize_message

    classes = {}
    for raw in read_raw(bag_dir, topics):
        cls = classes.get(raw.type_name)
        if cls is None:
            cls = classes[raw.type_name] = message_class(raw.type_name)
        yield BagMessage(raw.topic, raw.type_name, raw.log_time_ns, raw.publish_time_ns,
                         deserialize_message(raw.data, cls))


# ---------------------------------------------------------------------- info
def bag_info(bag_dir):
    """Summary of a bag from its metadata.yaml and file sizes."""
    bag_dir = Path(bag_dir)
    files = bag_files(bag_dir)
    meta = load_metadata(bag_dir)
    topics = [TopicInfo(name=t["topic_metadata"]["name"],
                        type_name=t["topic_metadata"]["type"],
                        message_count=int(t.get("message_count", 0)),
                        serialization_format=t["topic_metadata"].get(
                            "serialization_format", SERIALIZATION_FORMAT),
                        offered_qos_profiles=t["topic_metadata"].get("offered_qos_profiles")
                        or [],
                        type_description_hash=t["topic_metadata"].get(
                            "type_description_hash", ""))
              for t in meta.get("topics_with_message_count") or []]
    return BagInfo(
        path=bag_dir,
        files=[f.name for f in files],
        size_bytes=sum(f.stat().st_size for f in files),
        storage_identifier=meta.get("storage_identifier", STORAGE_IDENTIFIER),
        ros_distro=meta.get("ros_distro") or "unknown",
        starting_time_ns=int(meta["starting_time"]["nanoseconds_since_epoch"]),
        duration_ns=int(meta["duration"]["nanoseconds"]),
        message_count=int(meta.get("message_count", 0)),
        topics=topics,
    )


def format_file_size(size_bytes):
    """'123 B', '1.5 KiB', ... as rosbag2 prints bag sizes."""
    size, units = float(size_bytes), ["B", "KiB", "MiB", "GiB", "TiB"]
    index = 0
    while size >= 1024 and index < len(units) - 1:
        size /= 1024
        index += 1
    return f"{size:.0f} {units[index]}" if index == 0 else f"{size:.1f} {units[index]}"


def _seconds(ns):
    milliseconds = ns // 1_000_000
    return f"{milliseconds // 1000}.{milliseconds % 1000:03d}"


def _time_point(ns):
    local = time.localtime(ns // 1_000_000_000)
    milliseconds = (ns // 1_000_000) % 1000
    return (f"{time.strftime('%b %e %Y', local)} {time.strftime('%H:%M:%S', local)}."
            f"{milliseconds:03d} ({_seconds(ns)})")


def format_bag_info(info):
    """`ros2 bag info` text of a BagInfo (rosbag2 format_bag_meta_data layout)."""
    pad = " " * 19
    lines = ["", "Files:             " + (f"\n{pad}".join(info.files))]
    lines += [
        f"Bag size:          {format_file_size(info.size_bytes)}",
        f"Storage id:        {info.storage_identifier}",
        f"ROS Distro:        {info.ros_distro}",
        f"Duration:          {_seconds(info.duration_ns)}s",
        f"Start:             {_time_point(info.starting_time_ns)}",
        f"End:               {_time_point(info.end_time_ns)}",
        f"Messages:          {info.message_count}",
    ]
    topic_lines = [f"Topic: {t.name} | Type: {t.type_name} | Count: {t.message_count} | "
                   f"Serialization Format: {t.serialization_format}" for t in info.topics]
    lines.append("Topic information: " + f"\n{pad}".join(topic_lines))
    lines += ["Service:           0", "Service information: "]
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------- reindex
def _complete_records(path):
    """Schemas, channels and messages of an MCAP file in file order, up to the first
    truncated or corrupt record (what a writer killed mid-chunk leaves behind)."""
    with open(path, "rb") as stream:
        try:
            for record in StreamReader(stream, validate_crcs=True).records:
                if isinstance(record, (Schema, Channel, Message)):
                    yield record
        except (McapError, EOFError, ValueError, struct.error, zlib.error):
            return  # a cut-off or corrupt record: everything before it is complete


def reindex(bag_dir, compression="zstd", chunk_size=DEFAULT_CHUNK_SIZE):
    """Rebuild the MCAP summary and metadata.yaml of a bag whose writer died (e.g. SIGKILL):
    every message in a complete chunk is kept, the file is rewritten with a summary and the
    `rosbag2` metadata record, and metadata.yaml is regenerated from the file. Returns the
    resulting BagMetadata. Works on a cleanly closed bag too (same content back)."""
    bag_dir = Path(bag_dir)
    candidates = sorted(bag_dir.glob("*.mcap")) if bag_dir.is_dir() else []
    if not candidates:
        raise FileNotFoundError(f"{bag_dir}: no .mcap file to reindex")
    source = candidates[0]
    tmp = source.with_name(source.name + ".reindex")
    metadata = BagMetadata(relative_file_path=source.name)
    schema_ids, channels = {}, {}
    start, end = None, 0
    with open(tmp, "wb") as out:
        writer = Writer(out, chunk_size=chunk_size, compression=COMPRESSIONS[compression])
        writer.start(profile=PROFILE, library=LIBRARY)
        for record in _complete_records(source):
            if isinstance(record, Schema):
                if record.id not in schema_ids:
                    schema_ids[record.id] = (writer.register_schema(
                        record.name, record.encoding, record.data), record.name)
            elif isinstance(record, Channel):
                if record.id not in channels and record.schema_id in schema_ids:
                    new_id, type_name = schema_ids[record.schema_id]
                    topic = TopicRecord(
                        name=record.topic, type_name=type_name,
                        offered_qos_profiles=record.metadata.get("offered_qos_profiles", ""),
                        type_description_hash=record.metadata.get("topic_type_hash", ""),
                        serialization_format=record.message_encoding)
                    channels[record.id] = (writer.register_channel(
                        record.topic, record.message_encoding, new_id, dict(record.metadata)),
                        topic)
                    metadata.topics.append(topic)
            elif record.channel_id in channels:
                new_id, topic = channels[record.channel_id]
                writer.add_message(new_id, record.log_time, record.data, record.publish_time,
                                   record.sequence)
                topic.message_count += 1
                start = record.log_time if start is None else min(start, record.log_time)
                end = max(end, record.log_time)
        metadata.starting_time_ns = start or 0
        metadata.duration_ns = (end - start) if start is not None else 0
        writer.add_metadata("rosbag2", {
            "serialized_metadata": metadata.serialized_information()})
        writer.finish()
    os.replace(tmp, source)
    metadata.write(bag_dir)
    return metadata
