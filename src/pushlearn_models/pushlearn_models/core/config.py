"""Every meta-parameter of the pushlearn learners in one typed, frozen config tree.

Values of the ``thesis`` preset are those of Table 5.3 and of the reference implementation
(issue 4 lists where the printed text differs from it). The ``default`` preset turns on the
improved learners of pushlearn (§6.1-6.3, §7.1 name the levers); each switch says which idea
it implements. ``preset(name)`` gives either tree; ``ModelConfig.to_dict()`` /
``ModelConfig.from_dict()`` convert it to and from plain data (YAML/JSON), rejecting unknown
keys and wrongly typed values with an error that names the key.

Model-specific learners take their section and, where their inputs need it (e.g. a
per-dimension metric), a ``dataclasses.replace`` of the shared ``aitm`` section.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from dataclasses import dataclass, field


class ConfigError(ValueError):
    """A config value or key is invalid; the message names the key."""


def _check(condition: bool, key: str, message: str) -> None:
    if not condition:
        raise ConfigError(f"{key}: {message}")


@dataclass(frozen=True)
class AITMConfig:
    """Adapted Instantaneous Topological Map (§4.4.2, Table 5.3).

    Thesis parameters: ``sigma`` (eq. 4.10), ``eps_max`` (eqs. 4.14, 4.17), the LLM learning
    rates ``lr_in``, ``lr_out``, ``lr_linear`` (η_in, η_out, η_A of eq. 4.12) and
    ``zero_output_exponent`` (k of eq. 4.16; the reference fixes k = 3, footnote 13).
    Distances are measured after multiplying inputs by ``input_scale``.
    """

    sigma: float = 0.05
    eps_max: float = 0.001
    lr_in: float = 0.0
    lr_out: float = 0.0
    lr_linear: float = 0.0
    zero_output_exponent: int = 3
    # Improvement "output interpolation over more neighbours" (§6.3): the network output
    # mixes this many nearest nodes with the eq. 4.10 weights (the thesis mixes 2, eq. 4.9).
    neighbours: int = 2
    # Improvement "local linear maps that actually learn, made stable" (§6.3, §7.1): the
    # eq. 4.12 update of A is normalised by (|x - w_in|^2 + linear_regularisation^2)
    # instead of |x - w_in|^2, which bounds every step (regularised NLMS); 0 = printed rule.
    linear_regularisation: float = 0.0
    # Same improvement: a node inserted next to a winner starts with the winner's A
    # (a smooth linear field) instead of the zero matrix (footnote 12).
    inherit_linear_map: bool = False
    # Improvement "feature scaling / metric adaptation" (§6.1, §7.1): per-dimension weights
    # of the input metric, |diag(input_scale) (x - w_in)|. Empty = the Euclidean norm.
    input_scale: tuple[float, ...] = ()
    # Improvement "insertion that does not grow linearly with experience" (§6.1, §6.3):
    # "half" = eq. 4.15 (the winner's output moves halfway to the sample); "mean" = the
    # winner's output is the running mean of all samples it absorbed, so repeated noisy
    # samples average out instead of forcing new nodes.
    close_update: str = "half"
    # Classification (§4.4.2): True = insert whenever the predicted label is wrong. False =
    # the reference rule (error > eps_ITM of eq. 4.16), which cannot insert for labels >= 10.
    label_insertion: bool = False
    # Nearest-node search: below ``index_min_nodes`` nodes brute force, above it a cell hash
    # over the ``index_dims`` input dimensions of largest spread (sublinear query cost).
    index_min_nodes: int = 8192
    index_dims: int = 3

    def __post_init__(self):
        _check(self.sigma > 0 and math.isfinite(self.sigma), "aitm.sigma", "must be > 0")
        _check(self.eps_max >= 0, "aitm.eps_max", "must be >= 0")
        for name in ("lr_in", "lr_out", "lr_linear"):
            value = getattr(self, name)
            _check(0 <= value <= 1, f"aitm.{name}", f"must lie in [0, 1], got {value}")
        _check(self.neighbours >= 1, "aitm.neighbours", "must be >= 1")
        _check(self.linear_regularisation >= 0, "aitm.linear_regularisation", "must be >= 0")
        _check(all(s > 0 and math.isfinite(s) for s in self.input_scale), "aitm.input_scale",
               "every weight must be finite and > 0")
        _check(self.close_update in ("half", "mean"), "aitm.close_update",
               f"must be 'half' or 'mean', got {self.close_update!r}")
        _check(self.index_min_nodes >= 2, "aitm.index_min_nodes", "must be >= 2")
        _check(1 <= self.index_dims <= 4, "aitm.index_dims", "must lie in 1..4")


@dataclass(frozen=True)
class AIMConfig:
    """Averaging Inverse Model (§3.4, §4.4.1, Alg. 4.3/4.4, Table 5.3, reference thresholds).

    ``change_threshold``: a change dimension trains its prototype when |d_i| > it.
    ``zero_threshold``: a value's sign is 0 when |x| < it (ε_Node, footnote 10).
    ``sticky_threshold``: the query keeps its dimension until the sign flips or
    |difference| < it (ε_Index, footnote 9). ``max_differing_dims``: combinations merge
    when they differ in at most this many dimensions (Table 5.3). ``alternative_ratio``:
    the second combination is an alternative when its average contribution is at least
    this fraction of the best one's (footnote 11).
    """

    change_threshold: float = 0.002
    zero_threshold: float = 0.001
    sticky_threshold: float = 0.01
    max_differing_dims: int = 1
    alternative_ratio: float = 0.5
    # Improvement of the alternative choice (§6.2, problem 2): the closeness of alternatives
    # is measured only over these precondition dimensions (e.g. positions, not the
    # directly controllable velocities). Empty = all dimensions (thesis).
    choice_dims: tuple[int, ...] = ()
    # Same improvement: with no second dimension to plan for, choose the alternative
    # closest to the current preconditions (less circling) instead of always the first.
    prefer_nearest_alternative: bool = False
    # Improvement of the merging (§6.2 problem 1, "loosing zero dimensions"; §7.1 "more
    # sophisticated merging strategies"): where merged combinations disagree (a 0 sign
    # merged with + or -), the merged value is the average of the members that agree with
    # the combination with the most zeros, so a strong off-centre push cannot pull a
    # centred precondition off zero. False = the weighted average over all members.
    keep_zero_dims: bool = False

    def __post_init__(self):
        for name in ("change_threshold", "zero_threshold", "sticky_threshold"):
            _check(getattr(self, name) >= 0, f"aim.{name}", "must be >= 0")
        _check(self.max_differing_dims >= 0, "aim.max_differing_dims", "must be >= 0")
        _check(0 <= self.alternative_ratio <= 1, "aim.alternative_ratio",
               "must lie in [0, 1]")
        _check(all(i >= 0 for i in self.choice_dims), "aim.choice_dims",
               "indices must be >= 0")


@dataclass(frozen=True)
class GatingConfig:
    """Gating (object-state) model (§4.3, Table 5.3): an object changed when
    |change| > ``change_threshold`` (ε_change)."""

    change_threshold: float = 0.0

    def __post_init__(self):
        _check(self.change_threshold >= 0, "gating.change_threshold", "must be >= 0")


@dataclass(frozen=True)
class InteractionConfig:
    """Interaction-state model (§3.2, §4.2, Table 5.3): a feature changed in an episode
    when |Pre - Post| > ``noise_threshold`` (ε_noise, eq. 3.2); Abstract Collections with
    fewer than ``min_episodes`` episodes are ignored by the selector (ε_min).

    Table 5.3's ε_noise = 0.01 belongs to a 10 Hz frame; at our 100 Hz frame the actuator
    moves 0.005 m per frame at full speed, so 0.01 would never register a change. 0.001 is
    the value the thesis's reference implementation uses at 100 Hz."""

    noise_threshold: float = 0.001
    min_episodes: int = 1

    def __post_init__(self):
        _check(self.noise_threshold >= 0, "interaction.noise_threshold", "must be >= 0")
        _check(self.min_episodes >= 0, "interaction.min_episodes", "must be >= 0")


