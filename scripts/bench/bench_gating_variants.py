#!/usr/bin/env python3
"""Config variants of a learner on one draw of the generalisation suite, beside its preset
and the nearest-neighbour baseline on the same frames.

Each condition's runs are simulated once per fold (``generalisation_run.simulate_conditions``,
cached under ``--cache``) and replayed into every variant: a variant is a JSON overlay put
over the preset (``ModelConfig.from_dict``), e.g.

    nice -n 10 python scripts/bench/bench_gating_variants.py --draw 1 --folds 3 \\
        --variant 'lr={"gating": {"predictor_lr_out": 0.1}}' [--targets]

Prints per condition and variant the N = 5 and N = 30 final block position / orientation
errors (mean over folds), the N = 5 shares of the baseline's, the N = 30 paired
differences to it and the nodes; with ``--targets`` also move to target (reached, mean
frames, the mirrored pair) exact and from jittered starts, and with ``--offsets`` the
N = 5 / N = 30 position error per test offset; with ``--goals`` the issue-16 checks
(``generalisation_run.suite_goals``) each variant misses, with their margins. Tune on the
tuning draws 1-4, never on the reporting draw 0.
"""

from __future__ import annotations

import argparse
import json
import pickle
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from pushlearn_models.core.config import ModelConfig
from pushlearn_models.core.registry import create_model
from pushlearn_models.evaluation import generalisation as suite
from pushlearn_models.evaluation import protocol
from pushlearn_models.evaluation.generalisation_run import (
    run_targets,
    simulate_conditions,
    suite_goals,
    summarise_push,
    summarise_targets,
)
from pushlearn_models.evaluation.offline import (
    BASELINE,
    evaluate_push_groups,
    group_runs,
    share_test_runs,
)


@dataclass(frozen=True)
class VariantSpec:
    """A learner built from a config overlay; the ``ModelSpec`` interface the suite's
    evaluation functions use (``label``, ``create``, ``preset``)."""

    kind: str
    name: str
    overlay: str  # JSON put over the preset "default"

    @property
    def label(self) -> str:
        return self.name

    @property
    def preset(self) -> str:
        return "variant"

    def config(self) -> ModelConfig:
        return ModelConfig.from_dict({"name": "default", **json.loads(self.overlay)})

    def create(self):
        return create_model(self.kind, self.config())


def simulated_runs(draw: int, folds: int, cache: Path, workers: int) -> list:
    path = cache / f"generalisation_draw{draw}_folds{folds}.pkl"
    if path.exists():
        return pickle.loads(path.read_bytes())
    runs = simulate_conditions(suite.draw_conditions(draw), draw, folds, workers)
    cache.mkdir(parents=True, exist_ok=True)
    path.write_bytes(pickle.dumps(runs))
    return runs


def _figure(summary: dict, key: str) -> float:
    return summary[key]["mean"]


def print_push(rows: list[dict], labels: list[str], offsets: bool) -> None:
    print(f"{'condition':14s} {'variant':18s} {'N5 pos':>8s} {'share':>6s} {'N5 ori':>8s} "
          f"{'share':>6s} {'N30 pos':>8s} {'diff':>8s} {'N30 ori':>8s} {'diff':>8s} "
          f"{'nodes':>6s}")
    for row in rows:
        models = row["models"]
        base = models[BASELINE.label]
        for label in [BASELINE.label, *labels]:
            n5, n30 = models[label]["n5"], models[label]["n30"]
            cells = [f"{_figure(n5, 'position'):8.4f}",
                     f"{_figure(n5, 'position') / _figure(base['n5'], 'position'):6.3f}",
                     f"{_figure(n5, 'orientation'):8.4f}",
                     f"{_figure(n5, 'orientation') / _figure(base['n5'], 'orientation'):6.3f}",
                     f"{_figure(n30, 'position'):8.4f}"]
            paired = n30.get("vs_baseline")
            cells.append(f"{paired['position']['mean']:+8.4f}" if paired else f"{'':8s}")
            cells.append(f"{_figure(n30, 'orientation'):8.4f}")
            cells.append(f"{paired['orientation']['mean']:+8.4f}" if paired else f"{'':8s}")
            cells.append(f"{n30['nodes']:6.0f}")
            print(f"{row['condition']:14s} {label:18s} " + " ".join(cells))
            if offsets:
                for n_key in ("n5", "n30"):
                    per = " ".join(f"{p['position']:.3f}{'*' if p['edge'] else ''}"
                                   for p in models[label][n_key]["per_offset"])
                    print(f"{'':14s}   {n_key} per offset: {per}")
    print()


