"""The interaction-state model, thesis §3.2 and §4.2 (Alg. 4.1, Fig. 3.2-3.4).

Parts:

* pairwise interaction states and episodes (``interaction_state``: Table 4.2, eqs. 4.1-4.5);
* one Abstract Collection (AC) per changed-feature set S (eq. 3.2), each with a forward AITM
  from [interaction state, local action] to the change of the features in S (§3.2.1);
* the Abstract Collection Selector (ACS): an AITM classifier from the same situation to the
  responsible AC (§3.2.2);
* one global Averaging Inverse Model trained on all episodes (§4.2.3: local inverse models
  see only part of a feature's preconditions);
* finalisation of the predicted interaction states back to object states (§4.2.1).
* with ``interaction.object_pairs`` (the open problem of §3.3.3 / §6.1.4): the states of
  two blocks learned by pair learners of their own, a block's change attributed to its
  nearest cause, prediction chained actuator -> block -> block (``core.interaction_pairs``);
  with ``blocked_forward`` each AC learns a blocked block's episodes apart.

Update (Alg. 4.1): for every pair of the new world, the episode (old state, action, new
state) trains the AC of its changed-feature set, the AIM and the ACS. Prediction (§3.2.2):
ACS -> AC forward model -> predicted changes added to the state -> finalisation.
Move-to-target (§4.2.3): AIM preconditions in the object frame -> ``move_to_target``.

The ``thesis`` preset runs the reference implementation's choices: the full 10-vector
[Table 4.2 features, local action] unscaled for the ACs and the ACS, the ACs answering with
their nearest node (reference ``aCTestMode = WINNER``), observed poses rounded to 3 decimals
(§5.1.2) for learning and for planning (the relative positions of the interaction states
and the circling distance of Alg. A.1 rounded as well),
an episode's second-object orientation compared relative to the reference object
(``interaction_state.episode_difference``), a precondition without motion answered with
the zero action at the goal point (``zero_push_stops``). The
``default`` preset changes the representation (its ``interaction`` section,
``config.default_config``, names the idea behind every value).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from .aim import AIM
from .aitm import AITM
from .config import InteractionConfig
from .distance_gate import DistanceGate
from .features import apply_local_change, closest_distance, local_change
from .frame_mirror import FrameMirror, axis_mirror, folded
from .interaction_pairs import N_PAIR_INPUTS, PAIR_SCALE, InteractionPairs
from .interaction_state import (
    FEATURE_NAMES,
    N_FEATURES,
    OTHER_POSITION,
    OTHER_YAW,
    REF_POSITION,
    REF_YAW,
    REFERENCE_POSE_FEATURES,
    Episode,
    InteractionState,
    changed_features,
    finalize,
    interaction_states,
)
from .model import PushModelBase
from .move_to_target import (
    plan_action,
    target_side,
)
from .object_pairs import BLOCKING_RANGE
from .overlap import separate
from .sample_memory import SampleMemory, learner_from_state
from .state import Action, Target, WorldState, is_continuation

# Layout of the situation vector the learners see: the 8 interaction-state features, the
# action in the reference frame (m/s), the contact features of Table 4.4, then the gap the
# action leaves after one frame.
ID_REF, ID_OTHER = 0, 1
OTHER_X, OTHER_Y = OTHER_POSITION.start, OTHER_POSITION.start + 1
ACTION_X, ACTION_Y = N_FEATURES, N_FEATURES + 1
LOCAL_ACTION = slice(ACTION_X, ACTION_Y + 1)
DISTANCE = N_FEATURES + 2
CLOSING = N_FEATURES + 3
GAP = N_FEATURES + 4
SITUATION_NAMES = (*FEATURE_NAMES, "action_x", "action_y", "distance", "closing", "gap")
# The AIM's preconditions: interaction state and local action, as in the reference (§4.2.3).
N_PRECONDITIONS = N_FEATURES + 2
# Feature groups of the two objects of a pair (Table 4.2).
_OBJECT_GROUPS = ((2, 3, 4), (5, 6, 7))
REF_X, REF_Y = REF_POSITION.start, REF_POSITION.start + 1
# With ``blocked_forward``: what ``object_pairs.blocking`` appends to the situation of a
# blocked block (free, bx, by), and its metric weights in the blocked forward AITMs (metres,
# as the gating model's blocked predictors weigh it).
BLOCK_FREE, BLOCK_X, BLOCK_Y = range(len(SITUATION_NAMES), len(SITUATION_NAMES) + 3)
BLOCKING_SCALE = (1.0, 1.0, 1.0)


# Per axis of the reference frame: the situation features a reflection about it changes in
# sign, the features of d it changes, and the inputs that may decide it, in this order.
_REFLECTIONS = {
    "x": ((REF_Y, REF_YAW, OTHER_Y, OTHER_YAW, ACTION_Y, BLOCK_Y),
          (REF_Y, REF_YAW, OTHER_Y, OTHER_YAW), (OTHER_Y, ACTION_Y)),
    "y": ((REF_X, REF_YAW, OTHER_X, OTHER_YAW, ACTION_X, BLOCK_X),
          (REF_X, REF_YAW, OTHER_X, OTHER_YAW), (OTHER_X, ACTION_X)),
}


def situation_mirror(axes: str, inputs: Sequence[int],
                     outputs: Sequence[int] = ()) -> FrameMirror | None:
    """The mirror of a learner from the situation features ``inputs`` to the features
    ``outputs`` of d about the reference object's x axis ("x", y -> -y) and / or its y axis
    ("y", x -> -x) (``interaction.mirror``, ``core.frame_mirror``).

    Every pair has a block as its reference object (the actuator is never one,
    ``interaction_state.interaction_states``, §4.2.1), and a box with uniform friction is
    symmetric about both its axes, so the mirrored pair is the same block with its second
    object (actuator or block) at the mirrored pose. Change sign: the coordinates along the
    mirrored axis (ref, other, action), both orientations (a reflection turns the other way)
    and, in d (eqs. 4.4, 4.5), the same features' changes (ref_x, ref_y, ref_yaw are 0 in
    every state a learner sees; their changes are the block's own motion). Unchanged: the
    ids, the distance, the gap (distances) and the closing speed (a scalar product of two
    vectors mirrored together). The mirror of a second block's relative orientation θ about
    the y axis is π - θ; it is taken as -θ, the same pose (a half turn maps a box to
    itself), and a change of it mirrors to minus the change either way. Not mirrorable:
    the actuator's relative orientation, minus the block's world yaw (the actuator's own
    stays 0), which a reflection about the block's axes leaves as it is; the config refuses
    it among the inputs of a mirrored model (its change, 0 or -d(ref_yaw), does mirror).

    Each reflection is decided by an input the learner sees — the second object's position,
    else the action (the actuator's own motion and the ACS do not see the position) — so
    that inputs the learner cannot tell apart fold alike; without either it learns the
    real frame."""
    flips = {}
    for axis, (flipped_inputs, flipped_outputs, keys) in _REFLECTIONS.items():
        key = next((k for k in keys if k in inputs), None)
        if axis in axes and key is not None:
            flips[axis] = (inputs.index(key), [inputs.index(i) for i in flipped_inputs
                                               if i in inputs],
                           [outputs.index(o) for o in flipped_outputs if o in outputs])
    return axis_mirror(axes, len(inputs), max(len(outputs), 1), flips)


def _needs_contact_features(settings: InteractionConfig) -> bool:
    """Whether any learner's inputs include distance, closing or gap (computed only then)."""
    return any(i in (DISTANCE, CLOSING, GAP)
               for i in (*settings.forward_inputs, *settings.other_inputs,
                         *settings.selector_inputs))


class AbstractCollection:
    """The episodes whose changed-feature set is ``features`` and their local forward model
    (§3.2.1): one AITM per part of ``features`` with its own inputs (``parts``: (features,
    input indices, AITM)), each folded with its ``situation_mirror`` about the ``mirror``
    axes. An AC of the empty set predicts no change. ``blocked_parts``
    (``interaction.blocked_forward``): the same for the episodes of a block that another
    block blocks, on the situation with ``object_pairs.blocking`` appended (``BLOCK_FREE``
    ...); they answer for a blocked block once they learned one."""

    def __init__(self, identifier: int, features: tuple[int, ...],
                 parts: list[tuple[tuple[int, ...], tuple[int, ...], AITM]], mirror: str,
                 blocked_parts: list | None = None):
        self.id = identifier
        self.features = features
        self.parts = parts
        self.blocked_parts = blocked_parts

        def indexed(parts):
            # the indices as arrays, built once (a list index is converted on every call)
            return [(np.array(f, dtype=np.intp), np.array(i, dtype=np.intp), forward,
                     situation_mirror(mirror, i, f)) for f, i, forward in parts]

        self._indices = indexed(parts)
        self._blocked = None if blocked_parts is None else indexed(blocked_parts)
        self.n_episodes = 0
        self.n_blocked = 0

    def _learners(self, situation: np.ndarray, block, learning: bool):
        """The parts that answer for ``situation`` and its view: the blocked parts with
        ``block`` appended where it is given (and, predicting, where they learned)."""
        if block is None or self._blocked is None or not (learning or self.n_blocked):
            return self._indices, situation
        return self._blocked, np.append(situation, block)

    @property
    def name(self) -> str:
        return "ac[" + ",".join(FEATURE_NAMES[i] for i in self.features) + "]"

    def learn(self, situation: np.ndarray, difference: np.ndarray, block=None) -> None:
        """One episode; ``block``: ``object_pairs.blocking`` where another block blocks the
        reference block (None: free)."""
        self.n_episodes += 1
        parts, situation = self._learners(situation, block, learning=True)
        self.n_blocked += parts is self._blocked
        for features, inputs, forward, mirror in parts:
            part_inputs, signs = folded(mirror, situation.take(inputs))
            forward.learn_one(part_inputs, difference.take(features) * signs)

    def predict(self, situation: np.ndarray, block=None) -> np.ndarray:
        """The predicted difference vector d (zero outside ``features``)."""
        change = np.zeros(N_FEATURES)
        parts, situation = self._learners(situation, block, learning=False)
        for features, inputs, forward, mirror in parts:
            part_inputs, signs = folded(mirror, situation.take(inputs))
            change[features] = forward.predict_one(part_inputs) * signs
        return change

    def n_nodes(self) -> int:
        return sum(forward.n_nodes for _, _, forward in (*self.parts,
                                                          *(self.blocked_parts or ())))


class InteractionModel(PushModelBase):
    """Interaction-state model with the PushModel interface (``core.model.PushModel``)."""

    kind = "interaction"

    def _new_learners(self) -> None:
        self.settings = self.config.interaction
        self._needs_contact = _needs_contact_features(self.settings)
        self._selector_inputs = np.array(self.settings.selector_inputs, dtype=np.intp)
        self._collections: list[AbstractCollection] = []
        self._by_features: dict[tuple[int, ...], AbstractCollection] = {}
        self._selector = AITM(len(self.settings.selector_inputs), 1, mode="classification",
                              config=self._aitm_config(self.settings.selector_scale))
        self._inverse = AIM(N_FEATURES, self._aim_config(), n_preconditions=N_PRECONDITIONS)
        self._selector_mirror = situation_mirror(self.settings.mirror,
                                                 self.settings.selector_inputs)
        # Per pair: the selector input and AC of the last learned frame (replay_switches).
        self._last_selection: dict[tuple[str, str], tuple[np.ndarray, int, int]] = {}
        # (observed world, its interaction states) of the last transition's next world: the
        # pre states of the transition that follows it
        self._last_states: tuple[WorldState, dict] | None = None
        self._pairs = InteractionPairs(
            self.actuator, lambda: AITM(N_PAIR_INPUTS, 3, config=self._aitm_config(
                PAIR_SCALE, neighbours=self.settings.forward_neighbours,
                **self._forward_rates())),
            self.settings.mirror, lambda: self.frame_period,
        ) if self.settings.object_pairs else None

    def _aim_config(self):
        """The ``aim`` section with ``interaction.aim_keep_zero_dims`` where that is set."""
        keep_zero_dims = self.config.interaction.aim_keep_zero_dims
        if keep_zero_dims is None:
            return self.config.aim
        return dataclasses.replace(self.config.aim, keep_zero_dims=keep_zero_dims)

    def _aitm_config(self, scale, learns_reference=False, **overrides):
        """The shared ``aitm`` section with this metric, ``interaction.insertion_factor``,
        ``insertion_factor_nodes``, ``insertion_threshold_max`` (with ``insertion_scope``
        "reference" only for an AITM that ``learns_reference``: of the reference object's
        features of an AC) and the given values (None = the section's)."""
        settings = self.settings
        if settings.insertion_scope is None or learns_reference:
            overrides = {"insertion_factor": settings.insertion_factor,
                         "insertion_factor_nodes": settings.insertion_factor_nodes,
                         "insertion_threshold_max": settings.insertion_threshold_max,
                         "insertion_reach": settings.insertion_reach,
                         **overrides}
        return dataclasses.replace(self.config.aitm, input_scale=tuple(scale),
                                   **{k: v for k, v in overrides.items() if v is not None})

    # -- situations -----------------------------------------------------------------------

    def _situation(self, state: InteractionState, world: WorldState,
                   velocity: tuple[float, float]) -> np.ndarray:
        """[interaction state, action in the reference frame, distance, closing, gap]; the
        contact features (§4.3.1, eq. 4.6) only where the config uses them. Closing is per
        frame and uses the action as the velocity of the actuator, relative to the velocity
        the reference object's state carries (eq. 4.6; predicted states carry one with
        ``predicted_velocity``, else the one of the state they were predicted from);
        another second object counts as resting. The gap is the distance between the
        reference object and the actuator moved by the action for one frame: the gating
        model's contact feature (§4.3: the old object state with the new actuator state),
        which decides whether the reference object moves in this frame; for another second
        object it is the distance."""
        situation = np.zeros(len(SITUATION_NAMES))
        situation[:N_FEATURES] = state.features
        situation[LOCAL_ACTION] = state.to_local(*velocity)
        if self._needs_contact:
            reference, other = world.get(state.reference), world.get(state.other)
            distance, (nx, ny) = closest_distance(reference, other)
            situation[DISTANCE] = situation[GAP] = distance
            if state.other == self.actuator:
                situation[CLOSING] = (nx * (velocity[0] - reference.vx)
                                      + ny * (velocity[1] - reference.vy)) * self.frame_period
                situation[GAP] = closest_distance(reference, other.moved(
                    other.x + velocity[0] * self.frame_period,
                    other.y + velocity[1] * self.frame_period, other.yaw))[0]
        return situation

    def _changed_set(self, difference: np.ndarray) -> tuple[int, ...]:
        changed = changed_features(difference, self.config.interaction.noise_threshold)
        if not self.settings.object_changes:
            return changed
        return tuple(i for group in _OBJECT_GROUPS if any(f in changed for f in group)
                     for i in group)

    def _collection(self, features: tuple[int, ...]) -> AbstractCollection:
        """The AC responsible for ``features``, created when first seen (Alg. 4.1, l. 5-7)."""
        collection = self._by_features.get(features)
        if collection is None:
            blocked = (self._forward_parts(features, blocked=True)
                       if self.settings.blocked_forward else None)
            collection = AbstractCollection(len(self._collections), features,
                                            self._forward_parts(features), self.settings.mirror,
                                            blocked)
            self._collections.append(collection)
            self._by_features[features] = collection
        return collection

    def _forward_parts(self, features: tuple[int, ...], blocked: bool = False):
        """The forward AITMs of a new AC: one over all of S, or (``other_inputs``) one for
        the reference object's and one for the second object's features of S; the latter
        (the actuator's own motion, from the action) learns with the ``aitm`` section's
        rates. ``blocked``: those of its blocked parts, whose reference-object AITM sees
        ``object_pairs.blocking`` as well, mixes ``interaction.blocked_neighbours`` output
        nodes (null: ``forward_neighbours``) and weighs them by their support to the power
        ``interaction.blocked_support`` (null: the ``aitm`` section's)."""
        settings = self.settings
        rates = self._forward_rates()
        forward_inputs, forward_scale = settings.forward_inputs, settings.forward_scale
        if blocked:  # None keeps forward_neighbours / the aitm section's exponent
            forward_inputs = (*forward_inputs, BLOCK_FREE, BLOCK_X, BLOCK_Y)
            forward_scale = (*forward_scale, *BLOCKING_SCALE) if forward_scale else ()
            rates = {**rates, "support_exponent": settings.blocked_support,
                     **({} if settings.blocked_neighbours is None
                        else {"neighbours": settings.blocked_neighbours})}
        groups = [(features, forward_inputs, forward_scale, rates)]
        if settings.other_inputs:
            reference = tuple(i for i in features if i in REFERENCE_POSE_FEATURES)
            other = tuple(i for i in features if i not in REFERENCE_POSE_FEATURES)
            groups = [(reference, forward_inputs, forward_scale, rates),
                      (other, settings.other_inputs, settings.other_scale, {})]
        return [(part, inputs, self._forward_learner(part, inputs, scale, overrides, blocked))
                for part, inputs, scale, overrides in groups if part]

    def _forward_learner(self, part, inputs, scale, overrides, blocked: bool):
        """The forward AITM of one part of an AC; of the reference block's features of a
        blocked part with ``interaction.blocked_memory``, the sample memory of its episodes
        in that AITM's metric (``core.sample_memory``)."""
        reference = any(i in REFERENCE_POSE_FEATURES for i in part)
        if blocked and reference and self.settings.blocked_memory is not None:
            return SampleMemory(len(inputs), len(part), neighbours=self.settings.blocked_memory,
                                input_scale=scale)
        return AITM(len(inputs), len(part), config=self._aitm_config(
            scale, reference, **{"neighbours": self.settings.forward_neighbours, **overrides}))

    def _forward_rates(self) -> dict:
        """η_out, η_A, η_in and σ of the forward AITMs (None: the ``aitm`` section's)."""
        settings = self.settings
        return {"lr_out": settings.forward_lr_out, "lr_linear": settings.forward_lr_linear,
                "lr_in": settings.forward_lr_in, "sigma": settings.forward_sigma}

    # -- learning (Alg. 4.1) --------------------------------------------------------------

    def learn(self, world: WorldState, action: Action, next_world: WorldState) -> None:
        if not is_continuation(world, next_world):
            return
        for state in (world, next_world):
            for obj in state.objects:
                if not all(math.isfinite(v) for v in (obj.x, obj.y, obj.yaw)):
                    raise ValueError(f"non-finite pose of '{obj.name}' in frame {state.frame}: "
                                     "nothing learned")
        if not all(math.isfinite(v) for v in action.vector):
            raise ValueError(f"non-finite action {action.vector}: nothing learned")
        if next_world.time > world.time:
            self.frame_period = next_world.time - world.time
        world, next_world = self._rounded_pair(world, next_world)
        last = self._last_states
        pre_states = (last[1] if last is not None and last[0] is world
                      else interaction_states(world, self.actuator, self.settings.decimals))
        post_states = interaction_states(next_world, self.actuator, self.settings.decimals)
        self._last_states = (next_world, post_states)
        for key, pre in pre_states.items():
            post = post_states.get(key)
            if post is None or not self._learns_state(key, world, next_world):
                continue
            episode = Episode.observe(pre, action.vector, post, self.settings.relative_other_yaw)
            # S does not change under the mirror (it only flips signs); the ACs and the ACS
            # fold the situation with their mirrors, the AIM plans in the real frame (§4.2.3)
            collection = self._collection(self._changed_set(episode.difference))
            situation = self._situation(pre, world, action.vector)
            collection.learn(situation, episode.difference, self._blocking(pre, world))
            self._inverse.learn_one(situation[:N_PRECONDITIONS], episode.difference)
            if collection.n_episodes >= self.config.interaction.min_episodes:
                self._learn_selection(key, self._selector_view(situation), collection.id,
                                      world.frame)

    def _learns_state(self, key: tuple[str, str], world: WorldState,
                      next_world: WorldState) -> bool:
        """Whether the ACs, the ACS and the AIM learn the pair ``key`` of this transition:
        every pair without ``object_pairs``; with them the block's state with the actuator
        where the actuator is the cause of its change or it did not change
        (``core.interaction_pairs``, whose learners take the pairs of two blocks)."""
        if self._pairs is None:
            return True
        name, other = key
        if other != self.actuator:
            return False
        change = local_change(world.get(name), next_world.get(name))
        changed = bool(np.any(np.abs(change) > self.settings.noise_threshold))
        return self._pairs.learn(world, next_world, name, changed, change)

    def _blocking(self, state: InteractionState, world: WorldState):
        """``object_pairs.blocking`` of the state's reference block with ``blocked_forward``
        where another block blocks it — its outline within ``interaction.blocked_range``
        of the block's (null: ``object_pairs.BLOCKING_RANGE``) — else None."""
        if self._pairs is None or not self.settings.blocked_forward:
            return None
        block = self._pairs.blocking(world.get(state.reference), world)
        reach = self.settings.blocked_range
        if block is None or reach is None or block[0] * BLOCKING_RANGE < reach:
            return block
        return None

    def _selector_view(self, situation: np.ndarray) -> np.ndarray:
        """The ACS's inputs, folded with its mirror (a label does not change sign)."""
        return folded(self._selector_mirror, situation.take(self._selector_inputs))[0]

    def _learn_selection(self, key, inputs: np.ndarray, label: int, frame: int) -> None:
        """Train the ACS (Alg. 4.1, l. 11); with ``replay_switches`` the previous frame of
        the pair is learned once more when the responsible AC has just changed."""
        self._selector.learn_one(inputs, label)
        if not self.settings.replay_switches:
            return
        last = self._last_selection.get(key)
        if last is not None and last[1] != label and last[2] == frame - 1:
            self._selector.learn_one(last[0], last[1])
        self._last_selection[key] = (inputs, label, frame)

    # -- prediction (§3.2.2, Fig. 3.3) ----------------------------------------------------

    def _select(self, situation: np.ndarray) -> AbstractCollection | None:
        if self._selector.n_nodes == 0:
            return None
        return self._collections[self._selector.predict_one(self._selector_view(situation))]

    def predict(self, world: WorldState, action: Action) -> WorldState:
        predicted = {}
        for key, state in interaction_states(world, self.actuator,
                                             self.settings.decimals).items():
            if self._pairs is not None and state.other != self.actuator:
                continue  # the pair learners answer for two blocks (self._pairs.chain)
            situation = self._situation(state, world, action.vector)
            collection = self._select(situation)
            if collection is None:
                predicted[key] = state
            else:
                change = collection.predict(situation, self._blocking(state, world))
                predicted[key] = state.with_features(state.features + change)
        next_world = finalize(world, predicted, self.actuator,
                              time=world.time + self.frame_period,
                              relative_other_yaw=self.settings.relative_other_yaw)
        if self.settings.predicted_velocity:
            next_world = next_world.with_objects(tuple(
                self._moved_to(old, new.x, new.y, new.yaw)
                for old, new in zip(world.objects, next_world.objects, strict=True)))
        if self._pairs is None:
            return next_world
        objects = self._pairs.chain(world, list(next_world.objects), self._moved_by)
        if self.settings.separation_share is not None:
            causes = self._pairs.moved(world, list(next_world.objects))
            separate(world, objects, causes, self._pairs.neighbours.of(world),
                     self.settings.separation_share, self._placed)
        return next_world.with_objects(tuple(objects))

    def _moved_by(self, obj, change: np.ndarray):
        """``obj`` after a predicted change [dx, dy, dyaw] in its frame."""
        return self._placed(obj, *apply_local_change(obj, change))

    def _placed(self, obj, x: float, y: float, yaw: float):
        """``obj`` at a predicted pose, with the velocity that step implies where
        ``predicted_velocity`` says so."""
        return self._moved_to(obj, x, y, yaw) if self.settings.predicted_velocity else \
            obj.moved(x, y, yaw)

    # -- acting (§3.2.3, §4.2.3) ----------------------------------------------------------

    def _act_towards(self, world: WorldState, obj, actuator, target: Target,
                     local: np.ndarray) -> Action:
        # The reference implementation plans from its observed interaction states, the poses
        # rounded to ``decimals`` (§5.1.2) as for learning.
        world, obj, actuator, local = self._as_observed(world, obj, actuator, target, local)
        # §4.2.3: the target interaction state only fixes the reference object's features.
        difference = np.zeros(N_FEATURES)
        difference[list(REFERENCE_POSE_FEATURES)] = local
        difference[REFERENCE_POSE_FEATURES[-1]] = self._yaw.follow(
            float(local[2]), target_side(obj, actuator, target))
        state = InteractionState.from_objects(obj, actuator, self.settings.decimals)
        current = self._situation(state, world, (actuator.vx, actuator.vy))
        chosen = self._inverse.query(difference, current=current[:N_PRECONDITIONS])
        preconditions = None
        if chosen is not None:
            values = chosen.values
            if self.settings.nearest_alternative:
                values = min(chosen.alternatives, key=lambda v: float(np.linalg.norm(
                    v[OTHER_POSITION] - current[OTHER_POSITION])))
            preconditions = (values[OTHER_POSITION], values[LOCAL_ACTION])

        return plan_action(obj, actuator, preconditions, self.config.move_to_target,
                           rng=self._rng, zero_push_stops=self.settings.zero_push_stops,
                           distance_decimals=self.settings.decimals)

    def _inverse_models(self):
        return (self._inverse,)

    # -- introspection and snapshots ------------------------------------------------------

    def node_counts(self) -> dict[str, int]:
        counts = {"selector": self._selector.n_nodes}
        for collection in self._collections:
            if collection.parts:
                counts[collection.name] = collection.n_nodes()
        if self._pairs is not None:
            counts.update(self._pairs.learners.node_counts())
        return counts

    def collections(self) -> list[tuple[tuple[int, ...], int]]:
        """(changed-feature set, number of episodes) of every AC, in creation order."""
        return [(c.features, c.n_episodes) for c in self._collections]

    def _learned_state(self) -> dict:
        pairs = {} if self._pairs is None else {
            "object_pairs": self._pairs.learners.state_dict()}
        return {
            **pairs,
            "selector": self._selector.state_dict(),
            "inverse": self._inverse.state_dict(),
            "last_selection": [
                {"pair": list(key), "inputs": inputs.copy(), "label": label, "frame": frame}
                for key, (inputs, label, frame) in sorted(self._last_selection.items())],
            "collections": [
                {"features": list(c.features), "episodes": c.n_episodes,
                 "parts": _parts_state(c.parts),
                 **({} if c.blocked_parts is None else {
                     "blocked_parts": _parts_state(c.blocked_parts),
                     "blocked_episodes": c.n_blocked})}
                for c in self._collections
            ],
        }

    def _restore_learned(self, state: dict) -> None:
        self._selector = AITM.from_state_dict(state["selector"])
        self._inverse = AIM.from_state_dict(state["inverse"], self._aim_config())
        for entry in state["collections"]:
            features = tuple(int(i) for i in entry["features"])
            if not all(0 <= i < N_FEATURES for i in features) or features in self._by_features:
                raise ValueError(f"bad changed-feature set {features}")
            blocked = entry.get("blocked_parts")
            collection = AbstractCollection(
                len(self._collections), features, _restored_parts(entry["parts"]),
                self.settings.mirror, None if blocked is None else _restored_parts(blocked))
            collection.n_episodes = int(entry["episodes"])
            collection.n_blocked = int(entry.get("blocked_episodes", 0))
            self._collections.append(collection)
            self._by_features[features] = collection
        if self._pairs is not None:
            self._pairs.learners.restore(state.get("object_pairs", []), DistanceGate)
        for entry in state["last_selection"]:
            reference, other = (str(name) for name in entry["pair"])
            self._last_selection[(reference, other)] = (
                np.asarray(entry["inputs"], dtype=float), int(entry["label"]),
                int(entry["frame"]))


def _parts_state(parts) -> list[dict]:
    return [{"features": list(f), "inputs": list(i), "forward": a.state_dict()}
            for f, i, a in parts]


def _restored_parts(state: list[dict]):
    """The parts ``_parts_state`` described."""
    return [(tuple(int(i) for i in part["features"]), tuple(int(i) for i in part["inputs"]),
             learner_from_state(part["forward"])) for part in state]
