"""The experiment protocols of thesis chapter 5 as plain data.

Every experiment is a list of runs (``RunSpec``): where the actuator starts, which constant
action it applies (or which target it pursues), for how many frames, and whether the run
trains the model or tests it. The experiment runner node executes exactly these plans, the
offline evaluation reads them back (from the ``run_info`` topic of a bag, or rebuilt from the
same parameters), so both sides agree on what every recorded run was.

Coordinates follow the thesis's world (§5.1, §5.2.1): the actuator starts on the line y = 0,
its start x is the run's *offset*; the blue block rests centred at (0, 0.25).
"""

from __future__ import annotations

import json
import random
from dataclasses import asdict, dataclass, field

# §5.1, Table 5.1 / §5.2.1: object names and resting poses of the thesis's world.
ACTUATOR = "actuator"
BLUE_BLOCK = "blue"  # object names of pushlearn_sim's scenarios
RED_BLOCK = "red"
BLUE_BLOCK_POSE = (0.0, 0.25, 0.0)
RED_BLOCK_POSE = (-0.6, 0.35, 0.0)  # §5.2.5: same gap from the start line to the near edge

# §5.2.1: constant action (m/s) and run length of the Push Task Simulation.
PUSH_ACTION = (0.0, 0.5)
PUSH_FRAMES = 150
# §5.2.4: random training offsets ~ U(-0.25, 0.25), test offsets -0.35 ... 0.35 step 0.035.
TRAIN_OFFSET_RANGE = (-0.25, 0.25)
LEARNING_CURVE_RUNS = (1, 2, 3, 5, 10, 20, 30)
FIXED_TRAIN_OFFSETS = (-0.18, 0.0, 0.18)
# §5.2.5: two objects, three fixed training runs per block, optional seventh in the gap.
TWO_OBJECT_TRAIN_OFFSETS = (-0.7, -0.6, -0.5, -0.18, 0.0, 0.18)
TWO_OBJECT_SEPARATING_OFFSET = -0.35

# Object-object interactions (§3.3.3, §6.1.4: "an object pushes another object", the
# thesis's open problem): the red block (Table 5.1) behind the blue block along the push,
# placed by the lateral offset of its centre from the blue block's and the gap between the
# blue block's far edge and its near edge (m). Random training placements within the
# ranges; the test grid is every push test offset at every test placement.
SECOND_BLOCK = RED_BLOCK
SECOND_BLOCK_HALF_DEPTH = 0.15  # half the red block's extent along y (Table 5.1)
FIRST_BLOCK_HALF_DEPTH = 0.05
OBJECT_OBJECT_LATERAL_RANGE = (-0.35, 0.35)
OBJECT_OBJECT_GAP_RANGE = (0.05, 0.45)
OBJECT_OBJECT_TEST_PLACEMENTS = ((0.0, 0.1), (0.25, 0.2), (-0.3, 0.35))  # (lateral, gap)
OBJECT_OBJECT_RUNS = (5, 10, 30)
# The second block moved in a test run when reality moved it by more than this (m / rad).
SECOND_MOVED_POSITION = 0.005
SECOND_MOVED_ORIENTATION = 0.05

# §5.3: Move to Target.
TARGET_OBJECT = BLUE_BLOCK
TARGET_TRAINING_RUNS = (  # Fig. 5.12: actuator start (m) -> constant action (m/s)
    ((0.24, 0.0), (0.0, 0.5)),
    ((0.3, 0.25), (-0.5, 0.0)),
    ((0.24, 0.5), (0.0, -0.5)),
    ((0.0, 0.5), (0.0, -0.5)),
    ((-0.24, 0.5), (0.0, -0.5)),
    ((-0.3, 0.25), (0.5, 0.0)),
    ((-0.24, 0.0), (0.0, 0.5)),
    ((0.0, 0.0), (0.0, 0.5)),
)
TARGETS = (  # Fig. 5.14: block targets (x, y, yaw)
    (0.6, 0.7, -2.1),
    (-0.6, 0.7, 0.75),
    (-0.6, -0.7, 0.0),
    (0.6, -0.7, 3.1415),
)
TARGET_START = (0.0, 0.0)  # actuator at the origin, block reset to BLUE_BLOCK_POSE
TARGET_MAX_FRAMES = 3000
TARGET_TOLERANCE = 0.01  # norm of [dx, dy, wrapped dyaw] (§5.3.1)
TARGET_REPETITIONS = 5
TARGET_JITTER = 0.005  # ±5 mm start jitter of the jittered variant