def print_targets(moves: dict, labels: list[str]) -> None:
    print("targets:", moves["targets"])
    for label in labels:
        for variant, s in moves["models"][label].items():
            per = " ".join("-" if t["frames"] is None else f"{t['frames']:.0f}"
                           for t in s["per_target"])
            gap = s["mirrored_gap"]
            print(f"{label:18s} {variant:6s} reached {s['reached']}/{s['runs']} "
                  f"mean {s['frames']:7.1f} per target {per} "
                  f"gap {'-' if gap is None else f'{100 * gap:.0f} %'}")
    print()


def missed_checks(push: list[dict], moves: dict, label: str) -> tuple[list[tuple], int]:
    """The checks of ``suite_goals`` that ``label`` misses, as (condition, check, value,
    limit, margin) with margin = value - limit (> 0: by how much it misses), and how many
    checks there were."""
    goals = suite_goals(push, moves, label)
    checks = [(condition, check, goal) for condition, entry in goals.items()
              if condition != "all_met" for check, goal in entry.items()]
    missed = []
    for condition, check, goal in checks:
        if goal["met"]:
            continue
        value, limit = goal["value"], goal["limit"]
        numeric = isinstance(value, (int, float)) and isinstance(limit, (int, float))
        missed.append((condition, check, value, limit, value - limit if numeric else None))
    return missed, len(checks)


def print_goals(push: list[dict], moves: dict, labels: list[str]) -> None:
    for label in labels:
        missed, total = missed_checks(push, moves, label)
        print(f"{label}: {len(missed)} of {total} checks missed")
        for condition, check, value, limit, margin in missed:
            shown = "None" if value is None else f"{value:.6f}"
            over = "" if margin is None else f" margin {margin:+.6f}"
            print(f"  {condition:14s} {check:28s} {shown} (goal {limit}){over}")
    print()


def parse_variant(text: str) -> tuple[str, str]:
    name, sep, overlay = text.partition("=")
    if not sep:
        raise SystemExit(f"--variant needs NAME=JSON, got {text!r}")
    try:
        ModelConfig.from_dict({"name": "default", **json.loads(overlay)})
    except ValueError as error:
        raise SystemExit(f"--variant {name}: {error}") from None
    return name, overlay


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kind", default="gating", choices=("gating", "interaction"))
    parser.add_argument("--draw", type=int, default=suite.TUNING_DRAW)
    parser.add_argument("--folds", type=int, default=3)
    parser.add_argument("--variant", action="append", default=[], metavar="NAME=JSON")
    parser.add_argument("--conditions", default="", help="comma-separated subset")
    parser.add_argument("--targets", action="store_true", help="also move to target")
    parser.add_argument("--no-push", action="store_true", help="move to target only")
    parser.add_argument("--offsets", action="store_true", help="per test offset errors")
    parser.add_argument("--goals", action="store_true",
                        help="the issue-16 checks each variant misses, with their margins")
    parser.add_argument("--jitter-repetitions", type=int, default=suite.JITTER_REPETITIONS)
    parser.add_argument("--max-frames", type=int, default=protocol.TARGET_MAX_FRAMES)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--cache", type=Path, default=Path("/tmp/pushlearn_bench_cache"))
    args = parser.parse_args(argv)
    models = [VariantSpec(args.kind, "preset", "{}")]
    models += [VariantSpec(args.kind, *parse_variant(v)) for v in args.variant]
    labels = [m.label for m in models]
    started, cpu = time.perf_counter(), time.process_time()
    push, moves = [], {}
    if not args.no_push:
        runs = simulated_runs(args.draw, args.folds, args.cache, args.workers)
        wanted = set(filter(None, args.conditions.split(",")))
        conditions = [c for c in suite.draw_conditions(args.draw)
                      if not wanted or c.name in wanted]
        runs = [r for r in runs if r.spec.variant in {c.name for c in conditions}]
        groups = share_test_runs(group_runs(runs))
        results = evaluate_push_groups(groups, [BASELINE, *models], suite.N_LIST,
                                       args.workers)
        push = summarise_push(conditions, results)
        print_push(push, labels, args.offsets)
    if args.targets or args.no_push:
        targets = suite.draw_targets(args.draw)
        found = run_targets(models, targets, args.draw, args.jitter_repetitions,
                            args.max_frames, args.workers)
        moves = summarise_targets(targets, found, args.max_frames)
        print_targets(moves, labels)
    if args.goals:
        print_goals(push, moves, labels)
    print(f"wall {time.perf_counter() - started:.0f} s, main-process CPU "
          f"{time.process_time() - cpu:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
