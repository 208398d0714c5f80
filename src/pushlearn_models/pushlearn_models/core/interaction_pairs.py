"""Object-object pairs of the interaction-state model: a moving block as the cause of
another's change (thesis §3.2, "interaction states between pairs of objects"; the open
problem of §3.3.3 and §6.1.4, ``interaction.object_pairs``).

The thesis's interaction model learns the states of two blocks in its Abstract Collections
like the actuator's, but finalises a block from its state with the actuator (§4.2.1): a
block pushed by another block is learned against the actuator, which then "pushes" it from
afar, and it is never predicted to move with the block that pushes it. Here the state of
every ordered pair of blocks (effect, cause) — the cause's *new* pose in the effect's frame
(Table 4.2: other_x, other_y and the relative orientation, modulo a half turn for a box),
the cause's step into it in that frame and the signed outline distance
(``features.signed_distance``, §4.3.1) — has a gate and a forward AITM of its own
(``object_pairs.ObjectPairs``, the gating model's pair learners), which predict the
effect's change [dx, dy, dyaw] in its own frame (eq. 4.4: the reference features' part of
d). The Abstract Collections keep the states with the actuator.

Learning attributes a block's change to the nearest cause after its move (the actuator or
another block, by outline distance, ``object_pairs.nearest_cause``): the actuator's state
of the block is learned only when the actuator is the cause or nothing changed. Prediction
chains: the blocks the actuator is predicted to move become causes for the blocks it left
in place, whose pairs answer (nearest cause first); blocks moved in turn become causes too,
until nothing more moves. With ``interaction.mirror`` the pair AITMs fold their inputs as
the gating model's pairs do (``object_pairs.pair_mirror``). ``blocking`` tells the model
where another block blocks a block (``interaction.blocked_forward``: the ACs' blocked
forward AITMs).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from . import object_pairs
from .aitm import AITM
from .distance_gate import DistanceGate
from .features import CLOSING, DISTANCE, REL_VX, REL_VY, REL_X, REL_Y, relative_features
from .frame_mirror import local_change_mirror
from .overlap import pose_of
from .state import ObjectState, WorldState, wrap_angle

# The pair AITMs' inputs: closing speed, the cause's position and step in the effect's
# frame (relative features, Table 4.4), then ``pair_input``'s relative yaw and turn; their
# metric weights: closing and step per frame x 20 and x 40 as the gating predictors'
# (``gating.predictor_scale``), positions and angles 1 (metres, radians).
PAIR_FEATURES = (CLOSING, REL_X, REL_Y, REL_VX, REL_VY)
PAIR_SCALE = (20.0, 1.0, 1.0, 40.0, 40.0, 1.0, 1.0)
N_PAIR_INPUTS = len(PAIR_FEATURES) + object_pairs.PAIR_EXTRA_INPUTS
# Neighbours within the pairs' range plus one frame's move (m), as the gating model's.
NEIGHBOUR_MARGIN = 0.06


class InteractionPairs:
    """The block-block pairs of one interaction model. ``new_forward()`` creates a pair's
    forward AITM (``N_PAIR_INPUTS`` inputs weighted by ``PAIR_SCALE``, 3 outputs);
    ``mirror``: ``interaction.mirror``'s axes; ``frame_period``: the model's (s), a callable
    since the model learns it from the stream."""

    def __init__(self, actuator: str, new_forward: Callable[[], AITM], mirror: str,
                 frame_period: Callable[[], float]):
        self.actuator = actuator
        self._frame_period = frame_period
        self._columns = np.array(PAIR_FEATURES, dtype=np.intp)
        folds = local_change_mirror(PAIR_FEATURES, (REL_X, REL_Y), (REL_VX, REL_VY), mirror)
        # no blocked predictors: the ACs keep the actuator's pushes of a blocked block
        self.learners = object_pairs.ObjectPairs(
            DistanceGate, new_forward, lambda f: float(f[DISTANCE]), None,
            object_pairs.pair_mirror(folds))
        self.neighbours = object_pairs.Neighbours(actuator, NEIGHBOUR_MARGIN)

    def blocking(self, obj: ObjectState, world: WorldState):
        """``object_pairs.blocking`` of ``obj`` by the blocks within range of it in
        ``world``, or None where none is (free)."""
        near = [name for name in self.neighbours.of(world).get(obj.name, ())
                if object_pairs.within_range(obj, world.get(name))]
        block = object_pairs.blocking(obj, world, near)
        return None if block[0] >= 1.0 else block

    def _step(self, obj: ObjectState) -> tuple[float, float]:
        """The velocity a state carries as a per-frame displacement."""
        period = self._frame_period()
        return (obj.vx * period, obj.vy * period)

    def situation(self, effect: ObjectState, cause: ObjectState,
                  cause_before: ObjectState) -> tuple[np.ndarray, np.ndarray]:
        """(relative features, pair AITM input) of ``cause`` (its new state, its step from
        ``cause_before``) in the frame of ``effect`` (its old state)."""
        step = (cause.x - cause_before.x, cause.y - cause_before.y)
        features = relative_features(effect, cause, other_velocity=step,
                                     ref_velocity=self._step(effect), signed=True)
        inputs = object_pairs.pair_input(features.take(self._columns), effect, cause,
                            wrap_angle(cause.yaw - cause_before.yaw))
        return features, inputs

    def learn(self, world: WorldState, next_world: WorldState, name: str, changed: bool,
              change: np.ndarray) -> bool:
        """Teach the pairs of block ``name`` (``changed`` by ``change`` in its old frame, or
        not) from the transition ``world`` -> ``next_world``; True when the actuator is
        the cause (or nothing changed), so that the block's state with the actuator is
        learned too."""
        old = world.get(name)
        found = {}
        for other in self.neighbours.of(next_world).get(name, ()):
            cause = next_world.get(other)
            if other in world and object_pairs.within_range(old, cause):
                found[other] = (cause, *self.situation(old, cause, world.get(other)))
        blamed = None
        if changed and found:
            actuator = relative_features(old, next_world.get(self.actuator))
            blamed = object_pairs.nearest_cause(actuator,
                                                {k: v[1] for k, v in found.items()})
        for other, (cause, features, inputs) in found.items():
            self.learners.learn((old.id, cause.id), (name, other), features, inputs, changed,
                                blamed == other, change)
        return blamed is None

    def moved(self, world: WorldState, predicted: list[ObjectState]) -> set[str]:
        """The names of the objects other than the actuator whose pose in ``predicted``
        differs from their pose in ``world``."""
        return {obj.name for old, obj in zip(world.objects, predicted, strict=True)
                if obj.name != self.actuator and pose_of(obj) != pose_of(old)}

    def chain(self, world: WorldState, predicted: list[ObjectState],
              move: Callable[[ObjectState, np.ndarray], ObjectState]) -> list[ObjectState]:
        """``predicted`` (the objects of ``world`` after the actuator's predicted push) with
        the blocks left in place moved by the blocks predicted to move, in turn; ``move``:
        an object after a change in its frame."""
        before = {obj.name: obj for obj in world.objects}
        objects = {obj.name: obj for obj in predicted}
        movers = self.moved(world, predicted)
        near = self.neighbours.of(world)
        while True:
            pushed = {}
            for name, obj in objects.items():
                if name in movers or name == self.actuator or obj.is_static:
                    continue
                causes = [objects[c] for c in near.get(name, ()) if c in movers]
                change = self._pushed(before[name], causes, before)
                if change is not None:
                    pushed[name] = move(before[name], change)
            if not pushed:
                return list(objects.values())
            objects.update(pushed)
            movers.update(pushed)

    def _pushed(self, effect: ObjectState, causes: list[ObjectState],
                before: dict[str, ObjectState]) -> np.ndarray | None:
        """The change of ``effect`` its nearest cause that answers predicts, or None."""
        found = [(cause, *self.situation(effect, cause, before[cause.name]))
                 for cause in causes if object_pairs.within_range(effect, cause)]
        for cause, features, inputs in sorted(found, key=lambda f: float(f[1][DISTANCE])):
            change = self.learners.predict((effect.id, cause.id), features, inputs)
            if change is not None:
                return change
        return None
