"""Offline evaluation: recorded runs -> fresh core models -> scored outcomes.

A ``RecordedRun`` is one run of a protocol (``RunSpec``) with the world states the
simulator produced and the actions applied between them. Runs come from bags
(``runs_from_bag``, episode boundaries from the ``run`` field of WorldState) or straight from
the physics core (``evaluation.inprocess``); everything below treats both alike.

Push task (§5.2.1, §5.2.4): a fresh model learns from the training runs, then predicts every
test run open loop from the real initial state — each prediction is fed back as the next
input, never corrected — and its last prediction is compared with the real end state. In
the online variant the model learns from the real frames of each test run while it predicts
it open loop. Recorded predictions (the graph's ``prediction`` topic) are re-scored as they
are. Move to target (§5.3) is closed loop and is re-scored from its recorded world states.

``evaluate_push_groups`` spreads (fold, model) tasks over worker processes (2 by default,
one per core of the reference machine) and evaluates bit-identical folds only once.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import math
import multiprocessing
import os
import signal
import sys
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

from pushlearn_common.frame_peek import peek_run_frame

from pushlearn_models.conversions import InvalidMessageError, action_from_msg, world_from_msg
from pushlearn_models.core.state import CMD_NOTHING, Action, Target, WorldState
from pushlearn_models.core.transition import learnable_action

from . import protocol
from .cdr_decode import decode_actuator_command, decode_world_state
from .metrics import (
    PushOutcome,
    TargetOutcome,
    moved_objects,
    prediction_errors,
    score_target_run,
)
from .progress import Progress

WORLD_TOPIC = "world_state"
COMMAND_TOPIC = "actuator_command"
PREDICTION_TOPIC = "prediction"
# std_msgs/String published by the experiment runner at the start of every run:
# ``RunSpec.to_json(run=<simulator run id>)`` (see protocol.parse_run_info).
RUN_INFO_TOPIC = "run_info"

BASELINE_KIND = "nearest_neighbour"
RECORDED = "recorded"  # model label of predictions re-scored from a bag


class BagContentError(ValueError):
    """A bag that does not hold the runs of a protocol."""


@dataclass(frozen=True)
class RecordedRun:
    """One run: its protocol entry, world states frame 0..T and the T actions between them
    (``actions[k]`` took ``worlds[k]`` to ``worlds[k + 1]``); recorded predictions by the
    frame they predict (from bags: the one of a test run's last frame, all that is scored);
    ``source`` names the bag it came from."""

    spec: protocol.RunSpec
    worlds: tuple[WorldState, ...]
    actions: tuple[Action, ...]
    predictions: dict = field(default_factory=dict)
    source: str = ""  # where it was recorded (a bag), for labelling recorded results

    def __post_init__(self):
        if len(self.worlds) < 1 or len(self.actions) != len(self.worlds) - 1:
            raise BagContentError(f"run {self.spec.index} of {self.spec.experiment}: "
                                  f"{len(self.worlds)} world states need "
                                  f"{max(len(self.worlds) - 1, 0)} actions, "
                                  f"got {len(self.actions)}")


@dataclass(frozen=True)
class ModelSpec:
    """Which learner to evaluate: a model kind and, for the learners, a config preset."""

    kind: str
    preset: str | None = None
    source: str = ""  # set for results recorded by a graph: "recorded" or the bag's name

    @property
    def label(self) -> str:
        base = self.kind if self.preset is None else f"{self.kind}/{self.preset}"
        return f"{base} ({self.source})" if self.source else base

    def create(self):
        if self.kind == BASELINE_KIND:
            from .baseline import NearestNeighbourModel

            return NearestNeighbourModel()
        from pushlearn_models.core.config import preset
        from pushlearn_models.core.registry import create_model

        if self.preset is None:
            return create_model(self.kind)

        return create_model(self.kind, preset(self.preset))


BASELINE = ModelSpec(BASELINE_KIND)
LEARNERS = tuple(ModelSpec(kind, name) for kind in ("gating", "interaction")
                 for name in ("thesis", "default"))


def parse_model_specs(labels) -> tuple[ModelSpec, ...]:
    """"gating/default,interaction/thesis,nearest_neighbour" -> ModelSpecs."""
    specs = []
    for label in labels:
        kind, _, preset_name = label.partition("/")
        specs.append(ModelSpec(kind, preset_name or None))
    return tuple(specs)


# ---------------------------------------------------------------------- replay
def learn_transition(model, before: WorldState, action: Action, after: WorldState) -> None:
    """Learn one recorded transition with the action the simulator applied, or not at all
    (``core.transition``; world states of bags recorded before the simulator reported it:
    with the recorded command)."""
    learnable = learnable_action(action, after)
    if learnable.action is not None:
        model.learn(before, learnable.action, after)


def train(model, run: RecordedRun) -> None:
    """Feed every transition of a run to the model (§3.1: learn on every frame)."""
    model.reset_episode()
    for before, action, after in zip(run.worlds[:-1], run.actions, run.worlds[1:], strict=True):
        learn_transition(model, before, action, after)


def predict_open_loop(model, run: RecordedRun, learn: bool = False) -> WorldState:
    """§5.2.1: predict the run from its real initial state, each prediction the next input.
    ``learn`` = the online variant (§5.2.4): the model also learns every real transition."""
    model.reset_episode()
    predicted = run.worlds[0]
    for before, action, after in zip(run.worlds[:-1], run.actions, run.worlds[1:], strict=True):
        predicted = model.predict(predicted, action)
        if learn:
            learn_transition(model, before, action, after)
    return predicted


def push_outcome(run: RecordedRun, predicted_end: WorldState) -> PushOutcome:
    actual_end = run.worlds[-1]
    return PushOutcome(offset=run.spec.offset, fold=run.spec.fold,
                       interacting=bool(moved_objects(run.worlds[0], actual_end)),
                       errors=prediction_errors(predicted_end, actual_end),
                       predicted_end=predicted_end, actual_end=actual_end,
                       start=run.worlds[0])


def evaluate_push_fold(runs: list[RecordedRun], model_spec: ModelSpec,
                       n_list=protocol.LEARNING_CURVE_RUNS) -> list[dict]:
    """One fold of one push experiment for one model: a list of points
    ``{"n", "outcomes", "node_counts"}`` — one per N of ``n_list`` for the learning curve
    (one model trained incrementally: the first N training runs of the fold), one per N of
    ``protocol.OBJECT_OBJECT_RUNS`` and one for all its training runs for object_object, one
    for the other experiments (all their training runs; 0 for the online variant)."""
    experiment = runs[0].spec.experiment
    train_runs = [r for r in runs if r.spec.role == protocol.TRAIN]
    test_runs = [r for r in runs if r.spec.role == protocol.TEST]
    if not test_runs:
        raise BagContentError(f"{experiment} fold {runs[0].spec.fold} has no test runs")
    model = model_spec.create()
    if experiment == "online":
        outcomes = [push_outcome(r, predict_open_loop(model, r, learn=True)) for r in test_runs]
        return [{"n": 0, "outcomes": outcomes, "node_counts": model.node_counts()}]
    if experiment == "learning_curve":
        ns = sorted({n for n in n_list if n <= len(train_runs)})
    elif experiment == "object_object":  # its own N list, and every training run recorded
        ns = sorted({n for n in protocol.OBJECT_OBJECT_RUNS if n <= len(train_runs)}
                    | {len(train_runs)})
    else:
        ns = [len(train_runs)]
    points, trained = [], 0
    for n in ns:
        for run in train_runs[trained:n]:
            train(model, run)
        trained = n
        outcomes = [push_outcome(r, predict_open_loop(model, r)) for r in test_runs]
        points.append({"n": n, "outcomes": outcomes, "node_counts": model.node_counts()})
    return points


def recorded_push_outcomes(runs: list[RecordedRun]) -> list[PushOutcome]:
    """Score the predictions the graph's model published for the test runs' last frames."""
    outcomes = []
    for run in runs:
        if run.spec.role != protocol.TEST:
            continue
        predicted = run.predictions.get(run.worlds[-1].frame)
        if predicted is not None:
            outcomes.append(push_outcome(run, predicted))
    return outcomes


def recorded_model(run: RecordedRun) -> ModelSpec:
    """Who produced a recorded run's predictions or actions: the model its ``run_info``
    names, else the bag it came from."""
    if run.spec.model:
        kind, _, preset_name = run.spec.model.partition("/")
        return ModelSpec(kind, preset_name or None, source=RECORDED)
    return ModelSpec(RECORDED, source=run.source or "bag")


def share_test_runs(groups: dict) -> dict:
    """Give push-experiment folds recorded without test runs the test runs of the first fold
    of the same experiment variant that has them (relabelled with the fold): the runner
    records the test runs once, since the deterministic lock-step world repeats them
    exactly in every fold."""
    tests = {}
    for key, runs in groups.items():
        found = [r for r in runs if r.spec.role == protocol.TEST]
        if found and key[:2] not in tests:
            tests[key[:2]] = found
    shared = {}
    for key, runs in groups.items():
        if key[0] in protocol.PUSH_EXPERIMENTS and key[:2] in tests and \
                not any(r.spec.role == protocol.TEST for r in runs):
            index = max(r.spec.index for r in runs) + 1
            runs = runs + [dataclasses.replace(t, spec=dataclasses.replace(
                t.spec, fold=key[2], index=index + i)) for i, t in enumerate(tests[key[:2]])]
        shared[key] = runs
    return shared


def incomplete_push_folds(groups: dict) -> list[tuple]:
    """Keys of push-experiment folds that hold no test run even after share_test_runs (the
    recording ended before the test runs): they cannot be evaluated."""
    return [key for key, runs in groups.items() if key[0] in protocol.PUSH_EXPERIMENTS
            and not any(r.spec.role == protocol.TEST for r in runs)]


def recorded_target_outcome(run: RecordedRun) -> TargetOutcome:
    """§5.3.2 from the recorded world states of one move-to-target run."""
    spec = run.spec
    target = Target(protocol.TARGET_OBJECT, *spec.target)
    return score_target_run(target, list(run.worlds), spec.target_index, spec.fold,
                            protocol.TARGET_TOLERANCE, spec.frames)


def group_key(spec: protocol.RunSpec) -> tuple:
    """Runs that belong to one fold of one experiment variant."""
    return (spec.experiment, spec.variant, spec.fold, spec.target_index)


def group_runs(runs: list[RecordedRun]) -> dict[tuple, list[RecordedRun]]:
    groups = defaultdict(list)
    for run in runs:
        groups[group_key(run.spec)].append(run)
    def order(key):
        experiment, variant, fold, target_index = key
        return experiment, variant, fold, -1 if target_index is None else target_index

    return {k: sorted(groups[k], key=lambda r: r.spec.index) for k in sorted(groups, key=order)}


def _push_task(args):
    key, runs, model_spec, n_list = args
    return key, model_spec, evaluate_push_fold(runs, model_spec, n_list)


def run_tasks(function, tasks: list, label: str, workers: int = 2):
    """Run ``function`` over ``tasks`` on ``workers`` processes (in order, with progress)."""
    results = []
    with Progress(len(tasks), label) as bar:
        if workers <= 1 or len(tasks) <= 1:
            for task in tasks:
                results.append(function(task))
                bar.advance()
            return results
        with worker_pool(min(workers, len(tasks))) as pool:
            pending = pool.imap(function, tasks)
            while len(results) < len(tasks):
                try:  # short waits keep the main process responsive to Ctrl-C / SIGTERM
                    results.append(pending.next(timeout=0.2))
                except multiprocessing.TimeoutError:
                    continue
                bar.advance()
    return results


def _ignore_interrupts():
    """Workers leave Ctrl-C to the main process, which stops them."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


INTERRUPTED = 130  # exit status after Ctrl-C / SIGTERM


@contextlib.contextmanager
def worker_pool(workers: int):
    """A pool of ``workers`` spawned processes. Ctrl-C (or SIGTERM raised as
    KeyboardInterrupt) kills them and ends the program at once with status 130: winding the
    pool down hangs for good when a worker dies while it sends a large result (a bag's runs)
    through its pipe, since the pool then waits for the rest of that message."""
    context = multiprocessing.get_context("spawn")
    pool = context.Pool(workers, initializer=_ignore_interrupts)
    try:
        yield pool
    except KeyboardInterrupt:
        for child in multiprocessing.active_children():
            child.kill()
        print("evaluate: interrupted, nothing written", file=sys.stderr, flush=True)
        os._exit(INTERRUPTED)
    except BaseException:
        pool.terminate()
        raise
    pool.close()
    pool.join()


def stream_signature(runs: list[RecordedRun]) -> str:
    """Digest of everything a model sees of a fold (plans without the fold number, every
    pose and action). Deterministic models give identical results for identical digests."""
    digest = hashlib.sha1()
    for run in runs:
        spec = dataclasses.asdict(run.spec)
        spec.pop("fold")
        digest.update(json.dumps(spec, sort_keys=True).encode())
        for world in run.worlds:
            digest.update(repr([(o.name, o.x, o.y, o.yaw, o.vx, o.vy, o.wz)
                                for o in world.objects]).encode())
        digest.update(repr([(a.vx, a.vy, a.cmd) for a in run.actions]).encode())
    return digest.hexdigest()


def distinct_push_folds(groups: dict) -> tuple[dict, dict]:
    """The push-experiment folds of ``groups`` that need evaluating: signature -> (group
    key, runs) of the first fold with that stream, and group key -> the keys of the later
    folds that repeat it exactly (the deterministic simulator repeats a fixed protocol)."""
    unique, duplicates = {}, defaultdict(list)
    for key, runs in groups.items():
        if key[0] not in protocol.PUSH_EXPERIMENTS:
            continue
        signature = (key[0], key[1], stream_signature(runs))
        if signature in unique:
            duplicates[unique[signature][0]].append(key)
        else:
            unique[signature] = (key, runs)
    return unique, duplicates


def relabel_points(points: list[dict], fold: int) -> list[dict]:
    """Points of one fold's evaluation, their outcomes relabelled with ``fold``."""
    return [{**point, "outcomes": [dataclasses.replace(o, fold=fold) for o in point["outcomes"]]}
            for point in points]


def evaluate_push_groups(groups: dict, models, n_list=protocol.LEARNING_CURVE_RUNS,
                         workers: int = 2, known: dict | None = None) -> list[tuple]:
    """(group key, model spec, points) for every push-experiment fold and model.

    Folds whose recorded streams are identical are evaluated once; their duplicates get the
    same outcomes under their own fold number. ``known`` maps (signature, model label) to
    the points of a fold already evaluated with that stream (``evaluation.follow`` does so
    while bags are still being recorded); only the other folds are evaluated here."""
    known = known or {}
    unique, duplicates = distinct_push_folds(groups)
    tasks = [(key, runs, model, tuple(n_list)) for signature, (key, runs) in unique.items()
             for model in models if (signature, model.label) not in known]
    computed = {(key, model.label): points for key, model, points in
                (run_tasks(_push_task, tasks, "push task", workers) if tasks else [])}
    results = []
    for signature, (key, _) in unique.items():
        for model in models:
            points = computed.get((key, model.label))
            if points is None:
                points = relabel_points(known[(signature, model.label)], key[2])
            results.append((key, model, points))
            results += [(other, model, relabel_points(points, other[2]))
                        for other in duplicates.get(key, [])]
    return results


# ---------------------------------------------------------------------- bags
def _topic_is(topic: str, name: str) -> bool:
    return topic == name or topic.endswith("/" + name)


def bag_label(bag_dir) -> str:
    """A short name for a bag: its directory, with its parent's names when it is just "bag"
    (.../graph_a/move_to_target/bag -> graph_a/move_to_target)."""
    parts = Path(bag_dir).resolve().parts
    return "/".join(parts[-3:-1]) if parts[-1] == "bag" and len(parts) > 2 else parts[-1]


START_TOLERANCE = 1e-3  # m: the actuator is at a run's start position
# Message types read straight from their bytes (evaluation.cdr_decode), the rest through rclpy.
FAST_DECODERS = {"pushlearn_msgs/msg/WorldState": decode_world_state,
                 "pushlearn_msgs/msg/ActuatorCommand": decode_actuator_command}


def _first_frame(frames: dict, commands: dict, spec: protocol.RunSpec) -> int:
    """The frame a run starts from: the first commanded frame that shows the actuator at
    the run's start and is not answered by a plain stop. Frames before it show the world
    before the runner placed the objects (the frame after the reset, answered with a stop
    command while the objects are placed) — no part of the run."""
    commanded = sorted(f for f in frames if f in commands)
    for frame in commanded:
        world, command = frames[frame], commands[frame]
        if command.cmd == CMD_NOTHING and command.vx == 0.0 and command.vy == 0.0:
            continue
        if protocol.ACTUATOR in world:
            actuator = world.get(protocol.ACTUATOR)
            if math.hypot(actuator.x - spec.start[0], actuator.y - spec.start[1]) \
                    < START_TOLERANCE:
                return frame
    return commanded[0]


STAMP_BUCKET_NS = 1_000_000  # 1 ms: a command's stamp and its world state's, rounded alike


def _stamp_bucket(stamp) -> int | None:
    """A header stamp in whole milliseconds, None for an unset (zero) stamp. The model node
    stamps each command with the simulated time of the world state it answers, so (stamp,
    frame) names that world state — and its run — also when a recorder that fell behind
    logged the command after the next run's first world state; for other commands see
    _run_of_command."""
    nanoseconds = int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)
    return round(nanoseconds / STAMP_BUCKET_NS) if nanoseconds else None


