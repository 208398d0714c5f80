"""move_to_target_runner: the Move to Target task of thesis §5.3 through the ROS graph.

For every target and repetition: a fresh model trained by the eight training runs of
Fig. 5.12 (block reset to (0, 0.25, 0) before each; run once, the trained model restored from
its snapshot ``<out>/trained_model.npz`` for every goal), then the actuator at the origin
(optionally jittered) and a ``move_to_target`` goal to the model node, which answers every
frame with its inverse model's action until the block is within tolerance or the frame
limit is spent. The goal is sent and its result fetched through the action's own services
(``move_to_target/_action/send_goal`` and ``get_result``): the runner needs no feedback, and
an rclpy ActionClient would take every frame's feedback message and every status change.
Every run is announced on ``run_info``; the outcomes go to ``<out>/results.json``
(Tables 5.6/5.7).

Parameters: ``targets`` (indices 0-3 of Fig. 5.14), ``repetitions`` (thesis: 5), ``jitter``
(m, start jitter in x and y), ``seed``, ``max_frames`` (thesis: 3000), ``tolerance``
(thesis: 0.01), ``train_frames`` (frames per training run, 150), ``out``, ``timeout``,
``model_namespace``.
"""

from __future__ import annotations

import sys
import time
import uuid

from action_msgs.msg import GoalStatus
from unique_identifier_msgs.msg import UUID

from pushlearn_models.action_source import TRAIN
from pushlearn_models.evaluation import protocol
from pushlearn_models.evaluation.metrics import TargetOutcome, summarize_targets
from pushlearn_models.parameters import NON_NEGATIVE, POSITIVE, Requirement, declare
from pushlearn_models.runner_common import (
    RunnerError,
    RunnerNode,
    resolve_name,
    run_experiment,
)
from pushlearn_msgs.action import MoveToTarget
from pushlearn_msgs.srv import Snapshot

SendGoal = MoveToTarget.Impl.SendGoalService
GetResult = MoveToTarget.Impl.GetResultService
GOAL_SLACK = 30.0  # s of wall time a goal may take beyond its frame budget at 100 frames/s