PUSH_EXPERIMENTS = ("learning_curve", "fixed_training", "online", "two_objects",
                    "object_object")
EXPERIMENTS = (*PUSH_EXPERIMENTS, "move_to_target")
# Experiments whose folds draw their own random training runs (the test runs are shared).
RANDOM_TRAINING_EXPERIMENTS = ("learning_curve", "object_object")

TRAIN = "train"
TEST = "test"
TARGET = "target"
ROLES = (TRAIN, TEST, TARGET)


class ProtocolError(ValueError):
    """A protocol parameter or a run description that makes no sense."""


def push_test_offsets() -> tuple[float, ...]:
    """§5.2.4: the 21 test offsets -0.35, -0.315, ..., 0.35 m."""
    return tuple(round(-0.35 + 0.035 * i, 6) for i in range(21))


def two_object_test_offsets() -> tuple[float, ...]:
    """§5.2.5: the 21 test offsets -0.8, -0.74, ..., 0.4 m."""
    return tuple(round(-0.8 + 0.06 * i, 6) for i in range(21))


def random_train_offsets(seed: int, count: int = max(LEARNING_CURVE_RUNS)) -> tuple[float, ...]:
    """§5.2.4: ``count`` training offsets ~ U(-0.25, 0.25) for the fold with ``seed``.

    The sequence is drawn one value at a time from one generator, so the offsets of a
    smaller N are a prefix of those of a larger N: one recorded fold of 30 training runs
    serves the whole learning curve N = 1, 2, 3, 5, 10, 20, 30."""
    if count < 0:
        raise ProtocolError(f"number of training runs must be >= 0, got {count}")
    rng = random.Random(seed)
    low, high = TRAIN_OFFSET_RANGE
    return tuple(round(rng.uniform(low, high), 6) for _ in range(count))


