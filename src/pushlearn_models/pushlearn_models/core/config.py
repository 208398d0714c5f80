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
    # Classification, a sample too close to the winner (eq. 4.14): "half" = eq. 4.15 on the
    # label, read back truncated to an integer (the reference implementation: the winner of
    # label 0 taught label 1 holds 0.5 and still answers 0); "replace" = the winner takes the
    # sample's label (a class label has no halfway point).
    label_absorption: str = "half"
    # Nearest-node search: below ``index_min_nodes`` nodes brute force, above it a cell hash
    # over the ``index_dims`` input dimensions of largest spread (sublinear query cost).
    index_min_nodes: int = 8192
    index_dims: int = 3
    # Adaptation dead zone: the winner adapts (eq. 4.12) only when the network's error
    # |y_net(x) - y| is at least this; 0 = on every sample, as eq. 4.12. An error at rounding
    # level (a kinematic actuator repeats its displacement to 1e-16 m) then leaves the network
    # unchanged, so a repeated query is answered from the last one (``AITM.version``).
    adapt_tolerance: float = 0.0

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
        _check(self.label_absorption in ("half", "replace"), "aitm.label_absorption",
               f"must be 'half' or 'replace', got {self.label_absorption!r}")
        _check(self.index_min_nodes >= 2, "aitm.index_min_nodes", "must be >= 2")
        _check(1 <= self.index_dims <= 4, "aitm.index_dims", "must lie in 1..4")
        _check(self.adapt_tolerance >= 0, "aitm.adapt_tolerance", "must be >= 0")


