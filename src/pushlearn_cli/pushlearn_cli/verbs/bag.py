"""`ros2 bag record|play|info|reindex` on top of pushlearn_bag: record and play exec the
`recorder` and `player` executables with the options translated, info and reindex call the
library directly."""

import os
import sys

from pushlearn_cli.ament_index import executable_path
from pushlearn_cli.errors import USAGE_ERROR, CliError
from pushlearn_cli.verbs import Verb

BAG_PACKAGE = "pushlearn_bag"
# rosbag2's MCAP storage presets mapped to the chunk compression they select.
PRESET_COMPRESSION = {"none": None, "fastwrite": "none", "zstd_fast": "zstd",
                      "zstd_small": "zstd"}


def _add_storage_argument(parser):
    parser.add_argument("-s", "--storage", default="mcap", choices=["mcap"],
                        help="Storage implementation of bag (default: mcap)")


def _add_record_arguments(parser):
    parser.add_argument("topics", nargs="*", default=[], metavar="TOPIC",
                        help="List of topics to record")
    parser.add_argument("--topics", dest="topic_list", nargs="+", default=[], metavar="TOPIC",
                        help="List of topics to record")
    parser.add_argument("-a", "--all", "--all-topics", dest="all", action="store_true",
                        help="Record all topics")
    parser.add_argument("-e", "--regex", default="",
                        help="Record only topics containing provided regular expression")
    parser.add_argument("-x", "--exclude-regex", default="",
                        help="Exclude topics containing provided regular expression")
    parser.add_argument("--include-hidden-topics", action="store_true",
                        help="Record also hidden topics")
    parser.add_argument("-o", "--output", default="",
                        help="Destination of the bagfile to create (default: "
                             "rosbag2_YYYY_MM_DD-HH_MM_SS)")
    _add_storage_argument(parser)
    parser.add_argument("--compression-format", choices=["zstd", "lz4"], default=None,
                        help="Chunk compression of the MCAP file (default: zstd)")
    parser.add_argument("--compression-mode", choices=["none", "file", "message"],
                        default=None,
                        help="'none' writes uncompressed chunks; 'file' and 'message' use "
                             "--compression-format")
    parser.add_argument("--storage-preset-profile", choices=sorted(PRESET_COMPRESSION),
                        default="none",
                        help="MCAP preset: fastwrite = uncompressed, zstd_fast/zstd_small = "
                             "zstd chunks")


def recorder_arguments(args):
    """The `recorder` command line equivalent to parsed `ros2 bag record` options."""
    argv = []
    if args.all:
        argv.append("-a")
    for option, value in (("-e", args.regex), ("-x", args.exclude_regex),
                          ("-o", args.output)):
        if value:
            argv += [option, value]
    if args.include_hidden_topics:
        argv.append("--include-hidden-topics")
    argv += ["-s", args.storage]
    compression = PRESET_COMPRESSION[args.storage_preset_profile]
    if args.compression_mode == "none":
        compression = "none"
    elif args.compression_format:
        compression = args.compression_format
    if compression:
        argv += ["--compression", compression]
    return argv + list(args.topics) + list(args.topic_list)


def _exec_bag_executable(executable, argv):
    path = executable_path(BAG_PACKAGE, executable)
    sys.stdout.flush()
    os.execv(path, [path] + argv)


def _record_main(args):
    if not (args.all or args.regex or args.topics or args.topic_list):
        raise CliError("Need to specify one of --all, --regex, --topics or a list of topics",
                       USAGE_ERROR)
    _exec_bag_executable("recorder", recorder_arguments(args))


