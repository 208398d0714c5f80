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

from .features import REL_X, REL_Y
from .frame_mirror import MIRROR_AXES
from .interaction_state import OTHER_YAW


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
    # Improvement "insertion that does not grow linearly with experience" (§6.1, §6.3): a
    # node is inserted where the error |y_net - y| exceeds this multiple of eps_ITM (eqs.
    # 4.13, 4.16); 1 = the thesis.
    insertion_factor: float = 1.0
    # ... from the moment the network holds this many nodes on (0 = from the start): the
    # first samples of a new network keep eq. 4.13 as printed, so early learning (a few
    # training runs) is that of the thesis's rule.
    insertion_factor_nodes: int = 0
    # Output weights by support: the eq. 4.10 weight of each mixed node times the number of
    # samples it was learned from (``AITM.support``) to this power, in predictions (learning
    # mixes as eq. 4.9); null = eq. 4.10 alone (the thesis).
    support_exponent: float | None = None
    # Improvement "an insertion threshold that does not coarsen tenfold with the turn rate"
    # (§6.1, §6.3): eps_ITM of eq. 4.16 is at most this (null = eq. 4.16 unbounded, the
    # thesis). Its decade steps make a sample of |y| >= 0.01 (a block turning 0.01 rad per
    # frame) ten times harder to insert than one just below.
    insertion_threshold_max: float | None = None
    # Improvement "a linear map trusted only near its node" (§6.3): a sample farther than
    # this from the winner's input (the scaled metric of eq. 4.11) becomes a node whatever
    # its error (eq. 4.13 inserts only on the error, which the winner's linear map, fitted
    # over the nearest samples, can keep below eps_ITM far from the node); null = eq. 4.13
    # alone (the thesis).
    insertion_reach: float | None = None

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
        _check(self.insertion_factor > 0 and math.isfinite(self.insertion_factor),
               "aitm.insertion_factor", "must be > 0")
        _check(self.insertion_factor_nodes >= 0, "aitm.insertion_factor_nodes",
               "must be >= 0")
        _check_exponent("aitm.support_exponent", self.support_exponent)
        _check_positive("aitm.insertion_threshold_max", self.insertion_threshold_max)
        _check_positive("aitm.insertion_reach", self.insertion_reach)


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
# (Table 4.2 features, local action, distance, closing, gap; ``interaction.SITUATION_NAMES``).
N_RELATIVE_FEATURES = 8
N_SITUATION = 13
ALL_RELATIVE_FEATURES = tuple(range(N_RELATIVE_FEATURES))
# The interaction model's reference inputs: interaction state and local action (§4.2).
ALL_PRECONDITIONS = tuple(range(10))
# move_to_target.YawFollower keeps a yaw difference up to pi + this (rad) on its branch.
SEAM_MARGIN_MAX = 0.5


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


def _check_share(key: str, share: float | None) -> None:
    _check(share is None or 0.0 <= share <= 1.0, key, f"must be null or in [0, 1], got "
           f"{share!r}")


def _check_positive(key: str, value: float | None) -> None:
    """An optional factor or bound: > 0 and finite, or null."""
    _check(value is None or (value > 0 and math.isfinite(value)), key, "must be > 0 or null")


def _check_neighbours(key: str, count: int | None) -> None:
    """A number of neighbours: an integer >= 1, or null."""
    _check(count is None or (isinstance(count, int) and not isinstance(count, bool)
                             and count >= 1), key, f"must be an integer >= 1 or null, got "
           f"{count!r}")


def _check_exponent(key: str, exponent: float | None) -> None:
    """A support exponent (``aitm.support_exponent``): >= 0 and finite, or null."""
    _check(exponent is None or (exponent >= 0 and math.isfinite(exponent)), key,
           "must be >= 0 or null")


