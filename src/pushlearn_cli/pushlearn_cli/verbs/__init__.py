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
