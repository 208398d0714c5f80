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

pushlearn_bag.reader   (BAG: a bag directory or a single .mcap file)
    read_messages(bag, topics=None, **options) -> Iterator[BagMessage]
        BagMessage(topic, type_name, log_time_ns, publish_time_ns, message)
    read_raw(bag, topics=None, skip_damaged=False, allow_unfinished=False, report=None)
        -> Iterator[RawMessage(topic, type_name, log_time_ns, publish_time_ns, data)]
        only from chunks whose CRC holds (DamagedBagError / UnfinishedBagError otherwise)
    bag_info(bag, verify=False) -> BagInfo;  format_bag_info(info) -> str  (`ros2 bag info`)
    message_class(type_name) -> rclpy message class
pushlearn_bag.storage.scan_file(path) -> FileScan   (chunks, damage, what the file holds)
pushlearn_bag.reindex.reindex(bag) -> ReindexResult  (metadata.yaml from the storage file;
    never rewrites it; an unfinished file gets a verified `<name>.repaired.mcap`)

pushlearn_bag.recorder.main(argv=None)   executable `recorder`
    recorder [-a|--all] [TOPIC ...] [-e|--regex REGEX] [-x|--exclude-regex REGEX]
             [-o|--output DIR] [-s|--storage mcap] [--compression zstd|lz4|none]
             [--include-hidden-topics] [--ros-args -p progress:=true ...]
pushlearn_bag.player.main(argv=None)     executable `player`
    player BAG [--rate R] [--clock [HZ]] [--loop] [--remap FROM:=TO ...] [--topics T ...]
           [--delay S] [--wait-for-subscribers [TIMEOUT]] [--skip-damaged]
"""

__version__ = "0.1.0"
