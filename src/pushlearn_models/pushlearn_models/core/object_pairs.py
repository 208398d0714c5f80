"""Object-object pairs of the gating model: a moving object as the cause of another's change
(thesis §3.3: "objects gated per pair"; the open problem of §3.3.3 and §6.1.4).

The thesis's gating model asks one question per object — does the actuator change it? — so
a block pushed by another block is never predicted to move. Here every ordered pair
(object, other object) has a gate and a predictor of its own, on the same relative features
(Table 4.4) as the actuator's, computed from the object's old state and the *new* state of
the other object with its displacement in the frame (as §4.3 pairs the old object with the
new actuator).

Learning attributes a change to one cause: the nearest of the actuator and the other
objects after their move (smallest outline distance, the ``distance`` feature). The cause's
gate learns "changed" and its predictor the change; when the object did not change, every
gate learns "unchanged"; when another cause changed it, the pair learns nothing (its
distance says nothing about contact then). Prediction chains: the objects the actuator is
predicted to move become possible causes for the others, whose pair gates and predictors
answer; objects moved in turn become causes too, until nothing more moves.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .aitm import AITM
from .features import DISTANCE

PairKey = tuple[int, int]  # (id of the object that changes, id of the object that causes it)


class ObjectPairs:
    """The gates and predictors of the object-object pairs, created on first sight.

    ``new_gate()`` and ``new_predictor()`` create one learner of each (the gating model's
    gate and predictor kinds), ``gate_input(features)`` and ``predictor_input(features)``
    select their inputs from the relative feature vector."""

    def __init__(self, new_gate: Callable, new_predictor: Callable, gate_input: Callable,
                 predictor_input: Callable):
        self._new_gate, self._new_predictor = new_gate, new_predictor
        self._gate_input, self._predictor_input = gate_input, predictor_input
        self.gates: dict[PairKey, object] = {}
        self.predictors: dict[PairKey, AITM] = {}
        self.names: dict[PairKey, tuple[str, str]] = {}

    def _gate(self, key: PairKey, names: tuple[str, str]):
        if key not in self.gates:
            self.gates[key] = self._new_gate()
            self.names[key] = names
        return self.gates[key]

    def learn(self, key: PairKey, names: tuple[str, str], features: np.ndarray,
              changed: bool, is_cause: bool, change: np.ndarray) -> None:
        """One sample of the pair: the object ``changed`` or not, and whether this pair is
        the cause the model attributes a change to."""
        if changed and not is_cause:
            return
        self._gate(key, names).learn_one(self._gate_input(features), int(changed))
        if changed:
            if key not in self.predictors:
                self.predictors[key] = self._new_predictor()
            self.predictors[key].learn_one(self._predictor_input(features), change)

    def predict(self, key: PairKey, features: np.ndarray) -> np.ndarray | None:
        """The pair's predicted local change, or None where its gate predicts no contact or
        it never learned a change."""
        predictor = self.predictors.get(key)
        if predictor is None or self.gates[key].predict_one(self._gate_input(features)) != 1:
            return None
        return predictor.predict_one(self._predictor_input(features))

    def node_counts(self) -> dict[str, int]:
        """Nodes of the pairs that have learned a change (a pair that never saw one
        predicts none and is not listed)."""
        counts = {}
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


def nearest_cause(actuator_features: np.ndarray, pair_features: dict) -> str | None:
    """The name of the nearest cause — None for the actuator, else the other object's name
    in ``pair_features`` — by the ``distance`` feature (ties: the actuator)."""
    best, best_distance = None, float(actuator_features[DISTANCE])
    for name, features in pair_features.items():
        if float(features[DISTANCE]) < best_distance:
            best, best_distance = name, float(features[DISTANCE])
    return best
