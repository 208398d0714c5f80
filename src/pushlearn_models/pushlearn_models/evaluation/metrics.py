"""The evaluation criteria of thesis §5.2.2 and §5.3.2.

Push task: at the end of every test run the predicted and the actual world are compared —
position error = Euclidean distance between the centres (m), orientation error = |wrapped
difference of yaw| (rad), and the actuator's position error. Means and standard deviations
are pooled over every test run of every fold, once over all 21 positions and once over the
interacting ones (the 15 central positions where the actuator moves the block, Fig. 5.3/5.4).

Move to target: reached count, frames needed, and the residual errors of the runs that did
not reach the target (Tables 5.6/5.7).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from pushlearn_models.core.state import ACTUATOR_NAME, Target, WorldState, wrap_angle

# A block counts as moved by a run when its centre moved or it turned by more than this
# (m / rad); the simulator's resting noise is far below it.
MOVED_THRESHOLD = 1e-3


@dataclass(frozen=True)
class PredictionErrors:
    """End-of-run errors of one test run. ``position``/``orientation`` are those of the
    worst-predicted non-actuator object (for one block simply the block's errors)."""

    position: float
    orientation: float
    actuator: float
    per_object: dict = field(default_factory=dict)  # name -> (position, orientation)


def pose_errors(predicted: WorldState, actual: WorldState, name: str) -> tuple[float, float]:
    """(Euclidean position error, |wrapped yaw error|) of object ``name``."""
    p, a = predicted.get(name), actual.get(name)
    return math.hypot(p.x - a.x, p.y - a.y), abs(wrap_angle(p.yaw - a.yaw))


def prediction_errors(predicted: WorldState, actual: WorldState,
                      actuator: str = ACTUATOR_NAME) -> PredictionErrors:
    """§5.2.2: compare a predicted end state with the actual one."""
    per_object = {o.name: pose_errors(predicted, actual, o.name)
                  for o in actual.objects if o.name != actuator}
    if not per_object:
        raise ValueError("the world holds no object besides the actuator")
    act_err = pose_errors(predicted, actual, actuator)[0] if actuator in actual else math.nan
    return PredictionErrors(position=max(e[0] for e in per_object.values()),
                            orientation=max(e[1] for e in per_object.values()),
                            actuator=act_err, per_object=per_object)


def moved_objects(start: WorldState, end: WorldState, actuator: str = ACTUATOR_NAME,
                  threshold: float = MOVED_THRESHOLD) -> tuple[str, ...]:
    """Names of the non-actuator objects the run actually moved."""
    moved = []
    for obj in start.objects:
        if obj.name == actuator or obj.name not in end:
            continue
        position, orientation = pose_errors(end, start, obj.name)
        if position > threshold or orientation > threshold:
            moved.append(obj.name)
    return tuple(moved)


def mean_std(values) -> dict:
    """{"mean", "std", "n"} of the finite values (population std, as error bars)."""
    arr = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if arr.size == 0:
        return {"mean": math.nan, "std": math.nan, "n": 0}
    return {"mean": float(arr.mean()), "std": float(arr.std()), "n": int(arr.size)}


@dataclass(frozen=True)
class PushOutcome:
    """One scored test run: where it started, its fold, whether it moved a block, its
    errors, the two end states (for the end-configuration figures) and the real start
    state (which objects reality moved, e.g. the second block of object_object)."""

    offset: float
    fold: int
    interacting: bool
    errors: PredictionErrors
    predicted_end: WorldState | None = None
    actual_end: WorldState | None = None
    start: WorldState | None = None


def summarize_push(outcomes: list[PushOutcome]) -> dict:
    """Pooled mean/std of position, orientation and actuator error over all test runs and
    over the interacting ones, mean/std per test position across folds, and per object."""
    if not outcomes:
        raise ValueError("no test outcomes to summarise")
    groups = {"all": outcomes, "interacting": [o for o in outcomes if o.interacting]}
    summary = {}
    for group, items in groups.items():
        summary[group] = {
            "position": mean_std(o.errors.position for o in items),
            "orientation": mean_std(o.errors.orientation for o in items),
            "actuator": mean_std(o.errors.actuator for o in items),
        }
    per_position = []
    for offset in sorted({o.offset for o in outcomes}):
        items = [o for o in outcomes if o.offset == offset]
        per_position.append({
            "offset": offset,
            "interacting": any(o.interacting for o in items),
            "position": mean_std(o.errors.position for o in items),
            "orientation": mean_std(o.errors.orientation for o in items),
            "actuator": mean_std(o.errors.actuator for o in items),
        })
    summary["per_position"] = per_position
    names = sorted({name for o in outcomes for name in o.errors.per_object})
    summary["objects"] = {name: {
        "position": mean_std(o.errors.per_object[name][0] for o in outcomes
                             if name in o.errors.per_object),
        "orientation": mean_std(o.errors.per_object[name][1] for o in outcomes
                                if name in o.errors.per_object)} for name in names}
    summary["folds"] = len({o.fold for o in outcomes})
    summary["runs"] = len(outcomes)
    return summary


def fold_means(outcomes: list[PushOutcome], quantity: str) -> dict[int, float]:
    """Per fold the mean ``quantity`` ("position" / "orientation") error of its test runs."""
    per_fold: dict[int, list[float]] = {}
    for outcome in outcomes:
        per_fold.setdefault(outcome.fold, []).append(getattr(outcome.errors, quantity))
    return {fold: float(np.mean(values)) for fold, values in sorted(per_fold.items())}


def paired_difference(mine: dict[int, float], baseline: dict[int, float]) -> dict:
    """Per-fold differences mine - baseline over the folds both have (the same frames):
    their mean, the values in fold order and how many folds are not worse (<= 0)."""
    folds = sorted(set(mine) & set(baseline))
    diffs = [mine[f] - baseline[f] for f in folds]
    return {"mean": float(np.mean(diffs)) if diffs else math.nan, "per_fold": diffs,
            "folds": folds, "folds_not_worse": sum(d <= 0 for d in diffs)}


@dataclass(frozen=True)
class TargetOutcome:
    """One move-to-target run (§5.3.2): reached within the frame limit or not, frames used,
    final errors, and the error trace (position, orientation) per frame (Fig. 5.15)."""

    target_index: int
    repetition: int
    reached: bool
    frames: int
    position_error: float
    orientation_error: float
    trace: tuple = ()


def score_target_run(target: Target, worlds: list[WorldState], target_index: int,
                     repetition: int, tolerance: float, max_frames: int) -> TargetOutcome:
    """Score the world states of one move-to-target run: the run reaches the target at the
    first frame whose combined error — norm of [dx, dy, wrapped dyaw], §5.3.1 — is below
    ``tolerance`` (the frame count is the number of actions taken until then); otherwise
    it ends after ``max_frames`` actions."""
    if not worlds:
        raise ValueError("a move-to-target run without world states")
    trace = []
    for step, world in enumerate(worlds[: max_frames + 1]):
        position, orientation = target.errors(world)
        trace.append((position, orientation))
        if math.hypot(position, orientation) < tolerance:
            return TargetOutcome(target_index, repetition, True, step, position, orientation,
                                 tuple(trace))
    position, orientation = trace[-1]
    return TargetOutcome(target_index, repetition, False, len(trace) - 1, position,
                         orientation, tuple(trace))


def summarize_targets(outcomes: list[TargetOutcome], max_frames: int) -> dict:
    """Tables 5.6/5.7 per target: reached count, mean residual errors of the runs that did
    not reach it, mean frames over all runs (a miss counts ``max_frames``) and over the
    reached ones; plus the totals."""
    if not outcomes:
        raise ValueError("no move-to-target outcomes to summarise")
    rows = []
    for index in sorted({o.target_index for o in outcomes}):
        items = [o for o in outcomes if o.target_index == index]
        missed = [o for o in items if not o.reached]
        reached = [o for o in items if o.reached]
        rows.append({
            "target": index + 1,
            "runs": len(items),
            "reached": len(reached),
            "residual_position": mean_std(o.position_error for o in missed),
            "residual_orientation": mean_std(o.orientation_error for o in missed),
            "frames_all": mean_std(o.frames if o.reached else max_frames for o in items),
            "frames_reached": mean_std(o.frames for o in reached),
        })
    return {
        "targets": rows,
        "runs": len(outcomes),
        "reached": sum(o.reached for o in outcomes),
        "frames_all": mean_std(o.frames if o.reached else max_frames for o in outcomes),
        "frames_reached": mean_std(o.frames for o in outcomes if o.reached),
    }
