"""`ros2 pkg list|executables|prefix|xml` over the ament index."""

import os
import xml.etree.ElementTree as ElementTree

from pushlearn_cli.ament_index import executable_paths, package_names, package_prefix
from pushlearn_cli.errors import CliError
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


def _add_xml_arguments(parser):
    parser.add_argument("package_name", help="The package name")
    parser.add_argument("-t", "--tag", help="The XML tag to output (e.g. 'version')")


def _xml_main(args):
    path = os.path.join(package_prefix(args.package_name), "share", args.package_name,
                        "package.xml")
    try:
        with open(path, encoding="utf-8") as handle:
            text = handle.read()
    except OSError as error:
        raise CliError(f"cannot read {path}: {error.strerror}") from None
    if args.tag is None:
        print(text, end="" if text.endswith("\n") else "\n")
        return 0
    try:
        values = [element.text or "" for element in ElementTree.fromstring(text).iter(args.tag)]
    except ElementTree.ParseError as error:
        raise CliError(f"invalid XML in {path}: {error}") from None
    if not values:
        raise CliError(f"No '{args.tag}' tag in {path}")
    for value in values:
        print(value.strip())
    return 0


VERBS = {
    "executables": Verb("Output a list of package specific executables",
                        _add_executables_arguments, _executables_main),
    "list": Verb("Output a list of available packages", no_arguments, _list_main),
    "prefix": Verb("Output the prefix path of a package", _add_prefix_arguments, _prefix_main),
    "xml": Verb("Output the XML of the package manifest or a specific tag", _add_xml_arguments,
                _xml_main),
}
