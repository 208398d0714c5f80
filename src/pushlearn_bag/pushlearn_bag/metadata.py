"""The `metadata.yaml` of a rosbag2 bag directory, format version 9 (ROS 2 Jazzy).

    rosbag2_bagfile_information:
      version: 9
      storage_identifier: mcap
      duration: {nanoseconds: N}
      starting_time: {nanoseconds_since_epoch: T}
      message_count: M
      topics_with_message_count:
        - topic_metadata: {name, type, serialization_format, offered_qos_profiles (list),
                           type_description_hash}
          message_count: m
      compression_format: ''     # '' : compression happens inside the MCAP chunks
      compression_mode: ''
      relative_file_paths: [<bag>_0.mcap]
      files: [{path, starting_time, duration, message_count}]
      custom_data: ~
      ros_distro: jazzy
"""

import os
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from pushlearn_common.files import write_atomically

from pushlearn_bag.qos import parse_profiles

METADATA_FILENAME = "metadata.yaml"
FORMAT_VERSION = 9
STORAGE_IDENTIFIER = "mcap"
SERIALIZATION_FORMAT = "cdr"
# custom_data keys of the recorder's frame accounting (pushlearn_bag.progress)
FRAME_ACCOUNTING_KEYS = ("pushlearn.frame_topic", "pushlearn.frames_missing",
                         "pushlearn.samples_lost")
# custom_data key prefix of a topic's message accounting (pushlearn_bag.sequence_gaps); the
# topic name follows
SEQUENCE_ACCOUNTING_PREFIX = "pushlearn.messages_missing:"


@dataclass
class TopicRecord:
    """One recorded topic: name, type, the publishers' QoS (YAML string as in the MCAP
    channel), RIHS01 type hash and how many messages were written."""

    name: str
    type_name: str
    offered_qos_profiles: str = ""
    type_description_hash: str = ""
    message_count: int = 0
    serialization_format: str = SERIALIZATION_FORMAT


@dataclass
class BagMetadata:
    """Contents of metadata.yaml for a single-file MCAP bag; times in ns since the epoch."""

    relative_file_path: str
    topics: list[TopicRecord] = field(default_factory=list)
    starting_time_ns: int = 0
    duration_ns: int = 0
    ros_distro: str = field(default_factory=lambda: os.environ.get("ROS_DISTRO", "jazzy"))
    custom_data: dict | None = None  # str -> str, as rosbag2's custom_data

    @property
    def message_count(self):
        return sum(t.message_count for t in self.topics)

    @classmethod
    def from_scan(cls, scan, relative_file_path):
        """The metadata of what a storage file holds (a storage.FileScan): every channel
        with a schema, its messages in intact chunks, their log-time range."""
        metadata = cls(relative_file_path=relative_file_path)
        for channel_id, channel in sorted(scan.channels.items()):
            schema = scan.schemas.get(channel.schema_id)
            metadata.topics.append(TopicRecord(
                name=channel.topic, type_name=schema.name if schema else "",
                offered_qos_profiles=channel.metadata.get("offered_qos_profiles", ""),
                type_description_hash=channel.metadata.get("topic_type_hash", ""),
                message_count=scan.counts.get(channel_id, 0),
                serialization_format=channel.message_encoding))
        if scan.start_ns is not None:
            metadata.starting_time_ns = scan.start_ns
            metadata.duration_ns = scan.end_ns - scan.start_ns
        return metadata

    def to_dict(self):
        """The mapping rosbag2 writes, key order included."""
        start = {"nanoseconds_since_epoch": int(self.starting_time_ns)}
        duration = {"nanoseconds": int(self.duration_ns)}
        return {"rosbag2_bagfile_information": {
            "version": FORMAT_VERSION,
            "storage_identifier": STORAGE_IDENTIFIER,
            "duration": duration,
            "starting_time": start,
            "message_count": self.message_count,
            "topics_with_message_count": [
                {"topic_metadata": {
                    "name": t.name,
                    "type": t.type_name,
                    "serialization_format": t.serialization_format,
                    "offered_qos_profiles": parse_profiles(t.offered_qos_profiles),
                    "type_description_hash": t.type_description_hash,
                }, "message_count": t.message_count}
                for t in self.topics],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [self.relative_file_path],
            "files": [{
                "path": self.relative_file_path,
                "starting_time": dict(start),
                "duration": dict(duration),
                "message_count": self.message_count,
            }],
            "custom_data": self.custom_data,
            "ros_distro": self.ros_distro,
        }}

    def to_yaml(self):
        return yaml.safe_dump(self.to_dict(), default_flow_style=False, sort_keys=False)

    def serialized_information(self):
        """The `serialized_metadata` value of the MCAP `rosbag2` metadata record: the
        bagfile-information mapping alone."""
        return yaml.safe_dump(self.to_dict()["rosbag2_bagfile_information"],
                              default_flow_style=False, sort_keys=False)

    def write(self, bag_dir):
        """Write `<bag_dir>/metadata.yaml` atomically (temporary file flushed to disk, then
        renamed); on failure (e.g. a full disk) the temporary file is removed and the old
        metadata.yaml stays."""
        path = Path(bag_dir) / METADATA_FILENAME
        write_atomically(path, self.to_yaml().encode("utf-8"), path.name + ".tmp")


def load_metadata(bag_dir):
    """The `rosbag2_bagfile_information` mapping of a bag directory's metadata.yaml."""
    path = Path(bag_dir) / METADATA_FILENAME
    if not path.is_file():
        raise FileNotFoundError(f"{bag_dir}: no {METADATA_FILENAME} (not a rosbag2 bag?)")
    try:
        loaded = yaml.safe_load(path.read_text())
    except (yaml.YAMLError, UnicodeDecodeError) as error:
        problem = " ".join(str(getattr(error, "problem", None) or error).split())
        mark = getattr(error, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise ValueError(f"{path}: malformed YAML{where}: {problem}") from None
    if not isinstance(loaded, dict) or not isinstance(
            loaded.get("rosbag2_bagfile_information"), dict):
        raise ValueError(f"{path}: not a rosbag2 metadata file")
    return loaded["rosbag2_bagfile_information"]
