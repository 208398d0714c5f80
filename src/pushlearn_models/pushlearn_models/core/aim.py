"""Averaging Inverse Model (AIM), thesis §3.4 and §4.4.1, Alg. 4.3 and 4.4.

The AIM learns which preconditions (e.g. the actuator's position and velocity relative to
a block) produce a change of a feature dimension in a given direction. For every change
dimension i and sign of d_i it keeps a *prototype*; a prototype keeps, for every sign
combination of the preconditions, the sum of contributions |d_i|, the contribution-weighted
sum of preconditions and the number of occurrences. Queried with a difference vector
(target - current), it greedily picks the dimension with the biggest difference (and sticks
to it, footnote 9), merges the prototype's equivalent combinations (Alg. 4.3), averages up
to two alternatives (Alg. 4.4) and chooses the alternative that also prepares the next
biggest difference (§4.4.1, Fig. 4.2). The number of stored values does not grow with
experience, only with the number of distinct sign combinations (§6.2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .arrays import finite_vector
from .config import AIMConfig


@dataclass(frozen=True)
class Preconditions:
    """The answer of ``AIM.query``.

    ``values``: the averaged precondition vector of the chosen alternative (what the
    caller should establish before acting). ``mask``: True for the dimensions the chosen
    combination pins down; False where the merged combinations disagreed (a 0 sign merged
    with a + or -, Alg. 4.3), i.e. where the averaged value is only a rough hint.
    ``signs``: the sign combination (-1, 0, +1 per dimension) of the chosen alternative.
    ``dimension`` / ``direction``: the difference dimension being reduced and the sign of
    the change that reduces it. ``alternatives``: the one or two candidate vectors the
    prototype offered (Alg. 4.4); ``values`` is ``alternatives[chosen]``.
    """

    values: np.ndarray
    mask: np.ndarray
    signs: np.ndarray
    dimension: int
    direction: int
    alternatives: tuple[np.ndarray, ...]
    chosen: int


@dataclass(frozen=True)
class _Merged:
    """A merged sign combination (Alg. 4.3 output): key, weight, input sum, count, and
    which dimensions all merged members agreed on."""

    key: tuple[int, ...]
    weight: float
    total: np.ndarray
    count: int
    pinned: np.ndarray


class _Prototype:
    """Preconditions for one (change dimension, sign): per sign combination the weight sum
    W, the weighted input sum I and the count N (§4.4.1, "Prototype")."""

    def __init__(self, n_preconditions: int):
        self.weights: dict[tuple[int, ...], float] = {}
        self.totals: dict[tuple[int, ...], np.ndarray] = {}
        self.counts: dict[tuple[int, ...], int] = {}
        self.n_preconditions = n_preconditions
        self._cache: tuple[tuple[np.ndarray, ...], tuple[_Merged, ...]] | None = None

    def add(self, key: tuple[int, ...], weight: float, preconditions: np.ndarray) -> None:
        if key in self.weights:
            self.weights[key] += weight
            self.totals[key] += weight * preconditions
            self.counts[key] += 1
        else:
            self.weights[key] = weight
            self.totals[key] = weight * preconditions
            self.counts[key] = 1
        self._cache = None

    def merged(self, config: AIMConfig) -> list[_Merged]:
        """Alg. 4.3: drop combinations seen less often than the mean, then merge, starting
        from the combination with the most zeros, every remaining combination equivalent to
        it (no opposing signs, at most ``max_differing_dims`` differing dimensions)."""
        mean_count = sum(self.counts.values()) / len(self.counts)
        useful = [key for key in self.weights if self.counts[key] >= mean_count]
        pending = sorted(useful, key=lambda key: -key.count(0))  # stable: ties keep order
        signs = np.array(pending, dtype=np.int8)
        open_rows = np.ones(len(pending), dtype=bool)
        result: dict[tuple[int, ...], _Merged] = {}
        for first in range(len(pending)):
            if not open_rows[first]:
                continue
            current = signs[first]
            equivalent = (open_rows & ~(signs * current < 0).any(axis=1)
                          & ((signs != current).sum(axis=1) <= config.max_differing_dims))
            open_rows &= ~equivalent
            members = [pending[i] for i in np.flatnonzero(equivalent)]
            weight = sum(self.weights[key] for key in members)
            total = np.sum([self.totals[key] for key in members], axis=0)
            count = sum(self.counts[key] for key in members)
            agree = signs[equivalent] == current
            pinned = agree.all(axis=0)
            if config.keep_zero_dims and not pinned.all():
                total = total.copy()
                weights = np.array([self.weights[key] for key in members])
                totals = np.array([self.totals[key] for key in members])
                for j in np.flatnonzero(~pinned):
                    total[j] = totals[agree[:, j], j].sum() / weights[agree[:, j]].sum() * weight
            key = _sign_key(total / weight, config.zero_threshold)
            if key in result:  # recomputed keys may coincide: pool them
                old = result[key]
                weight, total = weight + old.weight, total + old.total
                count, pinned = count + old.count, pinned & old.pinned
            result[key] = _Merged(key, weight, total, count, pinned)
        return list(result.values())

    def alternatives(self, config: AIMConfig) -> tuple[tuple[np.ndarray, ...],
                                                       tuple[_Merged, ...]]:
        """Up to two averaged preconditions (Alg. 4.4) and their merged combinations."""
        if self._cache is None:
            merged = self.merged(config)
            ranked = sorted(merged, key=lambda m: -m.weight / m.count)
            best = ranked[0]
            if len(ranked) == 1 or (ranked[1].weight / ranked[1].count
                                    < config.alternative_ratio * best.weight / best.count):
                self._cache = ((best.total / best.weight,), (best,))
            else:
                second = ranked[1]
                same = np.array(best.key) == np.array(second.key)
                pooled = (best.total + second.total) / (best.weight + second.weight)
                first = np.where(same, pooled, best.total / best.weight)
                other = np.where(same, pooled, second.total / second.weight)
                self._cache = ((first, other), (best, second))
        return self._cache

    def state(self) -> list[dict]:
        return [{"key": list(key), "weight": self.weights[key],
                 "total": self.totals[key].tolist(), "count": self.counts[key]}
                for key in self.weights]


def _sign_key(values: np.ndarray, zero_threshold: float) -> tuple[int, ...]:
    """Signs -1/0/+1, 0 where |x| <= zero_threshold (ε_Node, footnote 10).

    The boundary follows the reference implementation (a sign only above the threshold);
    the printed footnote 10 reads "0 if ‖f‖ < ε_Node". With features rounded to 3 decimals
    (Table 5.3) a value of exactly ±0.001 = ε_Node is common — a closing speed or velocity
    component of one millimetre per frame — and the printed reading gives those samples
    combinations of their own, which pass the count filter of Alg. 4.3 during a long run
    and offer off-centre pushes as alternatives (gating model, move-to-target target 2:
    the block is turned away while its position is pursued)."""
    signs = (values > zero_threshold).astype(np.int8) - (values < -zero_threshold)
    return tuple(signs.tolist())


class AIM:
    """Averaging Inverse Model over ``n_features`` change dimensions (§3.4, §4.4.1).

    ``learn_one(preconditions, change)``: ``change`` has ``n_features`` entries, the
    precondition vector any fixed length (``n_preconditions``; taken from the first sample
    when not given). ``query(difference, current=None)`` returns ``Preconditions`` or None.
    """

    def __init__(self, n_features: int, config: AIMConfig | None = None, *,
                 n_preconditions: int | None = None):
        if not isinstance(n_features, int | np.integer) or n_features < 1:
            raise ValueError(f"n_features must be a positive integer, got {n_features!r}")
        if n_preconditions is not None and (not isinstance(n_preconditions, int | np.integer)
                                            or n_preconditions < 1):
            raise ValueError(f"n_preconditions must be a positive integer, got "
                             f"{n_preconditions!r}")
        self.n_features = int(n_features)
        self.config = AIMConfig() if config is None else config
        self.n_preconditions = None
        if n_preconditions is not None:
            self._set_precondition_length(int(n_preconditions))
        self._prototypes: dict[tuple[int, int], _Prototype] = {}
        # (dimension, direction, following): the sticky dimension and the (dimension, sign)
        # of the next biggest difference fixed when it was selected (None: no other).
        self._sticky: tuple[int, int, tuple[int, int] | None] | None = None
        self._n_updates = 0

    @property
    def n_prototypes(self) -> int:
        return len(self._prototypes)

    @property
    def n_updates(self) -> int:
        return self._n_updates

    def prototype_keys(self) -> list[tuple[int, int]]:
        """(change dimension, sign) of every prototype, sorted."""
        return sorted(self._prototypes)

    def combinations(self, dimension: int, sign: int) -> dict[tuple[int, ...], tuple]:
        """Raw (weight, input sum, count) per sign combination of one prototype."""
        proto = self._prototypes[(dimension, sign)]
        return {key: (proto.weights[key], proto.totals[key].copy(), proto.counts[key])
                for key in proto.weights}

    def _set_precondition_length(self, length: int) -> None:
        if self.config.choice_dims and max(self.config.choice_dims) >= length:
            raise ValueError(f"aim.choice_dims {self.config.choice_dims} index beyond the "
                             f"{length} precondition dimensions")
        self.n_preconditions = length

    def learn_one(self, preconditions, change) -> None:
        """Add the preconditions to the prototype of every dimension i with
        |change_i| > change_threshold, weighted by |change_i| (§4.4.1)."""
        pre = finite_vector(preconditions, self.n_preconditions, "preconditions")
        d = finite_vector(change, self.n_features, "change")
        if self.n_preconditions is None:
            self._set_precondition_length(len(pre))
        self._n_updates += 1
        threshold = self.config.change_threshold
        changed = [(i, value) for i, value in enumerate(d.tolist()) if abs(value) > threshold]
        if not changed:
            return
        key = _sign_key(pre, self.config.zero_threshold)
        for i, value in changed:
            prototype_key = (i, 1 if value > 0 else -1)
            proto = self._prototypes.get(prototype_key)
            if proto is None:
                proto = self._prototypes[prototype_key] = _Prototype(len(pre))
            proto.add(key, abs(value), pre)

    def reset_query(self) -> None:
        """Forget the sticky dimension (new target or episode)."""
        self._sticky = None

    def query(self, difference, current=None) -> Preconditions | None:
        """Preconditions whose change reduces ``difference`` (= target - current in the
        change space), or None when nothing was learned for any open direction.

        The dimension is the remembered one while its difference keeps its sign and stays
        >= sticky_threshold, else the biggest |difference| with a prototype for its sign
        (footnote 9). With two alternatives, the one closer to an alternative of the next
        biggest dimension is chosen (ties: the first, §4.4.1). As in the thesis's reference
        implementation, that next dimension is fixed when the sticky dimension is selected:
        re-ranking it on every query flips the choice whenever two remaining differences
        are about equal, and the actuator circles between the alternatives without arriving.
        """
        d = finite_vector(difference, self.n_features, "difference")
        signs = _sign_key(d, self.config.zero_threshold)
        order = np.argsort(-np.abs(d), kind="stable")
        open_dims = [int(i) for i in order if signs[i] != 0
                     and (int(i), signs[i]) in self._prototypes]
        if not open_dims:
            self._sticky = None
            return None
        sticky = self._sticky
        if (sticky is not None and sticky[0] in open_dims and signs[sticky[0]] == sticky[1]
                and abs(d[sticky[0]]) >= self.config.sticky_threshold):
            dimension, direction, following = sticky
        else:
            dimension = open_dims[0]
            direction = signs[dimension]
            others = [i for i in open_dims if i != dimension]
            following = (others[0], signs[others[0]]) if others else None
            self._sticky = (dimension, direction, following)
        alternatives, merged = self._prototypes[(dimension, direction)].alternatives(
            self.config)
        chosen = self._choose(alternatives, following, current)
        return Preconditions(
            values=alternatives[chosen].copy(),
            mask=merged[chosen].pinned.copy(),
            signs=np.array(merged[chosen].key),
            dimension=dimension,
            direction=direction,
            alternatives=tuple(a.copy() for a in alternatives),
            chosen=chosen,
        )

    def _choose(self, alternatives, following, current) -> int:
        if len(alternatives) == 1:
            return 0
        dims = list(self.config.choice_dims) or slice(None)
        if following is not None:
            references, _ = self._prototypes[following].alternatives(self.config)
        elif current is not None and self.config.prefer_nearest_alternative:
            references = (finite_vector(current, self.n_preconditions, "current"),)
        else:
            return 0
        distances = [min(float(np.linalg.norm((a - r)[dims])) for r in references)
                     for a in alternatives]
        return 1 if distances[1] < distances[0] else 0

    def state_dict(self) -> dict:
        """Everything learned, as plain lists and numbers."""
        return {
            "n_features": self.n_features,
            "n_preconditions": self.n_preconditions,
            "n_updates": self._n_updates,
            "sticky": None if self._sticky is None else
            [self._sticky[0], self._sticky[1],
             None if self._sticky[2] is None else list(self._sticky[2])],
            "prototypes": [{"dimension": dim, "sign": sign,
                            "combinations": self._prototypes[(dim, sign)].state()}
                           for dim, sign in sorted(self._prototypes)],
        }

    @classmethod
    def from_state_dict(cls, state: dict, config: AIMConfig | None = None) -> AIM:
        """The AIM that ``state_dict`` described (with ``config``, default AIMConfig())."""
        try:
            n_pre = state["n_preconditions"]
            model = cls(int(state["n_features"]), config,
                        n_preconditions=None if n_pre is None else int(n_pre))
            model._n_updates = int(state["n_updates"])
            sticky = state["sticky"]
            if sticky is not None:
                # [dimension, direction] alone: a snapshot from before the fixed next
                # dimension; the next query selects it anew
                following = None if len(sticky) < 3 or sticky[2] is None else \
                    (int(sticky[2][0]), int(sticky[2][1]))
                model._sticky = (int(sticky[0]), int(sticky[1]), following)
            for entry in state["prototypes"]:
                proto = _Prototype(model.n_preconditions)
                for combo in entry["combinations"]:
                    key = tuple(int(v) for v in combo["key"])
                    total = np.asarray(combo["total"], dtype=float)
                    if len(key) != model.n_preconditions or total.shape != (len(key),):
                        raise ValueError("a combination does not match n_preconditions")
                    proto.weights[key] = float(combo["weight"])
                    proto.totals[key] = total
                    proto.counts[key] = int(combo["count"])
                model._prototypes[(int(entry["dimension"]), int(entry["sign"]))] = proto
        except (KeyError, TypeError, ValueError) as err:
            raise ValueError(f"invalid AIM state: {err}") from err
        return model
