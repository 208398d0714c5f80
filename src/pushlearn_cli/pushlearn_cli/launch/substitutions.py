"""Substitutions of ROS 2 launch files, `$(name arg ...)`, parsed as launch's frontend
grammar (launch/share/launch/frontend/grammar.lark, Jazzy) reads them: arguments separated
by one space, each unquoted, 'single-' or "double-quoted", substitutions nested in them.
Supported: var, env, optenv, find-pkg-share, find-pkg-prefix, dirname, filename; any other
name is refused with a clear error (LaunchFileError)."""

import os
from dataclasses import dataclass

from ament_index_python.packages import (
    PackageNotFoundError,
    get_package_prefix,
    get_package_share_directory,
)


class LaunchFileError(Exception):
    """A launch file that cannot be read or uses what is not supported (one-line message)."""


@dataclass(frozen=True)
class Substitution:
    """`$(name args...)`; each argument is a list of parts (str or Substitution)."""

    name: str
    arguments: tuple


IDENTIFIER_CHARACTERS = set("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-")


class _Parser:
    def __init__(self, text):
        self.text = text
        self.position = 0

    def error(self, what):
        return LaunchFileError(f"invalid substitution in '{self.text}' at character "
                               f"{self.position + 1}: {what}")

    def peek(self, length=1):
        return self.text[self.position:self.position + length]

    def template(self):
        """Parts of a whole attribute value: literal text and substitutions."""
        parts = []
        while self.position < len(self.text):
            if self.peek(2) == "$(":
                parts.append(self.substitution())
            else:
                self._append_text(parts, self.text[self.position])
                self.position += 1
        return parts

    def substitution(self):
        self.position += 2
        start = self.position
        while self.peek() and self.peek() in IDENTIFIER_CHARACTERS:
            self.position += 1
        name = self.text[start:self.position]
        if not name:
            raise self.error("a substitution name must follow '$('")
        arguments = []
        while self.peek() == " ":
            self.position += 1
            arguments.append(tuple(self.argument()))
        if self.peek() != ")":
            raise self.error(f"expected ')' to close '$({name}'")
        self.position += 1
        return Substitution(name, tuple(arguments))

    def argument(self):
        """One argument: a quoted string (substitutions inside) or unquoted parts."""
        quote = self.peek()
        parts = []
        if quote in ("'", '"'):
            self.position += 1
            while self.peek() != quote:
                if not self.peek():
                    raise self.error(f"unterminated {quote}-quoted argument")
                self._next_part(parts)
            self.position += 1
            return parts
        while self.peek() and self.peek() not in " ()'\"":
            self._next_part(parts)
        if not parts:
            raise self.error("empty argument")
        return parts

    def _next_part(self, parts):
        if self.peek(2) == "$(":
            parts.append(self.substitution())
        else:
            self._append_text(parts, self.peek())
            self.position += 1

    @staticmethod
    def _append_text(parts, text):
        if parts and isinstance(parts[-1], str):
            parts[-1] += text
        else:
            parts.append(text)


def parse(text):
    """The parts (str and Substitution) of an attribute value."""
    return _Parser(text).template()


class Context:
    """What substitutions read: launch configurations (args and lets, a dict) and the
    launch file being read."""

    def __init__(self, configurations, launch_file):
        self.configurations = configurations
        self.launch_file = launch_file


def _expect_arguments(substitution, minimum, maximum):
    count = len(substitution.arguments)
    if not minimum <= count <= maximum:
        expected = str(minimum) if minimum == maximum else f"{minimum} to {maximum}"
        raise LaunchFileError(f"$({substitution.name}) takes {expected} argument(s), "
                              f"got {count}")


def _variable(context, name):
    if name not in context.configurations:
        raise LaunchFileError(f"launch configuration '{name}' does not exist")
    return context.configurations[name]


def _environment(name, default, required):
    if name in os.environ:
        return os.environ[name]
    if default is None and required:
        raise LaunchFileError(f"environment variable '{name}' does not exist")
    return default or ""


def _package_directory(lookup, package):
    try:
        return lookup(package)
    except (PackageNotFoundError, ValueError):
        raise LaunchFileError(f"package '{package}' not found") from None


# name -> (min args, max args, f(context, evaluated args))
SUBSTITUTIONS = {
    "var": (1, 1, lambda context, args: _variable(context, args[0])),
    "env": (1, 2, lambda context, args: _environment(args[0], (args[1:] or [None])[0], True)),
    "optenv": (1, 2, lambda context, args: _environment(args[0], (args[1:] or [""])[0], False)),
    "find-pkg-share": (1, 1, lambda context, args: _package_directory(
        get_package_share_directory, args[0])),
    "find-pkg-prefix": (1, 1, lambda context, args: _package_directory(
        get_package_prefix, args[0])),
    "dirname": (0, 0, lambda context, args: os.path.dirname(context.launch_file)),
    "filename": (0, 0, lambda context, args: context.launch_file),
}


def evaluate(parts, context):
    """The text of parsed parts with every substitution performed."""
    text = []
    for part in parts:
        if isinstance(part, str):
            text.append(part)
            continue
        if part.name not in SUBSTITUTIONS:
            raise LaunchFileError(f"substitution '$({part.name})' is not supported by this "
                                  f"ros2 launch (supported: {', '.join(SUBSTITUTIONS)})")
        minimum, maximum, perform = SUBSTITUTIONS[part.name]
        _expect_arguments(part, minimum, maximum)
        text.append(perform(context, [evaluate(argument, context)
                                      for argument in part.arguments]))
    return "".join(text)


def substitute(text, context):
    """An attribute value with its substitutions performed."""
    return evaluate(parse(text), context)
