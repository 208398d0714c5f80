"""A memory of every sample: k-nearest-sample regression in the manner of Lau et al.
(thesis §2.3.2), who predict pushes by k-NN over every interaction they have seen.

``SampleMemory`` keeps each (input, output) sample without abstraction and answers with the
mean of the outputs of the ``neighbours`` samples nearest to the query, in the Euclidean
metric of the inputs times ``input_scale`` (the metric an AITM with that ``input_scale``
uses, eq. 4.11). Samples as near as the k-th (within ``TIE``) count as well: every frame of
one constant action is equally near, and answers with their mean rather than with whichever
the scan met first. With ``sigma`` the mean is weighted as eq. 4.10 weighs an AITM's nodes,
exp(-|x - x_i|^2 / sigma^2), relative to the nearest sample so that far queries do not
underflow to 0/0; null = the plain mean.

Where the samples are few — a blocked block's pushes, ``gating.blocked_memory`` — a memory
of them is affordable, and it cannot blend a single impact sample and a steady push learned
frame after frame into two equally weighted nodes, as an AITM's read-out does (docs/tuning.md,
"The blocked predictor's read-out"). The brute-force nearest-neighbour baseline
(``evaluation.baseline``) is the memory with one neighbour.

The API is the learners': ``learn_one`` / ``predict_one``, ``n_nodes`` (the samples held),
``state_dict`` / ``from_state_dict`` (inputs kept in the metric, so that a reloaded memory
answers bit-identically).
"""

from __future__ import annotations

import math

import numpy as np

from .aitm import AITM
from .arrays import finite_vector

TIE = 1e-12  # squared distances this close to the k-th nearest count as equally near
_INITIAL_CAPACITY = 64


