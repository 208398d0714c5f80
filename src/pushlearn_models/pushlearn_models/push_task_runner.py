"""push_task_runner: the Push Task Simulation of thesis §5.2 through the ROS graph.

For every fold it gives the model node a fresh model, then runs the fold's plan from
``evaluation.protocol``: training runs (the model learns from the real stream) and the 21
test runs (the model predicts open loop from the real initial state, §5.2.1; in the online
variant it also learns, §5.2.4), 150 frames of the constant action (0, 0.5) m/s each. Every
run is announced on ``run_info`` so a recorder's bag can be evaluated offline; the scores of
the model's live predictions go to ``<out>/results.json``.

Parameters: ``experiment`` (learning_curve | fixed_training | online | two_objects |
object_object, the last with the simulator's ``scenario:=object_object``), ``folds``,
``first_fold`` (folds first_fold ... first_fold + folds - 1, so that two graphs can share
the folds of one experiment), ``seed`` (fold f uses seed + f), ``train_runs`` (the N list of
the learning curve and of object_object; the tests run after each N), ``tested_folds``
(folds whose test runs are run live, -1 = all; the offline evaluation scores every N of
every fold from the recorded training runs), ``test_offsets`` (test positions in m instead
of the protocol's 21, at each placement of object_object; unset = the protocol's),
``separating_run`` (two objects: the seventh training run, Fig. 5.10), ``out``, ``timeout``,
``model_namespace``.
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
import time

from pushlearn_models.action_source import ONLINE, TEST, TRAIN
from pushlearn_models.evaluation import protocol
from pushlearn_models.evaluation.metrics import (
    PushOutcome,
    moved_objects,
    prediction_errors,
    summarize_push,
)
from pushlearn_models.parameters import NON_NEGATIVE, POSITIVE, Requirement, declare, one_of
from pushlearn_models.runner_common import RunnerError, RunnerNode, run_experiment


class PushTaskRunner(RunnerNode):
    def __init__(self):
        super().__init__("push_task_runner")
        self.experiment = declare(self, "experiment", "learning_curve",
                                  require=one_of(protocol.PUSH_EXPERIMENTS))
        self.folds = declare(self, "folds", 1, require=POSITIVE)
        self.first_fold = declare(self, "first_fold", 0, require=NON_NEGATIVE)
        self.seed = declare(self, "seed", 0)
        self.train_runs = sorted(set(declare(
            self, "train_runs", list(protocol.LEARNING_CURVE_RUNS),
            require=Requirement(lambda runs: runs and min(runs) >= 1,
                                "a non-empty list of N >= 1"))))
        self.tested_folds = declare(self, "tested_folds", -1)
        self.separating_run = declare(self, "separating_run", False)
        self.test_offsets = declare(self, "test_offsets", [], kind=float,
                                    require=Requirement(lambda offsets: all(
                                        math.isfinite(o) for o in offsets), "finite offsets"))

    def plan(self, fold: int) -> list[protocol.RunSpec]:
        if self.experiment == "learning_curve":
            plan = protocol.learning_curve_plan(fold, self.seed + fold, max(self.train_runs))
        elif self.experiment == "object_object":
            plan = protocol.object_object_plan(fold, self.seed + fold, max(self.train_runs))
        elif self.experiment == "two_objects":
            plan = protocol.two_object_plan(fold, separating_run=self.separating_run)
        else:
            plan = protocol.push_plan(self.experiment, fold)
        if not self.test_offsets:
            return plan
        train = [s for s in plan if s.role == protocol.TRAIN]
        placements = {}  # the test offsets at every placement of the objects (object_object)
        for spec in plan:
            if spec.role == protocol.TEST:
                placements.setdefault(json.dumps(spec.objects, sort_keys=True), spec)
        tests = [dataclasses.replace(test, start=(offset, 0.0))
                 for test in placements.values() for offset in self.test_offsets]
        return train + [dataclasses.replace(test, index=len(train) + i)
                        for i, test in enumerate(tests)]

    def push(self, spec, mode: int):
        """One run: place, drive ``spec.frames`` frames, return (start, end, prediction)."""
        start = self.prepare_run(spec)
        driving = time.monotonic()
        self.start_run(mode, spec.action, spec.frames, start)
        end_frame = start.frame + spec.frames
        end = self.wait_frame(start.run, end_frame)
        predicted = self.wait_prediction(start.run, end_frame)
        self.count_frames(spec.frames, time.monotonic() - driving)
        return start, end, predicted

    def run_tests(self, tests, mode, fold, n, outcomes, points):
        fold_outcomes = []
        for spec in tests:
            start, end, predicted = self.push(spec, mode)
            errors = prediction_errors(predicted, end)
            outcome = PushOutcome(offset=spec.offset, fold=fold,
                                  interacting=bool(moved_objects(start, end)), errors=errors)
            fold_outcomes.append(outcome)
        outcomes.setdefault(n, []).extend(fold_outcomes)
        summary = summarize_push(fold_outcomes)["all"]
        points.append({"fold": fold, "n": n, "node_counts": self.node_counts(),
                       "runs": [{"offset": o.offset, "interacting": o.interacting,
                                 "position": o.errors.position,
                                 "orientation": o.errors.orientation,
                                 "actuator": o.errors.actuator} for o in fold_outcomes]})
        self.get_logger().info(
            f"fold {fold}, N={n}: position {summary['position']['mean']:.4f} m, "
            f"orientation {summary['orientation']['mean']:.4f} rad over {len(tests)} tests")

    def node_counts(self):
        """The model's node counts from its next status message."""
        self.status = {}
        self.wait_until(lambda: bool(self.status), "the model's status")
        return dict(self.status.get("node_counts", {}))

    def execute(self):
        self.wait_for_graph()
        started = time.monotonic()
        outcomes: dict[int, list] = {}
        points: list[dict] = []
        for fold in range(self.first_fold, self.first_fold + self.folds):
            self.reset_model()
            plan = self.plan(fold)
            train = [s for s in plan if s.role == protocol.TRAIN]
            tests = [s for s in plan if s.role == protocol.TEST]
            live_tests = self.tested_folds < 0 or fold - self.first_fold < self.tested_folds
            test_mode = ONLINE if self.experiment == "online" else TEST
            checkpoints = (self.train_runs if self.experiment in
                           protocol.RANDOM_TRAINING_EXPERIMENTS else [len(train)])
            if not train and live_tests:
                self.run_tests(tests, test_mode, fold, 0, outcomes, points)
            for i, spec in enumerate(train, start=1):
                self.push(spec, TRAIN)
                if i in checkpoints and live_tests:
                    self.run_tests(tests, test_mode, fold, i, outcomes, points)
        elapsed = time.monotonic() - started
        results = {
            "experiment": self.experiment, "variant": "separating" if self.separating_run else "",
            "folds": self.folds, "first_fold": self.first_fold, "seed": self.seed,
            "train_runs": self.train_runs,
            "tested_folds": self.tested_folds,
            "summary": {str(n): summarize_push(items) for n, items in sorted(outcomes.items())},
            "points": points,
            **self.frame_rates(elapsed),
        }
        path = self.write_results(results)
        self.get_logger().info(
            f"{self.experiment}: {self.folds} folds in {elapsed:.1f} s "
            f"({results['frames_per_s']:.0f} frames/s overall, "
            f"{results['lockstep_frames_per_s']:.0f} within runs); results in {path}")


def main(args=None):
    def experiment(node):
        try:
            node.execute()
        except (KeyError, ValueError) as err:
            raise RunnerError(f"bad data from the graph: {err}") from err

    return run_experiment(PushTaskRunner, experiment)


if __name__ == "__main__":
    sys.exit(main())
