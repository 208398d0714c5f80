"""Offline replay: in-process runs from the physics core and the same runs through a bag."""

import dataclasses
import json
import math

import pytest
from evaluation_helpers import actuator, block, world, write_bag
from pushlearn_models.core.state import Action
from pushlearn_models.evaluation import inprocess, offline, protocol
from pushlearn_models.evaluation.cli import main as evaluate_main
from pushlearn_models.evaluation.metrics import TargetOutcome, summarize_push

SHORT = 60  # frames per run: contact from frame ~35, a short push after it


@pytest.fixture(scope="module")
def fixed_runs():
    plan = [dataclasses.replace(s, frames=SHORT) for s in protocol.fixed_training_plan(0)]
    return inprocess.simulate_plan(plan)


def test_in_process_runs_follow_the_plan(fixed_runs):
    assert len(fixed_runs) == 24
    first = fixed_runs[0]
    assert len(first.worlds) == SHORT + 1 and len(first.actions) == SHORT
    assert first.worlds[0].get("actuator").x == pytest.approx(-0.18)
    assert first.actions[0] == Action(0.0, 0.5)
    # kinematic actuator: 0.5 m/s for 60 frames of 0.01 s
    assert first.worlds[-1].get("actuator").y == pytest.approx(0.3, abs=1e-6)
    assert len({w.run for w in first.worlds}) == 1
    assert fixed_runs[1].worlds[0].run == first.worlds[0].run + 1


def test_baseline_replays_a_training_position_exactly(fixed_runs):
    (point,) = offline.evaluate_push_fold(fixed_runs, offline.BASELINE)
    assert point["n"] == 3
    by_offset = {o.offset: o for o in point["outcomes"]}
    assert len(by_offset) == 21
    # the deterministic world repeats the training run at 0.0: nearest neighbour is exact
    assert by_offset[0.0].errors.position < 1e-9
    assert by_offset[0.0].interacting
    assert not by_offset[0.35].interacting and not by_offset[-0.35].interacting
    assert by_offset[0.0].actual_end.get("blue").y > 0.26  # it was really pushed
    summary = summarize_push(point["outcomes"])
    assert summary["all"]["position"]["n"] == 21


def test_open_loop_feeds_predictions_back(fixed_runs):
    """An untrained baseline predicts no change at all, so the open-loop end state is the
    start state: the error equals how far the real run moved the block."""
    run = fixed_runs[13]  # offset 0.0
    model = offline.BASELINE.create()
    predicted = offline.predict_open_loop(model, run)
    assert predicted.frame == run.worlds[-1].frame
    start, end = run.worlds[0].get("blue"), run.worlds[-1].get("blue")
    err = offline.push_outcome(run, predicted).errors.position
    assert err == pytest.approx(math.hypot(end.x - start.x, end.y - start.y))


def test_online_variant_learns_while_predicting(fixed_runs):
    tests = [r for r in fixed_runs if r.spec.role == protocol.TEST]
    runs = [dataclasses.replace(r, spec=dataclasses.replace(r.spec, experiment="online"))
            for r in tests]
    (point,) = offline.evaluate_push_fold(runs, offline.BASELINE)
    assert point["n"] == 0
    assert point["node_counts"]["actuator transitions"] == 21 * SHORT


def test_bag_replay_gives_the_in_process_streams(tmp_path, fixed_runs):
    bag = tmp_path / "fixed"
    write_bag(bag, fixed_runs)
    replayed = offline.runs_from_bag(bag)
    assert [r.spec for r in replayed] == [r.spec for r in fixed_runs]
    for a, b in zip(fixed_runs, replayed, strict=True):
        assert b.actions == a.actions
        assert len(b.worlds) == len(a.worlds)
        end_a, end_b = a.worlds[-1].get("blue"), b.worlds[-1].get("blue")
        assert (end_b.x, end_b.y, end_b.yaw) == pytest.approx((end_a.x, end_a.y, end_a.yaw))
    direct = offline.evaluate_push_fold(fixed_runs, offline.BASELINE)[0]["outcomes"]
    via_bag = offline.evaluate_push_fold(replayed, offline.BASELINE)[0]["outcomes"]
    assert [o.errors.position for o in via_bag] == pytest.approx(
        [o.errors.position for o in direct], abs=1e-9)


