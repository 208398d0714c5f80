#!/usr/bin/env python3
"""The object-object experiment's five figures for config variants of one model, fast.

The runs of ``protocol.object_object_plan`` (N random training runs, then the 63 test runs:
21 offsets x 3 placements of the red block, 150 frames open loop) are simulated once per fold
and kept in ``--cache`` (pickles, reused when present); every variant — a
``ModelConfig.from_dict`` overlay on the model's preset — is then trained and tested on the
same recorded frames, so variants differ by the model alone. Prints, per variant and N, the
second block's position / orientation error over the test runs where reality moved it, its
position error where it stayed and over all test runs, and the first block's position /
orientation error (means over every test run of every fold, as
``evaluation.object_object.entry`` takes them), beside the first variant (the preset
itself).

Tune on folds the report does not use (the README reports folds 0-4):

    source scripts/env.sh
    nice -n 10 python scripts/bench/bench_object_object_variants.py --folds 20-24 \\
        --variant 'wide_gate={"gating": {"change_threshold": 2e-4}}'

``--force first`` (or ``second``) is a diagnostic only: the named block's predicted state
is replaced every frame by the state reality reached (teacher forcing), so that the other
block's error is split from the error it inherits through the open-loop chain (the gating
and the interaction model, ``teacher_forced``).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import pickle
import statistics
import sys
import time
from pathlib import Path

from pushlearn_models.core.config import ModelConfig
from pushlearn_models.core.registry import create_model
from pushlearn_models.core.state import WorldState
from pushlearn_models.evaluation import baseline as _baseline  # noqa: F401  registers "nearest_neighbour"
from pushlearn_models.evaluation import protocol
from pushlearn_models.evaluation.inprocess import simulate_plan
from pushlearn_models.evaluation.object_object import FIRST, SECOND, second_block_moved
from pushlearn_models.evaluation.offline import predict_open_loop, push_outcome, train

METRICS = ("second_moved_position_m", "second_moved_orientation_rad",
           "second_static_position_m", "second_position_m", "first_position_m",
           "first_orientation_rad")
HEADERS = ("2nd moved m", "2nd moved rad", "2nd static m", "2nd all m", "1st m", "1st rad")


def fold_list(text: str) -> list[int]:
    """"20-24" or "0,3,5" -> fold numbers."""
    folds = []
    for part in text.split(","):
        low, _, high = part.partition("-")
        folds.extend(range(int(low), int(high or low) + 1))
    return folds


def variant(text: str) -> tuple[str, dict]:
    """"NAME=JSON overlay" -> (name, overlay)."""
    name, sep, overlay = text.partition("=")
    if not sep:
        raise argparse.ArgumentTypeError(f"expected NAME=JSON, got {text!r}")
    try:
        return name, json.loads(overlay)
    except json.JSONDecodeError as err:
        raise argparse.ArgumentTypeError(f"variant {name}: not JSON ({err})") from None


def recorded_fold(fold: int, cache: Path):
    """The fold's simulated runs, from the cache or simulated now (and cached)."""
    path = cache / f"object_object_fold{fold:02d}.pkl"
    if path.exists():
        return pickle.loads(path.read_bytes())
    runs = simulate_plan(protocol.object_object_plan(fold))
    cache.mkdir(parents=True, exist_ok=True)
    partial = path.with_suffix(".partial")
    partial.write_bytes(pickle.dumps(runs))
    partial.replace(path)
    return runs


@contextlib.contextmanager
def teacher_forced(model, run, name: str):
    """Diagnostic: within the block, ``model`` predicts object ``name`` as the state reality
    reached in ``run`` (its other objects as before), every frame of that run, and the
    other objects see that state where they are predicted from it (the gating model's pairs
    and the interaction model's chain: the cause's true new pose and step). Only instance
    attributes are set, and removed on exit: the model's code is not changed."""
    first_frame = run.worlds[0].frame

    def truth(world: WorldState):
        return run.worlds[world.frame + 1 - first_frame].get(name)

    def with_truth(objects, world: WorldState) -> list:
        return [truth(world) if obj.name == name else obj for obj in objects]

    patched = []
    if model.kind == "gating":
        predict_object = type(model)._predict_object

        def forced_object(obj, actuator, step, obj_step, world):
            if obj.name != name:
                return predict_object(model, obj, actuator, step, obj_step, world)
            return truth(world)

        patched.append((model, "_predict_object", forced_object))
    elif model.kind == "interaction":
        predict = type(model).predict

        def forced_predict(world, action):
            predicted = predict(model, world, action)
            return predicted.with_objects(tuple(with_truth(predicted.objects, world)))

        patched.append((model, "predict", forced_predict))
        pairs = model._pairs
        if pairs is not None:
            chain = type(pairs).chain

            def forced_chain(world, predicted, move):
                return with_truth(chain(pairs, world, with_truth(predicted, world), move),
                                  world)

            patched.append((pairs, "chain", forced_chain))
    else:
        raise SystemExit(f"--force: the gating and interaction models only, not {model.kind}")
    for owner, attribute, value in patched:
        setattr(owner, attribute, value)
    try:
        yield model
    finally:
        for owner, attribute, _ in patched:
            delattr(owner, attribute)


