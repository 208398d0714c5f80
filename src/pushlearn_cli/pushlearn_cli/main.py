"""The `ros2` entry point: `ros2 <command> <verb> ...` dispatched like ros2cli, with
one-line errors (`ros2: error: ...`): exit status 1 for failures (bad type or YAML included),
2 for malformed command lines and for Ctrl-C (ros2cli returns signal.SIGINT)."""

import argparse
import sys

from rclpy.executors import ExternalShutdownException

from pushlearn_cli.errors import INTERRUPTED, RUNTIME_ERROR, USAGE_ERROR, CliError
from pushlearn_cli.message_yaml import MessageYamlError
from pushlearn_cli.verbs import (
    Verb,
    action,
    bag,
    daemon,
    interface,
    node,
    param,
    pkg,
    run,
    service,
    topic,
)
from pushlearn_cli.verbs.doctor import DOCTOR
from pushlearn_cli.verbs.launch import LAUNCH

COMMANDS = {
    "action": ("Various action related sub-commands", action.VERBS),
    "bag": ("Various rosbag related sub-commands", bag.VERBS),
    "daemon": ("Various daemon related sub-commands (no daemon is used)", daemon.VERBS),
    "doctor": ("Check ROS setup and other potential issues", DOCTOR),
    "interface": ("Show information about ROS interfaces", interface.VERBS),
    "launch": ("Run a launch file", LAUNCH),
    "node": ("Various node related sub-commands", node.VERBS),
    "param": ("Various param related sub-commands", param.VERBS),
    "pkg": ("Various package related sub-commands", pkg.VERBS),
    "run": ("Run a package specific executable", None),
    "service": ("Various service related sub-commands", service.VERBS),
    "topic": ("Various topic related sub-commands", topic.VERBS),
}


def build_parser():
    """argparse tree of every command and verb (`run` is parsed by verbs.run itself; a
    command given as one Verb, like `doctor`, takes its arguments itself)."""
    parser = argparse.ArgumentParser(
        prog="ros2", description="ros2 is an extensible command-line tool for ROS 2 "
                                 "(pushlearn subset for installs without ros2cli).")
    commands = parser.add_subparsers(
        dest="command", metavar="Commands", title="Commands",
        help="Call `ros2 <command> -h` for more detailed usage.")
    for command, (help_text, verbs) in COMMANDS.items():
        command_parser = commands.add_parser(command, help=help_text, description=help_text)
        if verbs is None:
            continue
        if isinstance(verbs, Verb):
            verbs.add_arguments(command_parser)
            command_parser.set_defaults(main=verbs.main)
            continue
        verb_parsers = command_parser.add_subparsers(
            dest="verb", metavar="Commands", title="Commands",
            help=f"Call `ros2 {command} <command> -h` for more detailed usage.")
        for verb_name, verb in verbs.items():
            verb_parser = verb_parsers.add_parser(verb_name, help=verb.help,
                                                  description=verb.help)
            verb.add_arguments(verb_parser)
            verb_parser.set_defaults(main=verb.main)
        command_parser.set_defaults(command_parser=command_parser)
    return parser


def _dispatch(argv):
    if argv and argv[0] == "run":
        return run.main(argv[1:])
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    if getattr(args, "main", None) is None:
        args.command_parser.print_help(sys.stderr)
        return USAGE_ERROR
    return args.main(args)


def main(argv=None):
    """Run `ros2 ARGV...`; returns the exit status."""
    argv = sys.argv[1:] if argv is None else argv
    try:
        return _dispatch(argv) or 0
    except CliError as error:
        print(f"ros2: error: {error}", file=sys.stderr)
        return error.status
    except MessageYamlError as error:
        print(f"ros2: error: {error}", file=sys.stderr)
        return RUNTIME_ERROR
    except (KeyboardInterrupt, ExternalShutdownException):
        return INTERRUPTED
    except BrokenPipeError:
        return 0
