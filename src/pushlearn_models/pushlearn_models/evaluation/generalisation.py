"""The held-out generalisation suite: push-task learning curves and move to target in worlds
and towards targets the presets were not tuned on (issue 16).

A suite *draw* (an integer seed) fixes its conditions, drawn from fixed ranges:

* ``benchmark``: the world of the thesis protocols (blue block of Table 5.1, yaw 0,
  friction as Table 5.1) — the same-run control;
* ``red``: the red block of Table 5.1 (0.3 x 0.3 x 0.1 m);
* two other block footprints, width ``SIZE_WIDTH`` x depth ``SIZE_DEPTH`` (m);
* two start orientations, one from [0, pi/4), one from [pi/4, pi/2] (rad);
* two block friction coefficients, the effective block-ground coefficient (PyBullet
  multiplies the two bodies' coefficients) x ``FRICTION_LOW`` and x ``FRICTION_HIGH``.

Every condition is a world of its own: the block rests with its near edge 0.2 m ahead of
the start line y = 0, as the blue block of §5.2.1; training offsets ~ U(-h, h) and the 21
test offsets span -(h + 0.1) .. h + 0.1 around its centre, h = the half extent of its
footprint across the push (for the blue block the thesis's -0.25 .. 0.25 and -0.35 ..
0.35 of §5.2.4). Test runs whose actuator path only grazes the block (|offset| within
``EDGE_BAND`` actuator radii of h) are the *edge contacts*.

Move to target (§5.3.1) runs in the benchmark world with the eight training runs of
Fig. 5.12 towards ``N_TARGETS`` targets drawn over the reachable workspace plus one pair of
targets at one position whose yaws mirror each other within ``MIRROR_MARGIN`` rad of +-pi;
exact and from +-5 mm jittered starts.

The draw that reports (the default, ``REPORT_DRAW``) is not the one that tunes
(``TUNING_DRAW``): tune on one, report on the other.
"""

from __future__ import annotations

import dataclasses
import math
import random
from dataclasses import dataclass

from . import protocol

REPORT_DRAW = 0
TUNING_DRAW = 1
SUITE_EXPERIMENT = "learning_curve"  # the suite's push runs are learning-curve folds
DEFAULT_FOLDS = 10
JITTER_REPETITIONS = 2  # move-to-target repetitions per target from jittered starts
N_LIST = (5, 30)

BLUE_SIZE = (0.5, 0.1, 0.1)  # Table 5.1
RED_SIZE = (0.3, 0.3, 0.1)  # Table 5.1
BLOCK_FRICTION = 0.9  # Table 5.1, both blocks
NEAR_EDGE_Y = 0.2  # m: the blue block's near edge at its §5.2.1 resting pose
SIZE_WIDTH = (0.15, 0.6)  # m, ranges of the drawn footprints
SIZE_DEPTH = (0.08, 0.3)
YAW_RANGES = ((0.0, math.pi / 4), (math.pi / 4, math.pi / 2))
FRICTION_LOW = (0.5, 0.8)  # factor on the effective block-ground coefficient
FRICTION_HIGH = (1.25, 2.0)
TEST_MARGIN = 0.1  # m beyond the half extent: the thesis's 0.35 - 0.25
N_TEST = 21
EDGE_BAND = 1.0  # actuator radii either side of the block's edge
ACTUATOR_RADIUS = 0.025  # Table 5.1

N_TARGETS = 4
TARGET_X = (-0.7, 0.7)  # m, the reachable workspace of the benchmark world's targets
TARGET_Y = (-0.7, 0.8)
TARGET_MIN_TRAVEL = 0.3  # m a target lies at least from the block's start
MIRROR_MARGIN = 0.1  # rad: the mirrored pair's yaws lie within this of +-pi


class SuiteError(ValueError):
    """A suite parameter that makes no sense."""


@dataclass(frozen=True)
class Condition:
    """One world of the suite: block footprint and height (m), start yaw (rad) and the
    factor on its friction coefficient."""

    name: str
    size: tuple[float, float, float] = BLUE_SIZE
    yaw: float = 0.0
    friction_factor: float = 1.0

    @property
    def half_across(self) -> float:
        """Half extent of the footprint along x (across the push along +y)."""
        return 0.5 * (abs(self.size[0] * math.cos(self.yaw))
                      + abs(self.size[1] * math.sin(self.yaw)))

    @property
    def half_along(self) -> float:
        """Half extent of the footprint along y (the push direction)."""
        return 0.5 * (abs(self.size[0] * math.sin(self.yaw))
                      + abs(self.size[1] * math.cos(self.yaw)))

    @property
    def block_pose(self) -> tuple[float, float, float]:
        """Resting pose: centred on x = 0, near edge at ``NEAR_EDGE_Y``."""
        return (0.0, round(NEAR_EDGE_Y + self.half_along, 6), self.yaw)

    def describe(self) -> str:
        w, d, _ = self.size
        return (f"{w:.3f} x {d:.3f} m, yaw {self.yaw:.3f} rad, friction x "
                f"{self.friction_factor:.2f}")


def _uniform(rng: random.Random, bounds) -> float:
    return round(rng.uniform(*bounds), 4)