class MoveToTargetRunner(RunnerNode):
    def __init__(self):
        super().__init__("move_to_target_runner")
        indices = range(len(protocol.TARGETS))
        self.targets = declare(self, "targets", [0, 1, 2, 3], require=Requirement(
            lambda targets: targets and all(t in indices for t in targets),
            f"a non-empty list of target indices 0..{len(protocol.TARGETS) - 1}"))
        self.repetitions = declare(self, "repetitions", protocol.TARGET_REPETITIONS,
                                   require=POSITIVE)
        self.jitter = declare(self, "jitter", 0.0, require=NON_NEGATIVE)
        self.seed = declare(self, "seed", 0)
        self.max_frames = declare(self, "max_frames", protocol.TARGET_MAX_FRAMES,
                                  require=POSITIVE)
        self.tolerance = declare(self, "tolerance", protocol.TARGET_TOLERANCE, require=POSITIVE)
        self.train_frames = declare(self, "train_frames", protocol.PUSH_FRAMES,
                                    require=POSITIVE)
        prefix = f"{self.model_ns}/" if self.model_ns else ""
        action = prefix + "move_to_target/_action/"
        self.goal_client = self.create_client(SendGoal, action + "send_goal")
        self.result_client = self.create_client(GetResult, action + "get_result")
        self.save_client = self.create_client(Snapshot, prefix + "save_model")
        self.load_client = self.create_client(Snapshot, prefix + "load_model")
        self.snapshot = (self.out_dir / "trained_model.npz").resolve()

    def pursue(self, spec) -> TargetOutcome:
        start = self.prepare_run(spec)
        x, y, yaw = spec.target
        goal = MoveToTarget.Goal(object=resolve_name(protocol.TARGET_OBJECT, start.names),
                                 x=float(x), y=float(y), yaw=float(yaw),
                                 tolerance=self.tolerance, max_frames=self.max_frames)
        self.wait_model_at(start)  # the goal starts from the newest state the model has
        goal_id = UUID(uuid=list(uuid.uuid4().bytes))
        answer = self.request(self.goal_client, SendGoal.Request(goal_id=goal_id, goal=goal),
                              "goal acceptance")
        if not answer.accepted:
            raise RunnerError("the model node refused the move_to_target goal")
        driving = time.monotonic()
        answer = self.request(self.result_client, GetResult.Request(goal_id=goal_id),
                              "the move_to_target result", self.max_frames / 100.0 + GOAL_SLACK)
        result = answer.result
        if answer.status == GoalStatus.STATUS_UNKNOWN:
            raise RunnerError("move_to_target: the model node does not know the goal")
        if result.message.startswith("goal rejected"):
            raise RunnerError(f"move_to_target: {result.message}")
        self.count_frames(result.frames, time.monotonic() - driving)
        return TargetOutcome(spec.target_index, spec.fold, bool(result.reached),
                             int(result.frames), float(result.position_error),
                             float(result.orientation_error))

    def train(self, plan):
        """The eight training runs of Fig. 5.12 with a fresh model, saved as a snapshot."""
        self.reset_model()
        for spec in plan:
            if spec.role != protocol.TRAIN:
                continue
            start = self.prepare_run(spec)
            driving = time.monotonic()
            self.start_run(TRAIN, spec.action, spec.frames, start)
            self.wait_frame(start.run, start.frame + spec.frames)
            self.count_frames(spec.frames, time.monotonic() - driving)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.call(self.save_client, Snapshot.Request(path=str(self.snapshot)), "save")

    def execute(self):
        """A fresh model trained on the same training set for every target and repetition
        (§5.3.2). The training runs are scripted and the lock-step world is deterministic,
        so they are run once and their model is restored from its snapshot for every goal:
        the same model as training it again, without recording the same runs again."""
        self.wait_for_graph()
        started = time.monotonic()
        outcomes = []
        trained = False
        for target in self.targets:
            for repetition in range(self.repetitions):
                plan = protocol.move_to_target_plan(target, repetition, jitter=self.jitter,
                                                    seed=self.seed, max_frames=self.max_frames,
                                                    train_frames=self.train_frames)
                if not trained:
                    self.train(plan)
                    trained = True
                self.call(self.load_client, Snapshot.Request(path=str(self.snapshot)), "load")
                outcome = self.pursue(next(s for s in plan if s.role == protocol.TARGET))
                outcomes.append(outcome)
                self.get_logger().info(
                    f"target {target + 1}, repetition {repetition + 1}: "
                    f"reached={outcome.reached} in {outcome.frames} frames "
                    f"(errors {outcome.position_error:.4f} m / "
                    f"{outcome.orientation_error:.4f} rad)")
        elapsed = time.monotonic() - started
        results = {
            "experiment": "move_to_target", "variant": "jitter" if self.jitter > 0 else "",
            "targets": self.targets, "repetitions": self.repetitions, "jitter": self.jitter,
            "max_frames": self.max_frames, "tolerance": self.tolerance,
            "summary": summarize_targets(outcomes, self.max_frames),
            "runs": [{"target": o.target_index + 1, "repetition": o.repetition,
                      "reached": o.reached, "frames": o.frames,
                      "position_error": o.position_error,
                      "orientation_error": o.orientation_error} for o in outcomes],
            **self.frame_rates(elapsed),
        }
        path = self.write_results(results)
        summary = results["summary"]
        self.get_logger().info(f"move_to_target: reached {summary['reached']}/{summary['runs']} "
                               f"in {elapsed:.1f} s; results in {path}")


def main(args=None):
    return run_experiment(MoveToTargetRunner, lambda node: node.execute())


if __name__ == "__main__":
    sys.exit(main())
