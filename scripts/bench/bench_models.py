#!/usr/bin/env python3
"""Offline accuracy and cost of the push models on the simulator's physics core.

Push Task Simulation (thesis §5.2): N training runs from actuator offsets ~ U(-0.25, 0.25)
(the model learns every frame), then the 21 test runs at offsets -0.35 ... 0.35 step 0.035,
150 frames of the action (0, 0.5) m/s, predicted open loop from the real initial state with
every prediction fed back as the next input (§5.2.1). Prints, per preset and N, the mean/std
final position and orientation error of the block over all 21 and over the 15 interacting
positions, the node counts, and the per-frame learn + predict cost (median, p99) measured on
one further training run after the largest N (each frame the minimum of --cost-repeats
replays on copies of the model, so that other processes on a shared machine do not count).
``--move-to-target`` adds the §5.3 task (8 training runs, 4 targets, at most 3000 frames).

    source scripts/env.sh && python scripts/bench/bench_models.py [--folds 3] [--model gating]

Runs are recorded once per fold and replayed into every preset, so both presets see the
same frames.
"""

from __future__ import annotations

import argparse
import copy
import gc
import math
import os
import statistics
import sys
import time
from itertools import pairwise

import numpy as np
from pushlearn_models.core.config import preset
from pushlearn_models.core.registry import create_model
from pushlearn_models.core.state import (
    ACTUATOR_NAME,
    Action,
    Target,
    WorldState,
    wrap_angle,
)
from pushlearn_models.evaluation.inprocess import world_state
from pushlearn_sim.physics.scenario import load_scenario
from pushlearn_sim.physics.world import World

PUSH_ACTION = Action(0.0, 0.5)
PUSH_FRAMES = 150
TEST_OFFSETS = tuple(round(-0.35 + 0.035 * i, 6) for i in range(21))
INTERACTING = tuple(i for i, o in enumerate(TEST_OFFSETS) if abs(o) < 0.26)  # the 15 central
TARGET_TRAINING = (  # §5.3.1, Fig. 5.12: actuator start -> action
    ((0.24, 0.0), (0.0, 0.5)), ((0.3, 0.25), (-0.5, 0.0)), ((0.24, 0.5), (0.0, -0.5)),
    ((0.0, 0.5), (0.0, -0.5)), ((-0.24, 0.5), (0.0, -0.5)), ((-0.3, 0.25), (0.5, 0.0)),
    ((-0.24, 0.0), (0.0, 0.5)), ((0.0, 0.0), (0.0, 0.5)),
)
TARGETS = ((0.6, 0.7, -2.1), (-0.6, 0.7, 0.75), (-0.6, -0.7, 0.0), (0.6, -0.7, 3.1415))


def start_run(world: World, start) -> WorldState:
    world.reset()
    world.set_pose(ACTUATOR_NAME, start[0], start[1])
    return world_state(world)


def record_push(world: World, offset: float, action=PUSH_ACTION) -> list[WorldState]:
    states = [start_run(world, (offset, 0.0))]
    for _ in range(PUSH_FRAMES):
        world.step(action.vx, action.vy)
        states.append(world_state(world))
    return states


def learn_run(model, states, action=PUSH_ACTION):
    for before, after in pairwise(states):
        model.learn(before, action, after)


def predict_open_loop(model, states, action=PUSH_ACTION) -> WorldState:
    predicted = states[0]
    for _ in range(len(states) - 1):
        predicted = model.predict(predicted, action)
    return predicted


def block_name(world: World) -> str:
    return next(s.name for s in world.objects if s.name != ACTUATOR_NAME)


def mean_std(values):
    return statistics.fmean(values), statistics.pstdev(values)


def push_task(args, world: World, block: str):
    """{preset: {N: {"pos": [...], "ori": [...], "nodes": {...}}}} over all folds, and the
    per-frame costs {preset: [seconds]}."""
    runs = max(args.runs)
    tests = [record_push(world, o) for o in TEST_OFFSETS]
    results = {name: {n: {"pos": [], "ori": [], "nodes": []} for n in args.runs}
               for name in args.presets}
    costs = {name: [] for name in args.presets}
    for fold in range(args.folds):
        rng = np.random.default_rng(args.seed + fold)
        train = [record_push(world, float(o)) for o in rng.uniform(-0.25, 0.25, runs + 1)]
        for name in args.presets:
            model = create_model(args.model, config=preset(name))
            done = 0
            for n in sorted(args.runs):
                for states in train[done:n]:
                    learn_run(model, states)
                done = n
                for states in tests:
                    final = predict_open_loop(model, states)
                    actual, guess = states[-1].get(block), final.get(block)
                    results[name][n]["pos"].append(math.hypot(actual.x - guess.x,
                                                              actual.y - guess.y))
                    results[name][n]["ori"].append(abs(wrap_angle(actual.yaw - guess.yaw)))
                results[name][n]["nodes"].append(model.node_counts())
            extra = train[runs]
            # The recorded runs are ~10^5 Python objects that every full garbage collection
            # would walk; freezing them keeps the timing about the model (the model's own
            # objects are still collected).
            gc.collect()
            gc.freeze()
            costs[name].extend(frame_costs(model, extra, args.cost_repeats))
    return results, costs


def frame_costs(model, states, repeats: int):
    """(wall, thread CPU) seconds of learn + predict for every frame of ``states``, each the
    minimum over ``repeats`` replays on copies of ``model`` (the minimum is what the model
    costs; the rest is other processes on a shared machine)."""
    best = np.full((len(states) - 1, 2), np.inf)
    for _ in range(repeats):
        replica = copy.deepcopy(model)
        for j, (before, after) in enumerate(pairwise(states)):
            wall, cpu = time.perf_counter(), time.thread_time()
            replica.learn(before, PUSH_ACTION, after)
            replica.predict(after, PUSH_ACTION)
            spent = (time.perf_counter() - wall, time.thread_time() - cpu)
            best[j] = np.minimum(best[j], spent)
    return best.tolist()


