"""Object-object pairs of the gating model: a moving object as the cause of another's change
(thesis §3.3: "objects gated per pair"; the open problem of §3.3.3 and §6.1.4).

The thesis's gating model asks one question per object — does the actuator change it? — so
a block pushed by another block is never predicted to move. Here every ordered pair
(object, other object) has a gate and a predictor of its own, on the same relative features
(Table 4.4) as the actuator's, computed from the object's old state and the *new* state of
the other object with its displacement in the frame (as §4.3 pairs the old object with the
new actuator).

The pairs measure the outline distance signed (``features.signed_distance``): an open-loop
chain that predicts one block a step into another must see contact, not a gap.

Where another object blocks an object (within ``BLOCKING_RANGE``), the actuator's change
of it is learned and predicted by a predictor of its own, with three more inputs,
``blocking``: how near the other one is and where it stands in the object's frame, since a
block pushed into another moves otherwise than a free one.

With ``gating.mirror`` the pair predictors learn and predict in one half (quadrant) of the
object's frame as the actuator's do (``core.frame_mirror``), keyed on where the cause stands
in it (``pair_mirror``).

Learning attributes a change to one cause: the nearest of the actuator and the other
objects after their move (smallest outline distance, the ``distance`` feature). The cause's
gate learns "changed" and its predictor the change; when the object did not change, every
gate learns "unchanged"; when another cause changed it, the pair learns nothing (its
distance says nothing about contact then). Prediction chains: the objects the actuator is
predicted to move become possible causes for the others, whose pair gates and predictors
answer; objects moved in turn become causes too, until nothing more moves.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from .aitm import AITM
from .features import DISTANCE, signed_distance, to_local
from .frame_mirror import FrameMirror, folded
from .sample_memory import SampleMemory, learner_from_state
from .state import SHAPE_SPHERE, WorldState

# How near another object must be to change how the actuator moves an object (m): with an
# outline gap below this the object is blocked (its blocked predictor answers, and gets the
# gap as a fraction of this, 0 = touching, 1 = free). Pairs farther apart than this (by
# their bounding circles) are not looked at: in one frame (0.01 s) no object moves 0.05 m.
BLOCKING_RANGE = 0.05

PairKey = tuple[int, int]  # (id of the object that changes, id of the object that causes it)


class ObjectPairs:
    """The gates and predictors of the object-object pairs, created on first sight, and
    per object the predictor of the actuator's change of it while another object blocks it.

    ``new_gate()`` and ``new_predictor()`` create one learner of each (the gating model's
    gate and predictor kinds), ``gate_input(features)`` selects the gate's input from the
    relative feature vector; the predictor's input comes with every sample
    (``pair_input``). ``new_blocked_predictor()`` creates a blocked predictor (an AITM
    or, with ``gating.blocked_memory``, a ``SampleMemory``): the actuator predictor's input
    and ``blocking``'s. A blocked block moves and turns otherwise than a free one, so it
    learns apart: the free object's predictor stays the single-object
    model's (what it learned from single-block pushes is kept, and what it predicts for
    them), and the blocked one has only blocked pushes to tell apart. ``mirror``: the fold
    of the pair predictors' inputs (``pair_mirror``; None: the whole frame)."""

    def __init__(self, new_gate: Callable, new_predictor: Callable, gate_input: Callable,
                 new_blocked_predictor: Callable, mirror: FrameMirror | None = None):
        self._new_gate, self._new_predictor = new_gate, new_predictor
        self._mirror = mirror
        self._new_blocked_predictor = new_blocked_predictor
        self._gate_input = gate_input
        self.gates: dict[PairKey, object] = {}
        self.predictors: dict[PairKey, AITM] = {}
        self.names: dict[PairKey, tuple[str, str]] = {}
        # object id -> its blocked predictor (an AITM or a ``SampleMemory``: the same API)
        self.blocked: dict[int, AITM | SampleMemory] = {}
        self.blocked_names: dict[int, str] = {}

    def learn_blocked(self, obj, inputs: np.ndarray, change: np.ndarray) -> None:
        """The actuator changed ``obj`` while another object blocked it."""
        if obj.id not in self.blocked:
            self.blocked[obj.id] = self._new_blocked_predictor()
            self.blocked_names[obj.id] = obj.name
        self.blocked[obj.id].learn_one(inputs, change)

    def predict_blocked(self, obj, inputs: np.ndarray) -> np.ndarray | None:
        """The blocked predictor's change of ``obj``, or None where it has none."""
        predictor = self.blocked.get(obj.id)
        return None if predictor is None else predictor.predict_one(inputs)

    def blocked_state_dict(self) -> list[dict]:
        return [{"id": key, "name": self.blocked_names[key],
                 "predictor": self.blocked[key].state_dict()} for key in sorted(self.blocked)]

    def restore_blocked(self, state: list[dict]) -> None:
        """The blocked predictors ``blocked_state_dict`` described (AITMs or sample
        memories, as each state says)."""
        for item in state:
            key = int(item["id"])
            self.blocked_names[key] = str(item["name"])
            self.blocked[key] = learner_from_state(item["predictor"])

    def _gate(self, key: PairKey, names: tuple[str, str]):
        if key not in self.gates:
            self.gates[key] = self._new_gate()
            self.names[key] = names
        return self.gates[key]

    def learn(self, key: PairKey, names: tuple[str, str], features: np.ndarray,
              inputs: np.ndarray, changed: bool, is_cause: bool, change: np.ndarray) -> None:
        """One sample of the pair: the object ``changed`` or not, and whether this pair is
        the cause the model attributes a change to."""
        if changed and not is_cause:
            return
        self._gate(key, names).learn_one(self._gate_input(features), int(changed))
        if changed:
            if key not in self.predictors:
                self.predictors[key] = self._new_predictor()
            inputs, signs = folded(self._mirror, inputs)
            self.predictors[key].learn_one(inputs, change * signs)

    def predict(self, key: PairKey, features: np.ndarray,
                inputs: np.ndarray) -> np.ndarray | None:
        """The pair's predicted local change, or None where its gate predicts no contact or
        it never learned a change."""
        predictor = self.predictors.get(key)
        if predictor is None or self.gates[key].predict_one(self._gate_input(features)) != 1:
            return None
        inputs, signs = folded(self._mirror, inputs)
        return predictor.predict_one(inputs) * signs

    def node_counts(self) -> dict[str, int]:
        """Nodes of the blocked predictors and of the pairs that have learned a change (a
        pair that never saw one predicts none and is not listed)."""
        counts = {f"blocked_predictor:{self.blocked_names[key]}": self.blocked[key].n_nodes
                  for key in sorted(self.blocked)}
        for key in sorted(self.predictors):
            changed, cause = self.names[key]
            counts[f"pair_gate:{changed}<-{cause}"] = self.gates[key].n_nodes
            counts[f"pair_predictor:{changed}<-{cause}"] = self.predictors[key].n_nodes
        return counts

    def state_dict(self) -> list[dict]:
        return [{"key": list(key), "names": list(self.names[key]),
                 "gate": self.gates[key].state_dict(),
                 "predictor": (self.predictors[key].state_dict()
                               if key in self.predictors else None)}
                for key in sorted(self.gates)]

    def restore(self, state: list[dict], gate_type) -> None:
        """The pairs ``state_dict`` described (``gate_type``: the gating model's gate class)."""
        for pair in state:
            key = (int(pair["key"][0]), int(pair["key"][1]))
            self.names[key] = (str(pair["names"][0]), str(pair["names"][1]))
            self.gates[key] = gate_type.from_state_dict(pair["gate"])
            if pair["predictor"] is not None:
                self.predictors[key] = AITM.from_state_dict(pair["predictor"])