@dataclass(frozen=True)
class MoveToTargetConfig:
    """Move-to-target (§4.2.3, §4.3.2, Appendix A.1, Table 5.3), metres and m/s.

    Circle at ``circle_min_distance``..``circle_max_distance`` from the object while
    farther than ``close_distance`` (ε_close, footnote 7) from the goal point; approach it
    directly below that; push once closer than ``close_enough`` (ε_closeEnough, footnote 8).
    """

    circle_min_distance: float = 0.04
    circle_max_distance: float = 0.06
    close_distance: float = 0.1
    close_enough: float = 0.01
    push_speed: float = 0.3
    circling_speed: float = 0.4

    def __post_init__(self):
        _check(0 <= self.circle_min_distance <= self.circle_max_distance,
               "move_to_target.circle_min_distance", "must lie in [0, circle_max_distance]")
        for name in ("close_distance", "close_enough", "push_speed", "circling_speed"):
            _check(getattr(self, name) > 0, f"move_to_target.{name}", "must be > 0")


@dataclass(frozen=True)
class SimulationConfig:
    """The simulation settings of Table 5.3 the models were evaluated with."""

    step_size: float = 0.001
    real_time_update_rate: float = 500.0
    model_rate_hz: float = 100.0
    decimals: int = 3

    def __post_init__(self):
        for name in ("step_size", "real_time_update_rate", "model_rate_hz"):
            _check(getattr(self, name) > 0, f"simulation.{name}", "must be > 0")
        _check(self.decimals >= 0, "simulation.decimals", "must be >= 0")


