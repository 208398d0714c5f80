#!/usr/bin/env python3
"""Per-frame cost of the push models next to their accuracy, against the nearest-neighbour
baseline on the same stream (issue 8: "faster at equal or better accuracy").

1. Training runs: per fold, the Push Task Simulation's stream (thesis §5.2.4: random training
   offsets ~ U(-0.25, 0.25), the 21 test offsets -0.35 ... 0.35, 150 frames of (0, 0.5) m/s)
   is simulated once on the physics core and replayed into every model. After N = 1, 10, 30
   training runs each model (a) predicts the 21 test runs open loop (§5.2.1) — mean final
   block position / orientation error over all 21 — and (b) a copy of it learns and predicts
   ``--timing-runs`` further training runs, frame by frame: ``learn(s_k, a, s_k+1)`` then
   ``predict(s_k+1, a)`` timed together (wall clock and thread CPU time). Each of
   ``--repeats`` repetitions starts from a fresh copy; the figures are the medians over the
   repetitions of each repetition's median and p99 (and, less sensitive to a shared
   machine, the median and p99 of every frame's fastest repetition).
2. Scale: a generated world of the actuator and 1, 5, 20, 50 cubes of 0.1 m in a grid 0.3 m
   apart, the first cube centred 0.25 m ahead of the actuator. Per size: physics-core control
   frames/s (``World.step`` + snapshot, as bench_sim.py) against bare PyBullet stepping of the
   same bodies, and the gating model's per-frame cost after a few push runs into the first
   cube, against the baseline on the same stream.

    source scripts/env.sh && python scripts/bench/bench_model_cost.py [--out FILE.json]
        [--runs 1 10 30] [--folds 1] [--repeats 5] [--timing-runs 2] [--objects 1 5 20 50]
"""

from __future__ import annotations

import argparse
import copy
import gc
import json
import math
import os
import platform
import statistics
import sys
import tempfile
import time
from itertools import pairwise
from pathlib import Path

import numpy as np
import yaml
from pushlearn_models.core.state import Action
from pushlearn_models.evaluation import protocol
from pushlearn_models.evaluation.inprocess import simulate_plan, world_state
from pushlearn_models.evaluation.metrics import summarize_push
from pushlearn_models.evaluation.offline import (
    BASELINE,
    ModelSpec,
    RecordedRun,
    predict_open_loop,
    push_outcome,
    train,
)

MODELS = ("gating/default", "gating/thesis", "interaction/default", "interaction/thesis",
          BASELINE.label)
PUSH = Action(*protocol.PUSH_ACTION)
CUBE = 0.1  # m, edge of the scale scenario's cubes
GRID_SPACING = 0.3  # m between cube centres (as many_objects.yaml)
SCALE_TRAIN_OFFSETS = (-0.04, 0.0, 0.04, -0.02, 0.02)  # actuator x of the pushes into cube 1


# ---------------------------------------------------------------- timing helpers
def model_spec(label: str) -> ModelSpec:
    """"gating/default" -> ModelSpec("gating", "default"); "nearest_neighbour" -> baseline."""
    kind, _, preset_name = label.partition("/")
    return ModelSpec(kind, preset_name or None)


def percentile(values, q: float) -> float:
    return float(np.percentile(np.asarray(values, dtype=float), q))


def time_frames(model, runs: list[RecordedRun]) -> tuple[list[float], list[float]]:
    """Wall and thread-CPU seconds of learn + predict for every transition of ``runs``."""
    wall, cpu = [], []
    gc.collect()
    gc.freeze()  # the recorded streams are ~10^5 objects no collection needs to walk
    try:
        for run in runs:
            model.reset_episode()
            for (before, after), action in zip(pairwise(run.worlds), run.actions, strict=True):
                w0, c0 = time.perf_counter(), time.thread_time()
                model.learn(before, action, after)
                model.predict(after, action)
                cpu.append(time.thread_time() - c0)
                wall.append(time.perf_counter() - w0)
    finally:
        gc.unfreeze()
    return wall, cpu


def repeated_cost(model, runs: list[RecordedRun], repeats: int) -> dict:
    """Per-frame cost (ms) of ``repeats`` fresh copies of ``model`` on ``runs``: medians
    over the repetitions of their median and p99, every repetition's figures, and the
    median and p99 of each frame's minimum over the repetitions (the same frames replayed:
    what the model costs with other processes' interruptions filtered out)."""
    reps, fastest = [], None
    for _ in range(repeats):
        wall, cpu = time_frames(copy.deepcopy(model), runs)
        fastest = wall if fastest is None else [min(a, b) for a, b in zip(fastest, wall,
                                                                           strict=True)]
        reps.append({"wall_median_ms": 1e3 * statistics.median(wall),
                     "wall_p99_ms": 1e3 * percentile(wall, 99),
                     "cpu_median_ms": 1e3 * statistics.median(cpu),
                     "cpu_p99_ms": 1e3 * percentile(cpu, 99), "frames": len(wall)})
    summary = {key: statistics.median(r[key] for r in reps)
               for key in ("wall_median_ms", "wall_p99_ms", "cpu_median_ms", "cpu_p99_ms")}
    return {**summary, "min_of_repeats_median_ms": 1e3 * statistics.median(fastest),
            "min_of_repeats_p99_ms": 1e3 * percentile(fastest, 99),
            "frames_per_repetition": reps[0]["frames"], "repetitions": reps}