def print_push(results, costs, folds, repeats):
    print(f"Push Task Simulation, {folds} fold(s) x 21 test positions (block, final frame)")
    print(f"{'preset':8} {'N':>3}  {'pos all [m]':>15} {'ori all [rad]':>15}"
          f"  {'pos 15 [m]':>15} {'ori 15 [rad]':>15}  nodes (mean)")
    for name, by_n in results.items():
        for n, r in by_n.items():
            pos, ori = np.array(r["pos"]).reshape(folds, 21), np.array(r["ori"]).reshape(folds, 21)
            cells = []
            for values in (pos.ravel(), ori.ravel(), pos[:, INTERACTING].ravel(),
                           ori[:, INTERACTING].ravel()):
                m, s = mean_std(values.tolist())
                cells.append(f"{m:7.4f}±{s:6.4f}")
            # the interaction model's ACs differ between folds: a missing AC holds 0 nodes
            keys = dict.fromkeys(k for c in r["nodes"] for k in c)
            nodes = ", ".join(f"{k} {statistics.fmean(c.get(k, 0) for c in r['nodes']):.0f}"
                              for k in keys)
            print(f"{name:8} {n:>3}  {cells[0]:>15} {cells[1]:>15}  {cells[2]:>15} "
                  f"{cells[3]:>15}  {nodes}")
    print("\nPer-frame learn + predict after the largest N (one more training run per fold, "
          f"each frame the minimum of {repeats} replay(s)); wall clock and thread CPU time, "
          f"load average {os.getloadavg()[0]:.1f}")
    for name, values in costs.items():
        wall, cpu = (np.array(values) * 1e3).T
        print(f"{name:8} wall median {np.median(wall):.3f} ms, p99 {np.percentile(wall, 99):.3f}"
              f" ms   cpu median {np.median(cpu):.3f} ms, p99 {np.percentile(cpu, 99):.3f} ms"
              f"   ({len(wall)} frames)")


def train_for_targets(model, world: World):
    """§5.3.1: the eight training runs of Fig. 5.12, block reset before each."""
    for (sx, sy), (ax, ay) in TARGET_TRAINING:
        states = [start_run(world, (sx, sy))]
        for _ in range(PUSH_FRAMES):
            world.step(ax, ay)
            states.append(world_state(world))
        learn_run(model, states, Action(ax, ay))


def reach_target(model, world: World, target: Target, start, max_frames=3000):
    """Closed loop until ‖[dx, dy, wrapped dyaw]‖ < 0.01 (§5.3.1): (frames, pos, ori)."""
    model.reset_episode()
    state = start_run(world, start)
    frames = 0
    while frames < max_frames and math.hypot(*target.errors(state)) >= 0.01:
        action = model.act(state, target)
        world.step(action.vx, action.vy)
        following = world_state(world)
        model.learn(state, action, following)
        state = following
        frames += 1
    return (frames, *target.errors(state))


def move_to_target(args, world: World, block: str):
    print(f"\nMove to Target (8 training runs, then at most 3000 frames per target; "
          f"{args.repetitions} repetition(s), start jitter ±{args.jitter} m)")
    for name in args.presets:
        frames_used, reached, runs = [], 0, 0
        for t, (tx, ty, tyaw) in enumerate(TARGETS):
            for rep in range(args.repetitions):
                model = create_model(args.model, config=preset(name))
                train_for_targets(model, world)
                jitter = np.random.default_rng((t, rep)).uniform(-1, 1, 2) * args.jitter
                frames, pos_err, ori_err = reach_target(model, world, Target(block, tx, ty, tyaw),
                                                        (float(jitter[0]), float(jitter[1])))
                ok = math.hypot(pos_err, ori_err) < 0.01
                reached += ok
                runs += 1
                frames_used.append(frames)
                print(f"{name:8} target {t + 1} ({tx:+.2f}, {ty:+.2f}, {tyaw:+.4f}) rep {rep}: "
                      f"{'reached' if ok else 'missed '} after {frames:4d} frames, "
                      f"residual {pos_err:.3f} m / {ori_err:.3f} rad")
        print(f"{name:8} reached {reached}/{runs}, mean frames "
              f"{statistics.fmean(frames_used):.0f}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="gating")
    parser.add_argument("--presets", nargs="+", default=["thesis", "default"])
    parser.add_argument("--runs", nargs="+", type=int, default=[1, 5, 10, 30])
    parser.add_argument("--folds", type=int, default=3)
    parser.add_argument("--seed", type=int, default=1000,
                        help="training offsets of fold k are drawn with seed SEED + k")
    parser.add_argument("--scenario", default="thesis")
    parser.add_argument("--move-to-target", action="store_true")
    parser.add_argument("--repetitions", type=int, default=1)
    parser.add_argument("--jitter", type=float, default=0.0,
                        help="move-to-target start jitter (m, uniform in x and y)")
    parser.add_argument("--no-push-task", action="store_true")
    parser.add_argument("--cost-repeats", type=int, default=5,
                        help="replays of the cost run; each frame's cost is their minimum")
    args = parser.parse_args(argv)
    world = World(load_scenario(args.scenario))
    block = block_name(world)
    if not args.no_push_task:
        results, costs = push_task(args, world, block)
        print_push(results, costs, args.folds, args.cost_repeats)
    if args.move_to_target:
        move_to_target(args, world, block)
    world.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
