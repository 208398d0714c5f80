"""Reads a bag with three independent readers (rosbags, mcap-ros2-support, pushlearn_bag) into
the same comparable rows, so tests can check that all three see identical values."""

from pathlib import Path

import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from pushlearn_bag.reader import read_messages
from rosbags.highlevel import AnyReader


def _row(topic, log_time_ns, msg):
    """(topic, log time, values) for WorldState and std_msgs/String messages."""
    if hasattr(msg, "models"):
        model = msg.models[0]
        values = (msg.frame, msg.run, msg.header.stamp.sec, msg.header.stamp.nanosec,
                  msg.header.frame_id, model.name, model.id, model.shape,
                  model.scale.x, model.scale.y, model.scale.z, model.pose.position.x,
                  model.pose.orientation.w)
    else:
        values = (msg.data,)
    return topic, log_time_ns, values


def rows_rosbags(bag_dir):
    with AnyReader([Path(bag_dir)]) as reader:
        return [_row(c.topic, t, reader.deserialize(raw, c.msgtype))
                for c, t, raw in reader.messages()]


def rows_mcap_ros2(bag_dir):
    (name,) = yaml.safe_load((Path(bag_dir) / "metadata.yaml").read_text())[
        "rosbag2_bagfile_information"]["relative_file_paths"]
    mcap_file = Path(bag_dir) / name
    with open(mcap_file, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        return [_row(channel.topic, message.log_time, decoded)
                for _, channel, message, decoded in reader.iter_decoded_messages()]


def rows_pushlearn(bag_dir):
    return [_row(m.topic, m.log_time_ns, m.message) for m in read_messages(bag_dir)]


def sorted_rows(rows):
    return sorted(rows, key=lambda r: (r[1], r[0]))
