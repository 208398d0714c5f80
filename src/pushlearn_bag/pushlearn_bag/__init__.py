"""rosbag2-compatible MCAP recorder, player and offline bag reader.

Bags are directories laid out exactly as rosbag2 (ROS 2 Jazzy, MCAP storage) writes them, so
the real `ros2 bag`, rosbags and mcap-ros2-support read them too (mcap-ros2-support cannot
decode service/action-derived types such as `pkg/action/X_FeedbackMessage`: its parser
rejects underscores in type names; rosbags and pushlearn_bag.reader can).

Public API
----------
pushlearn_bag.writer.BagWriter(bag_dir, compression="zstd"|"lz4"|"none",
                               chunk_size=786432, flush_period_s=1.0)
    .add_topic(name, type_name, offered_qos_profiles: str, type_description_hash=None)
    .write(topic, serialized: bytes, log_time_ns, publish_time_ns=None)
    .flush(), .flush_if_due(), .close()   (close writes the summary and metadata.yaml)

pushlearn_bag.reader
    read_messages(bag_dir, topics=None) -> Iterator[BagMessage]
        BagMessage(topic, type_name, log_time_ns, publish_time_ns, message)
    read_raw(bag_dir, topics=None) -> Iterator[RawMessage]   (UnfinishedBagError: reindex first)
        RawMessage(topic, type_name, log_time_ns, publish_time_ns, data)
    bag_info(bag_dir) -> BagInfo;  format_bag_info(info) -> str   (`ros2 bag info` text)
    reindex(bag_dir) -> BagMetadata   (recover a bag whose recorder was killed)
    message_class(type_name) -> rclpy message class

pushlearn_bag.recorder.main(argv=None)   executable `recorder`
    recorder [-a|--all] [TOPIC ...] [-e|--regex REGEX] [-x|--exclude-regex REGEX]
             [-o|--output DIR] [-s|--storage mcap] [--compression zstd|lz4|none]
             [--include-hidden-topics] [--ros-args ...]
pushlearn_bag.player.main(argv=None)     executable `player`
    player BAG [--rate R] [--clock [HZ]] [--loop] [--remap FROM:=TO ...] [--topics T ...]
           [--delay S] [--wait-for-subscribers [TIMEOUT]]
"""

__version__ = "0.1.0"
