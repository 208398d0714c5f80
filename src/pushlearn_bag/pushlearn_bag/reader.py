"""Reading rosbag2 MCAP bags offline (no running ROS graph needed).

    read_raw(bag, topics=None, skip_damaged=False, allow_unfinished=False, report=None)
                                        -> Iterator[RawMessage]  (serialised CDR bytes)
    read_messages(bag, topics=None, ...) -> Iterator[BagMessage] (deserialised rclpy messages)
    bag_info(bag, verify=False) -> BagInfo;  format_bag_info(info) -> str  (`ros2 bag info`)

``bag`` is a bag directory or a single .mcap storage file (as rosbag2 accepts since Humble).
Messages come in log-time (receive-time) order, from chunks whose CRC holds only
(pushlearn_bag.storage): a damaged chunk stops the read with DamagedBagError naming every
damaged chunk, or is skipped and counted in ``report`` with ``skip_damaged``. A file whose
writer was killed raises UnfinishedBagError unless ``allow_unfinished`` (then what is
readable comes back; `ros2 bag reindex` repairs it, pushlearn_bag.reindex).
"""

import importlib
import time
from dataclasses import dataclass, field
from pathlib import Path

from pushlearn_bag.definitions import split_type_name
from pushlearn_bag.metadata import (
    FRAME_ACCOUNTING_KEYS,
    METADATA_FILENAME,
    SEQUENCE_ACCOUNTING_PREFIX,
    SERIALIZATION_FORMAT,
    STORAGE_IDENTIFIER,
    BagMetadata,
    load_metadata,
)
from pushlearn_bag.storage import (
    DamagedBagError,
    NotABagFileError,
    is_finished,
    iter_file_messages,
    scan_file,
)

__all__ = ["DamagedBagError", "NotABagFileError", "UnfinishedBagError", "bag_files",
           "bag_info", "format_bag_info", "message_class", "read_messages", "read_raw"]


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
    unfinished: list = field(default_factory=list)  # (file name, readable messages)
    damaged: list | None = None  # (file name, storage.ChunkRecord); None: not verified
    custom_data: dict = field(default_factory=dict)
    chunk_count: int = 0  # chunks checked when verified

    @property
    def end_time_ns(self):
        return self.starting_time_ns + self.duration_ns


# ---------------------------------------------------------------------- files and types
def bag_files(bag):
    """The MCAP files of a bag: the file itself for a .mcap path; for a directory the files
    its metadata.yaml lists, else every *.mcap in it."""
    bag = Path(bag)
    if bag.is_file():
        return [bag]
    if not bag.is_dir():
        raise FileNotFoundError(f"no such bag directory or file: {bag}")
    if (bag / METADATA_FILENAME).is_file():
        names = load_metadata(bag).get("relative_file_paths") or []
        files = [bag / str(name) for name in names]
    else:
        files = sorted(bag.glob("*.mcap"))
    missing = [str(f) for f in files if not f.is_file()]
    if missing or not files:
        raise FileNotFoundError(f"{bag}: missing storage file(s) {missing or '*.mcap'}")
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


@dataclass
class ReadReport:
    """What a read_raw pass met besides messages: the damaged chunks it skipped and the
    unfinished files it read as far as they go."""

    skipped: list = field(default_factory=list)  # storage.ChunkRecord of skipped chunks
    unfinished: list = field(default_factory=list)  # (path, readable message count)

    @property
    def skipped_messages(self):
        return sum(c.message_count or 0 for c in self.skipped)


def read_raw(bag, topics=None, skip_damaged=False, allow_unfinished=False, report=None):
    """Iterate the serialised messages of a bag (optionally only `topics`) in log-time order,
    from intact chunks only (see the module docstring); ``report`` (a ReadReport) collects
    what was skipped."""
    wanted = None if topics is None else set(topics)
    report = ReadReport() if report is None else report
    for path in bag_files(bag):
        scan = scan_file(path)
        if not scan.finished:
            if not allow_unfinished:
                raise UnfinishedBagError(f"{path} was not closed cleanly (no MCAP footer); "
                                         "run `ros2 bag reindex` on the bag first")
            report.unfinished.append((path, scan.message_count))
        if scan.damaged:
            if not skip_damaged:
                raise DamagedBagError(path, scan.damaged)
            report.skipped += scan.damaged
        channel_ids = None if wanted is None else [
            i for i, c in scan.channels.items() if c.topic in wanted]
        for schema, channel, message in iter_file_messages(scan, channel_ids, skip_damaged):
            yield RawMessage(channel.topic, schema.name if schema else "",
                             message.log_time, message.publish_time, message.data)


