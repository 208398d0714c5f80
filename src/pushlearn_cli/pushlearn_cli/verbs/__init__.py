"""The verbs of each `ros2` command: every module exposes VERBS = {name: Verb}."""

from collections.abc import Callable
from dataclasses import dataclass


@dataclass(frozen=True)
class Verb:
    """One `ros2 <command> <verb>`: help line, argparse setup, and main(args) -> status."""

    help: str
    add_arguments: Callable
    main: Callable


def no_arguments(parser):
    """add_arguments of a verb without options."""


def int_at_least(minimum: int, name: str):
    """An argparse ``type`` for integers >= ``minimum``; argparse's error calls it ``name``
    (ros2cli's ``positive_int`` / ``nonnegative_int``)."""

    def parse(text):
        value = int(text)
        if value < minimum:
            raise ValueError(text)
        return value

    parse.__name__ = name
    return parse
