"""`ros2 pkg list|executables|prefix` over the ament index."""

import os

from pushlearn_cli.ament_index import executable_paths, package_names, package_prefix
from pushlearn_cli.verbs import Verb, no_arguments


def _list_main(args):
    for name in package_names():
        print(name)
    return 0


def _add_executables_arguments(parser):
    parser.add_argument("package_name", nargs="?", help="The package name")
    parser.add_argument("--full-path", action="store_true",
                        help="Show the full path of each executable")


def _executables_main(args):
    packages = [args.package_name] if args.package_name else package_names()
    for package in packages:
        for path in executable_paths(package):
            print(path if args.full_path else f"{package} {os.path.basename(path)}")
    return 0


def _add_prefix_arguments(parser):
    parser.add_argument("package_name", help="The package name")
    parser.add_argument("--share", action="store_true",
                        help="Show share directory for the package")


def _prefix_main(args):
    prefix = package_prefix(args.package_name)
    print(os.path.join(prefix, "share", args.package_name) if args.share else prefix)
    return 0


VERBS = {
    "executables": Verb("Output a list of package specific executables",
                        _add_executables_arguments, _executables_main),
    "list": Verb("Output a list of available packages", no_arguments, _list_main),
    "prefix": Verb("Output the prefix path of a package", _add_prefix_arguments, _prefix_main),
}
