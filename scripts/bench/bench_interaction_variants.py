#!/usr/bin/env python3
"""Interaction-model variants on the generalisation suite's push conditions (issue 16).

Simulates the runs of one suite draw once (``evaluation.generalisation_run``, cached as a
pickle under --cache), then replays every fold into the nearest-neighbour baseline and into
each variant: a ``ModelConfig.from_dict`` overlay on the ``default`` preset's
``interaction`` (and ``aitm``) sections, given as JSON. Prints per condition the final block
position error after 5 and 30 runs (mean over folds and the 21 test runs), the orientation
error after 30, the node count after 30 and, per variant, how many conditions meet the
issue-16 goals against the baseline of the same folds (N30 <= baseline paired, N5 <= 0.6 x
baseline); ``--per-offset`` adds the N30 error per test offset.

    source scripts/env.sh && nice -n 10 python scripts/bench/bench_interaction_variants.py \
        --draw 1 --folds 3 --variant '{}' --variant '{"interaction": {"forward_lr_out": 0.03}}'

The same ``evaluate_push_fold`` as the suite; every variant sees the same frames.
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
import sys
import time
from dataclasses import dataclass

import numpy as np
from pushlearn_models.core.config import ModelConfig
from pushlearn_models.core.registry import create_model
from pushlearn_models.evaluation import generalisation as suite
from pushlearn_models.evaluation.generalisation_run import (
    GOAL_N5_SHARE,
    simulate_conditions,
)
from pushlearn_models.evaluation.offline import (
    BASELINE,
    evaluate_push_fold,
    group_runs,
    run_tasks,
    share_test_runs,
)


@dataclass(frozen=True)
class VariantSpec:
    """An interaction model on the ``default`` preset with ``overlay`` put over it (the
    ``create`` / ``label`` of ``offline.ModelSpec``)."""

    overlay: str  # JSON of the partial config (sections without "name")

    @property
    def label(self) -> str:
        return self.overlay

    def create(self):
        data = {"name": "default", **json.loads(self.overlay)}
        return create_model("interaction", ModelConfig.from_dict(data))


def load_runs(draw: int, folds: int, cache: str, workers: int) -> dict:
    path = os.path.join(cache, f"interaction_variants_draw{draw}_folds{folds}.pickle")
    if os.path.exists(path):
        with open(path, "rb") as stream:
            return pickle.load(stream)
    runs = simulate_conditions(suite.draw_conditions(draw), draw, folds, workers)
    groups = share_test_runs(group_runs(runs))
    os.makedirs(cache, exist_ok=True)
    with open(path + ".part", "wb") as stream:
        pickle.dump(groups, stream)
    os.replace(path + ".part", path)
    return groups


def _fold_task(task):
    key, runs, spec = task
    return key, spec.label, evaluate_push_fold(runs, spec, suite.N_LIST)


def _mean_error(points, n: int, quantity: str) -> float:
    point = next(p for p in points if p["n"] == n)
    return float(np.mean([getattr(o.errors, quantity) for o in point["outcomes"]]))


def _per_offset(points, n: int) -> dict[float, float]:
    point = next(p for p in points if p["n"] == n)
    return {o.offset: o.errors.position for o in point["outcomes"]}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--draw", type=int, default=suite.TUNING_DRAW)
    parser.add_argument("--folds", type=int, default=3)
    parser.add_argument("--variant", action="append", default=[],
                        help="JSON overlay on the default preset (repeatable; '{}' = default)")
    parser.add_argument("--conditions", default="",
                        help="comma-separated condition names (default: all)")
    parser.add_argument("--per-offset", action="store_true")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--cache", default="/tmp/pushlearn_bench_cache")
    args = parser.parse_args(argv)
    variants = [VariantSpec(json.dumps(json.loads(v), sort_keys=True))
                for v in (args.variant or ["{}"])]
    for spec in variants:
        spec.create()  # a bad overlay fails here with the config's one-line error
    started, cpu = time.monotonic(), time.process_time()
    groups = load_runs(args.draw, args.folds, args.cache, args.workers)
    wanted = set(filter(None, args.conditions.split(",")))
    groups = {k: v for k, v in groups.items() if not wanted or k[1] in wanted}
    baseline_path = os.path.join(args.cache, f"interaction_variants_draw{args.draw}_folds"
                                 f"{args.folds}_baseline.pickle")
    results = {}
    if os.path.exists(baseline_path):  # the baseline's points do not depend on the variants
        with open(baseline_path, "rb") as stream:
            results.update(pickle.load(stream))
    tasks = [(key, runs, spec) for key, runs in groups.items()
             for spec in (BASELINE, *variants)
             if (key[1], key[2], spec.label) not in results]
    for key, label, points in run_tasks(_fold_task, tasks, "variants", args.workers):
        results[(key[1], key[2], label)] = points
    baseline = {k: v for k, v in results.items() if k[2] == BASELINE.label}
    with open(baseline_path + ".part", "wb") as stream:
        pickle.dump(baseline, stream)
    os.replace(baseline_path + ".part", baseline_path)
    conditions = [c.name for c in suite.draw_conditions(args.draw)
                  if not wanted or c.name in wanted]
    folds = sorted({key[2] for key in groups})
    labels = [BASELINE.label, *(v.label for v in variants)]
    met = {label: [0, 0] for label in labels[1:]}
    print(f"draw {args.draw}, folds {folds}: N5 pos / N30 pos (paired diff) / N30 yaw / "
          "nodes N30")
    for condition in conditions:
        print(f"== {condition}")
        base5 = np.mean([_mean_error(results[(condition, f, BASELINE.label)], 5, "position")
                         for f in folds])
        base30 = {f: _mean_error(results[(condition, f, BASELINE.label)], 30, "position")
                  for f in folds}
        for label in labels:
            per = [results[(condition, f, label)] for f in folds]
            n5 = float(np.mean([_mean_error(p, 5, "position") for p in per]))
            n30 = {f: _mean_error(p, 30, "position") for f, p in zip(folds, per, strict=True)}
            yaw30 = float(np.mean([_mean_error(p, 30, "orientation") for p in per]))
            nodes = float(np.mean([sum(next(q for q in p if q["n"] == 30)["node_counts"]
                                       .values()) for p in per]))
            diff = float(np.mean([n30[f] - base30[f] for f in folds]))
            mark = ""
            if label != BASELINE.label:
                ok30, ok5 = diff <= 0, n5 <= GOAL_N5_SHARE * base5
                met[label][0] += ok30
                met[label][1] += ok5
                mark = f"  {'N30ok' if ok30 else '     '} {'N5ok' if ok5 else ''}"
            print(f"  {n5:.4f} / {np.mean(list(n30.values())):.4f} ({diff:+.4f}) / "
                  f"{yaw30:.4f} / {nodes:6.0f}  {label}{mark}")
            if args.per_offset:
                offsets = [_per_offset(p, 30) for p in per]
                row = " ".join(f"{np.mean([o[k] for o in offsets]):.3f}"
                               for k in sorted(offsets[0]))
                print(f"      per offset N30: {row}")
    print("== goals met (conditions: N30 <= baseline, N5 <= 0.6 x baseline)")
    for label, (ok30, ok5) in met.items():
        print(f"  {ok30}/{len(conditions)} {ok5}/{len(conditions)}  {label}")
    print(f"wall {time.monotonic() - started:.0f} s, main-process CPU "
          f"{time.process_time() - cpu:.0f} s, load {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