def _run_of_command(frame: int, run_at_stamp, newest_run: int, next_run, worlds) -> int:
    """The run a recorded command answered: the one run with a world state of its stamp and
    frame (``run_at_stamp``) if there is one; otherwise (no stamp, several runs at it, a
    stamp of no recorded world state) the run of the newest world state logged before it or,
    where the command was not applied in that run (it has no frame after the command's) but
    was in the run of the next world state logged after it (``next_run``), that run. A
    recorder logs a world state when its callback runs and a command when the middleware
    received it: the first run's first command (stamp 0, as frame 0 of the simulator's
    unstepped run 0) was once logged 0.1 ms before that run's first world state, after run
    0's, and run 0 counted as a run with commands."""
    if run_at_stamp is not None:
        return run_at_stamp
    for run in (newest_run, next_run):
        if run is not None and frame in worlds[run] and frame + 1 in worlds[run]:
            return run
    return newest_run


def _wanted_topics(bag_dir) -> list[str] | None:
    """The bag's topics the replay reads (markers and the rest stay undeserialised); None
    (= read everything) when the bag's metadata lists no topics."""
    from pushlearn_bag.reader import bag_info

    try:
        names = [t.name for t in bag_info(bag_dir).topics]
    except Exception:  # no or unreadable metadata: the reader reports the real problem
        return None
    wanted = [n for n in names if any(_topic_is(n, t) for t in
                                      (WORLD_TOPIC, COMMAND_TOPIC, PREDICTION_TOPIC,
                                       RUN_INFO_TOPIC))]
    return wanted or None


