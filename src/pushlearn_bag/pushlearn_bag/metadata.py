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

from pushlearn_bag.qos import parse_profiles

METADATA_FILENAME = "metadata.yaml"
FORMAT_VERSION = 9
STORAGE_IDENTIFIER = "mcap"
SERIALIZATION_FORMAT = "cdr"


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

    @property
    def message_count(self):
        return sum(t.message_count for t in self.topics)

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
            "custom_data": None,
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
        """Write `<bag_dir>/metadata.yaml` atomically (temporary file, then rename)."""
        path = Path(bag_dir) / METADATA_FILENAME
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text(self.to_yaml())
        os.replace(tmp, path)


def load_metadata(bag_dir):
    """The `rosbag2_bagfile_information` mapping of a bag directory's metadata.yaml."""
    path = Path(bag_dir) / METADATA_FILENAME
    if not path.is_file():
        raise FileNotFoundError(f"{bag_dir}: no {METADATA_FILENAME} (not a rosbag2 bag?)")
    loaded = yaml.safe_load(path.read_text())
    if not isinstance(loaded, dict) or "rosbag2_bagfile_information" not in loaded:
        raise ValueError(f"{path}: not a rosbag2 metadata file")
    return loaded["rosbag2_bagfile_information"]