def _add_play_arguments(parser):
    parser.add_argument("bag_path", help="Bag to open (directory or .mcap file)")
    _add_storage_argument(parser)
    parser.add_argument("--skip-damaged", action="store_true",
                        help="Play only the intact chunks of a bag whose chunks fail their "
                             "CRC (default: refuse to play it)")
    parser.add_argument("-r", "--rate", type=float, default=1.0,
                        help="Rate at which to play back messages (default: 1.0)")
    parser.add_argument("-l", "--loop", action="store_true",
                        help="Enables loop playback when playing a bagfile")
    parser.add_argument("--clock", nargs="?", type=float, const=40.0, default=0.0,
                        metavar="HZ",
                        help="Publish to /clock at a specific frequency in Hz (default when "
                             "given without a value: 40), to act as a ROS Time Source")
    parser.add_argument("-m", "--remap", nargs="+", default=[], metavar="FROM:=TO",
                        help="List of topics to be remapped, in the form "
                             "'old_topic1:=new_topic1 old_topic2:=new_topic2'")
    parser.add_argument("--topics", nargs="+", default=[], metavar="TOPIC",
                        help="Topics to replay, separated by space (default: all)")
    parser.add_argument("-d", "--delay", type=float, default=0.0, metavar="SECONDS",
                        help="Sleep duration before play (each loop), in seconds")


def player_arguments(args):
    """The `player` command line equivalent to parsed `ros2 bag play` options."""
    if not args.rate > 0:
        raise CliError(f"--rate must be positive, got {args.rate:g}", USAGE_ERROR)
    if args.clock < 0 or args.delay < 0:
        raise CliError("--clock and --delay must not be negative", USAGE_ERROR)
    argv = [args.bag_path, "--rate", repr(args.rate)]
    if args.skip_damaged:
        argv.append("--skip-damaged")
    if args.loop:
        argv.append("--loop")
    if args.clock:
        argv += ["--clock", repr(args.clock)]
    if args.delay:
        argv += ["--delay", repr(args.delay)]
    for remap in args.remap:
        if ":=" not in remap:
            raise CliError(f"invalid remap '{remap}': expected FROM:=TO", USAGE_ERROR)
    if args.remap:
        argv += ["--remap", *args.remap]
    if args.topics:
        argv += ["--topics", *args.topics]
    return argv


def _play_main(args):
    _exec_bag_executable("player", player_arguments(args))


def _add_bag_path_argument(parser):
    parser.add_argument("bag_path", help="Bag to open (directory or .mcap file)")
    _add_storage_argument(parser)


def _add_info_arguments(parser):
    _add_bag_path_argument(parser)
    parser.add_argument("--verify", action="store_true",
                        help="Check the CRC of every chunk and list the damaged ones (exit "
                             "status 1 if there are any)")


def _info_main(args):
    # Imported here: only the bag verbs need pushlearn_bag (and its mcap dependencies).
    from pushlearn_bag.reader import bag_info, format_bag_info
    try:
        info = bag_info(args.bag_path, verify=args.verify)
    except (OSError, ValueError, KeyError, TypeError) as error:
        raise CliError(f"cannot read bag '{args.bag_path}': {error}") from None
    print(format_bag_info(info), end="")
    return 1 if info.damaged else 0


def _reindex_main(args):
    from pushlearn_bag.reindex import reindex
    try:
        result = reindex(args.bag_path)
    except (OSError, ValueError) as error:
        text = getattr(error, "strerror", None) or error
        raise CliError(f"cannot reindex bag '{args.bag_path}': {text}") from None
    for chunk in result.damaged:
        print(f"warning: damaged {chunk.describe()}: its messages are not counted",
              file=sys.stderr)
    repaired = (f" (repaired copy of the unfinished {result.original.name}, which is kept "
                "unchanged)" if result.repaired else "")
    print(f"Reindexed '{args.bag_path}': {result.message_count} messages in "
          f"{result.storage_file.name}{repaired}")
    return 0


VERBS = {
    "info": Verb("Print information about a bag to the screen", _add_info_arguments,
                 _info_main),
    "play": Verb("Play back ROS data from a bag", _add_play_arguments, _play_main),
    "record": Verb("Record ROS data to a bag", _add_record_arguments, _record_main),
    "reindex": Verb("Reconstruct metadata file for a bag", _add_bag_path_argument,
                    _reindex_main),
}
