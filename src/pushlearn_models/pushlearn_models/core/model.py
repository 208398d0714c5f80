"""The interface every pushlearn model offers, and the registry that creates them by name.

Thesis §3.1, Fig. 3.1: on every frame the model is updated with the transition it has just
observed, predicts the next world state for an action, and proposes the action that brings
an object towards a target. Both the gating (object-state) model (§3.3, §4.3) and the
interaction-state model (§3.2, §4.2) implement this protocol.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

from .state import Action, Target, WorldState


class PushModel(Protocol):
    """Incremental forward/inverse model of pushing, in the style of River's learners."""

    kind: str

    def learn(self, world: WorldState, action: Action, next_world: WorldState) -> None:
        """Update from one observed transition. Pairs that are not a continuation
        (``state.is_continuation`` is False: reset, new run, skipped frame) are ignored."""

    def predict(self, world: WorldState, action: Action) -> WorldState:
        """The predicted next world state (``frame`` = world.frame + 1)."""

    def act(self, world: WorldState, target: Target) -> Action:
        """The action that moves ``target.object`` towards the target pose."""

    def reset_episode(self) -> None:
        """Forget per-episode state (e.g. the AIM's sticky dimension) without forgetting
        what was learned."""

    def node_counts(self) -> dict[str, int]:
        """Number of nodes of every AITM in the model, by a descriptive name."""

    def state_dict(self) -> dict:
        """Everything learned, as plain numpy arrays / lists / numbers (for snapshots)."""


_REGISTRY: dict[str, Callable[..., PushModel]] = {}


def register(kind: str):
    """Class decorator: make a model creatable by ``create_model(kind, ...)``."""

    def _register(factory):
        _REGISTRY[kind] = factory
        return factory

    return _register


def model_kinds() -> tuple[str, ...]:
    _import_builtin_models()
    return tuple(sorted(_REGISTRY))


def create_model(kind: str, config=None, **options) -> PushModel:
    """A fresh model of the given kind ("gating" or "interaction")."""
    _import_builtin_models()
    try:
        factory = _REGISTRY[kind]
    except KeyError:
        raise ValueError(
            f"unknown model kind '{kind}' (known: {', '.join(sorted(_REGISTRY))})"
        ) from None
    return factory(config=config, **options)


def _import_builtin_models():
    from . import gating, interaction  # noqa: F401  (registers the built-in kinds)
