"""`ros2 interface list [-m|-s|-a]` and `ros2 interface show <type>` over the installed
interface definitions."""

from pushlearn_cli.interface_files import (
    definition_text,
    expanded_lines,
    interfaces_by_package,
    split_type_name,
)
from pushlearn_cli.verbs import Verb

SECTIONS = (("msg", "Messages:"), ("srv", "Services:"), ("action", "Actions:"))


def _add_list_arguments(parser):
    group = parser.add_mutually_exclusive_group()
    group.add_argument("-m", "--only-msgs", action="store_true", help="Print out only the messages")
    group.add_argument("-s", "--only-srvs", action="store_true", help="Print out only the services")
    group.add_argument("-a", "--only-actions", action="store_true",
                       help="Print out only the actions")


def _list_main(args):
    only = {"msg": args.only_msgs, "srv": args.only_srvs, "action": args.only_actions}
    wanted = [kind for kind in only if only[kind]] or list(only)
    interfaces = interfaces_by_package()
    for kind, title in SECTIONS:
        if kind not in wanted:
            continue
        print(title)
        for package, names in interfaces.items():
            for name in names:
                if name.startswith(f"{kind}/"):
                    print(f"    {package}/{name}")
    return 0


def _add_show_arguments(parser):
    parser.add_argument("type", help="Show an interface definition (e.g. 'example_interfaces/"
                                     "msg/String')")
    parser.add_argument("--no-comments", action="store_true",
                        help="Show the interface definition without comments")


def _show_main(args):
    package, kind, name = split_type_name(args.type)
    text = definition_text(package, kind, name)
    for line in expanded_lines(text, package, keep_comments=not args.no_comments):
        print(line)
    return 0


VERBS = {
    "list": Verb("List all interface types available", _add_list_arguments, _list_main),
    "show": Verb("Output the interface definition", _add_show_arguments, _show_main),
}