# ---------------------------------------------------------------- 1. training runs
def fold_streams(fold: int, timing_runs: int):
    """(training runs, timing runs, test runs) of one learning-curve fold, from the core."""
    train_runs = max(protocol.LEARNING_CURVE_RUNS)
    plan = protocol.learning_curve_plan(fold, train_runs=train_runs + timing_runs)
    runs = simulate_plan(plan)
    trained = [r for r in runs if r.spec.role == protocol.TRAIN]
    tests = [r for r in runs if r.spec.role == protocol.TEST]
    return trained[:train_runs], trained[train_runs:], tests


def bench_training(model_labels, n_list, folds: int, timing_runs: int, repeats: int) -> list:
    """One row per model and N: accuracy over all folds, cost on fold 0's timing runs."""
    specs = [model_spec(label) for label in model_labels]
    rows = {(spec.label, n): {"model": spec.label, "n": n, "outcomes": []}
            for spec in specs for n in n_list}
    for fold in range(folds):
        started = time.monotonic()
        trained, timing, tests = fold_streams(fold, timing_runs)
        print(f"[model_cost] fold {fold}: {len(trained)} training, {len(timing)} timing, "
              f"{len(tests)} test runs simulated in {time.monotonic() - started:.1f} s",
              file=sys.stderr, flush=True)
        for spec in specs:
            model, done = spec.create(), 0
            for n in n_list:
                for run in trained[done:n]:
                    train(model, run)
                done = n
                row = rows[(spec.label, n)]
                row["outcomes"] += [push_outcome(r, predict_open_loop(model, r)) for r in tests]
                row["node_counts"] = model.node_counts()
                if fold == 0:
                    row["cost"] = repeated_cost(model, timing, repeats)
                print(f"[model_cost] {spec.label:24s} N={n:2d}: "
                      f"{row.get('cost', {}).get('wall_median_ms', math.nan):.3f} ms median",
                      file=sys.stderr, flush=True)
    results = []
    for row in rows.values():
        summary = summarize_push(row.pop("outcomes"))["all"]
        row["position_error_m"] = summary["position"]["mean"]
        row["orientation_error_rad"] = summary["orientation"]["mean"]
        row["folds"] = folds
        results.append(row)
    return results


# ---------------------------------------------------------------- 2. scale
def scale_scenario(count: int) -> dict:
    """The actuator and ``count`` cubes in a grid (ceil(sqrt(count)) columns, 0.3 m apart),
    the first cube at (0, 0.25), materials as thesis.yaml (scenario-file data)."""
    columns = math.ceil(math.sqrt(count))
    objects = [{"name": "actuator", "id": 0, "shape": "sphere", "size": [0.025], "mass": 10.0,
                "friction": 0.01, "start": {"x": 0.0, "y": 0.0}}]
    for i in range(count):
        row, column = divmod(i, columns)
        # columns alternate right and left of x = 0, so cube 1 sits straight ahead
        side = (column + 1) // 2 * (1 if column % 2 else -1)
        objects.append({"name": f"cube_{i + 1:02d}", "id": i + 1, "shape": "box",
                        "size": [CUBE] * 3, "mass": 1.0, "friction": 0.9,
                        "spinning_friction": 0.045,
                        "start": {"x": GRID_SPACING * side, "y": 0.25 + GRID_SPACING * row}})
    return {"name": f"cubes_{count}", "ground": {"friction": 1.0}, "objects": objects}


def push_runs(world, offsets) -> list[RecordedRun]:
    """150-frame pushes at (0, 0.5) m/s from (offset, 0), the world reset before each."""
    runs = []
    for offset in offsets:
        world.reset()
        world.set_pose(protocol.ACTUATOR, offset, 0.0)
        states = [world_state(world)]
        for _ in range(protocol.PUSH_FRAMES):
            world.step(PUSH.vx, PUSH.vy)
            states.append(world_state(world))
        spec = protocol.RunSpec(experiment="learning_curve", role=protocol.TRAIN,
                                index=len(runs), fold=0, start=(offset, 0.0), objects={})
        runs.append(RecordedRun(spec=spec, worlds=tuple(states),
                                actions=(PUSH,) * protocol.PUSH_FRAMES))
    return runs


