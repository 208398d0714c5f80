"""The gate that generalises, shared by the gating model's gates (§4.3) and the object-object
pairs of both models (``core.object_pairs``, ``core.interaction_pairs``): contact predicted
from one distance by one learned boundary."""

from __future__ import annotations

import math


class DistanceGate:
    """A gate that generalises (improvement of §6.1.2, §6.1.4, §7.1): contact is predicted
    from the distance feature alone — the gap between the object's outline and the actuator
    *after* its move — by one learned boundary instead of memorised nodes.

    The boundary is the midpoint between the largest distance at which the object was seen
    to change and the smallest contact-free distance beyond it (a 1-D maximum-margin rule);
    until a contact-free sample beyond the contacts is known, the largest contact distance
    itself. A contact seen farther out than a remembered free sample makes that free sample
    obsolete. One push teaches it where contact starts: a memory-based classifier only
    stores the samples it got wrong and puts the boundary halfway between its first nodes.
    """

    def __init__(self, contact_max: float = -math.inf, free_min: float = math.inf):
        self.contact_max = float(contact_max)
        self.free_min = float(free_min)

    n_nodes = 0

    def learn_one(self, distance: float, changed: bool) -> None:
        if changed:
            if distance > self.contact_max:
                self.contact_max = distance
                if self.free_min <= distance:
                    self.free_min = math.inf
        elif self.contact_max < distance < self.free_min:
            self.free_min = distance

    @property
    def boundary(self) -> float:
        if math.isinf(self.free_min):
            return self.contact_max
        return 0.5 * (self.contact_max + self.free_min)

    def predict_one(self, distance: float) -> int:
        return int(distance <= self.boundary)

    def state_dict(self) -> dict:
        return {"contact_max": self.contact_max, "free_min": self.free_min}

    @classmethod
    def from_state_dict(cls, state: dict) -> DistanceGate:
        return cls(float(state["contact_max"]), float(state["free_min"]))