def scored(model, run, force: str | None):
    if force is None:
        return push_outcome(run, predict_open_loop(model, run))
    with teacher_forced(model, run, {"first": FIRST, "second": SECOND}[force]):
        return push_outcome(run, predict_open_loop(model, run))


def evaluate(runs, config: ModelConfig, kind: str, ns: list[int], force: str | None):
    """{N: [PushOutcome of every test run]} for one fold, one model trained incrementally."""
    model = create_model(kind, config)
    train_runs = [r for r in runs if r.spec.role == protocol.TRAIN]
    test_runs = [r for r in runs if r.spec.role == protocol.TEST]
    found, trained = {}, 0
    for n in ns:
        for run in train_runs[trained:n]:
            train(model, run)
        trained = n
        found[n] = [scored(model, r, force) for r in test_runs]
    return found


def figures(outcomes) -> dict[str, float]:
    moved = [o for o in outcomes if second_block_moved(o)]
    static = [o for o in outcomes if not second_block_moved(o)]

    def mean(items, name, index):
        return statistics.fmean(o.errors.per_object[name][index] for o in items)

    return {"second_moved_position_m": mean(moved, SECOND, 0),
            "second_moved_orientation_rad": mean(moved, SECOND, 1),
            "second_static_position_m": mean(static, SECOND, 0),
            "second_position_m": mean(outcomes, SECOND, 0),
            "first_position_m": mean(outcomes, FIRST, 0),
            "first_orientation_rad": mean(outcomes, FIRST, 1)}


def print_detail(outcomes) -> None:
    """Per placement of the red block and whether reality moved it: the mean errors."""
    groups = {}
    for o in outcomes:
        red = o.start.get(SECOND)
        key = (round(red.x, 3), round(red.y, 3), second_block_moved(o))
        groups.setdefault(key, []).append(o)
    print("placement (red x, y), red moved: runs, 2nd m / rad, 1st m / rad")
    for (x, y, moved), items in sorted(groups.items()):
        errors = [statistics.fmean(o.errors.per_object[name][i] for o in items)
                  for name in (SECOND, FIRST) for i in (0, 1)]
        print(f"  ({x:+.2f}, {y:.2f}) {'moved ' if moved else 'static'}: {len(items):3d}, "
              f"{errors[0]:.4f} / {errors[1]:.3f}, {errors[2]:.4f} / {errors[3]:.3f}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--folds", type=fold_list, default=fold_list("20-24"),
                        help="folds of the plan, e.g. 20-24 (default; the README reports 0-4)")
    parser.add_argument("--model", default="gating", help="model kind (default gating)")
    parser.add_argument("--preset", default="default", help="preset under the overlays")
    parser.add_argument("--n", type=int, nargs="+", default=[30],
                        help="training runs N (default 30)")
    parser.add_argument("--variant", type=variant, action="append", default=[],
                        help="NAME=JSON config overlay on the preset (repeatable)")
    parser.add_argument("--force", choices=("first", "second"),
                        help="diagnostic: that block predicted as reality moved it")
    parser.add_argument("--detail", action="store_true",
                        help="also the figures per placement of the red block (first variant)")
    parser.add_argument("--cache", type=Path, default=Path("/tmp/pushlearn_object_object"),
                        help="where the simulated runs are kept (default %(default)s)")
    args = parser.parse_args(argv)
    variants = [("preset", {}), *args.variant]
    ns = sorted(set(args.n))
    outcomes = {(name, n): [] for name, _ in variants for n in ns}
    cpu, wall = time.process_time(), time.perf_counter()
    for fold in args.folds:
        runs = recorded_fold(fold, args.cache)
        for name, overlay in variants:
            config = ModelConfig.from_dict({**overlay, "name": args.preset})
            for n, found in evaluate(runs, config, args.model, ns, args.force).items():
                outcomes[(name, n)].extend(found)
    moved = sum(second_block_moved(o) for o in outcomes[(variants[0][0], ns[0])])
    total = len(outcomes[(variants[0][0], ns[0])])
    print(f"object_object, {args.model}/{args.preset}, folds {args.folds}: second block moved "
          f"in {moved} of {total} test runs"
          + (f"; {args.force} block teacher-forced (diagnostic)" if args.force else ""))
    print(f"{'variant':28} {'N':>3} " + " ".join(f"{h:>13}" for h in HEADERS))
    for n in ns:
        reference = figures(outcomes[(variants[0][0], n)])
        for name, _ in variants:
            values = figures(outcomes[(name, n)])
            cells = [f"{values[k]:.4f}" + ("" if name == variants[0][0] else
                                           f"{values[k] - reference[k]:+.4f}"[0:7])
                     for k in METRICS]
            print(f"{name:28} {n:>3} " + " ".join(f"{c:>13}" for c in cells))
    if args.detail:
        print_detail(outcomes[(variants[0][0], ns[-1])])
    print(f"CPU {time.process_time() - cpu:.1f} s, wall {time.perf_counter() - wall:.1f} s, "
          f"load average {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
