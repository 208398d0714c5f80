"""ROS 2 XML launch files (launch_xml / launch_ros, Jazzy) read into the processes to start.

Tags: <launch>, <arg name default description>, <let name value>, <group scoped if unless>,
<push-ros-namespace namespace> (also push_ros_namespace), <include file if unless> with
<arg name value> children, <node pkg exec name namespace args output on_exit if unless> with
<param name value> (nested <param name> groups become 'a.b'), <param from> and
<remap from to> children. Every attribute value may hold substitutions (substitutions.py).
As in launch, <include> sets its args in the including scope and the included file's args
and lets stay set after it; a scoped <group> (the default) keeps what is set inside it.
Anything else (a tag, an attribute, a second value of on_exit) is refused with a
LaunchFileError naming it and the file."""

import os
import shlex
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass, field

from pushlearn_cli.ament_index import executable_path
from pushlearn_cli.launch.substitutions import Context, LaunchFileError, substitute
from pushlearn_cli.verbs.run import command_line

NAMESPACE_CONFIGURATION = "ros_namespace"  # where launch_ros keeps the pushed namespace
OUTPUTS = ("screen", "log", "both")
MAX_INCLUDE_DEPTH = 20


@dataclass(frozen=True)
class ProcessDescription:
    """One process to start: launch's process name (the executable's file name, numbered
    when started), its command line, and whether its exit shuts the launch down."""

    name: str
    command: tuple
    shutdown_on_exit: bool = False


@dataclass(frozen=True)
class DeclaredArgument:
    """An <arg> as `ros2 launch --show-args` lists it (default as written, not evaluated)."""

    name: str
    default: str | None
    description: str


@dataclass
class LaunchDescription:
    processes: list = field(default_factory=list)


def _condition(text, where):
    value = text.strip().lower()
    if value in ("true", "1"):
        return True
    if value in ("false", "0"):
        return False
    raise LaunchFileError(f"{where}: condition value must be true/false or 1/0, got "
                          f"'{text}'")


def prefix_namespace(base, namespace):
    """launch_ros's namespace joining: an absolute `namespace` replaces `base`."""
    if not namespace or namespace.startswith("/") or not base:
        return namespace or base
    return f"{base.rstrip('/')}/{namespace}"


def absolute_namespace(namespace):
    return namespace if namespace.startswith("/") else f"/{namespace}"


