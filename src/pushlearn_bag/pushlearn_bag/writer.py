"""BagWriter: writes a rosbag2 (Jazzy, metadata version 9) bag directory with one MCAP file.

Layout, as rosbag2 with the MCAP storage plugin writes it:
    <bag>/metadata.yaml
    <bag>/<bag>_0.mcap   profile `ros2`; one `ros2msg` schema per type (complete definition,
                         see pushlearn_bag.definitions); one channel per topic with
                         message_encoding `cdr` and metadata `offered_qos_profiles`,
                         `topic_type_hash`; chunked and compressed; a `rosbag2` metadata
                         record holding the serialized bag information.

Crash safety: the chunk in progress is closed and the file flushed to the operating system
whenever `flush_period_s` has passed since the last flush (checked on every write and by
`flush_if_due()`), so a writer killed with SIGKILL loses at most that much;
`pushlearn_bag.reindex` recovers the rest.
"""

import threading
import time
from dataclasses import dataclass
from pathlib import Path

from mcap.writer import CompressionType, Writer

from pushlearn_bag import __version__
from pushlearn_bag.definitions import DefinitionNotFoundError, full_definition, type_hash
from pushlearn_bag.metadata import SERIALIZATION_FORMAT, BagMetadata, TopicRecord
from pushlearn_bag.qos import parse_profiles

COMPRESSIONS = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4,
                "none": CompressionType.NONE}
DEFAULT_CHUNK_SIZE = 768 * 1024
PROFILE = "ros2"
LIBRARY = f"pushlearn_bag {__version__}"
SCHEMA_ENCODING = "ros2msg"
UNKNOWN_SCHEMA_ENCODING = "unknown"


@dataclass
class _Channel:
    channel_id: int
    record: TopicRecord


