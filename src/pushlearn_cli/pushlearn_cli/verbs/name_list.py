"""`ros2 topic list` and `ros2 service list`: the same options and output for both kinds."""

from pushlearn_cli.graph import CliNode, add_spin_time_argument
from pushlearn_cli.verbs import Verb


def format_name_line(name, types, show_types):
    """One line of a list: '/name' or '/name [pkg/msg/A, pkg/msg/B]'."""
    return f"{name} [{', '.join(types)}]" if show_types else name


def list_verb(kind: str, names_and_types) -> Verb:
    """`ros2 <kind> list [-t] [-c] [--include-hidden-<kind>s] [--spin-time S]` for ``kind``
    "topic" or "service"; ``names_and_types(node, include_hidden=...)`` gives the sorted
    (name, types) pairs."""

    def add_arguments(parser):
        parser.add_argument("-t", "--show-types", action="store_true",
                            help=f"Additionally show the {kind} type")
        parser.add_argument("-c", f"--count-{kind}s", dest="count", action="store_true",
                            help=f"Only display the number of {kind}s discovered")
        parser.add_argument(f"--include-hidden-{kind}s", dest="include_hidden",
                            action="store_true", help=f"Consider hidden {kind}s as well")
        add_spin_time_argument(parser)

    def main(args):
        with CliNode(f"{kind}_list", args.spin_time) as node:
            found = names_and_types(node, include_hidden=args.include_hidden)
        if args.count:
            print(len(found))
            return 0
        for name, types in found:
            print(format_name_line(name, types, args.show_types))
        return 0

    return Verb(f"Output a list of available {kind}s", add_arguments, main)