def bench_scale(counts, model_labels, frames: int, repeats: int, workdir: Path) -> list:
    from bench_sim import bench_core
    from pushlearn_sim.physics import World, load_scenario

    results = []
    for count in counts:
        path = workdir / f"cubes_{count}.yaml"
        path.write_text(yaml.safe_dump(scale_scenario(count)))
        row = {"objects": count, "sim": bench_core(str(path), frames, repeats)}
        with World(load_scenario(str(path))) as world:
            runs = push_runs(world, SCALE_TRAIN_OFFSETS)
        training, timing = runs[:-2], runs[-2:]
        row["models"] = {}
        for label in model_labels:
            model = model_spec(label).create()
            for run in training:
                train(model, run)
            row["models"][label] = repeated_cost(model, timing, repeats)
        print(f"[model_cost] {count:2d} objects: core {row['sim']['core_frames_per_s']:.0f} "
              f"frames/s, {model_labels[0]} "
              f"{row['models'][model_labels[0]]['wall_median_ms']:.3f} ms median",
              file=sys.stderr, flush=True)
        results.append(row)
    return results


# ---------------------------------------------------------------- output
def print_tables(training, scale) -> None:
    print(f"{'model':24s} {'N':>3s} {'median ms':>10s} {'p99 ms':>8s} {'cpu med':>8s} "
          f"{'min med':>8s} {'min p99':>8s} {'pos err m':>10s} {'ori err rad':>12s}")
    for row in training:
        cost = row["cost"]
        print(f"{row['model']:24s} {row['n']:3d} {cost['wall_median_ms']:10.3f} "
              f"{cost['wall_p99_ms']:8.3f} {cost['cpu_median_ms']:8.3f} "
              f"{cost['min_of_repeats_median_ms']:8.3f} {cost['min_of_repeats_p99_ms']:8.3f} "
              f"{row['position_error_m']:10.4f} {row['orientation_error_rad']:12.4f}")
    if not scale:
        return
    print(f"\n{'objects':>7s} {'core f/s':>9s} {'bare f/s':>9s} "
          + " ".join(f"{label + ' med/p99 ms':>30s}" for label in scale[0]["models"]))
    for row in scale:
        cells = " ".join(f"{c['wall_median_ms']:>19.3f} / {c['wall_p99_ms']:8.3f}"
                         for c in row["models"].values())
        print(f"{row['objects']:7d} {row['sim']['core_frames_per_s']:9.0f} "
              f"{row['sim']['bare_pybullet_frames_per_s']:9.0f} {cells}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--models", nargs="+", default=list(MODELS),
                        help="kind/preset labels; nearest_neighbour is the baseline")
    parser.add_argument("--runs", nargs="+", type=int, default=[1, 10, 30],
                        help="training-run counts N (at most 30)")
    parser.add_argument("--folds", type=int, default=1, help="folds for the accuracy")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--timing-runs", type=int, default=2,
                        help="further 150-frame training runs timed after each N")
    parser.add_argument("--objects", nargs="*", type=int, default=[1, 5, 20, 50],
                        help="cube counts of the scale rows (none: skip them)")
    parser.add_argument("--scale-frames", type=int, default=1000,
                        help="control frames per physics-rate repetition")
    parser.add_argument("--out", help="write the figures to this JSON file")
    args = parser.parse_args(argv)
    if not args.runs or min(args.runs) < 1 or max(args.runs) > max(protocol.LEARNING_CURVE_RUNS):
        parser.error("--runs must lie in 1..30")
    if min(args.folds, args.repeats, args.timing_runs, args.scale_frames) < 1:
        parser.error("--folds, --repeats, --timing-runs and --scale-frames must be >= 1")
    if any(c < 1 for c in args.objects):
        parser.error("--objects must be >= 1")
    load_start = os.getloadavg()[0]
    training = bench_training(args.models, sorted(set(args.runs)), args.folds,
                              args.timing_runs, args.repeats)
    scale_models = ["gating/default", BASELINE.label]
    with tempfile.TemporaryDirectory(prefix="bench_model_cost_") as workdir:
        scale = bench_scale(args.objects, scale_models, args.scale_frames, args.repeats,
                            Path(workdir))
    print_tables(training, scale)
    if args.out:
        with open(args.out, "w") as handle:
            json.dump({"benchmark": "model_cost", "machine": platform.platform(),
                       "cpus": os.cpu_count(), "load_average_start": load_start,
                       "load_average_end": os.getloadavg()[0], "repeats": args.repeats,
                       "timing_runs": args.timing_runs, "baseline": BASELINE.label,
                       "training": training, "scale": scale}, handle, indent=2)
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
