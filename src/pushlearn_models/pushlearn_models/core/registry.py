"""The models creatable by name: the built-in gating (§3.3, §4.3) and interaction-state
(§3.2, §4.2) models, and any model a caller adds with ``register``.

This module imports the model classes and nothing in the core imports it, so the core's
imports stay free of cycles (``core.model`` defines the interface the models share, the
models import it, and the registry imports the models).
"""

from __future__ import annotations

from collections.abc import Callable

from .gating import GatingModel
from .interaction import InteractionModel
from .model import PushModel

_REGISTRY: dict[str, Callable[..., PushModel]] = {
    GatingModel.kind: GatingModel,
    InteractionModel.kind: InteractionModel,
}


def register(kind: str):
    """Class decorator: make a model creatable by ``create_model(kind, ...)``."""

    def _register(factory):
        _REGISTRY[kind] = factory
        return factory

    return _register


def model_kinds() -> tuple[str, ...]:
    return tuple(sorted(_REGISTRY))


def create_model(kind: str, config=None, **options) -> PushModel:
    """A fresh model of the given kind ("gating" or "interaction")."""
    try:
        factory = _REGISTRY[kind]
    except KeyError:
        raise ValueError(
            f"unknown model kind '{kind}' (known: {', '.join(sorted(_REGISTRY))})"
        ) from None
    return factory(config=config, **options)