class BagWriter:
    """Writes serialised messages into a new bag directory.

    BagWriter(bag_dir, compression="zstd"|"lz4"|"none", chunk_size=..., flush_period_s=1.0)
      add_topic(name, type_name, offered_qos_profiles: str, type_description_hash=None)
      write(topic, serialized: bytes, log_time_ns, publish_time_ns=None)
      flush(), flush_if_due(), close()  (close writes the summary and metadata.yaml)

    Raises FileExistsError if `bag_dir` exists and OSError (e.g. PermissionError) if it cannot
    be created. Thread-safe: all methods take one lock.
    """

    def __init__(self, bag_dir, compression="zstd", chunk_size=DEFAULT_CHUNK_SIZE,
                 flush_period_s=1.0):
        if compression not in COMPRESSIONS:
            raise ValueError(f"compression must be one of {sorted(COMPRESSIONS)}, "
                             f"got {compression!r}")
        if chunk_size <= 0 or flush_period_s <= 0:
            raise ValueError("chunk_size and flush_period_s must be positive")
        self.bag_dir = Path(bag_dir)
        if self.bag_dir.exists():
            raise FileExistsError(f"bag directory already exists ({self.bag_dir}), "
                                  "can't overwrite existing bag")
        self.bag_dir.mkdir(parents=True)
        self.file_name = f"{self.bag_dir.name}_0.mcap"
        self.path = self.bag_dir / self.file_name
        self._lock = threading.Lock()
        self._flush_period_s = float(flush_period_s)
        self._channels = {}
        self._schemas = {}
        self._start_ns = None
        self._end_ns = 0
        self._closed = False
        self._stream = open(self.path, "xb")
        self._mcap = Writer(self._stream, chunk_size=int(chunk_size),
                            compression=COMPRESSIONS[compression])
        self._mcap.start(profile=PROFILE, library=LIBRARY)
        self._metadata = BagMetadata(relative_file_path=self.file_name)
        self.custom_data = {}  # str -> str, into metadata.yaml's custom_data at close
        self._mcap.add_metadata("rosbag2", {
            "serialized_metadata": self._metadata.serialized_information()})
        self._metadata.write(self.bag_dir)
        self._last_flush = time.monotonic()

    # ------------------------------------------------------------------ topics
    def add_topic(self, name, type_name, offered_qos_profiles="", type_description_hash=None):
        """Register a topic (once; a second call with the same type is a no-op). Returns
        False when no message definition of the type is installed (the schema is then
        stored with encoding 'unknown', as rosbag2 does), else True."""
        parse_profiles(offered_qos_profiles)  # reject malformed QoS text early
        with self._lock:
            self._check_open()
            if name in self._channels:
                known = self._channels[name].record.type_name
                if known != type_name:
                    raise ValueError(f"topic {name} already recorded with type {known}, "
                                     f"not {type_name}")
                return True
            found = True
            try:
                definition = full_definition(type_name)
            except DefinitionNotFoundError:
                definition, found = "", False
            if type_name not in self._schemas:
                self._schemas[type_name] = self._mcap.register_schema(
                    name=type_name,
                    encoding=SCHEMA_ENCODING if found else UNKNOWN_SCHEMA_ENCODING,
                    data=definition.encode())
            digest = type_hash(type_name) if type_description_hash is None \
                else type_description_hash
            record = TopicRecord(name=name, type_name=type_name,
                                 offered_qos_profiles=offered_qos_profiles,
                                 type_description_hash=digest)
            channel_id = self._mcap.register_channel(
                topic=name, message_encoding=SERIALIZATION_FORMAT,
                schema_id=self._schemas[type_name],
                metadata={"offered_qos_profiles": offered_qos_profiles,
                          "topic_type_hash": digest})
            self._channels[name] = _Channel(channel_id, record)
            self._metadata.topics.append(record)
            return found

    @property
    def topics(self):
        """Names of the registered topics."""
        return list(self._channels)

    # ------------------------------------------------------------------ messages
    def write(self, topic, serialized, log_time_ns, publish_time_ns=None):
        """Append one serialised (CDR) message. `log_time_ns` is the receive time and
        `publish_time_ns` the sender's send time, both in wall-clock ns since the epoch, as
        rosbag2 (Jazzy) writes them; the publish time defaults to the log time when the send
        time is unknown. Simulated time stays in the message's header."""
        with self._lock:
            channel = self._channels.get(topic)
            if channel is None or self._closed:
                self._check_open()
                raise KeyError(f"topic {topic!r} not added; call add_topic() first")
            if publish_time_ns is None:
                publish_time_ns = log_time_ns
            record = channel.record
            self._mcap.add_message(channel.channel_id, log_time_ns, serialized,
                                   publish_time_ns, sequence=record.message_count)
            record.message_count += 1
            if self._start_ns is None or log_time_ns < self._start_ns:
                self._start_ns = log_time_ns
            if log_time_ns > self._end_ns:
                self._end_ns = log_time_ns
            if time.monotonic() - self._last_flush >= self._flush_period_s:
                self._flush_locked()

    def flush(self):
        """Close the chunk in progress and hand everything to the operating system."""
        with self._lock:
            self._check_open()
            self._flush_locked()

    def flush_if_due(self):
        """flush() if `flush_period_s` has passed since the last one (call periodically when
        messages may stop arriving)."""
        with self._lock:
            if not self._closed and time.monotonic() - self._last_flush >= self._flush_period_s:
                self._flush_locked()

    def _flush_locked(self):
        self._mcap.flush()
        self._last_flush = time.monotonic()

    @property
    def message_count(self):
        return self._metadata.message_count

    # ------------------------------------------------------------------ closing
    def close(self):
        """Write the rosbag2 metadata record, the MCAP summary and metadata.yaml. Idempotent."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            self._update_times()
            self._metadata.custom_data = dict(self.custom_data) or None
            try:
                self._mcap.add_metadata("rosbag2", {
                    "serialized_metadata": self._metadata.serialized_information()})
                self._mcap.finish()
            finally:
                self._stream.close()
            self._metadata.write(self.bag_dir)

    def _update_times(self):
        self._metadata.starting_time_ns = self._start_ns or 0
        self._metadata.duration_ns = (self._end_ns - self._start_ns) if self._start_ns else 0

    def _check_open(self):
        if self._closed:
            raise RuntimeError(f"bag {self.bag_dir} is closed")

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