def test_run_info_with_run_ids_matches_runs_by_id(tmp_path, fixed_runs):
    bag = tmp_path / "ids"
    write_bag(bag, fixed_runs[:3], run_ids=True)
    replayed = offline.runs_from_bag(bag)
    assert [r.spec for r in replayed] == [r.spec for r in fixed_runs[:3]]
    assert [r.worlds[0].run for r in replayed] == [r.worlds[0].run for r in fixed_runs[:3]]


def test_bag_without_run_info_needs_the_plan(tmp_path, fixed_runs):
    bag = tmp_path / "bare"
    write_bag(bag, fixed_runs[:4], run_info=False)
    with pytest.raises(offline.BagContentError, match="no run_info entry"):
        offline.runs_from_bag(bag)
    plan = [r.spec for r in fixed_runs]
    assert [r.spec for r in offline.runs_from_bag(bag, plan)] == plan[:4]


def test_recorded_predictions_are_rescored(tmp_path, fixed_runs):
    test_run = fixed_runs[13]
    last = test_run.worlds[-1]
    off = last.with_objects([o.moved(o.x + 0.03, o.y + 0.04, o.yaw) if o.name == "blue" else o
                             for o in last.objects])
    bag = tmp_path / "pred"
    write_bag(bag, fixed_runs, predictions={(test_run.spec.index, last.frame): off})
    (outcome,) = offline.recorded_push_outcomes(offline.runs_from_bag(bag))
    assert outcome.offset == 0.0 and outcome.errors.position == pytest.approx(0.05)


def test_recorded_move_to_target_run_is_scored_from_its_world_states():
    spec = protocol.move_to_target_plan(2, 1)[-1]  # target (-0.6, -0.7, 0.0)
    worlds = tuple(world(f, actuator(0, 0), block(-0.6 + 0.1 * max(0, 3 - f), -0.7))
                   for f in range(6))
    run = offline.RecordedRun(spec=spec, worlds=worlds, actions=(Action(),) * 5)
    outcome = offline.recorded_target_outcome(run)
    assert outcome.reached and outcome.frames == 3 and outcome.target_index == 2
    assert outcome.repetition == 1


def test_evaluate_cli_writes_results_report_and_figures(tmp_path, fixed_runs):
    bag = tmp_path / "bag"
    write_bag(bag, fixed_runs)
    out = tmp_path / "out"
    assert evaluate_main([str(bag), "--out", str(out), "--models", "nearest_neighbour",
                          "--workers", "1"]) == 0
    results = json.loads((out / "results.json").read_text())
    (row,) = results["results"]
    assert (row["experiment"], row["model"], row["n"], row["folds"]) == \
        ("fixed_training", "nearest_neighbour", 3, 1)
    assert row["metrics"]["interacting"]["position"]["n"] == 15
    assert len(row["metrics"]["per_position"]) == 21
    report = (out / "report.md").read_text()
    assert "fixed training" in report and "nearest_neighbour" in report
    assert (out / "per_position_fixed_training_nearest_neighbour_n3.png").stat().st_size > 1000
    assert (out / "end_configurations_fixed_training_N_3_nearest_neighbour.png").exists()


def test_evaluate_cli_rejects_bad_input(tmp_path, capsys):
    assert evaluate_main([str(tmp_path / "missing"), "--out", str(tmp_path / "o"),
                          "--models", "nearest_neighbour"]) == 2
    assert evaluate_main(["--out", str(tmp_path / "o"), "--simulate", "dance"]) == 2
    assert "unknown experiment" in capsys.readouterr().err
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "broken_0.mcap").write_bytes(b"not a bag")
    assert evaluate_main([str(broken), "--out", str(tmp_path / "o"),
                          "--models", "nearest_neighbour"]) == 2
    assert f"evaluate: {broken}:" in capsys.readouterr().err