def read_messages(bag, topics=None, **options):
    """Iterate a bag's messages deserialised with rclpy.serialization, by log time
    (``options`` as for read_raw)."""
    from rclpy.serialization import deserialize_message

    classes = {}
    for raw in read_raw(bag, topics, **options):
        cls = classes.get(raw.type_name)
        if cls is None:
            cls = classes[raw.type_name] = message_class(raw.type_name)
        yield BagMessage(raw.topic, raw.type_name, raw.log_time_ns, raw.publish_time_ns,
                         deserialize_message(raw.data, cls))


# ---------------------------------------------------------------------- info
def _topic_info(entry):
    topic = entry["topic_metadata"]
    return TopicInfo(name=str(topic["name"]), type_name=str(topic["type"]),
                     message_count=int(entry.get("message_count", 0)),
                     serialization_format=topic.get("serialization_format",
                                                    SERIALIZATION_FORMAT),
                     offered_qos_profiles=topic.get("offered_qos_profiles") or [],
                     type_description_hash=topic.get("type_description_hash", ""))


def _info_from_metadata(bag, files, meta):
    try:
        return BagInfo(
            path=bag,
            files=[f.name for f in files],
            size_bytes=sum(f.stat().st_size for f in files),
            storage_identifier=str(meta.get("storage_identifier", STORAGE_IDENTIFIER)),
            ros_distro=meta.get("ros_distro") or "unknown",
            starting_time_ns=int(meta["starting_time"]["nanoseconds_since_epoch"]),
            duration_ns=int(meta["duration"]["nanoseconds"]),
            message_count=int(meta.get("message_count", 0)),
            topics=[_topic_info(t) for t in meta.get("topics_with_message_count") or []],
            custom_data={str(k): str(v) for k, v in (meta.get("custom_data") or {}).items()},
        )
    except (KeyError, TypeError, ValueError, AttributeError) as error:
        where = bag if bag.is_file() else bag / METADATA_FILENAME
        raise ValueError(f"{where}: malformed bag metadata ({type(error).__name__}: "
                         f"{error})") from None


def bag_info(bag, verify=False):
    """Summary of a bag (directory: its metadata.yaml; single .mcap file: what the file
    holds) with its unfinished files and their readable messages; ``verify`` also checks
    every chunk's CRC (``BagInfo.damaged``)."""
    bag = Path(bag)
    files = bag_files(bag)
    meta = None if bag.is_file() else load_metadata(bag)
    scans = {path: scan_file(path) for path in files
             if meta is None or verify or not is_finished(path)}
    if meta is None or (len(files) == 1 and files[0] in scans
                        and not scans[files[0]].finished):
        # a single file, or a recording that never closed (its metadata.yaml lists nothing
        # yet): what the file holds
        meta = BagMetadata.from_scan(scans[files[0]], files[0].name).to_dict()
        meta = meta["rosbag2_bagfile_information"]
    info = _info_from_metadata(bag, files, meta)
    info.unfinished = [(path.name, scan.message_count) for path, scan in scans.items()
                       if not scan.finished]
    if verify:
        info.chunk_count = sum(len(scan.chunks) for scan in scans.values())
        info.damaged = [(path.name, c) for path, scan in scans.items() for c in scan.damaged]
    return info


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
    if all(key in info.custom_data for key in FRAME_ACCOUNTING_KEYS):
        topic, gaps, lost = (info.custom_data[key] for key in FRAME_ACCOUNTING_KEYS)
        lines.append(f"Missing frames:    {gaps} of {topic} (gaps in the frame counter), "
                     f"{lost} samples reported lost by the middleware")
    lines += [f"Missing messages:  {count} of {key[len(SEQUENCE_ACCOUNTING_PREFIX):]} (gaps in "
              "the publisher's sequence numbers)" for key, count in info.custom_data.items()
              if key.startswith(SEQUENCE_ACCOUNTING_PREFIX)]
    lines += [f"unfinished: {count} messages readable in {name}, run `ros2 bag reindex`"
              for name, count in info.unfinished]
    if info.damaged is not None:
        lines += [f"damaged: {name}: {chunk.describe()}" for name, chunk in info.damaged]
        lost = sum(chunk.message_count or 0 for _, chunk in info.damaged)
        lines.append(f"Verified:          {info.chunk_count} chunks, "
                     f"{len(info.damaged)} damaged ({lost} messages)")
    return "\n".join(lines) + "\n"
