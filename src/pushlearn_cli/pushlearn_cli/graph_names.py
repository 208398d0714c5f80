"""Name lookups shared by the graph verbs: fully qualified node names, and finding the
names that carry a given type."""

from pushlearn_cli.errors import CliError

HIDDEN_NODE_PREFIX = "_"


def fully_qualified_name(name, namespace):
    """'/ns/name' from a node's name and namespace ('/' for the root namespace)."""
    return f"{namespace.rstrip('/')}/{name}"


def visible_node_names(node, include_hidden=False):
    """Sorted fully qualified names of the graph's nodes other than `node` itself, hidden
    ones ('_' prefix) only with include_hidden."""
    return sorted(fully_qualified_name(name, namespace)
                  for name, namespace in node.get_node_names_and_namespaces()
                  if name != node.get_name()
                  and (include_hidden or not name.startswith(HIDDEN_NODE_PREFIX)))


def split_node_name(full_name):
    """(name, namespace) of '/ns/name' (a name without a leading '/' is in '/')."""
    full_name = full_name if full_name.startswith("/") else f"/{full_name}"
    namespace, _, name = full_name.rpartition("/")
    return name, namespace or "/"


def find_node(node, full_name):
    """(name, namespace) of the node `full_name` in the graph; CliError when unknown."""
    name, namespace = split_node_name(full_name)
    if (name, namespace) not in node.get_node_names_and_namespaces():
        raise CliError(f"Unable to find node '{full_name}'")
    return name, namespace


def names_with_type(names_and_types, type_name):
    """The names whose types include `type_name` (also given as 'pkg/Type')."""
    parts = type_name.split("/")
    return [name for name, types in names_and_types
            if type_name in types or any(t.split("/")[::2] == parts for t in types)]


def types_of(names_and_types, name, what):
    """The types of `name`; CliError naming `what` ('topic', ...) when it is unknown."""
    types = dict(names_and_types).get(name)
    if not types:
        raise CliError(f"Unknown {what} '{name}'")
    return types


def print_names(names, count_only):
    """`names` one per line, or with count_only their number (-c of the list/find verbs)."""
    if count_only:
        print(len(names))
        return
    for name in names:
        print(name)