def test_identical_folds_are_evaluated_once_and_reported_per_fold(fixed_runs):
    second = [dataclasses.replace(r, spec=dataclasses.replace(r.spec, fold=1))
              for r in fixed_runs]
    changed = list(second)
    last = changed[-1]
    moved = last.worlds[-1].with_objects(
        [o.moved(o.x + 0.01, o.y, o.yaw) for o in last.worlds[-1].objects])
    changed[-1] = dataclasses.replace(last, worlds=last.worlds[:-1] + (moved,))
    assert offline.stream_signature(fixed_runs) == offline.stream_signature(second)
    assert offline.stream_signature(fixed_runs) != offline.stream_signature(changed)
    groups = offline.group_runs(fixed_runs + second)
    results = offline.evaluate_push_groups(groups, [offline.BASELINE], workers=1)
    assert sorted(key[2] for key, _, _ in results) == [0, 1]
    by_fold = {key[2]: points[0]["outcomes"] for key, _, points in results}
    assert {o.fold for o in by_fold[1]} == {1}
    assert [o.errors for o in by_fold[1]] == [o.errors for o in by_fold[0]]


def test_a_run_starts_where_the_actuator_is_placed_not_at_the_stale_reset_frame(
        tmp_path, fixed_runs):
    """A runner whose simulator does not republish after set_pose answers the reset frame
    with a stop command; the placed world appears one frame later."""
    shifted = []
    for run in fixed_runs[:3]:
        first = run.worlds[0]
        stale = first.with_objects([o.moved(0.0, 0.0, 0.0) if o.name == "actuator" else o
                                    for o in first.objects], frame=0)
        worlds = (stale,) + tuple(w.with_objects(w.objects, frame=w.frame + 1)
                                  for w in run.worlds)
        shifted.append(dataclasses.replace(run, worlds=worlds,
                                           actions=(Action(0.0, 0.0, 0),) + run.actions))
    bag = tmp_path / "stale"
    write_bag(bag, shifted)
    replayed = offline.runs_from_bag(bag)
    assert [r.worlds[0].frame for r in replayed] == [1, 1, 1]
    assert [r.worlds[0].get("actuator").x for r in replayed] == pytest.approx([-0.18, 0.0, 0.18])
    assert [r.actions for r in replayed] == [r.actions for r in fixed_runs[:3]]


def test_folds_recorded_without_test_runs_share_the_first_folds_tests(fixed_runs):
    plan = protocol.learning_curve_plan(1, train_runs=3)
    trained_only = [dataclasses.replace(r, spec=s) for r, s in zip(fixed_runs[:3], plan[:3],
                                                                   strict=True)]
    tested = [dataclasses.replace(r, spec=dataclasses.replace(r.spec, experiment="learning_curve"))
              for r in fixed_runs]
    groups = offline.share_test_runs(offline.group_runs(tested + trained_only))
    fold1 = groups[("learning_curve", "", 1, None)]
    assert [r.spec.role for r in fold1] == [protocol.TRAIN] * 3 + [protocol.TEST] * 21
    assert {r.spec.fold for r in fold1} == {1}
    assert [r.spec.index for r in fold1] == list(range(24))
    assert fold1[3].worlds == tested[3].worlds


def test_recorded_results_are_labelled_by_model_or_bag(tmp_path, fixed_runs):
    bag = tmp_path / "graph_a" / "fixed" / "bag"
    bag.parent.mkdir(parents=True)
    write_bag(bag, fixed_runs[:2])
    (run, _) = offline.runs_from_bag(bag)
    assert run.source == "graph_a/fixed"
    assert offline.recorded_model(run).label == "recorded (graph_a/fixed)"
    named = dataclasses.replace(run, spec=dataclasses.replace(run.spec, model="gating/default"))
    spec = offline.recorded_model(named)
    assert (spec.kind, spec.preset, spec.label) == ("gating", "default",
                                                    "gating/default (recorded)")


