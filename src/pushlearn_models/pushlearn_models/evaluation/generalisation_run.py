"""Running the generalisation suite (``evaluation.generalisation``) and scoring it per
condition and model: N = 5 / 30 errors with their per-fold values, the per-fold difference
to the nearest-neighbour baseline of the same fold, node counts, per-offset errors and
move-to-target reached / frames; ``suite_goals`` checks the issue-16 goals of the
``default`` presets against the baseline."""

from __future__ import annotations

import math
from collections import defaultdict

import numpy as np

from . import generalisation as suite
from . import protocol
from .inprocess import move_to_target, simulate_run
from .metrics import fold_means, paired_difference
from .offline import (
    BASELINE,
    evaluate_push_groups,
    group_runs,
    run_tasks,
    share_test_runs,
)

# Goals of issue 16 for the ``default`` presets (baseline = the nearest-neighbour memory).
GOAL_N5_SHARE = 0.6  # N = 5 error at most this share of the baseline's
GOAL_NODE_SHARE = 0.02  # stored nodes at most this share of the baseline's transitions
GOAL_FRAMES = 800  # mean move-to-target frames over the suite's targets
GOAL_MIRROR_SHARE = 0.2  # mirrored +-pi targets within this share of each other's frames


def _simulate_task(task):
    from pushlearn_sim.physics import World

    condition, plan = task
    world = World(suite.condition_scenario(condition))
    try:
        return [simulate_run(world, spec) for spec in plan]
    finally:
        world.close()


def simulate_conditions(conditions, draw: int, folds: int, workers: int = 2) -> list:
    """Every condition's runs: each fold's training runs, the test runs once (fold 0; the
    deterministic world repeats them, ``share_test_runs`` gives them to every fold)."""
    tasks = []
    for condition in conditions:
        for fold in range(folds):
            plan = suite.condition_plan(condition, draw, fold)
            tasks.append((condition, plan if fold == 0 else
                          [s for s in plan if s.role == protocol.TRAIN]))
    return [run for runs in run_tasks(_simulate_task, tasks, "simulate", workers)
            for run in runs]


def _point_summary(condition, points) -> dict:
    """One (condition, model, N) from its folds' points (fold -> point)."""
    outcomes = [o for point in points.values() for o in point["outcomes"]]
    summary = {"folds": len(points),
               "nodes": float(np.mean([sum(p["node_counts"].values())
                                       for p in points.values()]))}
    for quantity in ("position", "orientation"):
        per_fold = fold_means(outcomes, quantity)
        summary[quantity] = {"mean": float(np.mean(list(per_fold.values()))),
                             "per_fold": [per_fold[f] for f in sorted(per_fold)],
                             "folds": sorted(per_fold)}
    per_offset = defaultdict(list)
    for outcome in outcomes:
        per_offset[outcome.offset].append(outcome.errors.position)
    summary["per_offset"] = [{"offset": offset, "edge": suite.is_edge_contact(condition, offset),
                              "position": float(np.mean(values))}
                             for offset, values in sorted(per_offset.items())]
    edge = [p["position"] for p in summary["per_offset"] if p["edge"]]
    summary["edge_position"] = float(np.mean(edge)) if edge else math.nan
    return summary


def _paired(summary: dict, baseline: dict) -> dict:
    """Per-fold differences model - baseline (the same fold's frames)."""
    return {quantity: paired_difference(
        dict(zip(summary[quantity]["folds"], summary[quantity]["per_fold"], strict=True)),
        dict(zip(baseline[quantity]["folds"], baseline[quantity]["per_fold"], strict=True)))
        for quantity in ("position", "orientation")}


def summarise_push(conditions, push_results) -> list[dict]:
    """Per condition: per model label, per N, ``_point_summary`` plus ``vs_baseline``."""
    by_condition = {c.name: c for c in conditions}
    points = defaultdict(dict)  # (condition, label, n) -> fold -> point
    for key, model_spec, fold_points in push_results:
        _, variant, fold, _ = key
        for point in fold_points:
            points[(variant, model_spec.label, point["n"])][fold] = point
    rows = []
    for condition in conditions:
        models = {}
        labels = sorted({label for name, label, _ in points if name == condition.name})
        for label in labels:
            models[label] = {f"n{n}": _point_summary(by_condition[condition.name],
                                                      points[(condition.name, label, n)])
                             for n in suite.N_LIST if (condition.name, label, n) in points}
        base = models.get(BASELINE.label)
        for label, per_n in models.items():
            for n_key, summary in per_n.items():
                if base is not None and label != BASELINE.label:
                    summary["vs_baseline"] = _paired(summary, base[n_key])
        rows.append({"condition": condition.name, "description": condition.describe(),
                     "size": list(condition.size), "yaw": condition.yaw,
                     "friction_factor": condition.friction_factor,
                     "block_pose": list(condition.block_pose),
                     "half_across": condition.half_across, "models": models})
    return rows


def _target_task(task):
    model_spec, plan = task
    return model_spec, plan[-1].variant, move_to_target(model_spec, plan,
                                                        seed=plan[-1].fold)