class _Reader:
    def __init__(self):
        self.description = LaunchDescription()

    def read_file(self, path, configurations, depth=0):
        if depth > MAX_INCLUDE_DEPTH:
            raise LaunchFileError(f"{path}: more than {MAX_INCLUDE_DEPTH} nested includes")
        if not path.endswith(".xml"):
            raise LaunchFileError(f"{path}: only XML launch files (.xml) are supported by this "
                                  "ros2 launch")
        root = parse_xml(path)
        self._attributes(root, path, allowed=("version",))
        self._children(root, Context(configurations, path), depth)

    def _children(self, element, context, depth):
        for child in element:
            handler = self.TAGS.get(child.tag)
            if handler is None:
                raise LaunchFileError(f"{context.launch_file}: tag <{child.tag}> is not "
                                      f"supported by this ros2 launch (supported: "
                                      f"{', '.join(f'<{tag}>' for tag in self.TAGS)})")
            attributes = self._attributes(child, context.launch_file, *self.ATTRIBUTES[child.tag])
            if self._skipped(child.tag, attributes, context):
                continue
            handler(self, child, attributes, context, depth)

    @staticmethod
    def _attributes(element, launch_file, allowed=(), required=()):
        """The element's attributes (raw text); LaunchFileError for an unknown or missing one."""
        where = f"{launch_file}: <{element.tag}>"
        for name in element.attrib:
            if name not in allowed:
                raise LaunchFileError(f"{where}: attribute '{name}' is not supported by this "
                                      f"ros2 launch (supported: {', '.join(allowed) or 'none'})")
        for name in required:
            if name not in element.attrib:
                raise LaunchFileError(f"{where}: attribute '{name}' is required")
        return dict(element.attrib)

    @staticmethod
    def _skipped(tag, attributes, context):
        """True when an if/unless attribute rules the action out."""
        where = f"{context.launch_file}: <{tag}>"
        if "if" in attributes and not _condition(substitute(attributes["if"], context), where):
            return True
        return ("unless" in attributes
                and _condition(substitute(attributes["unless"], context), where))

    def _arg(self, element, attributes, context, depth):
        self._no_children(element, context)
        name = substitute(attributes["name"], context)
        if name in context.configurations:
            return
        if "default" not in attributes:
            description = attributes.get("description", "no description given")
            raise LaunchFileError(f"{context.launch_file}: missing required argument '{name}' "
                                  f"(description: '{description}'); pass it as {name}:=VALUE")
        context.configurations[name] = substitute(attributes["default"], context)

    def _let(self, element, attributes, context, depth):
        self._no_children(element, context)
        context.configurations[substitute(attributes["name"], context)] = substitute(
            attributes["value"], context)

    def _group(self, element, attributes, context, depth):
        scoped = _condition(substitute(attributes.get("scoped", "true"), context),
                            f"{context.launch_file}: <group scoped>")
        inner = Context(dict(context.configurations) if scoped else context.configurations,
                        context.launch_file)
        self._children(element, inner, depth)

    def _push_ros_namespace(self, element, attributes, context, depth):
        self._no_children(element, context)
        pushed = substitute(attributes["namespace"], context)
        previous = context.configurations.get(NAMESPACE_CONFIGURATION, "")
        context.configurations[NAMESPACE_CONFIGURATION] = absolute_namespace(
            prefix_namespace(previous, pushed))

    def _include(self, element, attributes, context, depth):
        values = []
        for child in element:
            if child.tag != "arg":
                raise LaunchFileError(f"{context.launch_file}: <include> takes only <arg> "
                                      f"children, got <{child.tag}>")
            child_attributes = self._attributes(child, context.launch_file,
                                                ("name", "value"), ("name", "value"))
            values.append((substitute(child_attributes["name"], context),
                           substitute(child_attributes["value"], context)))
        path = substitute(attributes["file"], context)
        context.configurations.update(values)
        self.read_file(os.path.abspath(path), context.configurations, depth + 1)

    def _node(self, element, attributes, context, depth):
        package = substitute(attributes["pkg"], context)
        executable = substitute(attributes["exec"], context)
        where = f"{context.launch_file}: <node pkg='{package}' exec='{executable}'>"
        output = substitute(attributes.get("output", "log"), context)
        if output not in OUTPUTS:
            raise LaunchFileError(f"{where}: output must be one of {', '.join(OUTPUTS)}, "
                                  f"got '{output}'")
        on_exit = attributes.get("on_exit")
        if on_exit not in (None, "shutdown"):
            raise LaunchFileError(f"{where}: on_exit must be 'shutdown', got '{on_exit}'")
        ros_arguments = []
        if "name" in attributes:
            ros_arguments += ["-r", f"__node:={substitute(attributes['name'], context)}"]
        namespace = prefix_namespace(context.configurations.get(NAMESPACE_CONFIGURATION, ""),
                                     substitute(attributes.get("namespace", ""), context))
        if namespace:
            ros_arguments += ["-r", f"__ns:={absolute_namespace(namespace)}"]
        remaps = []
        for child in element:
            if child.tag == "param":
                ros_arguments += self._parameter(child, context, prefix="")
            elif child.tag == "remap":
                remap = self._attributes(child, context.launch_file, ("from", "to"),
                                         ("from", "to"))
                remaps += ["-r", f"{substitute(remap['from'], context)}:="
                                 f"{substitute(remap['to'], context)}"]
            else:
                raise LaunchFileError(f"{where}: child <{child.tag}> is not supported "
                                      f"(supported: <param>, <remap>)")
        arguments = shlex.split(substitute(attributes.get("args", ""), context))
        ros_arguments += remaps
        command = command_line([], executable_path(package, executable),
                               arguments + (["--ros-args", *ros_arguments]
                                            if ros_arguments else []))
        self.description.processes.append(ProcessDescription(
            executable, tuple(command), shutdown_on_exit=on_exit == "shutdown"))

    def _parameter(self, element, context, prefix):
        """ros-args for one <param>: `-p name:=value` (the value read as YAML, as launch_ros
        guesses an untyped value's type), `--params-file` for `from`; nested <param> elements
        under a named <param> make dotted names."""
        attributes = self._attributes(element, context.launch_file, ("name", "value", "from"))
        if "from" in attributes:
            if "name" in attributes or "value" in attributes or len(element):
                raise LaunchFileError(f"{context.launch_file}: <param from> takes no name, "
                                      "value or children")
            return ["--params-file", substitute(attributes["from"], context)]
        if "name" not in attributes:
            raise LaunchFileError(f"{context.launch_file}: <param> needs name or from")
        name = prefix + substitute(attributes["name"], context)
        if "value" in attributes:
            if len(element):
                raise LaunchFileError(f"{context.launch_file}: <param name='{name}'>: nested "
                                      "parameters and value attributes are mutually exclusive")
            return ["-p", f"{name}:={substitute(attributes['value'], context)}"]
        if not len(element):
            raise LaunchFileError(f"{context.launch_file}: <param name='{name}'>: either a "
                                  "value attribute or nested params are needed")
        nested = []
        for child in element:
            if child.tag != "param":
                raise LaunchFileError(f"{context.launch_file}: <param name='{name}'> takes "
                                      f"only <param> children, got <{child.tag}>")
            nested += self._parameter(child, context, prefix=f"{name}.")
        return nested

    @staticmethod
    def _no_children(element, context):
        if len(element):
            raise LaunchFileError(f"{context.launch_file}: <{element.tag}> takes no children")

    TAGS = {
        "arg": _arg,
        "let": _let,
        "group": _group,
        "push-ros-namespace": _push_ros_namespace,
        "push_ros_namespace": _push_ros_namespace,
        "include": _include,
        "node": _node,
    }
    CONDITIONS = ("if", "unless")
    # tag -> (allowed attributes, required attributes)
    ATTRIBUTES = {
        "arg": (("name", "default", "description"), ("name",)),
        "let": (("name", "value"), ("name", "value")),
        "group": (("scoped", *CONDITIONS), ()),
        "push-ros-namespace": (("namespace",), ("namespace",)),
        "push_ros_namespace": (("namespace",), ("namespace",)),
        "include": (("file", *CONDITIONS), ("file",)),
        "node": (("pkg", "exec", "name", "namespace", "args", "output", "on_exit",
                  *CONDITIONS), ("pkg", "exec")),
    }


def parse_xml(path):
    """The root <launch> element of `path`; LaunchFileError when unreadable or not one."""
    try:
        root = ElementTree.parse(path).getroot()
    except OSError as error:
        raise LaunchFileError(f"cannot read launch file {path}: {error.strerror}") from None
    except ElementTree.ParseError as error:
        raise LaunchFileError(f"{path}: not well-formed XML: {error}") from None
    if root.tag != "launch":
        raise LaunchFileError(f"{path}: the root element must be <launch>, got <{root.tag}>")
    return root


def read_launch_file(path, arguments):
    """The LaunchDescription of the XML launch file `path` with the launch arguments
    `arguments` ({name: value})."""
    reader = _Reader()
    reader.read_file(os.path.abspath(path), dict(arguments))
    return reader.description


def declared_arguments(path):
    """The <arg> declarations of `path` itself (not of the files it includes), in order."""
    return [DeclaredArgument(element.get("name"), element.get("default"),
                             element.get("description", "no description given"))
            for element in parse_xml(path).iter("arg")
            if element.get("value") is None]