@pytest.mark.parametrize("model", ["gating/thesis", "gating/default", "nearest_neighbour"])
def test_incremental_learning_curve_equals_fresh_models(fixed_runs, model):
    """The learning curve trains one model incrementally and tests it at every N; this is
    only right when predicting leaves the learned state alone: compare with a fresh model."""
    (spec,) = offline.parse_model_specs([model])
    runs = [dataclasses.replace(r, spec=dataclasses.replace(r.spec, experiment="learning_curve"))
            for r in fixed_runs]
    incremental = offline.evaluate_push_fold(runs, spec, (1, 2, 3))[-1]["outcomes"]
    fresh = offline.evaluate_push_fold(runs, spec, (3,))[-1]["outcomes"]
    assert [o.errors for o in incremental] == [o.errors for o in fresh]


def test_evaluate_simulates_a_deterministic_protocol_once_for_all_folds(tmp_path):
    out = tmp_path / "sim"
    assert evaluate_main(["--out", str(out), "--simulate", "online", "--folds", "3",
                          "--models", "nearest_neighbour", "--workers", "1",
                          "--no-figures"]) == 0
    (row,) = json.loads((out / "results.json").read_text())["results"]
    assert (row["experiment"], row["n"], row["folds"]) == ("online", 0, 3)
    assert row["metrics"]["runs"] == 63
    assert row["metrics"]["all"]["position"]["n"] == 63


def test_move_to_target_acts_on_the_physics_core_until_the_frame_limit():
    plan = [dataclasses.replace(s, frames=20) if s.role == protocol.TRAIN else s
            for s in protocol.move_to_target_plan(0, 2, max_frames=15)]
    outcome = inprocess.move_to_target(offline.BASELINE, plan)
    assert (outcome.target_index, outcome.repetition) == (0, 2)
    assert not outcome.reached and outcome.frames == 15 and len(outcome.trace) == 16
    # the block starts at (0, 0.25, 0); target 1 is (0.6, 0.7, -2.1)
    assert outcome.trace[0] == pytest.approx((0.75, 2.1), abs=1e-3)


def test_exact_move_to_target_runs_each_target_once_per_model(monkeypatch):
    calls = []

    def fake(model_spec, plan, command_jitter_steps=0, seed=0):
        calls.append(plan[-1].target_index)
        return TargetOutcome(plan[-1].target_index, plan[-1].fold, True, 100, 0.0, 0.0)

    monkeypatch.setattr(inprocess, "move_to_target", fake)
    results = inprocess.evaluate_move_to_target([offline.BASELINE], repetitions=3, workers=1)
    assert sorted(calls) == [0, 1, 2, 3]
    assert sorted((o.target_index, o.repetition) for _, o in results) == \
        [(t, r) for t in range(4) for r in range(3)]
    jittered = inprocess.evaluate_move_to_target([offline.BASELINE], repetitions=2,
                                                 jitter=0.005, workers=1)
    assert len(calls) == 4 + 8 and len(jittered) == 8


@pytest.mark.parametrize("frame_id", ["", "w", "world", "worldx", "a_much_longer_frame_id"])
def test_peek_run_frame_reads_the_serialised_world_state_header(frame_id):
    from pushlearn_models.conversions import world_to_msg
    from rclpy.serialization import serialize_message

    msg = world_to_msg(world(123456789, actuator(0.0, 0.0), block(0.0, 0.25), run=42))
    msg.header.frame_id = frame_id
    assert offline.peek_run_frame(serialize_message(msg)) == (42, 123456789)
    assert offline.peek_run_frame(b"\x00\x00" + bytes(20)) is None  # big-endian: not peeked
    assert offline.peek_run_frame(b"\x00\x01\x00\x00") is None


def test_evaluate_reads_several_bags_in_parallel(tmp_path, fixed_runs):
    second = [dataclasses.replace(r, spec=dataclasses.replace(r.spec, fold=1))
              for r in fixed_runs]
    write_bag(tmp_path / "fold0", fixed_runs)
    write_bag(tmp_path / "fold1", second)
    out = tmp_path / "out"
    assert evaluate_main([str(tmp_path / "fold0"), str(tmp_path / "fold1"), "--out", str(out),
                          "--models", "nearest_neighbour", "--workers", "2",
                          "--no-figures"]) == 0
    (row,) = json.loads((out / "results.json").read_text())["results"]
    assert row["folds"] == 2 and row["metrics"]["runs"] == 42


