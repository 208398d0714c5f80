"""`list`, `type` and `find` of `ros2 topic` and `ros2 service`: the same verbs over the
graph's topics or services, with ros2cli's option names for each."""

from collections.abc import Callable
from dataclasses import dataclass

from pushlearn_cli.graph import (
    CliNode,
    add_spin_time_argument,
    expand_name,
    service_names_and_types,
    topic_names_and_types,
)
from pushlearn_cli.graph_names import names_with_type, print_names, types_of
from pushlearn_cli.verbs import Verb


@dataclass(frozen=True)
class Entity:
    """What the verbs list: 'topic' or 'service', an example name and type, and
    names_and_types(node, include_hidden) -> sorted [(name, [types])]."""

    kind: str
    example: str
    example_type: str
    names_and_types: Callable

    @property
    def plural(self):
        return f"{self.kind}s"


TOPICS = Entity("topic", "/chatter", "std_msgs/msg/String", topic_names_and_types)
SERVICES = Entity("service", "/add_two_ints", "example_interfaces/srv/AddTwoInts",
                  service_names_and_types)


def format_name_line(name, types, show_types):
    """One line of a list: '/name' or '/name [pkg/msg/A, pkg/msg/B]'."""
    return f"{name} [{', '.join(types)}]" if show_types else name


def _add_count_and_hidden_arguments(parser, entity):
    parser.add_argument("-c", f"--count-{entity.plural}", action="store_true", dest="count",
                        help=f"Only display the number of {entity.plural} discovered")
    parser.add_argument(f"--include-hidden-{entity.plural}", action="store_true",
                        dest="include_hidden", help=f"Consider hidden {entity.plural} as well")
    add_spin_time_argument(parser)


def list_verb(entity):
    """`ros2 <kind> list [-t] [-c] [--include-hidden-<kinds>]`."""
    def add_arguments(parser):
        parser.add_argument("-t", "--show-types", action="store_true",
                            help=f"Additionally show the {entity.kind} type")
        _add_count_and_hidden_arguments(parser, entity)

    def main(args):
        with CliNode(f"{entity.kind}_list", args.spin_time) as node:
            found = entity.names_and_types(node, include_hidden=args.include_hidden)
        print_names([format_name_line(name, types, args.show_types) for name, types in found],
                    args.count)
        return 0

    return Verb(f"Output a list of available {entity.plural}", add_arguments, main)


def type_verb(entity):
    """`ros2 <kind> type <name>`: its types, one per line."""
    def add_arguments(parser):
        parser.add_argument(f"{entity.kind}_name", metavar=f"{entity.kind}_name",
                            help=f"Name of the ROS {entity.kind} to get type "
                                 f"(e.g. '{entity.example}')")
        add_spin_time_argument(parser)

    def main(args):
        with CliNode(f"{entity.kind}_type", args.spin_time) as node:
            name = expand_name(node, getattr(args, f"{entity.kind}_name"))
            types = types_of(entity.names_and_types(node, include_hidden=True), name,
                             entity.kind)
        print_names(types, count_only=False)
        return 0

    return Verb(f"Output a {entity.kind}'s type", add_arguments, main)


def find_verb(entity):
    """`ros2 <kind> find <type> [-c] [--include-hidden-<kinds>]`: the names of that type."""
    def add_arguments(parser):
        parser.add_argument("type", metavar=f"{entity.kind}_type",
                            help=f"Name of the ROS {entity.kind} type to filter for "
                                 f"(e.g. '{entity.example_type}')")
        _add_count_and_hidden_arguments(parser, entity)

    def main(args):
        with CliNode(f"{entity.kind}_find", args.spin_time) as node:
            found = entity.names_and_types(node, include_hidden=args.include_hidden)
        print_names(names_with_type(found, args.type), args.count)
        return 0

    return Verb(f"Output a list of available {entity.plural} of a given type",
                add_arguments, main)
