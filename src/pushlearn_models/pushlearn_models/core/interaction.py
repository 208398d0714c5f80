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

Update (Alg. 4.1): for every pair of the new world, the episode (old state, action, new
state) trains the AC of its changed-feature set, the AIM and the ACS. Prediction (§3.2.2):
ACS -> AC forward model -> predicted changes added to the state -> finalisation.
Move-to-target (§4.2.3): AIM preconditions in the object frame -> ``move_to_target``.

The ``thesis`` preset runs the reference implementation's choices: the full 10-vector
[Table 4.2 features, local action] unscaled for the ACs and the ACS, the ACs answering with
their nearest node (reference ``aCTestMode = WINNER``), observed poses rounded to 3 decimals
(§5.1.2). The ``default`` preset changes the representation (``InteractionDesign``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .aim import AIM
from .aitm import AITM
from .config import ModelConfig, preset
from .features import closest_distance
from .interaction_state import (
    FEATURE_NAMES,
    N_FEATURES,
    OTHER_POSITION,
    REFERENCE_POSE_FEATURES,
    Episode,
    InteractionState,
    changed_features,
    finalize,
    interaction_states,
)
from .model import register
from .move_to_target import plan_action, target_difference
from .snapshot import load_snapshot, save_snapshot
from .state import ACTUATOR_NAME, Action, Target, WorldState, is_continuation

# Layout of the situation vector the learners see: the 8 interaction-state features, the
# action in the reference frame (m/s), then the contact features of Table 4.4.
ID_REF, ID_OTHER = 0, 1
OTHER_X, OTHER_Y = OTHER_POSITION.start, OTHER_POSITION.start + 1
ACTION_X, ACTION_Y = N_FEATURES, N_FEATURES + 1
LOCAL_ACTION = slice(ACTION_X, ACTION_Y + 1)
DISTANCE = N_FEATURES + 2
CLOSING = N_FEATURES + 3
SITUATION_NAMES = (*FEATURE_NAMES, "action_x", "action_y", "distance", "closing")
# The AIM's preconditions: interaction state and local action, as in the reference (§4.2.3).
N_PRECONDITIONS = N_FEATURES + 2
# A target counts as reached when ‖[dx, dy, dyaw]‖ is below this (§5.3.1); act() then stops.
TARGET_REACHED = 0.01
# Feature groups of the two objects of a pair (Table 4.2).
_OBJECT_GROUPS = ((2, 3, 4), (5, 6, 7))


@dataclass(frozen=True)
class InteractionDesign:
    """How the interaction model represents its inputs (the switches of ``default``).

    * ``forward_inputs`` / ``selector_inputs``: indices into the situation vector
      (``SITUATION_NAMES``) fed to the AC forward AITMs / the ACS; ``*_scale``: per-input
      metric weights (AITM ``input_scale``, empty = Euclidean).
    * ``other_inputs``: when given, an AC predicts the second object's features of S with a
      separate AITM on these inputs (local feature selection in the ACs, §3.2.1, §7.1) and
      ``forward_inputs`` serve the reference object's features only.
    * ``forward_neighbours``: nodes the AC outputs mix (None = the AITM config's);
      ``forward_lr_out``: η_out (eq. 4.12) of the AITMs on ``forward_inputs`` (None = the
      AITM config's).
    * ``object_changes``: S is closed over the features of an object (if one of its pose
      features changed, all of them count).
    * ``replay_switches``: when the AC of a pair changes from one frame to the next, the
      ACS learns the frame before the switch once more, so that both sides of a contact
      onset or loss become nodes.
    * ``nearest_alternative``: of the AIM's two alternative preconditions (Alg. 4.4) the
      one whose actuator position is nearer to the actuator is taken, instead of the AIM's
      choice by closeness to the next dimension's preconditions.
    * ``decimals``: rounding of observed poses (reference: 3, §5.1.2).
    """

    forward_inputs: tuple[int, ...] = tuple(range(N_PRECONDITIONS))
    forward_scale: tuple[float, ...] = ()
    other_inputs: tuple[int, ...] = ()
    other_scale: tuple[float, ...] = ()
    forward_neighbours: int | None = 1
    forward_lr_out: float | None = None
    selector_inputs: tuple[int, ...] = tuple(range(N_PRECONDITIONS))
    selector_scale: tuple[float, ...] = ()
    object_changes: bool = False
    replay_switches: bool = False
    nearest_alternative: bool = False
    decimals: int | None = 3

    def __post_init__(self):
        for name in ("forward_inputs", "selector_inputs", "other_inputs"):
            indices = getattr(self, name)
            if (not indices and name != "other_inputs") or \
                    not all(0 <= i < len(SITUATION_NAMES) for i in indices):
                raise ValueError(f"{name} must be non-empty indices into {SITUATION_NAMES}")
        for inputs, scale in (("forward_inputs", "forward_scale"),
                              ("selector_inputs", "selector_scale"),
                              ("other_inputs", "other_scale")):
            if getattr(self, scale) and len(getattr(self, scale)) != len(getattr(self, inputs)):
                raise ValueError(f"{scale} needs one weight per entry of {inputs}")

    @property
    def needs_contact_features(self) -> bool:
        return any(i in (DISTANCE, CLOSING)
                   for i in (*self.forward_inputs, *self.other_inputs,
                             *self.selector_inputs))


THESIS_DESIGN = InteractionDesign()

DEFAULT_DESIGN = InteractionDesign(
    # Improvement "combine both concepts" (§7.1: a gating function reduces the number of
    # ACs): S is taken per object — nothing / the actuator / the block / both moved — so
    # the ACS chooses between at most four ACs instead of ~16 feature subsets, most of
    # them slight variants of the same push (§6.1.1: a wrong AC ruins an open-loop run).
    object_changes=True,
    # Improvement "the ACS gets the information the gate has" (§6.1.1, §6.1.2): distance
    # and closing speed (per frame, like a distance) decide contact; the actuator position
    # in the block frame (weight 0.3 relative to them) and the action (0.02: 0.5 m/s ->
    # 0.01) only refine it; the always-zero reference pose and the actuator's yaw are
    # dropped. The ids (integers, weight 1 relative) keep pairs of different objects apart,
    # like the gating model's object groups (§4.3). All weights are x10 so that the last
    # free frame before contact (gap ~0.003 m) lies farther than the AITM's eps_max from
    # the first contact frame: within eps_max a classifier overwrites the winner's label
    # (eq. 4.15) and the two would keep relabelling one node.
    selector_inputs=(ID_REF, ID_OTHER, OTHER_X, OTHER_Y, DISTANCE, CLOSING, ACTION_X,
                     ACTION_Y),
    selector_scale=(10.0, 10.0, 3.0, 3.0, 10.0, 10.0, 0.2, 0.2),
    # Improvement "local feature selection in the ACs" (§3.2.1, §7.1) with feature scaling
    # (§6.1): the block's change is learned from the contact geometry — the actuator's
    # position in the block frame (weight 3) and the push direction in that frame (the
    # action, m/s) — and the actuator's own change from the local action alone (weight 10),
    # like the gating model's actuator model (§4.3). With the linear maps of the default
    # AITM the latter is learned exactly (d = A · action · dt).
    forward_inputs=(ID_REF, ID_OTHER, OTHER_X, OTHER_Y, ACTION_X, ACTION_Y),
    forward_scale=(1.0, 1.0, 3.0, 3.0, 1.0, 1.0),
    other_inputs=(ID_REF, ID_OTHER, ACTION_X, ACTION_Y),
    other_scale=(1.0, 1.0, 10.0, 10.0),
    # Improvement "output interpolation over more neighbours" (§6.3): the AC outputs mix
    # the 4 nearest nodes (eq. 4.9/4.10) instead of the nearest only (push task, 3 folds,
    # after 30 runs: 4 nodes 0.020 m / 0.057 rad, 2 nodes 0.021 m / 0.065 rad).
    forward_neighbours=4,
    # Improvement "nodes that actually learn" (§6.3): the winner's output follows the
    # samples it wins (η_out = 0.1, eq. 4.12). With η_out = 0 a node keeps the change of
    # the first sample that created it — at contact onset 0.0046 m instead of the 0.0050 m
    # of the steady push that follows, which no later sample corrects because its error
    # stays below ε_ITM (eq. 4.13): 0.025 m after one centre push. The actuator's part
    # keeps η_out = 0: its linear map alone is exact there.
    forward_lr_out=0.1,
    # Improvement "a selector that generalises" (§6.1.3, §6.3: the classifier inserts only
    # on errors, so after the first contact sample its boundary lies midway between that
    # node and the last free-motion node, tens of frames too early): the sample before a
    # change of AC is learned again and, now misclassified, becomes a node; the boundary
    # then lies between two consecutive frames.
    replay_switches=True,
    # Improvement of the alternative choice (§6.2, problem 2): the AIM picks the
    # alternative that suits the next biggest difference, which flips as the block moves;
    # the actuator then circles the 0.5 m block from one alternative to the other and
    # back (~250 frames each way) for a few frames of pushing. Taking the nearer one
    # avoids the detour.
    nearest_alternative=True,
    # Full precision: rounding a 0.005 m change to 0.001 m is a 10 % error per frame.
    decimals=None,
)


def design_for(config: ModelConfig) -> InteractionDesign:
    """The representation of a config tree: the thesis's for the ``thesis`` preset, the
    improved one otherwise."""
    return THESIS_DESIGN if config.name == "thesis" else DEFAULT_DESIGN


class AbstractCollection:
    """The episodes whose changed-feature set is ``features`` and their local forward model
    (§3.2.1): one AITM per part of ``features`` with its own inputs (``parts``: (features,
    input indices, AITM)). An AC of the empty set predicts no change."""

    def __init__(self, identifier: int, features: tuple[int, ...],
                 parts: list[tuple[tuple[int, ...], tuple[int, ...], AITM]]):
        self.id = identifier
        self.features = features
        self.parts = parts
        self.n_episodes = 0

    @property
    def name(self) -> str:
        return "ac[" + ",".join(FEATURE_NAMES[i] for i in self.features) + "]"

    def learn(self, situation: np.ndarray, difference: np.ndarray) -> None:
        self.n_episodes += 1
        for features, inputs, forward in self.parts:
            forward.learn_one(situation[list(inputs)], difference[list(features)])

    def predict(self, situation: np.ndarray) -> np.ndarray:
        """The predicted difference vector d (zero outside ``features``)."""
        change = np.zeros(N_FEATURES)
        for features, inputs, forward in self.parts:
            change[list(features)] = forward.predict_one(situation[list(inputs)])
        return change

    def n_nodes(self) -> int:
        return sum(forward.n_nodes for _, _, forward in self.parts)


@register("interaction")
class InteractionModel:
    """Interaction-state model with the PushModel interface (``core.model.PushModel``)."""

    kind = "interaction"

    def __init__(self, config: ModelConfig | None = None, actuator: str = ACTUATOR_NAME,
                 seed: int = 0, frame_period: float = 0.01):
        self.config = preset("default") if config is None else config
        if not isinstance(self.config, ModelConfig):
            raise TypeError(f"config must be a ModelConfig, got {type(self.config).__name__}")
        if not (math.isfinite(frame_period) and frame_period > 0):
            raise ValueError(f"frame_period must be a positive number, got {frame_period!r}")
        self.design = design_for(self.config)
        self._needs_contact = self.design.needs_contact_features
        self._selector_inputs = np.array(self.design.selector_inputs)
        self.actuator = actuator
        self.seed = int(seed)
        self.frame_period = float(frame_period)
        self._rng = np.random.default_rng(self.seed)
        self._collections: list[AbstractCollection] = []
        self._by_features: dict[tuple[int, ...], AbstractCollection] = {}
        self._selector = AITM(len(self.design.selector_inputs), 1, mode="classification",
                              config=self._aitm_config(self.design.selector_scale))
        self._inverse = AIM(N_FEATURES, self.config.aim, n_preconditions=N_PRECONDITIONS)
        # Per pair: the selector input and AC of the last learned frame (replay_switches).
        self._last_selection: dict[tuple[str, str], tuple[np.ndarray, int, int]] = {}

    def _aitm_config(self, scale, neighbours: int | None = None, lr_out: float | None = None):
        aitm = self.config.aitm
        return dataclasses.replace(
            aitm, input_scale=tuple(scale),
            neighbours=aitm.neighbours if neighbours is None else neighbours,
            lr_out=aitm.lr_out if lr_out is None else lr_out)

    # -- situations -----------------------------------------------------------------------

    def _situation(self, state: InteractionState, world: WorldState,
                   velocity: tuple[float, float]) -> np.ndarray:
        """[interaction state, action in the reference frame, distance, closing]; the contact
        features (§4.3.1, eq. 4.6) only where the design uses them. Closing is per frame
        and uses the action as the velocity of the actuator; another second object counts
        as resting (the velocities of predicted states are not predicted)."""
        situation = np.zeros(len(SITUATION_NAMES))
        situation[:N_FEATURES] = state.features
        situation[LOCAL_ACTION] = state.to_local(*velocity)
        if self._needs_contact:
            distance, (nx, ny) = closest_distance(world.get(state.reference),
                                                  world.get(state.other))
            situation[DISTANCE] = distance
            if state.other == self.actuator:
                situation[CLOSING] = (nx * velocity[0] + ny * velocity[1]) * self.frame_period
        return situation

    def _rounded(self, world: WorldState) -> WorldState:
        decimals = self.design.decimals
        if decimals is None:
            return world
        return world.with_objects(o.moved(round(o.x, decimals), round(o.y, decimals),
                                          round(o.yaw, decimals)) for o in world.objects)

    def _changed_set(self, difference: np.ndarray) -> tuple[int, ...]:
        changed = changed_features(difference, self.config.interaction.noise_threshold)
        if not self.design.object_changes:
            return changed
        return tuple(i for group in _OBJECT_GROUPS if any(f in changed for f in group)
                     for i in group)

    def _collection(self, features: tuple[int, ...]) -> AbstractCollection:
        """The AC responsible for ``features``, created when first seen (Alg. 4.1, l. 5-7)."""
        collection = self._by_features.get(features)
        if collection is None:
            collection = AbstractCollection(len(self._collections), features,
                                            self._forward_parts(features))
            self._collections.append(collection)
            self._by_features[features] = collection
        return collection

    def _forward_parts(self, features: tuple[int, ...]):
        """The forward AITMs of a new AC: one over all of S, or (``other_inputs``) one for
        the reference object's and one for the second object's features of S."""
        design = self.design
        groups = [(features, design.forward_inputs, design.forward_scale,
                   design.forward_lr_out)]
        if design.other_inputs:
            reference = tuple(i for i in features if i in REFERENCE_POSE_FEATURES)
            other = tuple(i for i in features if i not in REFERENCE_POSE_FEATURES)
            groups = [(reference, design.forward_inputs, design.forward_scale,
                       design.forward_lr_out),
                      (other, design.other_inputs, design.other_scale, None)]
        return [(part, inputs, AITM(len(inputs), len(part),
                                    config=self._aitm_config(scale, design.forward_neighbours,
                                                             lr_out)))
                for part, inputs, scale, lr_out in groups if part]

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
        world, next_world = self._rounded(world), self._rounded(next_world)
        post_states = interaction_states(next_world, self.actuator)
        for key, pre in interaction_states(world, self.actuator).items():
            post = post_states.get(key)
            if post is None:
                continue
            episode = Episode.observe(pre, action.vector, post)
            collection = self._collection(self._changed_set(episode.difference))
            situation = self._situation(pre, world, action.vector)
            collection.learn(situation, episode.difference)
            self._inverse.learn_one(situation[:N_PRECONDITIONS], episode.difference)
            if collection.n_episodes >= self.config.interaction.min_episodes:
                self._learn_selection(key, situation[self._selector_inputs],
                                      collection.id, world.frame)

    def _learn_selection(self, key, inputs: np.ndarray, label: int, frame: int) -> None:
        """Train the ACS (Alg. 4.1, l. 11); with ``replay_switches`` the previous frame of
        the pair is learned once more when the responsible AC has just changed."""
        self._selector.learn_one(inputs, label)
        if not self.design.replay_switches:
            return
        last = self._last_selection.get(key)
        if last is not None and last[1] != label and last[2] == frame - 1:
            self._selector.learn_one(last[0], last[1])
        self._last_selection[key] = (inputs, label, frame)

    # -- prediction (§3.2.2, Fig. 3.3) ----------------------------------------------------

    def _select(self, situation: np.ndarray) -> AbstractCollection | None:
        if self._selector.n_nodes == 0:
            return None
        return self._collections[self._selector.predict_one(
            situation[self._selector_inputs])]

    def predict(self, world: WorldState, action: Action) -> WorldState:
        predicted = {}
        for key, state in interaction_states(world, self.actuator).items():
            situation = self._situation(state, world, action.vector)
            collection = self._select(situation)
            if collection is None:
                predicted[key] = state
            else:
                change = collection.predict(situation)
                predicted[key] = state.with_features(state.features + change)
        result = finalize(world, predicted, self.actuator)
        return WorldState(frame=world.frame + 1, objects=result.objects, run=world.run,
                          time=world.time + self.frame_period)

    # -- acting (§3.2.3, §4.2.3) ----------------------------------------------------------

    def act(self, world: WorldState, target: Target) -> Action:
        speed = self.config.move_to_target.push_speed
        actuator = world.get(self.actuator)
        obj = world.get(target.object)
        if target.object == self.actuator:
            dx, dy = target.x - actuator.x, target.y - actuator.y
            norm = math.hypot(dx, dy)
            return Action(0.0, 0.0) if norm < TARGET_REACHED else \
                Action(speed * dx / norm, speed * dy / norm)
        local = target_difference(obj, target)
        if float(np.linalg.norm(local)) < TARGET_REACHED:
            return Action(0.0, 0.0)
        # §4.2.3: the target interaction state only fixes the reference object's features.
        difference = np.zeros(N_FEATURES)
        difference[list(REFERENCE_POSE_FEATURES)] = local
        state = InteractionState.from_objects(obj, actuator)
        current = self._situation(state, world, (actuator.vx, actuator.vy))
        chosen = self._inverse.query(difference, current=current[:N_PRECONDITIONS])
        preconditions = None
        if chosen is not None:
            values = chosen.values
            if self.design.nearest_alternative:
                values = min(chosen.alternatives, key=lambda v: float(np.linalg.norm(
                    v[OTHER_POSITION] - current[OTHER_POSITION])))
            preconditions = (values[OTHER_POSITION], values[LOCAL_ACTION])

        return plan_action(obj, actuator, preconditions, self.config.move_to_target,
                           rng=self._rng)

    def reset_episode(self) -> None:
        self._inverse.reset_query()

    # -- introspection and snapshots ------------------------------------------------------

    def node_counts(self) -> dict[str, int]:
        counts = {"selector": self._selector.n_nodes}
        for collection in self._collections:
            if collection.parts:
                counts[collection.name] = collection.n_nodes()
        return counts

    def collections(self) -> list[tuple[tuple[int, ...], int]]:
        """(changed-feature set, number of episodes) of every AC, in creation order."""
        return [(c.features, c.n_episodes) for c in self._collections]

    def state_dict(self) -> dict:
        return {
            "config": self.config.to_dict(),
            "actuator": self.actuator,
            "seed": self.seed,
            "frame_period": self.frame_period,
            "rng": self._rng.bit_generator.state,
            "selector": self._selector.state_dict(),
            "inverse": self._inverse.state_dict(),
            "last_selection": [
                {"pair": list(key), "inputs": inputs.copy(), "label": label, "frame": frame}
                for key, (inputs, label, frame) in sorted(self._last_selection.items())],
            "collections": [
                {"features": list(c.features), "episodes": c.n_episodes,
                 "parts": [{"features": list(f), "inputs": list(i), "forward": a.state_dict()}
                           for f, i, a in c.parts]}
                for c in self._collections
            ],
        }

    @classmethod
    def from_state_dict(cls, state: dict) -> InteractionModel:
        try:
            model = cls(config=ModelConfig.from_dict(state["config"]),
                        actuator=str(state["actuator"]), seed=int(state["seed"]),
                        frame_period=float(state["frame_period"]))
            model._rng.bit_generator.state = state["rng"]
            model._selector = AITM.from_state_dict(state["selector"])
            model._inverse = AIM.from_state_dict(state["inverse"], model.config.aim)
            for entry in state["collections"]:
                features = tuple(int(i) for i in entry["features"])
                if not all(0 <= i < N_FEATURES for i in features) or \
                        features in model._by_features:
                    raise ValueError(f"bad changed-feature set {features}")
                parts = [(tuple(int(i) for i in part["features"]),
                          tuple(int(i) for i in part["inputs"]),
                          AITM.from_state_dict(part["forward"])) for part in entry["parts"]]
                collection = AbstractCollection(len(model._collections), features, parts)
                collection.n_episodes = int(entry["episodes"])
                model._collections.append(collection)
                model._by_features[features] = collection
            for entry in state["last_selection"]:
                reference, other = (str(name) for name in entry["pair"])
                model._last_selection[(reference, other)] = (
                    np.asarray(entry["inputs"], dtype=float), int(entry["label"]),
                    int(entry["frame"]))
        except (KeyError, TypeError, ValueError) as err:
            raise ValueError(f"invalid interaction model state: {err}") from err
        return model

    def save(self, path) -> None:
        save_snapshot(path, self.kind, self.state_dict())

    @classmethod
    def load(cls, path) -> InteractionModel:
        return cls.from_state_dict(load_snapshot(path, cls.kind))
