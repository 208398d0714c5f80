"""``evaluate BAG... --out DIR``: offline evaluation of recorded experiments (no ROS graph).

Replays every bag's runs into fresh core models (train runs -> learn, test runs -> open-loop
prediction, §5.2.1), re-scores recorded predictions and move-to-target runs, evaluates the
nearest-neighbour baseline beside the learners, and writes ``DIR/results.json``,
``DIR/report.md`` and PNG figures. ``--simulate`` produces the runs in process from the
physics core instead of (or in addition to) bags. ``--follow LIST`` evaluates bags while
the experiments are still recording the next ones (``evaluation.follow``).
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import signal
import subprocess
import sys
import time
from pathlib import Path

from pushlearn_common.starter_watch import process_alive

from . import object_object, protocol
from .follow import END_OF_LIST, FollowError, follow_bags
from .generalisation import DEFAULT_FOLDS as DEFAULT_SUITE_FOLDS
from .generalisation import JITTER_REPETITIONS as SUITE_JITTER_REPETITIONS
from .generalisation import REPORT_DRAW, TUNING_DRAW
from .offline import (
    BASELINE,
    LEARNERS,
    ModelSpec,
    evaluate_push_groups,
    group_runs,
    incomplete_push_folds,
    parse_model_specs,
    recorded_model,
    recorded_push_outcomes,
    recorded_target_outcome,
    run_tasks,
    runs_from_bag,
    share_test_runs,
)

DEFAULT_MODELS = ",".join(m.label for m in (*LEARNERS, BASELINE))
SUITES = ("generalisation",)


def _int_list(text: str) -> tuple[int, ...]:
    try:
        values = tuple(int(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"not a comma-separated list of integers: {text!r}") from None
    if not values or any(v < 0 for v in values):
        raise argparse.ArgumentTypeError(f"need integers >= 0, got {text!r}")
    return values


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="evaluate", description=__doc__.splitlines()[0])
    parser.add_argument("bags", nargs="*", type=Path,
                        help="rosbag2 MCAP bag directories or .mcap files")
    parser.add_argument("--skip-damaged", action="store_true",
                        help="evaluate the intact chunks of bags whose chunks fail their CRC "
                             "(default: refuse such a bag)")
    parser.add_argument("--follow", type=Path, metavar="LIST",
                        help="also the bag directories appended to the file LIST, one per "
                             "line, while they are still being recorded: each is evaluated "
                             f"as soon as it is listed, up to a line '{END_OF_LIST}'")
    parser.add_argument("--writer-pid", type=int, metavar="PID",
                        help="with --follow: the process that appends to LIST; should it end "
                             f"before the '{END_OF_LIST}' line (killed), stop with an error "
                             "instead of waiting")
    parser.add_argument("--out", type=Path, required=True, help="output directory")
    parser.add_argument("--models", default=DEFAULT_MODELS,
                        help=f"comma-separated kind[/preset] list (default: {DEFAULT_MODELS})")
    parser.add_argument("--n", type=_int_list, default=protocol.LEARNING_CURVE_RUNS,
                        help="learning-curve training-run counts (default: 1,2,3,5,10,20,30; "
                             "object_object has its own: 5,10,30 and all its training runs)")
    parser.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--experiment", choices=protocol.EXPERIMENTS,
                        help="for bags without a run_info topic: the experiment they hold "
                             "(its plan is rebuilt for --folds folds)")
    parser.add_argument("--simulate", default="",
                        help="comma-separated experiments to run in process on the physics "
                             f"core ({', '.join(protocol.EXPERIMENTS)}, move_to_target_jitter)")
    parser.add_argument("--folds", type=int, default=None,
                        help="folds per push experiment (default 20; with --suite "
                             f"generalisation {DEFAULT_SUITE_FOLDS})")
    parser.add_argument("--suite", choices=SUITES,
                        help="run a suite instead of bags / --simulate: 'generalisation' = "
                             "push-task learning curves (N = 5, 30) in worlds of other block "
                             "sizes, orientations and frictions beside the benchmark world, "
                             "and move to target towards drawn targets")
    parser.add_argument("--draw", type=int, default=REPORT_DRAW,
                        help=f"--suite: the seed of its conditions and targets (default "
                             f"{REPORT_DRAW}, the reported draw; {TUNING_DRAW} tunes)")
    parser.add_argument("--train-runs", type=int, default=max(protocol.LEARNING_CURVE_RUNS),
                        help="random training runs per learning-curve fold")
    parser.add_argument("--repetitions", type=int, default=protocol.TARGET_REPETITIONS,
                        help="move-to-target repetitions per target")
    parser.add_argument("--jitter-repetitions", type=int, default=None,
                        help="repetitions per target of move_to_target_jitter (default 10; "
                             f"with --suite generalisation {SUITE_JITTER_REPETITIONS})")
    parser.add_argument("--max-frames", type=int, default=protocol.TARGET_MAX_FRAMES,
                        help="move-to-target frame limit")
    parser.add_argument("--command-jitter-steps", type=int, default=0,
                        help="simulated runs only: a new command takes effect up to this many "
                             "physics steps late (thesis §5.1.2, noise source 3; 0 = exact)")
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    return parser


def _plan_for(experiment: str, folds: int, train_runs: int) -> list[protocol.RunSpec]:
    plan = []
    for fold in range(folds):
        if experiment == "learning_curve":
            plan += protocol.learning_curve_plan(fold, train_runs=train_runs)
        elif experiment == "object_object":
            plan += protocol.object_object_plan(fold, train_runs=train_runs)
        elif experiment == "move_to_target":
            for target in range(len(protocol.TARGETS)):
                plan += protocol.move_to_target_plan(target, fold)
        else:
            plan += protocol.push_plan(experiment, fold)
    return plan


def _usable_models(specs) -> tuple[list[ModelSpec], dict]:
    usable, skipped = [], {}
    for spec in specs:
        try:
            spec.create()
        except Exception as err:  # a model that cannot even be built is reported, not run
            skipped[spec.label] = f"{type(err).__name__}: {err}"
            print(f"[evaluate] skipping {spec.label}: {skipped[spec.label]}", file=sys.stderr)
            continue
        usable.append(spec)
    return usable, skipped


def _fold_plans(name: str, fold: int, train_runs: int) -> list[list[protocol.RunSpec]]:
    if name == "learning_curve":
        return [protocol.learning_curve_plan(fold, train_runs=train_runs)]
    if name == "object_object":
        return [protocol.object_object_plan(fold, train_runs=train_runs)]
    if name == "two_objects":
        return [protocol.two_object_plan(fold), protocol.two_object_plan(fold, separating_run=True)]
    return [protocol.push_plan(name, fold)]


def _simulated_runs(names, args):
    """The push experiments' runs from the physics core. Without command jitter the world
    is deterministic: like the graph's runner, each distinct run is simulated once — test
    runs in fold 0 only (learning curve, object_object; ``share_test_runs`` gives them to
    the other folds), the fixed protocols in fold 0 only, copied to the other folds."""
    from .inprocess import simulate_plans

    exact = args.command_jitter_steps == 0
    plans = []
    for name in names:
        random_training = name in protocol.RANDOM_TRAINING_EXPERIMENTS
        for fold in range(1 if exact and not random_training else args.folds):
            for plan in _fold_plans(name, fold, args.train_runs):
                if exact and fold > 0:  # learning curve: the fold's own training runs only
                    plan = [s for s in plan if s.role == protocol.TRAIN]
                plans.append(plan)
    runs = simulate_plans(plans, args.command_jitter_steps, args.workers) if plans else []
    if exact:
        runs += [dataclasses.replace(r, spec=dataclasses.replace(r.spec, fold=fold))
                 for r in runs if r.spec.experiment not in protocol.RANDOM_TRAINING_EXPERIMENTS
                 for fold in range(1, args.folds)]
    return runs


def _read_bag(task, skip_damaged=False):
    bag, plan = task
    try:
        return bag, runs_from_bag(bag, plan, skip_damaged), None
    except Exception as err:  # unreadable, unfinished or foreign bag: say why, no trace
        return bag, [], str(err) or type(err).__name__


def _git_commit() -> str | None:
    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                              check=True, cwd=Path(__file__).parent).stdout.strip() or None
    except (OSError, subprocess.CalledProcessError):
        return None


def run_generalisation(args) -> int:
    """``--suite generalisation``: the suite, results.json, report.md and its figure."""
    from .generalisation_report import edge_figure, write_suite_report, write_suite_results
    from .generalisation_run import run_suite

    if args.bags or args.simulate or args.follow:
        print("evaluate: --suite runs on its own (no bags, --follow or --simulate)",
              file=sys.stderr)
        return 2
    started, commit = time.monotonic(), _git_commit()  # the code that runs, not a later one
    models, skipped = _usable_models(parse_model_specs(args.models.split(",")))
    if BASELINE not in models:
        print("evaluate: --suite compares with the baseline: keep nearest_neighbour in "
              "--models", file=sys.stderr)
        return 2
    result = run_suite(models, args.draw, args.folds, args.jitter_repetitions,
                       args.max_frames, args.workers)
    args.out.mkdir(parents=True, exist_ok=True)
    figures = [] if args.no_figures else [edge_figure(args.out, result["conditions"])]
    result = {"suite": args.suite, "commit": commit,
              "models": [m.label for m in models], "skipped_models": skipped, **result,
              "wall_time_s": round(time.monotonic() - started, 2)}
    write_suite_results(args.out, result)
    report = write_suite_report(args.out, result, figures)
    print(f"[evaluate] suite {args.suite} draw {args.draw}: {len(result['conditions'])} "
          f"conditions in {result['wall_time_s']} s -> {report}", file=sys.stderr)
    return 0


def run(args) -> int:
    from .report import write_figures, write_report, write_results
    from .results import push_rows, target_rows

    started = time.monotonic()
    simulate = [s for s in args.simulate.split(",") if s.strip()]
    unknown = [s for s in simulate if s not in (*protocol.EXPERIMENTS, "move_to_target_jitter")]
    if unknown:
        print(f"evaluate: unknown experiment(s) to simulate: {', '.join(unknown)}",
              file=sys.stderr)
        return 2
    if not args.bags and not simulate and not args.follow:
        print("evaluate: give bag directories, --follow LIST or --simulate EXPERIMENTS",
              file=sys.stderr)
        return 2
    models, skipped = _usable_models(parse_model_specs(args.models.split(",")))
    runs = []
    plan = _plan_for(args.experiment, args.folds, args.train_runs) if args.experiment else None
    tasks = [(bag, plan) for bag in args.bags]
    read_bag = functools.partial(_read_bag, skip_damaged=args.skip_damaged)
    for bag, bag_runs, error in run_tasks(read_bag, tasks, "read bags", args.workers):
        if error:
            print(f"evaluate: {bag}: {error}", file=sys.stderr)
            return 2
        runs += bag_runs
    bags, known = list(args.bags), {}
    if args.follow:
        try:
            writer_alive = None if args.writer_pid is None else \
                functools.partial(process_alive, args.writer_pid)
            followed, followed_runs, known = follow_bags(args.follow, read_bag, models, args.n,
                                                         args.workers, plan, writer_alive)
        except FollowError as err:
            print(f"evaluate: {err}", file=sys.stderr)
            return 2
        bags += followed
        runs += followed_runs
    runs += _simulated_runs([s for s in simulate if s in protocol.PUSH_EXPERIMENTS], args)
    groups = group_runs(runs)
    incomplete = incomplete_push_folds(share_test_runs(groups))
    if incomplete:
        names = ", ".join(f"{key[0]}{'/' + key[1] if key[1] else ''} fold {key[2]}"
                          for key in incomplete)
        complete = len([k for k in groups if k[0] in protocol.PUSH_EXPERIMENTS]) - len(incomplete)
        print(f"evaluate: incomplete experiment: no test run recorded for {names}; "
              f"evaluating the {complete} complete fold(s)", file=sys.stderr)
        groups = {k: v for k, v in groups.items() if k not in incomplete}
        if not groups and not simulate:
            print("evaluate: nothing left to evaluate", file=sys.stderr)
            return 2
    recorded = []
    target_results = []
    for key, group in groups.items():
        by_model = {}
        for run_ in group:
            if run_.spec.role == protocol.TARGET:
                target_results.append((run_.spec.variant, recorded_model(run_),
                                       recorded_target_outcome(run_)))
            else:
                by_model.setdefault(recorded_model(run_), []).append(run_)
        recorded += [(key[0], key[1], model, recorded_push_outcomes(items))
                     for model, items in by_model.items()]
    push_results = evaluate_push_groups(share_test_runs(groups), models, args.n, args.workers,
                                        known=known)
    if {"move_to_target", "move_to_target_jitter"} & set(simulate):
        from .inprocess import evaluate_move_to_target

        for name, jitter, reps in (("move_to_target", 0.0, args.repetitions),
                                   ("move_to_target_jitter", protocol.TARGET_JITTER,
                                    args.jitter_repetitions)):
            if name in simulate:
                variant = "jitter" if jitter else ""
                target_results += [(variant, spec, outcome) for spec, outcome in
                                   evaluate_move_to_target(models, reps, jitter, args.workers,
                                                           args.max_frames,
                                                           args.command_jitter_steps)]
    rows, push_outcomes = push_rows(push_results, recorded)
    t_rows, t_outcomes = target_rows(target_results, args.max_frames)
    args.out.mkdir(parents=True, exist_ok=True)
    meta = {"sources": [str(b) for b in bags] + [f"simulated: {s}" for s in simulate],
            "models": [m.label for m in models], "skipped_models": skipped,
            "n_list": list(args.n), "commit": _git_commit(),
            "wall_time_s": None}
    if any(row["experiment"] == object_object.EXPERIMENT for row in rows):
        meta[object_object.EXPERIMENT] = object_object.entries(rows, push_outcomes)
    figures = [] if args.no_figures else write_figures(args.out, rows, push_outcomes,
                                                       t_outcomes, args.workers)
    meta["wall_time_s"] = round(time.monotonic() - started, 2)
    write_results(args.out, rows + t_rows, meta)
    report = write_report(args.out, rows + t_rows, meta, figures)
    print(f"[evaluate] {len(runs)} runs, {len(rows) + len(t_rows)} result rows, "
          f"{len(figures)} figures in {meta['wall_time_s']} s -> {report}", file=sys.stderr)
    return 0


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    if args.folds is None:
        args.folds = DEFAULT_SUITE_FOLDS if args.suite else 20
    if args.jitter_repetitions is None:
        args.jitter_repetitions = SUITE_JITTER_REPETITIONS if args.suite else 10
    if args.workers < 1 or args.folds < 1 or args.repetitions < 1 or args.max_frames < 1:
        print("evaluate: --workers, --folds, --repetitions and --max-frames must be >= 1",
              file=sys.stderr)
        return 2
    if not 0 <= args.command_jitter_steps <= 10:
        print("evaluate: --command-jitter-steps must lie in 0..10 (physics steps per frame)",
              file=sys.stderr)
        return 2
    signal.signal(signal.SIGTERM, _interrupt)
    try:
        return run_generalisation(args) if args.suite else run(args)
    except KeyboardInterrupt:
        print("evaluate: interrupted, nothing written", file=sys.stderr)
        return 130


def _interrupt(signum, frame):
    raise KeyboardInterrupt


if __name__ == "__main__":
    sys.exit(main())