def draw_conditions(draw: int = REPORT_DRAW) -> tuple[Condition, ...]:
    """The suite's conditions of ``draw``: benchmark, red and six drawn ones."""
    rng = random.Random(f"generalisation/conditions/{draw}")
    conditions = [Condition("benchmark"), Condition("red", size=RED_SIZE)]
    for i in (1, 2):
        size = (_uniform(rng, SIZE_WIDTH), _uniform(rng, SIZE_DEPTH), BLUE_SIZE[2])
        conditions.append(Condition(f"size_{i}", size=size))
    for i, bounds in enumerate(YAW_RANGES, start=1):
        conditions.append(Condition(f"yaw_{i}", yaw=_uniform(rng, bounds)))
    conditions.append(Condition("friction_low", friction_factor=_uniform(rng, FRICTION_LOW)))
    conditions.append(Condition("friction_high", friction_factor=_uniform(rng, FRICTION_HIGH)))
    return tuple(conditions)


def draw_targets(draw: int = REPORT_DRAW) -> tuple[tuple[float, float, float], ...]:
    """``N_TARGETS`` targets (x, y, yaw) over the workspace, at least ``TARGET_MIN_TRAVEL``
    from the block's start, then a pair at one position with yaws pi - d and -(pi - d),
    d ~ U(0.01, ``MIRROR_MARGIN``)."""
    rng = random.Random(f"generalisation/targets/{draw}")
    start = protocol.BLUE_BLOCK_POSE
    positions = []
    while len(positions) < N_TARGETS + 1:
        x, y = _uniform(rng, TARGET_X), _uniform(rng, TARGET_Y)
        if math.hypot(x - start[0], y - start[1]) >= TARGET_MIN_TRAVEL:
            positions.append((x, y))
    targets = [(x, y, _uniform(rng, (-math.pi, math.pi))) for x, y in positions[:-1]]
    near_pi = round(math.pi - rng.uniform(0.01, MIRROR_MARGIN), 4)
    x, y = positions[-1]
    return (*targets, (x, y, near_pi), (x, y, -near_pi))


def mirrored_pair(targets) -> tuple[int, int]:
    """Indices of the pair of targets mirrored around +-pi (the last two)."""
    return len(targets) - 2, len(targets) - 1


def test_offsets(condition: Condition) -> tuple[float, ...]:
    reach = condition.half_across + TEST_MARGIN
    return tuple(round(-reach + 2 * reach * i / (N_TEST - 1), 6) for i in range(N_TEST))


def is_edge_contact(condition: Condition, offset: float) -> bool:
    """The actuator path passes within ``EDGE_BAND`` actuator radii of the block's edge."""
    return abs(abs(offset) - condition.half_across) <= EDGE_BAND * ACTUATOR_RADIUS


def train_offsets(condition: Condition, draw: int, fold: int, count: int) -> tuple[float, ...]:
    """``count`` training offsets ~ U(-h, h) of one fold (a prefix for a smaller count)."""
    rng = random.Random(f"generalisation/train/{draw}/{condition.name}/{fold}")
    h = condition.half_across
    return tuple(round(rng.uniform(-h, h), 6) for _ in range(count))


def condition_plan(condition: Condition, draw: int, fold: int,
                   train_runs: int = max(N_LIST)) -> list[protocol.RunSpec]:
    """One learning-curve fold of ``condition``: training runs, then the 21 test runs."""
    objects = {protocol.BLUE_BLOCK: condition.block_pose}
    runs = [(protocol.TRAIN, o) for o in train_offsets(condition, draw, fold, train_runs)]
    runs += [(protocol.TEST, o) for o in test_offsets(condition)]
    return [protocol.RunSpec(experiment=SUITE_EXPERIMENT, role=role, index=i, fold=fold,
                             start=(float(o), 0.0), objects=dict(objects),
                             variant=condition.name)
            for i, (role, o) in enumerate(runs)]


def condition_scenario(condition: Condition):
    """The thesis world (pushlearn_sim's ``thesis`` scenario) with the block of
    ``condition``."""
    from pushlearn_sim.physics import load_scenario

    scenario = load_scenario("thesis")
    x, y, yaw = condition.block_pose
    objects = tuple(
        dataclasses.replace(spec, size=condition.size, start_x=x, start_y=y, start_yaw=yaw,
                            friction=spec.friction * condition.friction_factor)
        if spec.name == protocol.BLUE_BLOCK else spec for spec in scenario.objects)
    return dataclasses.replace(scenario, name=f"generalisation/{condition.name}",
                               objects=objects)


def target_plan(targets, target_index: int, repetition: int, jitter: float,
                draw: int, max_frames: int) -> list[protocol.RunSpec]:
    """§5.3.1's eight training runs, then the run towards ``targets[target_index]``."""
    plan = protocol.move_to_target_plan(0, repetition, jitter=jitter, seed=draw,
                                        max_frames=max_frames)
    if jitter > 0:  # the thesis plan draws the start from its own target index
        rng = random.Random(f"generalisation/jitter/{draw}/{target_index}/{repetition}")
        start = tuple(round(s + rng.uniform(-jitter, jitter), 6) for s in protocol.TARGET_START)
    else:
        start = protocol.TARGET_START
    plan = [dataclasses.replace(s, target_index=target_index) for s in plan]
    plan[-1] = dataclasses.replace(plan[-1], start=start, target=tuple(targets[target_index]))
    return plan


def check_folds(folds: int) -> None:
    if folds < 1:
        raise SuiteError(f"--folds must be >= 1, got {folds}")