PAIR_EXTRA_INPUTS = 2  # pair_input's inputs beyond the selected features
YAW_STEP_SCALE = 40.0  # rad per frame -> the weight of a per-frame displacement (x 40)


def pair_input(selected: np.ndarray, obj, cause, cause_yaw_step: float) -> np.ndarray:
    """A pair predictor's input: the selected relative features, the cause's yaw relative
    to the object's (modulo a half turn: a box is the same box turned by pi) and the cause's
    turn in the frame. Two boxes touch at a corner or along an edge depending on the one,
    and a turning pusher sweeps its corner across the other: the actuator, a sphere, has
    neither."""
    relative = math.remainder(cause.yaw - obj.yaw, math.pi)
    return np.append(selected, (relative, YAW_STEP_SCALE * cause_yaw_step))


def pair_mirror(mirror: FrameMirror | None) -> FrameMirror | None:
    """The fold of ``pair_input`` from ``mirror``, the fold of the selected features (keyed on
    the cause's position in the object's frame, ``frame_mirror.local_change_mirror``): the
    cause's relative yaw and its turn change sign under either reflection, as a turn does."""
    if mirror is None:
        return None
    return mirror.extended(PAIR_EXTRA_INPUTS, {r.key: (0, 1) for r in mirror.reflections})


