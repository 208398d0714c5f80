#!/usr/bin/env python3
"""Accuracy, size and cost of the interaction-state model on the simulator's physics core.

Push Task Simulation (thesis §5.2) as in ``bench_models.py``: per fold N training runs from
offsets ~ U(-0.25, 0.25) (the model learns every frame), then the 21 held-out test runs at
offsets -0.35 ... 0.35 step 0.035, 150 frames of the action (0, 0.5) m/s, predicted open
loop from the real initial state. Prints, per preset and N in {1, 5, 10, 30}, the mean final
block error (position, orientation) over all 21 and the 15 interacting positions, the
actuator error, the nodes (total, ACS, largest AC) and the number of ACs, next to the
reference implementation's figures on this world (issue 4); then the per-frame learn +
predict cost (median, p99 of thread CPU time, each frame the minimum of 5 replays on copies
of the model) over one more training run after N = 30.

    source scripts/env.sh && python scripts/bench/bench_interaction.py [--folds 5]
"""

from __future__ import annotations

import argparse
import statistics
import sys

import numpy as np
from bench_models import (
    INTERACTING,
    TEST_OFFSETS,
    block_name,
    frame_costs,
    learn_run,
    predict_open_loop,
    record_push,
)
from pushlearn_models.core.config import preset
from pushlearn_models.core.interaction import InteractionModel
from pushlearn_models.core.state import wrap_angle
from pushlearn_sim.physics.scenario import load_scenario
from pushlearn_sim.physics.world import World

RUNS = (1, 5, 10, 30)
COST_REPEATS = 5
# The reference implementation on this PyBullet world, all 21 positions (issue 4).
REFERENCE = {5: (0.18, 0.39), 30: (0.075, 0.27)}


def evaluate(name: str, tests, train_folds, block: str):
    """{N: {"pos", "ori", "act": [errors over folds x 21], "nodes": [dicts], "acs": [int]}}
    and the per-frame costs of one extra training run per fold (s)."""
    results = {n: {"pos": [], "ori": [], "act": [], "nodes": [], "acs": []} for n in RUNS}
    costs = []
    for train in train_folds:
        model = InteractionModel(preset(name))
        done = 0
        for n in RUNS:
            for states in train[done:n]:
                learn_run(model, states)
            done = n
            for states in tests:
                final, actual = predict_open_loop(model, states), states[-1]
                guess, real = final.get(block), actual.get(block)
                results[n]["pos"].append(float(np.hypot(real.x - guess.x, real.y - guess.y)))
                results[n]["ori"].append(abs(wrap_angle(real.yaw - guess.yaw)))
                ga, ra = final.get("actuator"), actual.get("actuator")
                results[n]["act"].append(float(np.hypot(ra.x - ga.x, ra.y - ga.y)))
            results[n]["nodes"].append(model.node_counts())
            results[n]["acs"].append(len(model.collections()))
        costs.extend(cpu for _, cpu in frame_costs(model, train[max(RUNS)], COST_REPEATS))
    return results, costs


def report(name: str, results, costs, folds: int) -> None:
    print(f"\n{name} preset, {folds} fold(s) x 21 test positions (block at the final frame)")
    print(f"{'N':>3}  {'pos all [m]':>15} {'ori all [rad]':>15}  {'pos 15 [m]':>8} "
          f"{'ori 15':>7}  {'act [m]':>7}  {'nodes':>6} {'ACS':>5} {'max AC':>6} {'ACs':>4}"
          f"  reference (pos / ori, all 21)")
    for n, r in results.items():
        pos = np.array(r["pos"]).reshape(folds, 21)
        ori = np.array(r["ori"]).reshape(folds, 21)
        total = statistics.fmean(sum(c.values()) for c in r["nodes"])
        selector = statistics.fmean(c["selector"] for c in r["nodes"])
        largest = statistics.fmean(max((v for k, v in c.items() if k != "selector"), default=0)
                                   for c in r["nodes"])
        ref = REFERENCE.get(n)
        print(f"{n:>3}  {pos.mean():7.4f}±{pos.std():6.4f} {ori.mean():7.4f}±{ori.std():6.4f}"
              f"  {pos[:, INTERACTING].mean():8.4f} {ori[:, INTERACTING].mean():7.4f}"
              f"  {statistics.fmean(r['act']):7.4f}  {total:6.0f} {selector:5.0f} "
              f"{largest:6.0f} {statistics.fmean(r['acs']):4.1f}"
              f"  {'' if ref is None else f'{ref[0]:.3f} m / {ref[1]:.2f} rad'}")
    ms = np.array(costs) * 1e3
    print(f"per-frame learn + predict after N = {max(RUNS)} (thread CPU time, each frame the "
          f"minimum of {COST_REPEATS} replays): median {np.median(ms):.3f} ms, "
          f"p99 {np.percentile(ms, 99):.3f} ms ({len(ms)} frames)")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--presets", nargs="+", default=["thesis", "default"])
    parser.add_argument("--folds", type=int, default=3)
    parser.add_argument("--scenario", default="thesis")
    args = parser.parse_args(argv)
    if args.folds < 1:
        parser.error("--folds must be >= 1")
    world = World(load_scenario(args.scenario))
    block = block_name(world)
    tests = [record_push(world, offset) for offset in TEST_OFFSETS]
    train_folds = []
    for fold in range(args.folds):
        rng = np.random.default_rng(1000 + fold)
        offsets = rng.uniform(-0.25, 0.25, max(RUNS) + 1)
        train_folds.append([record_push(world, float(o)) for o in offsets])
    world.close()
    for name in args.presets:
        results, costs = evaluate(name, tests, train_folds, block)
        report(name, results, costs, args.folds)
    return 0


if __name__ == "__main__":
    sys.exit(main())