def run_targets(models, targets, draw: int, jitter_repetitions: int, max_frames: int,
                workers: int = 2) -> list[tuple]:
    """(model spec, variant, TargetOutcome) for every model, target, protocol: exact once
    (deterministic), jittered ``jitter_repetitions`` times."""
    tasks = [(model, suite.target_plan(targets, t, rep, jitter, draw, max_frames))
             for model in models for t in range(len(targets))
             for jitter, reps in ((0.0, 1), (protocol.TARGET_JITTER, jitter_repetitions))
             for rep in range(reps)]
    return run_tasks(_target_task, tasks, "move to target", workers)


def summarise_targets(targets, target_results, max_frames: int) -> dict:
    """Per model label and protocol ("exact", "jitter"): reached / runs, mean frames (a
    miss counts ``max_frames``), per target; and the mirrored pair's frames."""
    grouped = defaultdict(list)
    for model_spec, variant, outcome in target_results:
        grouped[(model_spec.label, variant or "exact")].append(outcome)
    models = defaultdict(dict)
    first, second = suite.mirrored_pair(targets)
    for (label, variant), outcomes in sorted(grouped.items()):
        frames = {i: [o.frames if o.reached else max_frames for o in outcomes
                      if o.target_index == i] for i in range(len(targets))}
        mean_frames = {i: float(np.mean(v)) for i, v in frames.items() if v}
        pair = (mean_frames.get(first), mean_frames.get(second))
        models[label][variant] = {
            "runs": len(outcomes), "reached": sum(o.reached for o in outcomes),
            "frames": float(np.mean([f for v in frames.values() for f in v])),
            "per_target": [{"target": i, "reached": sum(o.reached for o in outcomes
                                                        if o.target_index == i),
                            "runs": len(frames[i]), "frames": mean_frames.get(i)}
                           for i in range(len(targets))],
            "mirrored_frames": list(pair),
            "mirrored_gap": (abs(pair[0] - pair[1]) / min(pair)
                             if None not in pair and min(pair) > 0 else None),
        }
    return {"targets": [list(t) for t in targets], "mirrored_pair": [first, second],
            "models": dict(models)}


def _goal(value: float, limit: float, met: bool) -> dict:
    return {"value": value, "limit": limit, "met": bool(met)}


def suite_goals(push: list[dict], targets: dict, label: str) -> dict:
    """The issue-16 goals for the model ``label`` on this suite run."""
    goals = {}
    for row in push:
        models = row["models"]
        if label not in models or BASELINE.label not in models:
            continue
        mine, base = models[label], models[BASELINE.label]
        entry = {}
        if "n30" in mine:
            for quantity in ("position", "orientation"):
                diff = mine["n30"]["vs_baseline"][quantity]["mean"]
                entry[f"n30_{quantity}_paired_diff"] = _goal(diff, 0.0, diff <= 0)
            nodes, base_nodes = mine["n30"]["nodes"], base["n30"]["nodes"]
            share = nodes / base_nodes if base_nodes else math.inf
            entry["n30_node_share"] = _goal(share, GOAL_NODE_SHARE, share <= GOAL_NODE_SHARE)
        if "n5" in mine:
            for quantity in ("position", "orientation"):
                share = mine["n5"][quantity]["mean"] / base["n5"][quantity]["mean"]
                entry[f"n5_{quantity}_share"] = _goal(share, GOAL_N5_SHARE,
                                                      share <= GOAL_N5_SHARE)
        goals[row["condition"]] = entry
    per_protocol = targets.get("models", {}).get(label, {})
    if per_protocol:
        entry = {}
        for variant, summary in per_protocol.items():
            entry[f"{variant}_reached"] = _goal(summary["reached"], summary["runs"],
                                                summary["reached"] == summary["runs"])
            entry[f"{variant}_frames"] = _goal(summary["frames"], GOAL_FRAMES,
                                               summary["frames"] <= GOAL_FRAMES)
            gap = summary["mirrored_gap"]
            entry[f"{variant}_mirrored_gap"] = _goal(gap, GOAL_MIRROR_SHARE,
                                                     gap is not None and gap <= GOAL_MIRROR_SHARE)
        goals["move_to_target"] = entry
    goals["all_met"] = all(g["met"] for entry in goals.values() for g in entry.values())
    return goals


def run_suite(models, draw: int, folds: int, jitter_repetitions: int, max_frames: int,
              workers: int = 2) -> dict:
    """The whole suite: push-task conditions and move to target, scored."""
    suite.check_folds(folds)
    conditions = suite.draw_conditions(draw)
    targets = suite.draw_targets(draw)
    runs = simulate_conditions(conditions, draw, folds, workers)
    groups = share_test_runs(group_runs(runs))
    push = summarise_push(conditions, evaluate_push_groups(groups, models, suite.N_LIST,
                                                           workers))
    target_results = run_targets(models, targets, draw, jitter_repetitions, max_frames,
                                 workers)
    moves = summarise_targets(targets, target_results, max_frames)
    goals = {m.label: suite_goals(push, moves, m.label) for m in models
             if m.preset == "default"}
    return {"draw": draw, "folds": folds, "n_list": list(suite.N_LIST),
            "jitter_repetitions": jitter_repetitions, "max_frames": max_frames,
            "conditions": push, "move_to_target": moves, "goals": goals}
