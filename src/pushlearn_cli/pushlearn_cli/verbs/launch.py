"""`ros2 launch <package> <file> [name:=value ...]` (or `ros2 launch <path> [name:=value ...]`)
with ros2launch's (Jazzy) options, file lookup and messages, for XML launch files
(pushlearn_cli.launch: the tags and substitutions it supports, and how processes are run)."""

import os

from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

from pushlearn_cli.errors import CliError
from pushlearn_cli.launch.launch_xml import declared_arguments, read_launch_file
from pushlearn_cli.launch.processes import LaunchRun
from pushlearn_cli.launch.substitutions import LaunchFileError
from pushlearn_cli.verbs import Verb

XML_SUFFIXES = (".xml",)


def _add_arguments(parser):
    parser.add_argument("-n", "--noninteractive", action="store_true",
                        help="Run the launch system non-interactively, with no terminal "
                             "associated (accepted: always non-interactive)")
    parser.add_argument("-d", "--debug", action="store_true",
                        help="Put the launch system in debug mode (accepted, changes nothing)")
    parser.add_argument("-s", "--show-args", "--show-arguments", action="store_true",
                        help="Show arguments that may be given to the launch file.")
    parser.add_argument("-a", "--show-all-subprocesses-output", action="store_true",
                        help="Show all launched subprocesses' output (always shown here)")
    parser.add_argument("package_name",
                        help="Name of the ROS package which contains the launch file")
    parser.add_argument("launch_file_name", nargs="?",
                        help="Name of the launch file")
    parser.add_argument("launch_arguments", nargs="*",
                        help="Arguments to the launch file; '<name>:=<value>' (for duplicates, "
                             "last one wins)")


def share_file_path(package, file_name):
    """The one file named `file_name` under the package's share directory (ros2launch's
    get_share_file_path_from_package)."""
    try:
        share = get_package_share_directory(package)
    except (PackageNotFoundError, ValueError) as error:
        raise CliError(f"Package '{package}' not found: {error}") from None
    matches = sorted(os.path.join(root, name) for root, _, files in os.walk(share)
                     for name in files if name == file_name)
    if not matches:
        raise CliError(f"file '{file_name}' was not found in the share directory of package "
                       f"'{package}' which is at '{share}'")
    if len(matches) > 1:
        raise CliError(f"file '{file_name}' was found more than once in the share directory "
                       f"of package '{package}': [{', '.join(repr(m) for m in matches)}]")
    return matches[0]


def parse_launch_arguments(words):
    """{name: value} of 'name:=value' words, the last of duplicates winning."""
    arguments = {}
    for word in words:
        count = word.count(":=")
        if count == 0 or word.startswith(":=") or (count == 1 and word.endswith(":=")):
            raise CliError(f"malformed launch argument '{word}', expected format "
                           "'<name>:=<value>'")
        name, value = word.split(":=", 1)
        arguments[name] = value
    return arguments


def launch_file_and_arguments(args):
    """(path, {name: value}) from the command line: a path as first word, or package + file."""
    if os.path.isfile(args.package_name):
        words = [args.launch_file_name] if args.launch_file_name is not None else []
        path = args.package_name
    elif args.launch_file_name is None:
        raise CliError("No launch file supplied")
    else:
        path = share_file_path(args.package_name, args.launch_file_name)
        words = []
    if not path.endswith(XML_SUFFIXES):
        raise CliError(f"'{path}': only XML launch files (.xml) are supported by this ros2 "
                       "launch (see src/pushlearn_cli/README.md)")
    return path, parse_launch_arguments(words + args.launch_arguments)


def format_declared_arguments(arguments):
    """ros2launch's --show-args text (defaults as written in the file)."""
    lines = ["Arguments (pass arguments as '<name>:=<value>'):"]
    for argument in arguments:
        lines.append(f"\n    '{argument.name}':\n        {argument.description}")
        if argument.default is not None:
            lines.append(f"        (default: '{argument.default}')")
    if not arguments:
        lines.append("\n  No arguments.")
    return "\n".join(lines)


def _main(args):
    path, arguments = launch_file_and_arguments(args)
    try:
        if args.show_args:
            print(format_declared_arguments(declared_arguments(path)))
            return 0
        description = read_launch_file(path, arguments)
    except LaunchFileError as error:
        raise CliError(str(error)) from None
    return LaunchRun(description).run()


LAUNCH = Verb("Run a launch file", _add_arguments, _main)