def bounding_radius(obj) -> float:
    """The radius of the object's bounding circle (scale: sphere radius, box extents)."""
    if obj.shape == SHAPE_SPHERE:
        return float(obj.scale[0])
    return 0.5 * math.hypot(obj.scale[0], obj.scale[1])


def within_range(obj, other, margin: float = BLOCKING_RANGE) -> bool:
    """Whether the two outlines may be closer than ``margin``: their bounding circles are
    (a lower bound of the outline distance, a few operations instead of eight corner-edge
    distances, so that worlds of many objects stay cheap)."""
    reach = bounding_radius(obj) + bounding_radius(other) + margin
    dx, dy = other.x - obj.x, other.y - obj.y
    return dx * dx + dy * dy <= reach * reach


class Neighbours:
    """Per world state, the movable objects within reach of each (``within_range`` of
    every pair at once, with numpy), kept for the last two worlds asked about: a stream of
    transitions asks about each world twice (as the next world, then as the world)."""

    def __init__(self, actuator: str, margin: float = BLOCKING_RANGE):
        self.actuator, self.margin = actuator, margin
        self._cache: list[tuple[WorldState, dict[str, tuple[str, ...]]]] = []

    def of(self, world: WorldState) -> dict[str, tuple[str, ...]]:
        for cached, found in self._cache:
            if cached is world:
                return found
        movable = [o for o in world.objects if o.name != self.actuator and not o.is_static]
        found = {o.name: () for o in movable}
        if len(movable) > 1:
            xy = np.array([(o.x, o.y) for o in movable])
            reach = np.array([bounding_radius(o) for o in movable])
            limit = reach[:, None] + reach[None, :] + self.margin
            gaps = ((xy[:, None, :] - xy[None, :, :]) ** 2).sum(axis=2)
            close = gaps <= limit * limit
            np.fill_diagonal(close, False)
            found = {o.name: tuple(movable[j].name for j in np.flatnonzero(close[i]))
                     for i, o in enumerate(movable)}
        self._cache = [*self._cache[-1:], (world, found)]
        return found


BLOCKING_INPUTS = 3  # what ``blocking`` adds to the actuator predictor's input


def blocking(obj, world, near: tuple[str, ...]) -> tuple[float, float, float]:
    """How ``obj`` is blocked by the movable objects ``near`` it in ``world``: (free, bx, by)
    with free the smallest outline gap to them (§4.3.1 distance, ``signed_distance``: an
    overlap is no gap), clipped to [0, BLOCKING_RANGE] and divided by it (1.0 with none),
    and (bx, by) the nearest one's centre in the frame of ``obj`` times (1 - free): where it
    blocks, 0 where nothing does. A block pushed into another moves and turns otherwise
    than a free one, and by where the other one stands against it (centred: it is held
    back; at one end: it turns about that end); the blocked predictor tells these apart by
    this input."""
    gap, nearest = BLOCKING_RANGE, None
    for name in near:
        other = world.get(name)
        distance = max(0.0, signed_distance(obj, other)[0])
        if distance < gap:
            gap, nearest = distance, other
    if nearest is None:
        return (1.0, 0.0, 0.0)
    free = gap / BLOCKING_RANGE
    bx, by = to_local(obj.x, obj.y, obj.yaw, nearest.x, nearest.y)
    return (free, (1.0 - free) * bx, (1.0 - free) * by)


def nearest_cause(actuator_features: np.ndarray, pair_features: dict) -> str | None:
    """The name of the nearest cause — None for the actuator, else the other object's name
    in ``pair_features`` — by the ``distance`` feature (ties: the actuator)."""
    best, best_distance = None, float(actuator_features[DISTANCE])
    for name, features in pair_features.items():
        if float(features[DISTANCE]) < best_distance:
            best, best_distance = name, float(features[DISTANCE])
    return best
