"""The gating (object-state) model, thesis §3.3 and §4.3 (Alg. 4.2, Fig. 3.5–3.7).

Parts:

* an actuator forward model: AITM from the action (vx, vy) to the actuator's per-frame
  displacement (§4.3, "updateActuator");
* the gate, answering "does this object change?" from the relative interaction features of
  the object and the *new* actuator state (§3.3, §4.3): an AITM classifier (thesis) or the
  ``DistanceGate`` (default);
* per object group (object id, §4.3) a predictor — AITM from the same features to the local
  change [dx, dy, dyaw] in the object's frame — and an Averaging Inverse Model (§3.4, §4.4.1)
  trained on the same pairs.

Training pairs the OLD object state with the NEW actuator state (§4.3: prediction uses the
predicted actuator, so training uses the actuator that resulted from the action). Prediction
chains actuator → gate → predictor (§3.3.1, Fig. 3.6). Velocities in the features are
per-frame displacements (§4.3.1): the actuator's from its two states, an object's from its
velocity times the frame period or, with ``observed_velocity``, from its last two observed
poses (predicted states carry the velocity they imply, so an open-loop chain sees the same
quantities as training).

The ``thesis`` preset is Alg. 4.2 as the reference implementation runs it: observed poses,
features and changes rounded to 3 decimals, an observed object's velocity taken from its
last two observed poses (§4.3.1, ``ObservedSteps``), a predicted displacement rounded in
world coordinates before it is added, the gate and the predictor on the full 8-vector of
Table 4.4, unscaled, and its move-to-target rules. The ``default`` preset (its
``gating`` section, ``config.default_config``) learns a contact boundary instead of
memorising the gate, feeds the predictor scaled contact geometry with stronger local linear
maps, and chooses and approaches preconditions so that it does not deadlock; each value
there names the idea it implements, and ``scripts/bench/bench_models.py`` measures it.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .aim import AIM
from .aitm import AITM
from .distance_gate import DistanceGate
from .features import (
    DISTANCE,
    N_FEATURES,
    REL_VX,
    REL_VY,
    REL_X,
    REL_Y,
    apply_local_change,
    closest_distance,
    local_change,
    relative_features,
)
from .frame_mirror import folded, local_change_mirror
from .model import PushModelBase
from .move_to_target import (
    plan_action,
    target_difference,
    target_side,
)
from .object_pairs import (
    BLOCKING_INPUTS,
    BLOCKING_RANGE,
    PAIR_EXTRA_INPUTS,
    Neighbours,
    ObjectPairs,
    blocking,
    nearest_cause,
    pair_input,
    pair_mirror,
    within_range,
)
from .overlap import separate
from .sample_memory import SampleMemory
from .state import (
    Action,
    ObjectState,
    Target,
    WorldState,
    is_continuation,
    wrap_angle,
)


class ObservedSteps:
    """Object velocities as §4.3.1 estimates them, "by the finite difference of the current
    and last position": per object the displacement into the last world a learned
    transition led to, from the poses the model observed (``gating.observed_velocity``,
    the reference implementation's velocity of the objects it learns on and acts for).
    Any other world — the first of a run — has no steps: its objects count as resting."""

    def __init__(self):
        self._run_frame: tuple[int, int] | None = None
        self._steps: dict[str, tuple[float, float]] = {}

    def into(self, world: WorldState) -> dict[str, tuple[float, float]]:
        """Per object name the step into ``world`` (empty unless it is the last observed)."""
        return self._steps if (world.run, world.frame) == self._run_frame else {}

    def observe(self, world: WorldState, next_world: WorldState) -> None:
        """Remember the steps of the transition ``world`` -> ``next_world``."""
        self._steps = {o.name: (o.x - world.get(o.name).x, o.y - world.get(o.name).y)
                       for o in next_world.objects if o.name in world}
        self._run_frame = (next_world.run, next_world.frame)


class GatingModel(PushModelBase):
    """Gating model with the PushModel interface (``core.model.PushModel``)."""

    kind = "gating"

    def _new_learners(self) -> None:
        self.settings = self.config.gating
        # column indices as arrays, built once (a list index is converted on every call)
        self._gate_columns = np.array(self.settings.gate_inputs, dtype=np.intp)
        self._predictor_columns = np.array(self.settings.predictor_inputs, dtype=np.intp)
        self._distance_gate = self.settings.gate == "distance"  # tested on every frame
        self._actuator_model = AITM(2, 2, config=self.config.aitm)
        # (model, its version, action key, displacement) of the last actuator query
        self._last_step: tuple[AITM, int, tuple, tuple[float, float]] | None = None
        self._gate = self._new_gate()
        self._predictors: dict[int, AITM] = {}
        self._inverse: dict[int, AIM] = {}
        self._group_names: dict[int, str] = {}
        self._observed = ObservedSteps() if self.settings.observed_velocity else None
        self._mirror = local_change_mirror(self.settings.predictor_inputs, (REL_X, REL_Y),
                                           (REL_VX, REL_VY), self.settings.mirror)
        self._pairs = ObjectPairs(
            self._new_gate, lambda: self._new_predictor(PAIR_EXTRA_INPUTS), self._gate_input,
            self._new_blocked_predictor,
            pair_mirror(self._mirror),
        ) if self.settings.object_pairs else None
        self._neighbours = Neighbours(self.actuator, BLOCKING_RANGE + 0.01)  # + a frame's move
        # the blocked predictors' (free, bx, by): the blocker's centre mirrors with the frame
        self._blocked_mirror = None if self._mirror is None else self._mirror.extended(
            BLOCKING_INPUTS, {self._column(REL_Y): (2,), self._column(REL_X): (1,)})

    def _aitm_config(self, scale, **overrides):
        return dataclasses.replace(self.config.aitm, input_scale=tuple(scale), **overrides)

    def _new_gate(self):
        if self.settings.gate == "distance":
            return DistanceGate()
        return AITM(len(self.settings.gate_inputs), 1, mode="classification",
                    config=self._aitm_config(self.settings.gate_scale))

    # -- features -------------------------------------------------------------------------

    def _displacement(self, obj: ObjectState):
        """The velocity the state carries as a per-frame displacement (predicted states carry
        the one their predicted change implies)."""
        return (obj.vx * self.frame_period, obj.vy * self.frame_period)

    def _observed_steps(self, world: WorldState):
        """What ``_object_step`` takes for the objects of an observed ``world``: the steps
        into it (``observed_velocity``), else None (the states' velocities)."""
        return None if self._observed is None else self._observed.into(world)

    def _object_step(self, obj: ObjectState, steps) -> tuple[float, float]:
        if steps is None:
            return self._displacement(obj)
        return steps.get(obj.name, (0.0, 0.0))

    def _features(self, obj: ObjectState, actuator: ObjectState, actuator_step, obj_step):
        return relative_features(obj, actuator, other_velocity=actuator_step,
                                 ref_velocity=obj_step, decimals=self.settings.decimals)

    def _gate_input(self, features: np.ndarray):
        if self._distance_gate:
            return float(features[DISTANCE])
        return features.take(self._gate_columns)

    def _gate_says_contact(self, features: np.ndarray) -> bool:
        return self._gate.predict_one(self._gate_input(features)) == 1

    def _passes_by(self, obj: ObjectState, actuator: ObjectState, step) -> bool:
        """``gate_approach``: ``obj`` is at rest and the actuator's new state (its ``step``
        into it) does not enter its outline (``_moves_into``): where the gate says contact,
        a pass along an edge or a corner, not a push."""
        return self.settings.gate_approach is not None and self._at_rest(obj) \
            and not self._moves_into(obj, actuator, step)

    def _at_rest(self, obj: ObjectState) -> bool:
        """The state's own change per frame ([dx, dy, dyaw] from its velocities) is at most
        ε_change (``change_threshold``, §4.3): the block was not seen, or not predicted, to
        move into this frame."""
        dt = self.frame_period
        return math.sqrt((obj.vx * dt) ** 2 + (obj.vy * dt) ** 2 + (obj.wz * dt) ** 2) \
            <= self.settings.change_threshold

    def _moves_into(self, obj: ObjectState, actuator: ObjectState, step) -> bool:
        """The actuator's step enters the outline of ``obj`` taken as at rest: n · step <=
        -``gate_approach`` x |step|, n the outline's normal towards the actuator (the closing
        speed of eq. 4.6 with the block at rest). A pass along an edge or a corner (n · step
        about 0) is not a push."""
        _, (nx, ny) = closest_distance(obj, actuator)
        return nx * step[0] + ny * step[1] <= -self.settings.gate_approach * math.hypot(*step)

    # -- learning (Alg. 4.2) --------------------------------------------------------------

    def learn(self, world: WorldState, action: Action, next_world: WorldState) -> None:
        if not is_continuation(world, next_world):
            return
        if next_world.time > world.time:
            self.frame_period = next_world.time - world.time
        if self.settings.decimals is not None:
            world, next_world = self._rounded_pair(world, next_world)
        steps = self._observed_steps(world)
        old_actuator = world.get(self.actuator)
        new_actuator = next_world.get(self.actuator)
        step = (new_actuator.x - old_actuator.x, new_actuator.y - old_actuator.y)
        self._actuator_model.learn_one(action.vector, step)
        for new in next_world.objects:
            if new.name == self.actuator or new.is_static or new.name not in world:
                continue
            old = world.get(new.name)
            features = self._features(old, new_actuator, step, self._object_step(old, steps))
            change = local_change(old, new)
            if self.settings.decimals is not None:
                change = np.round(change, self.settings.decimals)
            changed = math.sqrt(change @ change) > self.settings.change_threshold
            if self._pairs is not None and not self._learn_pairs(
                    world, next_world, old, features, changed, change, steps):
                continue  # another object is the cause: the actuator's learners skip it
            self._gate.learn_one(self._gate_input(features), int(changed))
            if changed:
                self._learn_change(old, features, world, change)
                self._inverse[old.id].learn_one(features, change)
        if self._observed is not None:
            self._observed.observe(world, next_world)

    def _pair_features(self, world: WorldState, next_world: WorldState, old: ObjectState,
                       steps) -> dict[str, np.ndarray]:
        """Per other movable object within reach (``object_pairs.within_range``): the
        relative features of its new state (and its step into it) in the frame of ``old``
        (``core.object_pairs``)."""
        found = {}
        for name in self._neighbours.of(next_world).get(old.name, ()):
            other = next_world.get(name)
            if other.name not in world or not within_range(old, other):
                continue
            before = world.get(other.name)
            found[other.name] = self._pair_relative(old, other, before,
                                                    self._object_step(old, steps))
        return found

    def _pair_relative(self, obj: ObjectState, cause: ObjectState, cause_before: ObjectState,
                       obj_step) -> np.ndarray:
        """The relative features of a pair: ``cause`` (new state; its step from
        ``cause_before``) in the frame of ``obj``, with the signed outline distance (an
        overlap is contact, ``features.signed_distance``)."""
        step = (cause.x - cause_before.x, cause.y - cause_before.y)
        return relative_features(obj, cause, other_velocity=step, ref_velocity=obj_step,
                                 decimals=self.settings.decimals, signed=True)

    def _learn_pairs(self, world, next_world, old, features, changed, change, steps) -> bool:
        """Teach the object-object pairs of ``old`` (§3.3, ``core.object_pairs``); True when
        the actuator is the cause (or nothing changed), so its own learners learn too."""
        pair_features = self._pair_features(world, next_world, old, steps)
        cause = nearest_cause(features, pair_features) if changed else None
        for name, values in pair_features.items():
            other = next_world.get(name)
            inputs = pair_input(values.take(self._predictor_columns), old, other,
                                wrap_angle(other.yaw - world.get(name).yaw))
            self._pairs.learn((old.id, other.id), (old.name, name), values, inputs, changed,
                              cause == name, change)
        return cause is None

    def _new_predictor(self, extra_inputs: int = 0, sigma: float | None = None,
                       support: float | None = None,
                       threshold_max: float | None = None) -> AITM:
        """A predictor AITM on ``predictor_inputs`` and ``extra_inputs`` more (weight 1);
        ``sigma`` its σ (eq. 4.10; None = ``predictor_sigma``), ``support`` the exponent of
        its nodes' support in its output weights (``aitm.support_exponent``) and
        ``threshold_max`` its eq. 4.16 ceiling (``aitm.insertion_threshold_max``); None =
        the ``aitm`` section's."""
        overrides = {key: value for key, value in
                     (("lr_linear", self.settings.predictor_lr_linear),
                      ("lr_out", self.settings.predictor_lr_out),
                      ("lr_in", self.settings.predictor_lr_in),
                      ("sigma", sigma if sigma is not None else self.settings.predictor_sigma),
                      ("support_exponent", support),
                      ("insertion_threshold_max", threshold_max))
                     if value is not None}
        config = self._aitm_config(self._predictor_scale(extra_inputs), **overrides)
        return AITM(len(self.settings.predictor_inputs) + extra_inputs, 3, config=config)

    def _predictor_scale(self, extra_inputs: int) -> tuple[float, ...]:
        """The predictors' metric weights: ``predictor_scale`` and 1 for each of
        ``extra_inputs`` more inputs (empty: Euclidean)."""
        scale = self.settings.predictor_scale
        return (*scale, *(1.0,) * extra_inputs) if extra_inputs and scale else scale

    def _new_blocked_predictor(self) -> AITM | SampleMemory:
        """A blocked predictor on the predictor's inputs and ``blocking``'s: an AITM with
        ``blocked_sigma`` and ``blocked_support``, or with ``blocked_memory`` the memory of
        every blocked sample in the same metric (``core.sample_memory``)."""
        if self.settings.blocked_memory is None:
            return self._new_predictor(BLOCKING_INPUTS, self.settings.blocked_sigma,
                                       self.settings.blocked_support)
        return SampleMemory(len(self.settings.predictor_inputs) + BLOCKING_INPUTS, 3,
                            neighbours=self.settings.blocked_memory,
                            input_scale=self._predictor_scale(BLOCKING_INPUTS),
                            sigma=self.settings.blocked_memory_sigma)

    def _learn_change(self, old: ObjectState, features: np.ndarray, world: WorldState,
                      change: np.ndarray) -> None:
        """The actuator changed ``old``: its predictor learns the change — with object
        pairs, the object's blocked predictor where another object blocks it
        (``object_pairs.blocking``)."""
        predictor = self._predictor(old)
        selected = features.take(self._predictor_columns)
        block = self._blocking(old, world)
        if block is None:
            inputs, signs = folded(self._mirror, selected)
            predictor.learn_one(inputs, change * signs)
        else:
            inputs, signs = folded(self._blocked_mirror, np.append(selected, block))
            self._pairs.learn_blocked(old, inputs, change * signs)

    def _column(self, feature: int) -> int | None:
        """The predictor input column of a relative feature (None: not an input)."""
        inputs = self.settings.predictor_inputs
        return inputs.index(feature) if feature in inputs else None

    def _predicted_change(self, predictor: AITM, obj: ObjectState, features: np.ndarray,
                          world: WorldState) -> np.ndarray:
        """The actuator's predicted change of ``obj``: its blocked predictor's where another
        object blocks it and that predictor has learned, else ``predictor``'s."""
        selected = features.take(self._predictor_columns)
        block = self._blocking(obj, world)
        if block is not None:
            inputs, signs = folded(self._blocked_mirror, np.append(selected, block))
            change = self._pairs.predict_blocked(obj, inputs)
            if change is not None:
                return change * signs
        inputs, signs = folded(self._mirror, selected)
        return predictor.predict_one(inputs) * signs

    def _blocking(self, obj: ObjectState, world: WorldState):
        """``object_pairs.blocking`` of ``obj`` in ``world``, or None without object pairs
        or where nothing blocks it (a free object: the single-object predictor)."""
        if self._pairs is None:
            return None
        near = [name for name in self._neighbours.of(world).get(obj.name, ())
                if within_range(obj, world.get(name))]
        block = blocking(obj, world, near)
        return None if block[0] >= 1.0 else block

    def _predictor(self, obj: ObjectState) -> AITM:
        if obj.id not in self._predictors:
            self._predictors[obj.id] = self._new_predictor(
                threshold_max=self.settings.insertion_threshold_max)
            self._inverse[obj.id] = AIM(3, self.config.aim, n_preconditions=N_FEATURES)
            self._group_names[obj.id] = obj.name
        return self._predictors[obj.id]

    # -- prediction (§3.3.1, Fig. 3.6) ----------------------------------------------------

    def _actuator_step(self, action: Action) -> tuple[float, float]:
        """The actuator model's per-frame displacement for the action (§4.3). An open-loop
        run or a move-to-target search asks for the same action frame after frame: the
        answer is kept until the model changes (``AITM.version``) or is replaced."""
        model, (vx, vy) = self._actuator_model, action.vector
        # the signs as well: 0.0 == -0.0, but the sign of a zero can reach the output
        key = (vx, vy, math.copysign(1.0, vx), math.copysign(1.0, vy))
        cached = self._last_step
        if (cached is not None and cached[0] is model and cached[1] == model.version
                and cached[2] == key):
            return cached[3]
        step = model.predict_one((vx, vy))
        if self.settings.decimals is not None:
            step = np.round(step, self.settings.decimals)
        displacement = (float(step[0]), float(step[1]))
        self._last_step = (model, model.version, key, displacement)
        return displacement

    def _predict_actuator(self, actuator: ObjectState, action: Action):
        dx, dy = self._actuator_step(action)
        moved = actuator.with_motion(actuator.x + dx, actuator.y + dy, 0.0,
                                     dx / self.frame_period, dy / self.frame_period, 0.0)
        return moved, (dx, dy)

    def _predict_object(self, obj: ObjectState, actuator: ObjectState, step,
                        obj_step, world: WorldState, planning: bool = False) -> ObjectState:
        """``obj`` after the actuator's move to ``actuator`` (§3.3.1); ``planning``: for a
        candidate action of move to target, where a pass that the gate says touches the
        block counts as a push (``_passes_by`` left out: a direct approach that close is
        avoided, as without ``gate_approach``)."""
        features = self._features(obj, actuator, step, obj_step)
        predictor = self._predictors.get(obj.id)
        if predictor is None or not self._gate_says_contact(features) or (
                not planning and self._passes_by(obj, actuator, step)):
            return obj.with_motion(obj.x, obj.y, obj.yaw, 0.0, 0.0, 0.0)
        return self._moved_by(obj, self._predicted_change(predictor, obj, features, world))

    def predict(self, world: WorldState, action: Action) -> WorldState:
        actuator, step = self._predict_actuator(world.get(self.actuator), action)
        objects = []
        for obj in world.objects:
            if obj.name == self.actuator:
                objects.append(actuator)
            elif obj.is_static:
                objects.append(obj)
            else:
                objects.append(self._predict_object(obj, actuator, step,
                                                    self._displacement(obj), world))
        if self._pairs is not None:
            causes = {o.name for o, old in zip(objects, world.objects, strict=True)
                      if o.name != self.actuator and (o.x, o.y, o.yaw) != (old.x, old.y, old.yaw)}
            objects = self._predict_pushed(world, objects)
            if self.settings.separation_share is not None:
                separate(world, objects, causes, self._neighbours.of(world),
                         self.settings.separation_share, self._moved_to)
        return WorldState(frame=world.frame + 1, objects=tuple(objects), run=world.run,
                          time=world.time + self.frame_period)

    def _predict_pushed(self, world: WorldState, objects: list) -> list:
        """§3.3 with object pairs: objects left in place by the actuator, moved by an object
        predicted to move (nearest first); repeated while the chain grows."""
        before = {obj.name: obj for obj in world.objects}

        def moved(obj):
            old = before[obj.name]
            return (obj.x, obj.y, obj.yaw) != (old.x, old.y, old.yaw)

        movers = {obj.name for obj in objects if obj.name != self.actuator and moved(obj)}
        index = {obj.name: i for i, obj in enumerate(objects)}
        near = self._neighbours.of(world)
        for _ in range(len(objects)):
            pushed = {}
            for i, obj in enumerate(objects):
                if obj.name in movers or obj.name == self.actuator or obj.is_static:
                    continue
                old = before[obj.name]
                candidates = {}
                for name in near.get(obj.name, ()):
                    cause = objects[index[name]]
                    if name in movers and within_range(old, cause):
                        candidates[cause] = self._pair_relative(old, cause, before[cause.name],
                                                                self._displacement(old))
                for cause in sorted(candidates, key=lambda c: candidates[c][DISTANCE]):
                    features = candidates[cause]
                    inputs = pair_input(features.take(self._predictor_columns), old, cause,
                                        wrap_angle(cause.yaw - before[cause.name].yaw))
                    change = self._pairs.predict((old.id, cause.id), features, inputs)
                    if change is not None:
                        pushed[i] = self._moved_by(old, change)
                        break
            if not pushed:
                break
            for i, obj in pushed.items():
                objects[i] = obj
                movers.add(obj.name)
        return objects

    def _moved_by(self, obj: ObjectState, change) -> ObjectState:
        """``obj`` after a predicted local change, with the velocity the change implies."""
        return self._moved_to(obj, *apply_local_change(obj, change, self.settings.decimals))

    # -- acting (§3.3.2, §4.3.2) ----------------------------------------------------------

    def _act_towards(self, world: WorldState, obj, actuator, target: Target,
                     difference: np.ndarray) -> Action:
        _, obj, actuator, difference = self._as_observed(world, obj, actuator, target, difference)
        difference = difference.copy()
        difference[2] = self._yaw.follow(float(difference[2]),
                                         target_side(obj, actuator, target))
        steps = self._observed_steps(world)
        obj_step = self._object_step(obj, steps)
        preconditions, dimension = None, None
        if obj.id in self._inverse:
            current = self._features(obj, actuator, self._object_step(actuator, steps),
                                     obj_step)
            answer = self._inverse[obj.id].query(difference, current=current)
            if answer is not None:
                values = self._alternative(answer, current)
                preconditions = (values[[REL_X, REL_Y]], values[[REL_VX, REL_VY]])
                dimension = answer.dimension

        def contact_predicted(candidate: Action) -> bool:
            # §4.3.2: a direct move is only taken when the gate predicts no contact — or, as
            # the reference implementation also allows, when the predicted push helps
            # (otherwise a goal point on the object's outline could never be reached: every
            # approach to it touches the object).
            moved, step = self._predict_actuator(actuator, candidate)
            if not self._gate_says_contact(self._features(obj, moved, step, obj_step)):
                return False
            predicted = self._predict_object(obj, moved, step, obj_step, world, planning=True)
            after = target_difference(predicted, target)
            # the yaw on the same branch as ``difference`` (YawFollower)
            after[2] = difference[2] - wrap_angle(predicted.yaw - obj.yaw)
            if self.settings.direct_push_rule == "dimension":
                return abs(after[dimension]) >= abs(difference[dimension])
            # the reference circles only when the push is predicted to end farther away
            return float(np.linalg.norm(after)) > float(np.linalg.norm(difference))

        return plan_action(obj, actuator, preconditions, self.config.move_to_target,
                           contact_predicted=contact_predicted, rng=self._rng)

    def _alternative(self, answer, current: np.ndarray) -> np.ndarray:
        """The AIM alternative to pursue: the AIM's choice (closeness to the next
        dimension's preconditions, §4.4.1), or with ``nearest_alternative`` the one whose
        actuator position is nearest to the actuator now."""
        if not self.settings.nearest_alternative or len(answer.alternatives) == 1:
            return answer.values
        columns = [REL_X, REL_Y]
        return min(answer.alternatives,
                   key=lambda a: float(np.linalg.norm(a[columns] - current[columns])))

    def _inverse_models(self):
        return self._inverse.values()

    # -- introspection and snapshots ------------------------------------------------------

    def node_counts(self) -> dict[str, int]:
        counts = {"actuator": self._actuator_model.n_nodes, "gate": self._gate.n_nodes}
        for group, predictor in sorted(self._predictors.items()):
            counts[f"predictor:{self._group_names[group]}"] = predictor.n_nodes
        if self._pairs is not None:
            counts.update(self._pairs.node_counts())
        return counts

    def _learned_state(self) -> dict:
        pairs = {} if self._pairs is None else {
            "object_pairs": self._pairs.state_dict(),
            "blocked_predictors": self._pairs.blocked_state_dict()}
        return {
            **pairs,
            "actuator_model": self._actuator_model.state_dict(),
            "gate": self._gate.state_dict(),
            "groups": [
                {"id": group, "name": self._group_names[group],
                 "predictor": self._predictors[group].state_dict(),
                 "inverse": self._inverse[group].state_dict()}
                for group in sorted(self._predictors)
            ],
        }

    def _restore_learned(self, state: dict) -> None:
        self._actuator_model = AITM.from_state_dict(state["actuator_model"])
        gate_type = DistanceGate if self.settings.gate == "distance" else AITM
        self._gate = gate_type.from_state_dict(state["gate"])
        for group in state["groups"]:
            gid = int(group["id"])
            self._group_names[gid] = str(group["name"])
            self._predictors[gid] = AITM.from_state_dict(group["predictor"])
            self._inverse[gid] = AIM.from_state_dict(group["inverse"], self.config.aim)
        if self._pairs is not None:
            self._pairs.restore(state.get("object_pairs", []), gate_type)
            self._pairs.restore_blocked(state.get("blocked_predictors", []))