@dataclass(frozen=True)
class AIMConfig:
    """Averaging Inverse Model (§3.4, §4.4.1, Alg. 4.3/4.4, Table 5.3, reference thresholds).

    ``change_threshold``: a change dimension trains its prototype when |d_i| > it.
    ``zero_threshold``: a value's sign is 0 when |x| <= it (ε_Node, footnote 10; the
    reference implementation's boundary, the printed footnote has |x| < it).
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


# Layout of the learners' input vectors (config indices point into them): the gating
# model's relative features of Table 4.4 and the interaction model's situation vector
# (Table 4.2 features, local action, distance, closing; ``interaction.SITUATION_NAMES``).
N_RELATIVE_FEATURES = 8
N_SITUATION = 12
ALL_RELATIVE_FEATURES = tuple(range(N_RELATIVE_FEATURES))
# The interaction model's reference inputs: interaction state and local action (§4.2).
ALL_PRECONDITIONS = tuple(range(10))


def _check_inputs(section: str, name: str, inputs: tuple[int, ...], scale: tuple[float, ...],
                  length: int, allow_empty: bool = False) -> None:
    """``inputs`` index a vector of ``length``; ``scale`` is empty or one weight per input."""
    _check((allow_empty or inputs) and all(0 <= i < length for i in inputs),
           f"{section}.{name}_inputs", f"must be {'' if allow_empty else 'non-empty '}"
           f"indices into the {length} inputs, got {inputs}")
    _check(not scale or len(scale) == len(inputs), f"{section}.{name}_scale",
           f"needs one weight per entry of {name}_inputs ({len(inputs)}), got {len(scale)}")
    _check(all(w > 0 and math.isfinite(w) for w in scale), f"{section}.{name}_scale",
           "every weight must be finite and > 0")


def _check_decimals(key: str, decimals: int | None) -> None:
    _check(decimals is None or decimals >= 0, key, "must be >= 0 or null (no rounding)")


@dataclass(frozen=True)
class GatingConfig:
    """Gating (object-state) model (§4.3, Alg. 4.2, Table 5.3). Defaults = the thesis and
    its reference implementation; ``default_config`` says which improvement each other
    value implements.

    ``change_threshold``: an object changed when |change| > it (ε_change, "set according to
    the noise level", §4.3). ``gate``: "aitm" (AITM classifier on ``gate_inputs``, thesis)
    or "distance" (``gating.DistanceGate``). ``gate_inputs`` / ``predictor_inputs``:
    indices into the Table 4.4 feature vector fed to the gate / predictor AITMs;
    ``*_scale``: per-input metric weights (AITM ``input_scale``, empty = Euclidean).
    ``predictor_lr_linear``: η_A of the predictors (null = ``aitm.lr_linear``).
    ``predictor_lr_out``: η_out of the predictors (null = ``aitm.lr_out``).
    ``predictor_lr_in``: η_in of the predictors (null = ``aitm.lr_in``).
    ``predictor_sigma``: σ of the predictors' output weights (eq. 4.10; null =
    ``aitm.sigma``).
    ``decimals``: rounding of observed poses, features and changes (reference: 3, §5.1.2;
    null = full precision). ``observed_velocity``: an observed object's velocity in the
    features is the displacement between its last two observed poses (§4.3.1, "the finite
    difference of the current and last position", the reference implementation); false =
    the velocity its world state carries. ``nearest_alternative``: pursue the AIM
    alternative whose actuator position is nearest to the actuator (else the AIM's choice,
    §4.4.1).
    ``direct_push_rule``: when a direct approach that the gate says touches the object is
    still taken (§4.3.2) — "target": the predicted push reduces ‖difference‖ (reference
    implementation); "dimension": it reduces the difference in the AIM's dimension.
    """

    change_threshold: float = 0.0
    gate: str = "aitm"
    gate_inputs: tuple[int, ...] = ALL_RELATIVE_FEATURES
    gate_scale: tuple[float, ...] = ()
    predictor_inputs: tuple[int, ...] = ALL_RELATIVE_FEATURES
    predictor_scale: tuple[float, ...] = ()
    predictor_lr_linear: float | None = None
    predictor_lr_out: float | None = None
    predictor_lr_in: float | None = None
    predictor_sigma: float | None = None
    decimals: int | None = 3
    observed_velocity: bool = True
    nearest_alternative: bool = False
    direct_push_rule: str = "target"

    def __post_init__(self):
        _check(self.change_threshold >= 0, "gating.change_threshold", "must be >= 0")
        _check(self.gate in ("aitm", "distance"), "gating.gate",
               f"must be 'aitm' or 'distance', got {self.gate!r}")
        for name in ("gate", "predictor"):
            _check_inputs("gating", name, getattr(self, f"{name}_inputs"),
                          getattr(self, f"{name}_scale"), N_RELATIVE_FEATURES)
        for name in ("predictor_lr_linear", "predictor_lr_out", "predictor_lr_in"):
            value = getattr(self, name)
            _check(value is None or 0 <= value <= 1, f"gating.{name}",
                   "must lie in [0, 1] or be null")
        _check(self.predictor_sigma is None
               or (self.predictor_sigma > 0 and math.isfinite(self.predictor_sigma)),
               "gating.predictor_sigma", "must be > 0 or null")
        _check_decimals("gating.decimals", self.decimals)
        _check(self.direct_push_rule in ("target", "dimension"), "gating.direct_push_rule",
               f"must be 'target' or 'dimension', got {self.direct_push_rule!r}")


@dataclass(frozen=True)
class InteractionConfig:
    """Interaction-state model (§3.2, §4.2, Table 5.3). Defaults = the thesis and its
    reference implementation; ``default_config`` says which improvement each other value
    implements.

    ``noise_threshold``: a feature changed in an episode when |Pre - Post| > it (ε_noise,
    eq. 3.2). Table 5.3's ε_noise = 0.01 belongs to a 10 Hz frame; at our 100 Hz frame the
    actuator moves 0.005 m per frame at full speed, so 0.01 would never register a change;
    0.001 is the value the reference implementation uses at 100 Hz. ``min_episodes``:
    Abstract Collections with fewer episodes are ignored by the selector (ε_min).

    Representation: ``forward_inputs`` / ``selector_inputs`` index the situation vector
    (``interaction.SITUATION_NAMES``) fed to the AC forward AITMs / the ACS; ``*_scale``:
    per-input metric weights (empty = Euclidean). ``other_inputs``: when given, an AC
    predicts the second object's features with a separate AITM on these inputs (local
    feature selection, §3.2.1, §7.1) and ``forward_inputs`` serve the reference object's
    only. ``forward_neighbours`` / ``forward_lr_out``: the AC AITMs' output neighbours and
    η_out (null = the ``aitm`` section's; reference: the winner only, ``aCTestMode =
    WINNER``). ``object_changes``: S is closed over the features of an object.
    ``replay_switches``: when a pair's AC changes between frames, the ACS learns the frame
    before the switch once more. ``nearest_alternative``: of the AIM's two alternatives the
    one whose actuator position is nearer to the actuator. ``decimals``: rounding of
    observed poses, of the second object's position relative to the reference object and
    of the circling distance (reference: 3, §5.1.2; null = full precision).
    ``relative_other_yaw``: an episode's second-object orientation change is that of its
    orientation relative to the reference object, as the reference implementation computes
    episodes (``interaction_state.episode_difference``); false = the change of its own
    orientation. ``zero_push_stops``: a precondition without motion is the zero action at the
    goal point, as the reference implementation's interaction model acts (false = push
    through the object's centre).
    """

    noise_threshold: float = 0.001
    min_episodes: int = 1
    forward_inputs: tuple[int, ...] = ALL_PRECONDITIONS
    forward_scale: tuple[float, ...] = ()
    other_inputs: tuple[int, ...] = ()
    other_scale: tuple[float, ...] = ()
    forward_neighbours: int | None = 1
    forward_lr_out: float | None = None
    selector_inputs: tuple[int, ...] = ALL_PRECONDITIONS
    selector_scale: tuple[float, ...] = ()
    object_changes: bool = False
    replay_switches: bool = False
    nearest_alternative: bool = False
    decimals: int | None = 3
    relative_other_yaw: bool = True
    zero_push_stops: bool = True

    def __post_init__(self):
        _check(self.noise_threshold >= 0, "interaction.noise_threshold", "must be >= 0")
        _check(self.min_episodes >= 0, "interaction.min_episodes", "must be >= 0")
        for name in ("forward", "selector", "other"):
            _check_inputs("interaction", name, getattr(self, f"{name}_inputs"),
                          getattr(self, f"{name}_scale"), N_SITUATION,
                          allow_empty=name == "other")
        _check(self.forward_neighbours is None or self.forward_neighbours >= 1,
               "interaction.forward_neighbours", "must be >= 1 or null")
        _check(self.forward_lr_out is None or 0 <= self.forward_lr_out <= 1,
               "interaction.forward_lr_out", "must lie in [0, 1] or be null")
        _check_decimals("interaction.decimals", self.decimals)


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
    # Improvement "tangent approach" (§6.2: the circling decision costs the most steps):
    # farther than close_distance from the goal point, move straight there when the
    # straight path keeps clear of the object (circle otherwise); nearer, such a path is
    # taken without asking contact_predicted.
    straight_approach: bool = False
    # Improvement "approach along the push" (move_to_target.plan_action): approach a point
    # this far (m) behind the goal point on the push line; 0 = the goal point itself.
    approach_standoff: float = 0.0
    # Improvement "steer along the push line" (§6.2, move_to_target.plan_action, with
    # approach_standoff > 0): an actuator within close_enough of the goal point along the
    # push line and less than this far (m) beside it pushes on, steering back onto the
    # line; 0 = it backs off to the approach point once close_enough beside it.
    push_line_band: float = 0.0

    def __post_init__(self):
        _check(0 <= self.circle_min_distance <= self.circle_max_distance,
               "move_to_target.circle_min_distance", "must lie in [0, circle_max_distance]")
        for name in ("close_distance", "close_enough", "push_speed", "circling_speed"):
            _check(getattr(self, name) > 0, f"move_to_target.{name}", "must be > 0")
        _check(self.approach_standoff >= 0, "move_to_target.approach_standoff", "must be >= 0")
        _check(self.push_line_band >= 0, "move_to_target.push_line_band", "must be >= 0")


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
        """Build from a (possibly partial) nested dict. Missing keys take the values of the
        preset that ``data["name"]`` names (``{"name": "default", "aitm": {"sigma": 0.1}}``
        is the default preset with another sigma), else the field defaults (the thesis's
        values). Unknown keys and values of the wrong type raise ``ConfigError`` naming the
        key."""
        name = data.get("name") if isinstance(data, dict) else None
        if name in _PRESETS:
            data = _overlay(to_plain(preset(name)), data)
        return from_plain(cls, data)


def to_plain(value):
    """A config dataclass (any section) as nested dicts and lists."""
    if dataclasses.is_dataclass(value):
        return {f.name: to_plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, tuple):
        return [to_plain(v) for v in value]
    return value


def _overlay(base: dict, data: dict) -> dict:
    """``base`` with every key of ``data`` put over it, nested mappings key by key."""
    merged = dict(base)
    for key, value in data.items():
        below = merged.get(key)
        merged[key] = (_overlay(below, value) if isinstance(below, dict)
                       and isinstance(value, dict) else value)
    return merged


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
        args = [a for a in typing.get_args(hint) if a is not type(None)]
        if len(args) != 1 or len(typing.get_args(hint)) != 2:
            raise ConfigError(f"{key}: unsupported field type {hint}")
        return None if value is None else _convert(args[0], value, key)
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
    0.08 and 0.12 were no better than 0.05. The chosen set with the gating section below,
    learning-curve folds 0-19 (``evaluate --simulate learning_curve --folds 20``): 0.049 m /
    0.16 rad after 5 runs, 0.0146 m / 0.031 rad after 30, 81 predictor nodes (before the
    push-direction weight x 40 and the predictors' η_out: 0.049 m / 0.17 rad, 0.0161 m /
    0.040 rad, 64 nodes). Model designs override single learners where they measured better
    (e.g. the gating predictor's lr_linear and lr_out).
    The AIM switches stay off: ``prefer_nearest_alternative`` changed no move-to-target run
    of either model (8 training runs, 4 targets: same frames to every target);
    ``keep_zero_dims`` (4 targets x 3 starts jittered by 0.02 m, all reached) needed 1324
    instead of 1216 mean frames with the gating model, 1355 instead of 1364 with the
    interaction model.
    Move-to-target (``move_to_target`` below; 4 targets, exact protocol / ±5 mm start
    jitter x 5, mean frames; before: the reference's 0.3 / 0.4 m/s and Alg. A.1 circling,
    gating 1211 / 1239 frames (4/4, 20/20), interaction 1324 / 1406 (4/4, 20/20)). Pushing
    and circling at 0.5 m/s alone: gating 862 / 1104 frames but 17/20 jittered, interaction
    1072 jittered, 19/20 — the misses stall beside the long side of the block with the goal
    point on the actuator's bearing but 0.12 m away, Alg. A.1 turning back and forth around
    it, or alternate between a refused direct approach and circling's back-off next to a
    goal point that lies inside the contact margin (the straight approach alone: gating
    1/4 exact). With the straight approach and the approach along the push: gating 891 / 889
    frames (4/4, 20/20), interaction 821 / 819 (4/4, 20/20). A standoff of 0.015 m missed
    one exact target (gating); keeping the circling direction with hysteresis changed no
    run. Later measurements (learners of main 8eab969; exact protocol / ±5 mm start jitter
    x 10, mean frames with a miss counted as 3000): gating 846.5 / 936.9 (4/4, 39/40),
    interaction 821.2 / 831.9 (4/4, 40/40); the gating miss alternated for 2100 frames
    between an approach the gate refused 0.035 m from the block and circling's back-off,
    0.0078 m / 0.0086 rad from the target. Taking a clear straight path within
    close_distance without the gate (``straight_approach``): gating 842.5 / 904.0 (4/4,
    40/40); interaction unchanged (it has no gate). Where the frames went (gating, exact):
    turning the block by π for target 4 took 522 push and 263 approach frames — every
    3-5 push frames the turning goal point left the actuator close_enough beside the push
    line, and it backed off to the approach point and came back. Steering back onto the
    line while pushing (``push_line_band`` 0.02, sideways part beside / 0.04): gating 736.0
    / 794.8 (4/4, 40/40; per target 623 / 484 / 625 / 1212 exact), interaction 675.0 /
    733.9 (4/4, 40/40; 626 / 486 / 628 / 960); jitter x 20: gating 799.9 (80/80),
    interaction 752.8 (80/80). Circling 0.03-0.05 m from the block (Alg. A.1:
    0.04-0.06 m) on top: gating 715.5 exact (per target 610 / 478 / 615 / 1159), 756.3
    jittered x 20 (80/80); interaction 691.8 (718 / 475 / 618 / 956), 742.0 (80/80); with
    jitter x 10 gating 764.1, interaction 728.3 (40/40 each). An approach standoff of
    0.025 m instead of 0.03 (band 0.04-0.06): gating 1016.0 exact / 837.6 jittered x 10,
    interaction 768.0 / 777.0. The outcome is sensitive to the band and
    gain: band 0.02 with sideways part beside / 0.02: gating 791.5 / 853.5, interaction
    809.0 / 832.7 (39/40); band 0.03, beside / 0.06: gating 823.8 / 759.5, interaction
    778.8 / 856.4; a band of 0.02-0.05 that also starts pushes off the line (not only at
    the goal point) added 90 frames to target 3 (the block drifted sideways) and missed
    targets. Tried and dropped (before the clear-path rule, jitter x 3): translating
    before turning (yaw difference x 0.25 / x 0.5 in the inverse model's query; gating
    2/4 and 3/4 exact), slowing pushes near the target (speed x sqrt(remaining /
    0.03-0.05 m), at least x 0.2: +30 to +130 frames, gating); faster circling is capped
    by the world (0.5 m/s, §4.1.2).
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
            label_absorption="replace",
            adapt_tolerance=1e-9,
        ),
        gating=GatingConfig(
            # Improvement "a gate that generalises" (§6.1.2, §6.1.4): the DistanceGate learns
            # the contact boundary on the distance feature from one push instead of
            # memorising nodes.
            gate="distance",
            # Improvement "feature scaling / metric adaptation" (§6.1, §7.1): the predictor
            # sees the contact geometry — closing speed, relative position and the push
            # direction in the object frame (features CLOSING, REL_X, REL_Y, REL_VX, REL_VY)
            # — with the per-frame closing speed (~0.005 m) weighted x 20 to the order of the
            # positions and the push direction x 40, so that direction and closing take
            # part in the metric; the constant ids and the distance (redundant with the
            # relative position) are dropped. Weights chosen on held-out training data
            # (learning-curve folds 20-39, whose random training offsets the report's folds
            # 0-19 do not use; mean final block error over the 21 test positions after 30 /
            # 5 training runs): direction x 20 0.0163 m / 0.037 rad / 0.050 m, x 40
            # 0.0150 / 0.030 / 0.046, x 60 0.0164 / 0.032 / 0.049. With direction x 20:
            # closing x 10 0.0164 / 0.038; position x 0.5 0.0167 / 0.038 / 0.043, x 2
            # 0.0147 / 0.045 / 0.059. With x 40: closing x 40 0.0171 / 0.037, the distance
            # as a sixth input 0.0150 / 0.030 (no better).
            predictor_inputs=(3, 4, 5, 6, 7),
            predictor_scale=(20.0, 1.0, 1.0, 40.0, 40.0),
            # Full precision: rounding a 0.005 m change to 0.001 m is a 10 % error per
            # frame. The thesis's rounding also hid the simulator's settling jitter (a
            # resting PyBullet block moves up to 7e-6 m per frame after a reset); ε_change
            # "set according to the noise level" (§4.3) has to do that instead, or the gate
            # learns contact from jitter.
            decimals=None,
            change_threshold=1e-4,
            # The block's velocity in the features is the one its world state carries (the
            # simulator's), not the finite difference of its last two observed poses
            # (§4.3.1): every figure of this section was measured with it.
            observed_velocity=False,
            # Improvement "local linear maps that actually learn, made stable" (§6.3): the
            # shared default (2 neighbours, A regularisation 0.02) with a slower A rate for
            # the predictors. 6 folds, 30 runs: lr_linear 0.3 -> 0.013 m / 0.033 rad,
            # 0.4 -> 0.015 m / 0.040 rad, 0.5 (shared default) -> 0.014 m / 0.039 rad.
            predictor_lr_linear=0.3,
            # Same improvement, "nodes that actually learn" (§6.3): the winning predictor
            # node's output follows the samples it wins (η_out of eq. 4.12), so a node
            # created at contact onset does not keep that frame's change for good. Folds
            # 20-39 with the weights above, after 30 / 5 runs: η_out 0 -> 0.0150 m /
            # 0.030 rad / 0.046 m, 0.015 -> 0.0143 / 0.030 / 0.045, 0.03 -> 0.0136 /
            # 0.030 / 0.046, 0.05 -> 0.0143 / 0.033 / 0.046, 0.1 -> 0.0144 / 0.033 / 0.048
            # (0.1 with η_out on the actuator model as well). The actuator model keeps
            # η_out = 0 (its linear map alone is exact).
            predictor_lr_out=0.03,
            # Same improvement, node inputs that learn (η_in of eq. 4.12, with w_out moved
            # along A so that the node's map stays where it was) and a wider output
            # interpolation of the predictors (σ of eq. 4.10, "output interpolation", §6.3).
            # Three sets of 20 learning-curve folds (0-19, 20-39, 40-59), mean final block
            # error over the 21 test positions after 30 / 5 runs: before 0.0148 / 0.0138 /
            # 0.0156 m, 0.0327 / 0.0318 / 0.0323 rad, 0.0475 / 0.0444 / 0.0451 m; η_in 0.01
            # with σ 0.065: 0.0142 / 0.0129 / 0.0142 m, 0.0331 / 0.0308 / 0.0320 rad,
            # 0.0405 / 0.0448 / 0.0459 m, 79 predictor nodes instead of 77. η_in 0.01 alone:
            # 0.0137 / 0.0134 / 0.0142 m but 0.0326 / 0.0335 / 0.0345 rad; σ 0.08 alone:
            # 0.0151 / 0.0138 / 0.0149 m, 0.0354 / 0.0297 / 0.0284 rad; η_in 0.02 (folds
            # 0-19, 20-39): 0.0146 / 0.0123 m, 0.0387 / 0.0293 rad. Move to target
            # (evaluate --simulate move_to_target,move_to_target_jitter, 10 jittered
            # repetitions): 715.8 / 762.6 mean frames, 20/20 and 40/40, against 715.5 /
            # 764.1 without.
            predictor_lr_in=0.01,
            predictor_sigma=0.065,
            # Move-to-target (§6.2, problem 2: the network "might choose a bad
            # precondition"): of the two alternatives, pursue the one the actuator is nearer
            # to. The thesis's choice (closeness to the next dimension's alternatives) flips
            # whenever two differences swap their order, and an actuator circling towards
            # the side chosen a moment ago never arrives; the nearest alternative stays the
            # nearest while the actuator approaches it.
            nearest_alternative=True,
            # Same section: the AIM picked the preconditions to reduce one dimension; a push
            # towards them is wanted when it reduces that dimension, even if it costs
            # another one for a while (the whole-norm rule deadlocks: circling backs off,
            # the approach is refused).
            direct_push_rule="dimension",
        ),
        interaction=InteractionConfig(
            # Improvement "combine both concepts" (§7.1: a gating function reduces the
            # number of ACs): S is taken per object — nothing / the actuator / the block /
            # both moved — so the ACS chooses between at most four ACs instead of ~16
            # feature subsets, most of them slight variants of the same push (§6.1.1: a
            # wrong AC ruins an open-loop run).
            object_changes=True,
            # Improvement "the ACS gets the information the gate has" (§6.1.1, §6.1.2):
            # distance and closing speed (per frame, like a distance) decide contact; the
            # actuator position in the block frame (weight 0.3 relative to them) and the
            # action (0.02: 0.5 m/s -> 0.01) only refine it; the always-zero reference pose
            # and the actuator's yaw are dropped. The ids (integers, weight 1 relative) keep
            # pairs of different objects apart, like the gating model's object groups
            # (§4.3). All weights are x10 so that the last free frame before contact (gap
            # ~0.003 m) lies farther than the AITM's eps_max from the first contact frame:
            # within eps_max a classifier overwrites the winner's label (eq. 4.15) and the
            # two would keep relabelling one node. Inputs: id_ref, id_other, other_x,
            # other_y, distance, closing, action_x, action_y.
            selector_inputs=(0, 1, 5, 6, 10, 11, 8, 9),
            selector_scale=(10.0, 10.0, 3.0, 3.0, 10.0, 10.0, 0.2, 0.2),
            # Improvement "local feature selection in the ACs" (§3.2.1, §7.1) with feature
            # scaling (§6.1): the block's change is learned from the contact geometry — the
            # actuator's position in the block frame (weight 3) and the push direction in
            # that frame (the action, m/s) — and the actuator's own change from the local
            # action alone (weight 10), like the gating model's actuator model (§4.3). With
            # the linear maps of the default AITM the latter is learned exactly
            # (d = A · action · dt). Inputs: id_ref, id_other, other_x, other_y, action_x,
            # action_y; other: id_ref, id_other, action_x, action_y.
            forward_inputs=(0, 1, 5, 6, 8, 9),
            forward_scale=(1.0, 1.0, 3.0, 3.0, 1.0, 1.0),
            other_inputs=(0, 1, 8, 9),
            other_scale=(1.0, 1.0, 10.0, 10.0),
            # Improvement "output interpolation over more neighbours" (§6.3): the AC outputs
            # mix the 4 nearest nodes (eq. 4.9/4.10) instead of the nearest only (push task,
            # 3 folds, after 30 runs: 4 nodes 0.020 m / 0.057 rad, 2 nodes 0.021 m /
            # 0.065 rad).
            forward_neighbours=4,
            # Improvement "nodes that actually learn" (§6.3): the winner's output follows
            # the samples it wins (η_out = 0.1, eq. 4.12). With η_out = 0 a node keeps the
            # change of the first sample that created it — at contact onset 0.0046 m
            # instead of the 0.0050 m of the steady push that follows, which no later
            # sample corrects because its error stays below ε_ITM (eq. 4.13): 0.025 m after
            # one centre push. The actuator's part keeps η_out = 0: its linear map alone is
            # exact there.
            forward_lr_out=0.1,
            # Improvement "a selector that generalises" (§6.1.3, §6.3: the classifier
            # inserts only on errors, so after the first contact sample its boundary lies
            # midway between that node and the last free-motion node, tens of frames too
            # early): the sample before a change of AC is learned again and, now
            # misclassified, becomes a node; the boundary then lies between two consecutive
            # frames.
            replay_switches=True,
            # Improvement of the alternative choice (§6.2, problem 2): the AIM picks the
            # alternative that suits the next biggest difference, which flips as the block
            # moves; the actuator then circles the 0.5 m block from one alternative to the
            # other and back (~250 frames each way) for a few frames of pushing. Taking the
            # nearer one avoids the detour.
            nearest_alternative=True,
            # Full precision: rounding a 0.005 m change to 0.001 m is a 10 % error per
            # frame.
            decimals=None,
            # With S closed over each object (object_changes), the actuator's part would
            # otherwise have to learn the block's turn (d_7 = -d_4) from the action alone;
            # its own orientation does not change.
            relative_other_yaw=False,
            # A zero push cannot move the block; the default keeps pushing through its
            # centre.
            zero_push_stops=False,
        ),
        move_to_target=MoveToTargetConfig(
            # Pushing at the training pushes' speed (§5.3: 0.5 m/s), the model's predictions
            # hold there; circling as fast.
            push_speed=0.5,
            circling_speed=0.5,
            # Improvement "tangent approach": straight to the goal point where that path
            # keeps clear of the block, Alg. A.1 circling only around it.
            straight_approach=True,
            # Improvement "approach along the push": approach 0.03 m behind the goal point.
            approach_standoff=0.03,
            # Improvement "steer along the push line": keep pushing up to 0.02 m beside it.
            push_line_band=0.02,
            # Circling (Alg. A.1) 0.03-0.05 m from the block instead of 0.04-0.06 m: a
            # shorter way round.
            circle_min_distance=0.03,
            circle_max_distance=0.05,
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