def test_commands_logged_after_the_next_runs_first_frame_stay_with_their_run(tmp_path,
                                                                              fixed_runs):
    """A recorder that fell behind gets a burst of repaired world states before the commands
    that answered them: the commands' stamps (the time of the world state they answer) put
    them back into their run."""
    from pushlearn_bag.writer import BagWriter
    from pushlearn_models.conversions import action_to_msg, world_to_msg
    from rclpy.serialization import serialize_message
    from std_msgs.msg import String

    first, second = fixed_runs[:2]
    assert second.worlds[0].time > first.worlds[-1].time - 1e-9  # the clock runs on
    late = len(first.actions) - 10
    clock = [1_000_000_000]

    def put(writer, topic, msg):
        clock[0] += 1000
        writer.write(topic, serialize_message(msg), clock[0])

    def command(run, k):
        return action_to_msg(run.actions[k], run.worlds[k].frame, run.worlds[k].time)

    with BagWriter(tmp_path / "lagging") as writer:
        writer.add_topic("/world_state", "pushlearn_msgs/msg/WorldState")
        writer.add_topic("/actuator_command", "pushlearn_msgs/msg/ActuatorCommand")
        writer.add_topic("/run_info", "std_msgs/msg/String")
        for run in (first, second):
            put(writer, "/run_info", String(data=run.spec.to_json()))
            for k, state in enumerate(run.worlds):
                put(writer, "/world_state", world_to_msg(state))
                if run is second and k == 0:
                    for j in range(late, len(first.actions)):
                        put(writer, "/actuator_command", command(first, j))
                if k < len(run.actions) and not (run is first and k >= late):
                    put(writer, "/actuator_command", command(run, k))
    replayed = offline.runs_from_bag(tmp_path / "lagging")
    assert [r.actions for r in replayed] == [first.actions, second.actions]
    assert [len(r.worlds) for r in replayed] == [len(first.worlds), len(second.worlds)]


def test_a_first_command_logged_before_its_world_state_goes_to_its_run(tmp_path, fixed_runs):
    """The simulator's run 0 (before the runner's first reset) is never stepped, so its frame 0
    and the first run's frame 0 are both at simulated time 0. A recorder that logs a world
    state when its callback runs, and a command at the time the middleware received it, can
    log the first run's first command before that run's first world state (a single-host
    reproduce.sh on the loaded host did, by 0.1 ms): it belongs to the run in which it was
    applied (whose next frame exists), not to run 0 that was newest in the bag; before, run 0
    counted as a run with commands and the evaluation failed ('has no run_info entry')."""
    from pushlearn_bag.writer import BagWriter
    from pushlearn_models.conversions import action_to_msg, world_to_msg
    from rclpy.serialization import serialize_message
    from std_msgs.msg import String

    first = fixed_runs[0]
    assert first.worlds[0].run == 1 and first.worlds[0].time == 0.0
    idle = dataclasses.replace(first.worlds[0], run=0)  # run 0: the same frame 0, unstepped
    clock = [1_000_000_000]

    def put(writer, topic, msg):
        clock[0] += 1000
        writer.write(topic, serialize_message(msg), clock[0])

    with BagWriter(tmp_path / "early_command") as writer:
        writer.add_topic("/world_state", "pushlearn_msgs/msg/WorldState")
        writer.add_topic("/actuator_command", "pushlearn_msgs/msg/ActuatorCommand")
        writer.add_topic("/run_info", "std_msgs/msg/String")
        put(writer, "/world_state", world_to_msg(idle))
        put(writer, "/run_info", String(data=first.spec.to_json()))
        for k, state in enumerate(first.worlds):
            if k < len(first.actions):
                put(writer, "/actuator_command",
                    action_to_msg(first.actions[k], state.frame, state.time))
            put(writer, "/world_state", world_to_msg(state))  # logged after its command
    (replayed,) = offline.runs_from_bag(tmp_path / "early_command")
    assert replayed.actions == first.actions
    assert [(w.run, w.frame) for w in replayed.worlds] == [(w.run, w.frame)
                                                           for w in first.worlds]
