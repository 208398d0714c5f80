"""`ros2 run [--prefix PREFIX] <package> <executable> [args ...]`: find
<prefix>/lib/<package>/<executable> through the ament index and exec it, arguments
(including --ros-args ...) forwarded untouched."""

import os
import shlex
import sys

from pushlearn_cli.ament_index import executable_path
from pushlearn_cli.errors import USAGE_ERROR, CliError

USAGE = "usage: ros2 run [-h] [--prefix PREFIX] package_name executable_name [argv ...]"
HELP = f"""{USAGE}

Run a package specific executable

positional arguments:
  package_name     Name of the ROS package
  executable_name  Name of the executable
  argv             Pass arbitrary arguments to the executable

options:
  -h, --help       show this help message and exit
  --prefix PREFIX  Prefix command, which should go before the executable. Command must be
                   wrapped in quotes if it contains spaces (e.g. --prefix 'gdb -ex run
                   --args').
"""


def parse_run_arguments(argv):
    """(prefix words, package, executable, forwarded args) from the words after `run`;
    None when help was asked for. Options are only recognised before the package name."""
    prefix = []
    index = 0
    while index < len(argv) and argv[index].startswith("-"):
        option = argv[index]
        if option in ("-h", "--help"):
            return None
        if option == "--prefix" and index + 1 < len(argv):
            prefix = shlex.split(argv[index + 1])
            index += 2
        elif option.startswith("--prefix="):
            prefix = shlex.split(option.split("=", 1)[1])
            index += 1
        else:
            raise CliError(f"unrecognized option '{option}' before the package name\n{USAGE}",
                           USAGE_ERROR)
    if len(argv) - index < 2:
        raise CliError(f"the following arguments are required: package_name, "
                       f"executable_name\n{USAGE}", USAGE_ERROR)
    return prefix, argv[index], argv[index + 1], argv[index + 2:]


def command_line(prefix, path, forwarded):
    """The argv to exec: prefix words, the interpreter for .py files, the path, the args."""
    interpreter = [sys.executable] if path.endswith(".py") else []
    return prefix + interpreter + [path] + forwarded


def main(argv):
    """Replace this process by the executable (never returns unless it fails)."""
    parsed = parse_run_arguments(argv)
    if parsed is None:
        print(HELP, end="")
        return 0
    prefix, package, executable, forwarded = parsed
    argv_to_exec = command_line(prefix, executable_path(package, executable), forwarded)
    sys.stdout.flush()
    try:
        os.execvp(argv_to_exec[0], argv_to_exec)
    except OSError as error:
        raise CliError(f"cannot execute {argv_to_exec[0]}: {error.strerror}") from None