@dataclass(frozen=True)
class ModelConfig:
    """The whole config tree of one model run."""

    name: str = "thesis"
    aitm: AITMConfig = field(default_factory=AITMConfig)
    aim: AIMConfig = field(default_factory=AIMConfig)
    gating: GatingConfig = field(default_factory=GatingConfig)
    interaction: InteractionConfig = field(default_factory=InteractionConfig)
    move_to_target: MoveToTargetConfig = field(default_factory=MoveToTargetConfig)
    simulation: SimulationConfig = field(default_factory=SimulationConfig)

    def to_dict(self) -> dict:
        """Plain nested dict (tuples as lists), the inverse of ``from_dict``."""
        return to_plain(self)

    @classmethod
    def from_dict(cls, data: dict) -> ModelConfig:
        """Build from a (possibly partial) nested dict; missing keys keep their defaults.
        Unknown keys and values of the wrong type raise ``ConfigError`` naming the key."""
        return from_plain(cls, data)


def to_plain(value):
    """A config dataclass (any section) as nested dicts and lists."""
    if dataclasses.is_dataclass(value):
        return {f.name: to_plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, tuple):
        return [to_plain(v) for v in value]
    return value


def from_plain(cls, data, prefix: str = ""):
    """The config dataclass ``cls`` (any section) from a partial nested dict; errors name
    the key, prefixed by ``prefix`` (e.g. "aitm.")."""
    if not isinstance(data, dict):
        raise ConfigError(f"{prefix.rstrip('.') or 'config'}: expected a mapping, got "
                          f"{type(data).__name__}")
    hints = typing.get_type_hints(cls)
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - known)
    if unknown:
        key = f"{prefix}{unknown[0]}"
        raise ConfigError(f"{key}: unknown key (known: {', '.join(sorted(known))})")
    values = {name: _convert(hints[name], value, f"{prefix}{name}")
              for name, value in data.items()}
    return cls(**values)


def _convert(hint, value, key: str):
    if dataclasses.is_dataclass(hint):
        return from_plain(hint, value, key + ".")
    origin = typing.get_origin(hint)
    if origin is tuple:
        item_type = typing.get_args(hint)[0]
        if not isinstance(value, list | tuple):
            raise ConfigError(f"{key}: expected a list, got {type(value).__name__}")
        return tuple(_convert(item_type, v, f"{key}[{i}]") for i, v in enumerate(value))
    if origin is types.UnionType:
        raise ConfigError(f"{key}: unsupported field type {hint}")
    if hint is bool:
        ok = isinstance(value, bool)
    elif hint is int:
        ok = isinstance(value, int) and not isinstance(value, bool)
    elif hint is float:
        ok = isinstance(value, int | float) and not isinstance(value, bool)
        value = float(value) if ok else value
    else:
        ok = isinstance(value, hint)
    if not ok:
        raise ConfigError(f"{key}: expected {hint.__name__}, got {type(value).__name__} "
                          f"({value!r})")
    return value


def thesis_config() -> ModelConfig:
    """Table 5.3 and the reference implementation, unchanged."""
    return ModelConfig(name="thesis")


def default_config() -> ModelConfig:
    """pushlearn's improved learners (issue 4 "Better learners").

    AITM switches chosen on the gating model's push task (scripts/bench/bench_models.py
    protocol, default gating design; mean final block error over the 21 test positions
    after 30 training runs, 3 folds unless noted): linear maps on 0.017 m, off 0.028 m;
    "mean" absorption 0.013 m, eq. 4.15's halving 0.016 m; eps_max 0.005 needs 96 predictor
    nodes where 0.001 needs 150, at 0.017 vs 0.019 m; with linear maps on, mixing 2 nodes
    beat mixing 4 or 6 (0.016 / 0.017 / 0.020 m), so ``neighbours`` stays 2; sigma 0.03,
    0.08 and 0.12 were no better than 0.05. The chosen set, 6 folds: 0.037 m after 5 runs,
    0.014 m / 0.039 rad after 30, 58 predictor nodes. Model designs override single
    learners where they measured better (e.g. the gating predictor's lr_linear).
    The AIM switches stay off: ``prefer_nearest_alternative`` changed no move-to-target run
    of either model (8 training runs, 4 targets: same frames to every target);
    ``keep_zero_dims`` (4 targets x 3 starts jittered by 0.02 m, all reached) needed 1324
    instead of 1216 mean frames with the gating model, 1355 instead of 1364 with the
    interaction model.
    """
    return ModelConfig(
        name="default",
        aitm=AITMConfig(
            neighbours=2,
            lr_linear=0.5,
            linear_regularisation=0.02,
            inherit_linear_map=True,
            close_update="mean",
            eps_max=0.005,
            label_insertion=True,
        ),
    )


_PRESETS = {"thesis": thesis_config, "default": default_config}


def preset_names() -> tuple[str, ...]:
    return tuple(_PRESETS)


def preset(name: str) -> ModelConfig:
    """The named config tree: ``thesis`` or ``default``."""
    try:
        return _PRESETS[name]()
    except KeyError:
        raise ConfigError(f"unknown preset '{name}' (known: {', '.join(_PRESETS)})") from None
