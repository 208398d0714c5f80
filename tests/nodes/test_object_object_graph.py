"""The object_object experiment through the graph (issue 17): simulator (scenario
object_object, recorder in the loop), gating model node, recorder and push-task runner in
separate processes; the offline evaluation of the bag gives, for both `default` models, the
figures of the in-process run of the same plan on the physics core. A small protocol: one
fold, two training runs, two test offsets at each of the three placements of the red
block."""

import dataclasses
import json
import signal

import pytest
from conftest import installed_executable
from pushlearn_models.evaluation import object_object, protocol
from pushlearn_models.evaluation.inprocess import simulate_plan
from pushlearn_models.evaluation.offline import ModelSpec, evaluate_push_fold, runs_from_bag

pytest_plugins = ("graph_client",)

TRAIN_RUNS = 2
TEST_OFFSETS = (0.0, 0.35)
TOPICS = ("world_state", "actuator_command", "prediction")  # and run_info, once published


def small_plan():
    """The runner's plan for fold 0, seed 0, train_runs [2], test_offsets (0.0, 0.35)."""
    plan = protocol.object_object_plan(0, 0, TRAIN_RUNS)
    train = [s for s in plan if s.role == protocol.TRAIN]
    tests = [s for s in plan if s.role == protocol.TEST and s.offset in TEST_OFFSETS]
    return train + [dataclasses.replace(s, index=len(train) + i) for i, s in enumerate(tests)]


def test_graph_bag_evaluates_like_the_in_process_run(start_process, start_model, tmp_path):
    sim = start_process([installed_executable("pushlearn_sim", "sim_node"), "--ros-args",
                         "-p", "scenario:=object_object", "-p", "wait_for_recorder:=true"],
                        name="sim")
    assert sim.wait_for_output("scenario", 30), sim.output()
    start_model("model:=gating")
    bag = tmp_path / "bag"
    recorder = start_process([installed_executable("pushlearn_bag", "recorder"),
                              "-a", "-o", str(bag), "--ros-args",
                              "-p", "progress:=true"], name="recorder")
    for topic in TOPICS:
        assert recorder.wait_for_output(f"Subscribed to topic '/{topic}'", 60), \
            recorder.output()
    runner = start_process([installed_executable("pushlearn_models", "push_task_runner"),
                            "--ros-args", "-p", f"out:={tmp_path}", "-p",
                            "experiment:=object_object", "-p", "folds:=1", "-p",
                            f"train_runs:=[{TRAIN_RUNS}]", "-p",
                            f"test_offsets:=[{', '.join(str(o) for o in TEST_OFFSETS)}]"],
                           name="push_task_runner")
    runner.proc.wait(300)  # 8 runs of 150 frames; generous for a loaded 2-core machine
    assert runner.proc.returncode == 0, runner.output()
    recorder.proc.send_signal(signal.SIGINT)
    assert recorder.proc.wait(timeout=30) == 0, recorder.output()
    live = json.loads((tmp_path / "results.json").read_text())
    assert live["experiment"] == "object_object"
    assert len(live["points"][0]["runs"]) == len(TEST_OFFSETS) * 3

    recorded = runs_from_bag(bag)
    plan = small_plan()
    assert [r.spec for r in recorded] == plan
    simulated = simulate_plan(plan)
    # both models that learn object-object pushes, replayed from the bag and in process
    for model in (ModelSpec("gating", "default"), ModelSpec("interaction", "default")):
        (from_bag,), (in_process,) = (evaluate_push_fold(runs, model) for runs in
                                      (recorded, simulated))
        assert from_bag["n"] == in_process["n"] == TRAIN_RUNS
        assert from_bag["node_counts"] == in_process["node_counts"]
        row = {"model": model.label, "n": TRAIN_RUNS, "folds": 1,
               "node_counts": {}}
        figures = [object_object.entry(row, point["outcomes"]) for point in (from_bag, in_process)]
        for key in ("second_moved_position_m", "second_moved_orientation_rad",
                    "second_static_position_m", "first_position_m", "first_orientation_rad"):
            # the same physics from the same start: the same figures up to float noise
            assert figures[0][key] == pytest.approx(figures[1][key], abs=1e-6), key
        assert figures[0]["test_runs"] == figures[1]["test_runs"]
        assert figures[0]["test_runs"]["second_moved"] > 0