def _read_bag_messages(bag_dir, skip_damaged: bool):
    """The messages the replay needs, from the intact chunks of a bag (a damaged chunk stops
    it with DamagedBagError unless ``skip_damaged``); what was skipped and an unfinished
    recording are reported on stderr once the bag has been read."""
    from pushlearn_bag.reader import ReadReport, read_raw

    report = ReadReport()
    yield from read_raw(bag_dir, _wanted_topics(bag_dir), skip_damaged=skip_damaged,
                        allow_unfinished=True, report=report)
    for chunk in report.skipped:
        print(f"[evaluate] {bag_dir}: skipped damaged {chunk.describe()}", file=sys.stderr)
    if report.skipped:
        print(f"[evaluate] {bag_dir}: {len(report.skipped)} damaged chunk(s) skipped, "
              f"{report.skipped_messages} messages left out", file=sys.stderr)
    for path, count in report.unfinished:
        print(f"[evaluate] {bag_dir}: {Path(path).name} is an unfinished recording; "
              f"evaluating its {count} readable messages", file=sys.stderr)


def _cut_last_run(runs: list[RecordedRun], bag_dir) -> list[RecordedRun]:
    """The runs without a last push run that stops before its planned length (the recording
    ended during it), which is named on stderr."""
    if not runs or runs[-1].spec.role == protocol.TARGET or \
            len(runs[-1].actions) >= runs[-1].spec.frames:
        return runs
    spec = runs[-1].spec
    print(f"[evaluate] {bag_dir}: the recording ends during run {spec.index} of "
          f"{spec.experiment} fold {spec.fold} ({len(runs[-1].actions)} of {spec.frames} "
          "frames); that run is left out", file=sys.stderr)
    return runs[:-1]