class SampleMemory:
    """Every (input, output) sample, searched by brute force (``neighbours`` >= 1; an
    optional ``input_scale``, one weight > 0 per input; ``sigma`` > 0 or None)."""

    kind = "sample_memory"

    def __init__(self, input_dim: int, output_dim: int, *, neighbours: int = 1,
                 input_scale: tuple[float, ...] = (), sigma: float | None = None):
        if not isinstance(input_dim, int | np.integer) or input_dim < 1:
            raise ValueError(f"input_dim must be a positive integer, got {input_dim!r}")
        if not isinstance(output_dim, int | np.integer) or output_dim < 1:
            raise ValueError(f"output_dim must be a positive integer, got {output_dim!r}")
        if (isinstance(neighbours, bool) or not isinstance(neighbours, int | np.integer)
                or neighbours < 1):
            raise ValueError(f"neighbours must be an integer >= 1, got {neighbours!r}")
        if input_scale and (len(input_scale) != input_dim
                            or not all(w > 0 and math.isfinite(w) for w in input_scale)):
            raise ValueError(f"input_scale must be {input_dim} finite weights > 0, got "
                             f"{tuple(input_scale)}")
        if sigma is not None and not (sigma > 0 and math.isfinite(sigma)):
            raise ValueError(f"sigma must be > 0 or None, got {sigma!r}")
        self.input_dim, self.output_dim = int(input_dim), int(output_dim)
        self.neighbours = int(neighbours)
        self.input_scale = tuple(float(w) for w in input_scale)
        self.sigma = None if sigma is None else float(sigma)
        self._scale = np.array(self.input_scale) if self.input_scale else None
        self.inputs = np.empty((_INITIAL_CAPACITY, self.input_dim))  # in the metric
        self.outputs = np.empty((_INITIAL_CAPACITY, self.output_dim))
        self.size = 0
        self._last = None  # (query bytes, answer) of the latest predict() since a learn_one()

    @property
    def n_nodes(self) -> int:
        """The samples held (a memory's "nodes", as the learners' counts list them)."""
        return self.size

    def learn_one(self, x, y) -> bool:
        """Keep one sample (finite, of the memory's dimensions); True: it was added, as an
        AITM says a node was inserted."""
        xs = finite_vector(x, self.input_dim, "input")
        yv = finite_vector(np.reshape(y, -1), self.output_dim, "output")
        if self.size == len(self.inputs):
            self.inputs = np.concatenate([self.inputs, np.empty_like(self.inputs)])
            self.outputs = np.concatenate([self.outputs, np.empty_like(self.outputs)])
        self.inputs[self.size] = xs * self._scale if self._scale is not None else xs
        self.outputs[self.size] = yv
        self.size += 1
        self._last = None
        return True

    def predict(self, x) -> np.ndarray | None:
        """The (weighted) mean output of the nearest samples, or None while it holds none.
        The last answer is kept until a sample is added: an open-loop prediction asks the
        same query frame after frame (a constant action), and the scan would be repeated
        for an identical result."""
        if self.size == 0:
            return None
        query = finite_vector(x, self.input_dim, "input")
        if self._scale is not None:
            query = query * self._scale
        key = query.tobytes()
        if self._last is not None and self._last[0] == key:
            return self._last[1].copy()
        d = self.inputs[: self.size] - query
        d2 = np.einsum("ij,ij->i", d, d)
        k = min(self.neighbours, self.size)
        kth = d2.min() if k == 1 else np.partition(d2, k - 1)[k - 1]
        rows = np.flatnonzero(d2 <= kth + TIE)
        if len(rows) == 1:
            answer = self.outputs[rows[0]].copy()
        elif self.sigma is None:
            answer = self.outputs[rows].mean(axis=0)  # equally weighted samples: average
        else:
            near = d2[rows]
            weights = np.exp((near.min() - near) / (self.sigma * self.sigma))
            answer = weights @ self.outputs[rows] / np.add.reduce(weights)
        self._last = (key, answer)
        return answer.copy()

    def predict_one(self, x) -> np.ndarray:
        """``predict``, zeros while the memory is empty (an empty AITM's answer)."""
        answer = self.predict(x)
        return np.zeros(self.output_dim) if answer is None else answer

    def state_dict(self) -> dict:
        """Everything held, as plain numpy arrays / numbers (inputs in the metric)."""
        return {"kind": self.kind, "input_dim": self.input_dim, "output_dim": self.output_dim,
                "neighbours": self.neighbours, "input_scale": list(self.input_scale),
                "sigma": self.sigma, "inputs": self.inputs[: self.size].copy(),
                "outputs": self.outputs[: self.size].copy()}

    @classmethod
    def from_state_dict(cls, state: dict) -> SampleMemory:
        """The memory ``state_dict`` described (a ValueError naming what is wrong)."""
        try:
            if state["kind"] != cls.kind:
                raise ValueError(f"kind is {state['kind']!r}, not {cls.kind!r}")
            sigma = state["sigma"]
            memory = cls(int(state["input_dim"]), int(state["output_dim"]),
                         neighbours=int(state["neighbours"]),
                         input_scale=tuple(float(w) for w in state["input_scale"]),
                         sigma=None if sigma is None else float(sigma))
            inputs = np.asarray(state["inputs"], dtype=float).reshape(-1, memory.input_dim)
            outputs = np.asarray(state["outputs"], dtype=float).reshape(-1, memory.output_dim)
            if len(inputs) != len(outputs):
                raise ValueError(f"{len(inputs)} inputs but {len(outputs)} outputs")
            if not (np.isfinite(inputs).all() and np.isfinite(outputs).all()):
                raise ValueError("samples must be finite")
        except (KeyError, TypeError, ValueError) as err:
            raise ValueError(f"invalid sample memory state: {err}") from err
        capacity = _INITIAL_CAPACITY
        while capacity < len(inputs):
            capacity *= 2
        memory.inputs = np.empty((capacity, memory.input_dim))
        memory.outputs = np.empty((capacity, memory.output_dim))
        memory.inputs[: len(inputs)] = inputs
        memory.outputs[: len(outputs)] = outputs
        memory.size = len(inputs)
        return memory


def learner_from_state(state: dict) -> AITM | SampleMemory:
    """The learner a ``state_dict`` described: a ``SampleMemory`` where its state says so
    (``gating.blocked_memory``, ``interaction.blocked_memory``), else an AITM."""
    memory = state.get("kind") == SampleMemory.kind
    return (SampleMemory if memory else AITM).from_state_dict(state)