def _check_rates(config, section: str, rates: tuple[str, ...],
                 sigmas: tuple[str, ...]) -> None:
    """Optional learner overrides of a section: the rates lie in [0, 1], each σ is > 0, or
    null (= the ``aitm`` section's)."""
    for name in rates:
        value = getattr(config, name)
        _check(value is None or 0 <= value <= 1, f"{section}.{name}",
               "must lie in [0, 1] or be null")
    for name in sigmas:
        value = getattr(config, name)
        _check(value is None or (value > 0 and math.isfinite(value)), f"{section}.{name}",
               "must be > 0 or null")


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
    ``object_pairs``: every pair of two movable objects has a gate and a predictor of its
    own, so that an object moving another is learned and predicted (§3.3 "gated per
    pair", the open problem of §3.3.3 / §6.1.4; ``core.object_pairs``), and an object
    that another one blocks has a predictor of the actuator's change of it apart from the
    free object's; false = the thesis's model, in which only the actuator changes objects.
    ``blocked_sigma``: σ of the blocked predictors' output weights (eq. 4.10; null =
    ``predictor_sigma``).
    ``blocked_support``: the blocked predictors weigh each node's output by the samples it
    was learned from to this power (``aitm.support_exponent``): a steady push held by
    another block, learned frame after frame, outweighs the one frame of an impact next to
    it; null = eq. 4.10 alone.
    ``blocked_memory``: the blocked predictors are sample memories
    (``core.sample_memory``) instead of AITMs: every blocked sample is kept (its input after
    the mirror fold, in the blocked AITM's metric: ``predictor_scale`` and 1 for each
    ``blocking`` input) and a blocked block's change is the mean change of this many
    nearest samples (Lau et al.'s k-NN, §2.3.2; ``blocked_sigma`` and ``blocked_support``
    then set nothing); null = the blocked AITMs.
    ``blocked_memory_sigma`` (with ``blocked_memory``): the memory's mean weighs each
    sample by exp(-d^2 / σ^2) of its distance as eq. 4.10 weighs an AITM's nodes; null =
    the plain mean.
    ``mirror``: the predictors learn and predict in one half of the object's frame,
    mirrored about its x axis ("x": where the actuator stands at y < 0), its y axis ("y":
    at x < 0) or both ("xy", one quadrant) (``core.frame_mirror``); the pair predictors
    of ``object_pairs`` likewise, keyed on where the other object stands; "none": the
    whole frame (thesis).
    ``separation_share``: with ``object_pairs``, two movable boxes whose predicted outlines
    overlap (one of them predicted to move) are pushed apart along their separating axis
    until they touch (rigid blocks cannot overlap, ``core.overlap``), the pushed one (the
    effect) taking this share of the depth and its pusher (the cause) the rest; predictions
    only, nothing learned changes; null = overlaps stay.
    ``gate_approach``: where the gate says contact but the object is at rest (its state's
    change per frame at most ``change_threshold``), contact also needs the actuator's step to
    enter the object's outline at this share of its length (n · step <= -share x |step|):
    an actuator passing along an edge or a corner does not push; prediction only (the gate
    learns as before, and move to target still avoids such a pass as a contact); null = the
    gate alone.
    ``insertion_threshold_max``: the ``aitm`` section's ``insertion_threshold_max`` (eq.
    4.16's eps_ITM at most this) for the free objects' predictors alone; the blocked and pair
    predictors of ``object_pairs`` and the actuator model keep the section's; null = the
    section's.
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
    object_pairs: bool = False
    blocked_sigma: float | None = None
    blocked_support: float | None = None
    blocked_memory: int | None = None
    blocked_memory_sigma: float | None = None
    mirror: str = "none"
    separation_share: float | None = None
    gate_approach: float | None = None
    insertion_threshold_max: float | None = None

    def __post_init__(self):
        _check(self.change_threshold >= 0, "gating.change_threshold", "must be >= 0")
        _check_positive("gating.insertion_threshold_max", self.insertion_threshold_max)
        _check_share("gating.separation_share", self.separation_share)
        _check_share("gating.gate_approach", self.gate_approach)
        _check(self.mirror in MIRROR_AXES, "gating.mirror",
               f"must be one of {', '.join(MIRROR_AXES)}, got {self.mirror!r}")
        _check("x" not in self.mirror or REL_Y in self.predictor_inputs, "gating.mirror",
               "about the x axis needs rel_y among gating.predictor_inputs")
        _check("y" not in self.mirror or REL_X in self.predictor_inputs, "gating.mirror",
               "about the y axis needs rel_x among gating.predictor_inputs")
        _check(self.gate in ("aitm", "distance"), "gating.gate",
               f"must be 'aitm' or 'distance', got {self.gate!r}")
        for name in ("gate", "predictor"):
            _check_inputs("gating", name, getattr(self, f"{name}_inputs"),
                          getattr(self, f"{name}_scale"), N_RELATIVE_FEATURES)
        _check_rates(self, "gating", ("predictor_lr_linear", "predictor_lr_out",
                                      "predictor_lr_in"), ("predictor_sigma", "blocked_sigma"))
        _check_exponent("gating.blocked_support", self.blocked_support)
        _check_neighbours("gating.blocked_memory", self.blocked_memory)
        _check_positive("gating.blocked_memory_sigma", self.blocked_memory_sigma)
        _check(self.blocked_memory is not None or self.blocked_memory_sigma is None,
               "gating.blocked_memory_sigma", "needs gating.blocked_memory (the memory it "
               "weighs)")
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
    WINNER``); ``forward_lr_linear`` / ``forward_lr_in`` / ``forward_sigma``: their η_A,
    η_in and σ (eqs. 4.10, 4.12; null = the ``aitm`` section's), as the gating model's
    ``predictor_*``. ``object_changes``: S is closed over the features of an object.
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
    through the object's centre). ``predicted_velocity``: a predicted object carries the
    velocity its predicted change implies, as the gating model's, so that the closing
    speed (eq. 4.6: relative to the reference object) of an open-loop prediction sees the
    block moving; false = the velocity of the state it was predicted from (the reference
    implementation's states carry none). ``mirror``: the ACs' forward models and the ACS
    learn and predict in one half of the reference object's frame, mirrored about its x
    axis ("x": where the second object stands at y < 0; a learner that does not see its
    position: where the action points to y < 0), its y axis ("y": at x < 0) or both ("xy",
    one quadrant) (``interaction.situation_mirror``, ``core.frame_mirror``); the AIM keeps
    the real frame; "none": the whole frame (thesis).
    ``aim_keep_zero_dims``: the ``aim`` section's ``keep_zero_dims`` for this model's AIM
    (null = the section's value). ``insertion_factor``, ``insertion_threshold_max``: the
    ``aitm`` section's values of these for this model's AITMs (null = the section's), as
    ``insertion_factor_nodes`` (the node count from which the factor applies) and
    ``insertion_reach`` (the distance beyond which a sample becomes a node);
    ``insertion_scope`` "reference": for the ACs' forward AITMs of the reference object's
    features alone (the block's change, free and blocked), the selector, the second
    object's (actuator's) parts and the pair learners keeping the section's; null = all.
    ``object_pairs``: the interaction states between two blocks get learners of their own
    (``core.interaction_pairs``: a moving block as the cause of another's change, §3.2 and
    the open problem of §3.3.3 / §6.1.4) instead of the ACs; false = the thesis's, whose ACs
    learn them and whose finalisation takes a block from its state with the actuator.
    ``blocked_forward`` (with ``object_pairs``): a block's episodes with the actuator while
    another block blocks it are learned and predicted by forward AITMs of their own in
    each AC, which also see how near the other block is and where it stands
    (``object_pairs.blocking``), as the gating model's blocked predictors.
    ``separation_share`` (with ``object_pairs``): after the chained prediction of a frame,
    two movable boxes whose predicted outlines overlap are pushed apart until they touch,
    the pushed one taking this share of the depth (``overlap.separate``, as
    ``gating.separation_share``); null = overlaps stay. ``blocked_neighbours`` (with
    ``blocked_forward``): the output nodes the blocked forward AITMs of the reference
    block mix (null: ``forward_neighbours``). ``blocked_range`` (with ``blocked_forward``,
    m): the outline gap below which another block counts as blocking for them (null:
    ``object_pairs.BLOCKING_RANGE``, 0.05 m; larger values change nothing); farther off
    the block is pushed as a free one, by the free forward AITMs. ``blocked_support``
    (with ``blocked_forward``): those AITMs weigh each mixed node's output by the samples
    it was learned from to this power in their predictions (``aitm.support_exponent``, as
    ``gating.blocked_support``); null = eq. 4.10 alone. ``blocked_memory`` (with
    ``blocked_forward``): the blocked forward learner of the reference block's features is
    a sample memory with this many neighbours (``core.sample_memory``, in that AITM's
    metric, as ``gating.blocked_memory``; ``blocked_neighbours`` and ``blocked_support``
    then set nothing for it); null = the blocked forward AITM.
    """

    noise_threshold: float = 0.001
    min_episodes: int = 1
    forward_inputs: tuple[int, ...] = ALL_PRECONDITIONS
    forward_scale: tuple[float, ...] = ()
    other_inputs: tuple[int, ...] = ()
    other_scale: tuple[float, ...] = ()
    forward_neighbours: int | None = 1
    forward_lr_out: float | None = None
    forward_lr_linear: float | None = None
    forward_lr_in: float | None = None
    forward_sigma: float | None = None
    selector_inputs: tuple[int, ...] = ALL_PRECONDITIONS
    selector_scale: tuple[float, ...] = ()
    object_changes: bool = False
    replay_switches: bool = False
    nearest_alternative: bool = False
    decimals: int | None = 3
    relative_other_yaw: bool = True
    zero_push_stops: bool = True
    predicted_velocity: bool = False
    mirror: str = "none"
    aim_keep_zero_dims: bool | None = None
    object_pairs: bool = False
    blocked_forward: bool = False
    insertion_factor: float | None = None
    insertion_threshold_max: float | None = None
    insertion_factor_nodes: int | None = None
    insertion_scope: str | None = None
    insertion_reach: float | None = None
    separation_share: float | None = None
    blocked_neighbours: int | None = None
    blocked_range: float | None = None
    blocked_support: float | None = None
    blocked_memory: int | None = None

    def __post_init__(self):
        _check(self.noise_threshold >= 0, "interaction.noise_threshold", "must be >= 0")
        _check(self.blocked_neighbours is None or self.blocked_neighbours >= 1,
               "interaction.blocked_neighbours", "must be >= 1 or null")
        _check(self.blocked_range is None or self.blocked_range > 0.0,
               "interaction.blocked_range", "must be > 0 (m) or null")
        _check_exponent("interaction.blocked_support", self.blocked_support)
        _check_neighbours("interaction.blocked_memory", self.blocked_memory)
        for key in ("blocked_neighbours", "blocked_range", "blocked_support", "blocked_memory"):
            _check(self.blocked_forward or getattr(self, key) is None, f"interaction.{key}",
                   "needs interaction.blocked_forward (the learners it sets)")
        _check_share("interaction.separation_share", self.separation_share)
        _check(self.object_pairs or self.separation_share is None,
               "interaction.separation_share",
               "needs interaction.object_pairs (the chain it separates)")
        _check(self.mirror in MIRROR_AXES, "interaction.mirror",
               f"must be one of {', '.join(MIRROR_AXES)}, got {self.mirror!r}")
        # the actuator pair's other_yaw is minus the block's world yaw (the actuator's own
        # yaw stays 0): a reflection about the block's axes leaves it as it is, so it has no
        # mirror image in what is observed (interaction.situation_mirror)
        _check(self.mirror == "none" or OTHER_YAW not in (
                   *self.forward_inputs, *self.other_inputs, *self.selector_inputs),
               "interaction.mirror", "cannot mirror other_yaw (situation input 7): remove it "
               "from the forward, other and selector inputs")
        _check(self.object_pairs or not self.blocked_forward, "interaction.blocked_forward",
               "needs interaction.object_pairs (the blocks that block are its pairs)")
        _check(self.min_episodes >= 0, "interaction.min_episodes", "must be >= 0")
        for name in ("forward", "selector", "other"):
            _check_inputs("interaction", name, getattr(self, f"{name}_inputs"),
                          getattr(self, f"{name}_scale"), N_SITUATION,
                          allow_empty=name == "other")
        _check(self.forward_neighbours is None or self.forward_neighbours >= 1,
               "interaction.forward_neighbours", "must be >= 1 or null")
        _check_rates(self, "interaction", ("forward_lr_out", "forward_lr_linear",
                                           "forward_lr_in"), ("forward_sigma",))
        _check_positive("interaction.insertion_factor", self.insertion_factor)
        _check_positive("interaction.insertion_threshold_max", self.insertion_threshold_max)
        _check_positive("interaction.insertion_reach", self.insertion_reach)
        _check(self.insertion_factor_nodes is None or self.insertion_factor_nodes >= 0,
               "interaction.insertion_factor_nodes", "must be >= 0 or null")
        _check(self.insertion_scope in (None, "reference"), "interaction.insertion_scope",
               f"must be \"reference\" or null, got {self.insertion_scope!r}")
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
    # Improvement "one turn direction at the seam" (§6.2, move_to_target.YawFollower): an
    # episode's first yaw difference within seam_margin (rad) of +-pi turns the way of sign
    # seam_direction (+1 counter-clockwise, -1 clockwise, 0 = towards the side of the push
    # line the target lies on, move_to_target.target_side); 0 = the wrapped difference's sign.
    seam_margin: float = 0.0
    seam_direction: int = 0

    def __post_init__(self):
        _check(0 <= self.circle_min_distance <= self.circle_max_distance,
               "move_to_target.circle_min_distance", "must lie in [0, circle_max_distance]")
        for name in ("close_distance", "close_enough", "push_speed", "circling_speed"):
            _check(getattr(self, name) > 0, f"move_to_target.{name}", "must be > 0")
        _check(self.approach_standoff >= 0, "move_to_target.approach_standoff", "must be >= 0")
        _check(self.push_line_band >= 0, "move_to_target.push_line_band", "must be >= 0")
        _check(0 <= self.seam_margin <= SEAM_MARGIN_MAX, "move_to_target.seam_margin",
               f"must lie in [0, {SEAM_MARGIN_MAX}] (the yaw follower's margin)")
        _check(self.seam_direction in (-1, 0, 1), "move_to_target.seam_direction",
               f"must be -1, 0 or 1, got {self.seam_direction}")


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
    """pushlearn's improved learners (issue 4 "Better learners"). docs/tuning.md holds, per
    switch, the measurement that chose its value, the command that reproduces it and the
    commit; the comments below name the idea and the section there."""
    return ModelConfig(
        name="default",
        # tuning.md "AITM section": linear maps, mean absorption, eps_max, neighbours,
        # sigma (kept), label rules, the adaptation dead zone.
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
            # A gate that generalises (§6.1.2): tuning.md "gating.gate".
            gate="distance",
            # Predictor metric on the contact geometry, closing x 20, push direction x 40
            # (§6.1, §7.1): tuning.md "gating.predictor_inputs, gating.predictor_scale".
            predictor_inputs=(3, 4, 5, 6, 7),
            predictor_scale=(20.0, 1.0, 1.0, 40.0, 40.0),
            # Full precision; ε_change above the simulator's settling jitter (§4.3):
            # tuning.md "gating.decimals = null, gating.change_threshold = 1e-4".
            decimals=None,
            change_threshold=1e-4,
            # The block's velocity as its world state carries it (not §4.3.1's finite
            # difference): tuning.md "gating.observed_velocity = false".
            observed_velocity=False,
            # Local linear maps, a slower A rate for the predictors (§6.3): tuning.md
            # "gating.predictor_lr_linear = 0.3".
            predictor_lr_linear=0.3,
            # Predictor nodes whose outputs learn (η_out, §6.3): tuning.md
            # "gating.predictor_lr_out = 0.03".
            predictor_lr_out=0.03,
            # Node inputs that learn (η_in) and wider output interpolation (σ, §6.3):
            # tuning.md "gating.predictor_lr_in = 0.01, gating.predictor_sigma = 0.065".
            predictor_lr_in=0.01,
            predictor_sigma=0.065,
            # The AIM alternative nearer to the actuator (§6.2, problem 2): tuning.md
            # "gating.nearest_alternative = true".
            nearest_alternative=True,
            # A direct push that reduces the AIM's dimension is taken (§6.2): tuning.md
            # "gating.direct_push_rule".
            direct_push_rule="dimension",
            # Object-object pairs (§3.3, the open problem of §3.3.3 / §6.1.4): a block
            # pushed by another block; README "Object-object interactions".
            object_pairs=True,
            # A blocked block's predictor interpolates wider (σ, eq. 4.10): tuning.md
            # "Object pairs (issue 17)", "blocked predictor's σ".
            blocked_sigma=0.13,
            # ... and weighs its nodes by the samples each was learned from, so that an
            # impact's one frame does not outvote a steady push beside it: tuning.md
            # "The blocked predictor's read-out (issue 17, continued)".
            blocked_support=1.0,
            # The predictors learn in one half of the object's frame, mirrored about its y
            # axis where the actuator stands at x < 0 (a uniform box's symmetry,
            # core.frame_mirror; the pairs keyed on where the other block stands):
            # tuning.md "gating.mirror = y" and "The frame mirror for the pairs".
            mirror="y",
            # Two predicted blocks never overlap: the block pushed by another is moved out of
            # its way (core.overlap): tuning.md "Non-penetration in prediction".
            separation_share=1.0,
            # A block at rest is touched only where the actuator's step enters its outline
            # (closing speed, eq. 4.6, with the block at rest; §4.3 gate): a pass along an
            # edge or a corner is no push: tuning.md "friction_high after 30 runs".
            gate_approach=0.2,
            # eps_ITM (eq. 4.16) of the predictors at most 0.003: a block turning 0.01 rad
            # per frame or more is learned as finely as a slower one: tuning.md "The decade
            # step of eps_ITM in the gating predictors".
            insertion_threshold_max=0.003,
        ),
        interaction=InteractionConfig(
            # S per object, at most four ACs (§7.1 "combine both concepts"): tuning.md
            # "interaction.object_changes = true".
            object_changes=True,
            # The ACS decides on the gap the action leaves, as the gating model's gate on
            # the new actuator state (§4.3, §6.1.1, §6.1.2): tuning.md
            # "interaction.selector_inputs, interaction.selector_scale".
            selector_inputs=(0, 1, 12, 8, 9),
            selector_scale=(10.0, 10.0, 100.0, 0.2, 0.2),
            # Local feature selection in the ACs with feature scaling (§3.2.1, §6.1), the
            # block's change also from the closing speed relative to the block (eq. 4.6,
            # x 20 as per frame): tuning.md "interaction.forward_inputs, forward_scale,
            # other_inputs, other_scale" and "Generalisation suite: the forward models".
            forward_inputs=(0, 1, 5, 6, 8, 9, 11),
            forward_scale=(1.0, 1.0, 3.0, 3.0, 1.0, 1.0, 20.0),
            other_inputs=(0, 1, 8, 9),
            other_scale=(1.0, 1.0, 10.0, 10.0),
            # AC outputs mix the 4 nearest nodes (§6.3): tuning.md
            # "interaction.forward_neighbours = 4".
            forward_neighbours=4,
            # AC nodes whose outputs learn (η_out, §6.3): tuning.md
            # "interaction.forward_lr_out = 0.1".
            forward_lr_out=0.1,
            # Node inputs that learn (η_in) and a wider output interpolation (σ), as the
            # gating predictors' (§6.3): tuning.md "Generalisation suite: the forward models".
            forward_lr_in=0.02,
            forward_sigma=0.065,
            # Predicted objects carry the velocity of their predicted change, so that an
            # open-loop chain sees the block moving in the closing speed: the same section.
            predicted_velocity=True,
            # A selector that generalises (§6.1.3): tuning.md
            # "interaction.replay_switches = true".
            replay_switches=True,
            # The AIM alternative nearer to the actuator (§6.2, problem 2): tuning.md
            # "interaction.nearest_alternative = true".
            nearest_alternative=True,
            # Full precision: tuning.md "interaction.decimals = null".
            decimals=None,
            # The second object's own orientation change: tuning.md
            # "interaction.relative_other_yaw = false".
            relative_other_yaw=False,
            # Push through the object's centre: tuning.md "interaction.zero_push_stops".
            zero_push_stops=False,
            # The ACs and the ACS learn and predict in one half of the block's frame,
            # mirrored about its y axis where the actuator stands at x < 0 (learners that do
            # not see its position: where the action points to x < 0): tuning.md
            # "interaction.mirror".
            mirror="y",
            # A merged AIM precondition keeps the centred pushes' zeros (§6.2, problem 1),
            # so that the push for a position does not drift to the block's end while the
            # model learns on: tuning.md "interaction.aim_keep_zero_dims = true".
            aim_keep_zero_dims=True,
            # Object-object pairs (§3.2 "pairs of objects", the open problem of §3.3.3 /
            # §6.1.4): a block pushed by another block; README "Object-object interactions".
            object_pairs=True,
            # A blocked block's pushes learned apart, with where the other block stands
            # (as gating's blocked predictors): tuning.md "Object pairs of the interaction
            # model (issue 17)".
            blocked_forward=True,
            # Two predicted blocks never overlap, as gating's separation_share: tuning.md
            # "Non-penetration for the interaction model".
            separation_share=1.0,
            # A blocked block's change is the mean of the 5 nearest blocked episodes, a
            # memory of them all (k-NN, §2.3.2): tuning.md "A sample memory for the blocked
            # predictor".
            blocked_memory=5,
            # tuning.md "The decade step of eps_ITM": eps_ITM at most 0.003 and 1.18 eps_ITM
            # from the 20th node on, in the block's forward AITMs alone.
            insertion_threshold_max=0.003,
            insertion_factor=1.18,
            insertion_factor_nodes=20,
            insertion_scope="reference",
            # ... and a sample farther than 0.35 (scaled metric) from its winner becomes a
            # node whatever its error: tuning.md "A node where the linear map reaches far".
            insertion_reach=0.35,
        ),
        # tuning.md "Move-to-target section": one subsection per switch below.
        move_to_target=MoveToTargetConfig(
            # At the training pushes' speed (§5.3), circling as fast.
            push_speed=0.5,
            circling_speed=0.5,
            # Tangent approach (§6.2).
            straight_approach=True,
            # Approach 0.03 m behind the goal point on the push line.
            approach_standoff=0.03,
            # Steer along the push line up to 0.02 m beside it.
            push_line_band=0.02,
            # Circling (Alg. A.1) 0.03-0.05 m from the block instead of 0.04-0.06 m.
            circle_min_distance=0.03,
            circle_max_distance=0.05,
            # Targets about half a turn away turn towards the target's side of the push
            # line: tuning.md "move_to_target.seam_margin = 0.15, seam_direction = 0".
            seam_margin=0.15,
            seam_direction=0,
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
