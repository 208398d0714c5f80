"""The interface every pushlearn model offers and the base class the built-in models share
(``core.registry`` creates them by name).

Thesis §3.1, Fig. 3.1: on every frame the model is updated with the transition it has just
observed, predicts the next world state for an action, and proposes the action that brings
an object towards a target. Both the gating (object-state) model (§3.3, §4.3) and the
interaction-state model (§3.2, §4.2) implement this protocol.
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np

from .config import ModelConfig, preset
from .move_to_target import (
    TARGET_REACHED,
    YawFollower,
    actuator_target_action,
    target_difference,
)
from .snapshot import SnapshotError, load_snapshot, save_snapshot
from .state import ACTUATOR_NAME, Action, Target, WorldState, wrap_angle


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


class PushModelBase:
    """What both built-in models share: the constructor arguments (config tree, actuator
    name, seed of the move-to-target random fallback, frame period), the trivial cases of
    ``act``, their part of the state dict, and snapshots (issue 4, "Snapshots").
    Subclasses set ``kind``, create their learners and ``settings`` (their config section,
    with ``decimals``) in ``_new_learners``, plan with
    ``_act_towards`` and store them with ``_learned_state`` / ``_restore_learned``."""

    kind = ""

    def __init__(self, config: ModelConfig | None = None, actuator: str = ACTUATOR_NAME,
                 seed: int = 0, frame_period: float = 0.01):
        self.config = preset("default") if config is None else config
        if not isinstance(self.config, ModelConfig):
            raise TypeError(f"config must be a ModelConfig, got {type(self.config).__name__}")
        if not (math.isfinite(frame_period) and frame_period > 0):
            raise ValueError(f"frame_period must be a positive number, got {frame_period!r}")
        self.actuator = actuator
        self.seed = int(seed)
        self.frame_period = float(frame_period)
        self._rng = np.random.default_rng(self.seed)
        # (next world, its ``_rounded`` copy) of the last transition learned
        self._last_rounded: tuple[WorldState, WorldState] | None = None
        seam = self.config.move_to_target  # move-to-target's per-episode yaw tracking
        self._yaw = YawFollower(seam_margin=seam.seam_margin, seam_direction=seam.seam_direction)
        self._new_learners()

    def _new_learners(self) -> None:
        """Create the model's fresh learners from ``self.config`` (end of ``__init__``)."""
        raise NotImplementedError

    def reset_episode(self) -> None:
        """Forget the per-episode state: the yaw tracking and every inverse model's sticky
        dimension (not what was learned)."""
        self._yaw.reset()
        for inverse in self._inverse_models():
            inverse.reset_query()

    def _inverse_models(self):
        """The model's inverse models (AIMs)."""
        raise NotImplementedError

    def act(self, world: WorldState, target: Target) -> Action:
        """A target for the actuator itself is approached straight; a target already
        reached (‖[dx, dy, wrapped dyaw]‖ < TARGET_REACHED, §5.3.1) gives no motion; else
        the model plans (``_act_towards``) from the difference in the object's frame."""
        actuator = world.get(self.actuator)
        if target.object == self.actuator:
            return actuator_target_action(actuator, target,
                                          self.config.move_to_target.push_speed)
        obj = world.get(target.object)
        difference = target_difference(obj, target)
        if math.sqrt(difference @ difference) < TARGET_REACHED:
            return Action(0.0, 0.0)
        return self._act_towards(world, obj, actuator, target, difference)

    def _rounded(self, world: WorldState) -> WorldState:
        """The world as the model observes it: poses rounded to ``settings.decimals`` like
        the reference implementation's world-state parser (Table 5.3 "Number decimals",
        §5.1.2), unchanged when that is None."""
        decimals = self.settings.decimals
        if decimals is None:
            return world
        return world.with_objects(o.moved(round(o.x, decimals), round(o.y, decimals),
                                          round(o.yaw, decimals)) for o in world.objects)

    def _moved_to(self, obj, x: float, y: float, yaw: float):
        """``obj`` at (x, y, yaw), with the velocity of that move over one frame (a
        predicted object carries the velocity its predicted change implies)."""
        return obj.with_motion(x, y, yaw, (x - obj.x) / self.frame_period,
                               (y - obj.y) / self.frame_period,
                               wrap_angle(yaw - obj.yaw) / self.frame_period)

    def _as_observed(self, world: WorldState, obj, actuator, target: Target,
                     difference: np.ndarray):
        """(world, obj, actuator, difference) of ``act`` as the model observes them: planning
        starts from the rounded poses it learned from (``_rounded``)."""
        if self.settings.decimals is None:
            return world, obj, actuator, difference
        observed = self._rounded(world)
        obj, actuator = observed.get(obj.name), observed.get(actuator.name)
        return observed, obj, actuator, target_difference(obj, target)

    def _rounded_pair(self, world: WorldState,
                      next_world: WorldState) -> tuple[WorldState, WorldState]:
        """``_rounded`` of both worlds of a transition. A stream of transitions shares one
        world between two of them (the next world of one is the world of the next): its
        rounded copy is kept, not rounded again."""
        last = self._last_rounded
        rounded = last[1] if last is not None and last[0] is world else self._rounded(world)
        rounded_next = self._rounded(next_world)
        self._last_rounded = (next_world, rounded_next)
        return rounded, rounded_next

    def _act_towards(self, world: WorldState, obj, actuator, target: Target,
                     difference: np.ndarray) -> Action:
        """The model's move-to-target action for ``obj`` (``difference`` = target - obj in
        its frame)."""
        raise NotImplementedError

    def _learned_state(self) -> dict:
        """The model's learners as plain data (merged into ``state_dict``)."""
        raise NotImplementedError

    def _restore_learned(self, state: dict) -> None:
        """Replace the fresh learners by those ``_learned_state`` described."""
        raise NotImplementedError

    def state_dict(self) -> dict:
        return {
            "config": self.config.to_dict(),
            "actuator": self.actuator,
            "seed": self.seed,
            "frame_period": self.frame_period,
            "rng": self._rng.bit_generator.state,
            **self._learned_state(),
        }

    @classmethod
    def from_state_dict(cls, state: dict):
        try:
            model = cls(config=ModelConfig.from_dict(state["config"]),
                        actuator=str(state["actuator"]), seed=int(state["seed"]),
                        frame_period=float(state["frame_period"]))
            model._rng.bit_generator.state = state["rng"]
            model._restore_learned(state)
        except (KeyError, TypeError, ValueError) as err:
            raise ValueError(f"invalid {cls.kind} model state: {err}") from err
        return model

    def save(self, path) -> None:
        save_snapshot(path, self.kind, self.state_dict())

    @classmethod
    def load(cls, path):
        """The model saved in ``path``; a SnapshotError naming the file when the file is
        unreadable or its state does not fit this kind of model."""
        state = load_snapshot(path, cls.kind)
        try:
            return cls.from_state_dict(state)
        except (KeyError, ValueError, TypeError, IndexError) as err:
            raise SnapshotError(
                f"{path}: the snapshot's state does not fit a {cls.kind} model ({err})"
            ) from err