@dataclass(frozen=True)
class RunSpec:
    """One run of an experiment.

    ``start`` is the actuator's start position (m); ``objects`` the start poses of the other
    objects (name -> (x, y, yaw)); ``action`` the constant velocity (m/s) of a push run;
    ``target`` the block target (x, y, yaw) of a move-to-target run (``action`` unused).
    ``fold`` is the repetition the run belongs to, ``index`` its position in the plan;
    ``variant`` tells variants of one experiment apart ("separating": the seventh training
    run of Fig. 5.10; "jitter": move to target from jittered starts); ``model`` names the
    graph's model ("gating/default") when the runner knows it, for recorded results."""

    experiment: str
    role: str
    index: int
    fold: int
    start: tuple[float, float]
    action: tuple[float, float] = PUSH_ACTION
    frames: int = PUSH_FRAMES
    objects: dict = field(default_factory=lambda: {BLUE_BLOCK: BLUE_BLOCK_POSE})
    target: tuple[float, float, float] | None = None
    target_index: int | None = None
    variant: str = ""
    model: str = ""

    def __post_init__(self):
        if self.experiment not in EXPERIMENTS:
            raise ProtocolError(f"unknown experiment '{self.experiment}' "
                                f"(known: {', '.join(EXPERIMENTS)})")
        if self.role not in ROLES:
            raise ProtocolError(f"unknown run role '{self.role}' (known: {', '.join(ROLES)})")
        if self.frames <= 0:
            raise ProtocolError(f"a run needs at least one frame, got {self.frames}")
        if self.role == TARGET and self.target is None:
            raise ProtocolError("a move-to-target run needs a target")

    @property
    def offset(self) -> float:
        """The actuator's start x, the thesis's name for a push run's position."""
        return self.start[0]

    def to_json(self, run: int | None = None) -> str:
        """The ``run_info`` message text (std_msgs/String): the fields of this spec, plus
        the simulator's run id when the publisher knows it."""
        data = asdict(self)
        if run is not None:
            data["run"] = int(run)
        return json.dumps(data, sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> RunSpec:
        return parse_run_info(text)[0]


def parse_run_info(text: str) -> tuple[RunSpec, int | None]:
    """(spec, simulator run id or None) from a ``run_info`` message text."""
    try:
        data = json.loads(text)
        run = data.pop("run", None)
        data["start"] = tuple(data["start"])
        data["action"] = tuple(data["action"])
        data["objects"] = {k: tuple(v) for k, v in data["objects"].items()}
        if data.get("target") is not None:
            data["target"] = tuple(data["target"])
        return RunSpec(**data), None if run is None else int(run)
    except (json.JSONDecodeError, KeyError, TypeError, AttributeError, ValueError) as err:
        if isinstance(err, ProtocolError):
            raise
        raise ProtocolError(f"not a run description: {err}") from err


def _push_run(experiment, role, index, fold, offset, objects=None, variant="") -> RunSpec:
    return RunSpec(experiment=experiment, role=role, index=index, fold=fold,
                   start=(float(offset), 0.0),
                   objects=dict(objects or {BLUE_BLOCK: BLUE_BLOCK_POSE}), variant=variant)


def learning_curve_plan(fold: int, seed: int | None = None,
                        train_runs: int = max(LEARNING_CURVE_RUNS)) -> list[RunSpec]:
    """§5.2.4 "Generalization on random training data": ``train_runs`` random training runs
    followed by the 21 test runs. Evaluating N < ``train_runs`` uses the first N training
    runs of the same fold (see ``random_train_offsets``)."""
    seed = fold if seed is None else seed
    offsets = [(TRAIN, o) for o in random_train_offsets(seed, train_runs)]
    offsets += [(TEST, o) for o in push_test_offsets()]
    return [_push_run("learning_curve", role, i, fold, o) for i, (role, o) in enumerate(offsets)]


def fixed_training_plan(fold: int) -> list[RunSpec]:
    """§5.2.4 "Generalization on selected training data": training at -0.18, 0, 0.18."""
    offsets = [(TRAIN, o) for o in FIXED_TRAIN_OFFSETS]
    offsets += [(TEST, o) for o in push_test_offsets()]
    return [_push_run("fixed_training", role, i, fold, o) for i, (role, o) in enumerate(offsets)]


def online_plan(fold: int) -> list[RunSpec]:
    """§5.2.4 "Generalization with constant feedback": no training; the model learns from
    every frame of the test runs while it predicts them open loop."""
    return [_push_run("online", TEST, i, fold, o) for i, o in enumerate(push_test_offsets())]


def two_object_plan(fold: int, separating_run: bool = False) -> list[RunSpec]:
    """§5.2.5: blue and red block, six fixed training runs (three per block), optionally a
    seventh between the blocks (Fig. 5.10), 21 tests from -0.8 to 0.4 m."""
    objects = {BLUE_BLOCK: BLUE_BLOCK_POSE, RED_BLOCK: RED_BLOCK_POSE}
    train = list(TWO_OBJECT_TRAIN_OFFSETS)
    if separating_run:
        train.append(TWO_OBJECT_SEPARATING_OFFSET)
    offsets = [(TRAIN, o) for o in train] + [(TEST, o) for o in two_object_test_offsets()]
    variant = "separating" if separating_run else ""
    return [_push_run("two_objects", role, i, fold, o, objects, variant)
            for i, (role, o) in enumerate(offsets)]


def second_block_pose(lateral: float, gap: float) -> tuple[float, float, float]:
    """The red block's resting pose (x, y, yaw) for an object-object placement: its centre
    ``lateral`` m beside the blue block's, its near edge ``gap`` m beyond the blue block's
    far edge."""
    x, y, _ = BLUE_BLOCK_POSE
    return (round(x + lateral, 6),
            round(y + FIRST_BLOCK_HALF_DEPTH + gap + SECOND_BLOCK_HALF_DEPTH, 6), 0.0)


def object_object_train_runs(seed: int, count: int = max(OBJECT_OBJECT_RUNS)):
    """``count`` (actuator offset, lateral, gap) triples for the fold with ``seed``: offset ~
    U(-0.25, 0.25) as §5.2.4, the placement uniform within the ranges. Drawn one run at a
    time from one generator, so the runs of a smaller N are a prefix of a larger N's."""
    if count < 0:
        raise ProtocolError(f"number of training runs must be >= 0, got {count}")
    rng = random.Random(f"object_object/{seed}")
    runs = []
    for _ in range(count):
        offset = round(rng.uniform(*TRAIN_OFFSET_RANGE), 6)
        lateral = round(rng.uniform(*OBJECT_OBJECT_LATERAL_RANGE), 6)
        runs.append((offset, lateral, round(rng.uniform(*OBJECT_OBJECT_GAP_RANGE), 6)))
    return tuple(runs)


def object_object_plan(fold: int, seed: int | None = None,
                       train_runs: int = max(OBJECT_OBJECT_RUNS)) -> list[RunSpec]:
    """Object-object interactions: ``train_runs`` random training runs (actuator offset and
    red-block placement), then the test grid — the 21 test offsets of §5.2.4 at each of the
    ``OBJECT_OBJECT_TEST_PLACEMENTS`` — open loop for 150 frames each (§5.2.1)."""
    seed = fold if seed is None else seed
    runs = [(TRAIN, *run) for run in object_object_train_runs(seed, train_runs)]
    runs += [(TEST, offset, lateral, gap) for lateral, gap in OBJECT_OBJECT_TEST_PLACEMENTS
             for offset in push_test_offsets()]
    return [_push_run("object_object", role, i, fold, offset,
                      {BLUE_BLOCK: BLUE_BLOCK_POSE, SECOND_BLOCK: second_block_pose(lateral, gap)})
            for i, (role, offset, lateral, gap) in enumerate(runs)]


def move_to_target_plan(target_index: int, repetition: int, jitter: float = 0.0,
                        seed: int = 0, train_frames: int = PUSH_FRAMES,
                        max_frames: int = TARGET_MAX_FRAMES) -> list[RunSpec]:
    """§5.3.1: the eight training runs (block reset to (0, 0.25, 0) before each), then one
    run towards target ``target_index`` (0-3) from the origin, at most ``max_frames``.
    ``jitter`` > 0 moves the test start uniformly within ±jitter in x and y, drawn from
    (seed, target, repetition) so every repetition differs reproducibly."""
    if not 0 <= target_index < len(TARGETS):
        raise ProtocolError(f"target index must be 0..{len(TARGETS) - 1}, got {target_index}")
    if jitter < 0:
        raise ProtocolError(f"jitter must be >= 0, got {jitter}")
    variant = "jitter" if jitter > 0 else ""
    plan = [RunSpec(experiment="move_to_target", role=TRAIN, index=i, fold=repetition,
                    start=start, action=action, frames=train_frames, target_index=target_index,
                    variant=variant)
            for i, (start, action) in enumerate(TARGET_TRAINING_RUNS)]
    start = TARGET_START
    if jitter > 0:
        rng = random.Random(f"{seed}/{target_index}/{repetition}")
        start = (round(start[0] + rng.uniform(-jitter, jitter), 6),
                 round(start[1] + rng.uniform(-jitter, jitter), 6))
    plan.append(RunSpec(experiment="move_to_target", role=TARGET, index=len(plan),
                        fold=repetition, start=start, action=(0.0, 0.0), frames=max_frames,
                        target=TARGETS[target_index], target_index=target_index,
                        variant=variant))
    return plan


def push_plan(experiment: str, fold: int, **options) -> list[RunSpec]:
    """The plan of one fold of a push-task experiment, by name."""
    builders = {"learning_curve": learning_curve_plan, "fixed_training": fixed_training_plan,
                "online": online_plan, "two_objects": two_object_plan,
                "object_object": object_object_plan}
    try:
        builder = builders[experiment]
    except KeyError:
        raise ProtocolError(f"unknown push experiment '{experiment}' "
                            f"(known: {', '.join(builders)})") from None
    return builder(fold, **options)