def runs_from_bag(bag_dir, plan: list[protocol.RunSpec] | None = None,
                  skip_damaged: bool = False) -> list[RecordedRun]:
    """The runs recorded in a bag (directory or .mcap file). Episodes are split by the
    ``run`` field of WorldState; a run counts when at least one actuator command answered
    one of its frames, and starts at the first commanded frame that shows the actuator at
    the run's start. Each run is matched with its protocol entry from the ``run_info`` topic
    (by the "run" id it names, else in order), or else with ``plan`` in order. A push run
    cut short at the end of the recording is left out; damaged chunks stop the read unless
    ``skip_damaged`` (``_read_bag_messages``)."""
    from pushlearn_bag.reader import message_class
    from rclpy.serialization import deserialize_message

    classes = {}

    def decode(raw):
        fast = FAST_DECODERS.get(raw.type_name)
        msg = fast(raw.data) if fast is not None else None
        if msg is not None:
            return msg
        if raw.type_name not in classes:
            classes[raw.type_name] = message_class(raw.type_name)
        return deserialize_message(raw.data, classes[raw.type_name])

    worlds = defaultdict(dict)
    answered = {}  # (stamp bucket, frame) of the world states -> their run (None: several)
    # [frame, stamp bucket, run of the newest world state, of the next one, action]
    recorded_commands, awaiting_next_world = [], []
    predictions = {}  # (run, frame) -> raw message, decoded only where a score needs it
    infos_by_run, infos_in_order = {}, []
    current_run = None
    rejected = 0
    for raw in _read_bag_messages(bag_dir, skip_damaged):
        topic = raw.topic
        try:
            if _topic_is(topic, WORLD_TOPIC):
                msg = decode(raw)
                world = world_from_msg(msg)
                worlds[world.run][world.frame] = world
                key = (_stamp_bucket(msg.header.stamp), world.frame)
                if key[0] is not None:  # two runs at one stamp and frame: name neither
                    answered[key] = world.run if answered.get(key, world.run) == world.run \
                        else None
                current_run = world.run
                for command in awaiting_next_world:
                    command[3] = world.run
                awaiting_next_world.clear()
            elif _topic_is(topic, COMMAND_TOPIC):
                if current_run is not None:
                    msg = decode(raw)
                    recorded_commands.append([int(msg.frame), _stamp_bucket(msg.header.stamp),
                                              current_run, None, action_from_msg(msg)])
                    awaiting_next_world.append(recorded_commands[-1])
            elif _topic_is(topic, PREDICTION_TOPIC):
                key = peek_run_frame(raw.data)
                if key is None:
                    msg = decode(raw)
                    key = (int(msg.run), int(msg.frame))
                predictions[key] = raw
            elif _topic_is(topic, RUN_INFO_TOPIC):
                spec, run_id = protocol.parse_run_info(decode(raw).data)
                if run_id is None:
                    infos_in_order.append(spec)
                else:
                    infos_by_run[int(run_id)] = spec
        except (InvalidMessageError, protocol.ProtocolError):
            rejected += 1
    commands = defaultdict(dict)
    for frame, stamp, newest_run, next_run, action in recorded_commands:
        run = _run_of_command(frame, answered.get((stamp, frame)), newest_run, next_run, worlds)
        commands[run][frame] = action
    run_ids = [r for r in sorted(worlds) if commands.get(r)]
    if not run_ids:
        raise BagContentError(f"{bag_dir}: no run with world states and actuator commands")
    specs = []
    for position, run_id in enumerate(run_ids):
        if run_id in infos_by_run:
            specs.append(infos_by_run[run_id])
        elif position < len(infos_in_order):
            specs.append(infos_in_order[position])
        elif plan is not None and position < len(plan):
            specs.append(plan[position])
        else:
            raise BagContentError(
                f"{bag_dir}: run {run_id} (the {position + 1}. with commands) has no "
                f"{RUN_INFO_TOPIC} entry and no plan entry; name the experiment to rebuild "
                "its plan")
    runs = []
    for run_id, spec in zip(run_ids, specs, strict=True):
        frames = worlds[run_id]
        first = _first_frame(frames, commands[run_id], spec)
        states, actions = [frames[first]], []
        while states and states[-1].frame + 1 in frames and \
                states[-1].frame in commands[run_id]:
            actions.append(commands[run_id][states[-1].frame])
            states.append(frames[states[-1].frame + 1])
        if len(states) < 2:
            raise BagContentError(f"{bag_dir}: run {run_id} has no commanded frame after its "
                                  "start")
        predicted = {}
        last = (run_id, states[-1].frame)
        if spec.role == protocol.TEST and last in predictions:
            try:
                predicted[last[1]] = world_from_msg(decode(predictions[last]))
            except InvalidMessageError:
                rejected += 1
        runs.append(RecordedRun(spec=spec, worlds=tuple(states), actions=tuple(actions),
                                predictions=predicted, source=bag_label(bag_dir)))
    if rejected:
        print(f"[evaluate] {bag_dir}: skipped {rejected} invalid messages", file=sys.stderr)
    return _cut_last_run(runs, bag_dir)
