"""The object-object experiment (issue 17): its protocol, the in-process runs on the physics
core, the results.json contract and the report."""

import json
import math

import pytest
from evaluation_helpers import actuator, block, world
from pushlearn_models.evaluation import object_object as oo
from pushlearn_models.evaluation import protocol as p
from pushlearn_models.evaluation.metrics import PushOutcome, prediction_errors


def test_plan_draws_training_placements_within_the_ranges_and_prefix_consistent():
    plan = p.object_object_plan(fold=2, train_runs=30)
    train = [s for s in plan if s.role == p.TRAIN]
    tests = [s for s in plan if s.role == p.TEST]
    assert len(train) == 30 and len(tests) == 21 * len(p.OBJECT_OBJECT_TEST_PLACEMENTS) >= 63
    assert [s.index for s in plan] == list(range(len(plan)))
    for spec in train:
        assert -0.25 <= spec.offset <= 0.25
        red_x, red_y, red_yaw = spec.objects[p.RED_BLOCK]
        assert -0.35 <= red_x <= 0.35 and red_yaw == 0.0
        gap = red_y - 0.15 - 0.3  # near edge of the red block - far edge of the blue block
        assert 0.05 - 1e-9 <= gap <= 0.45 + 1e-9
        assert spec.objects[p.BLUE_BLOCK] == p.BLUE_BLOCK_POSE
    assert p.object_object_plan(fold=2, train_runs=5)[:5] == plan[:5]
    assert p.object_object_plan(fold=3, train_runs=5)[:5] != plan[:5]
    assert sorted({s.offset for s in tests}) == sorted(p.push_test_offsets())
    placements = {s.objects[p.RED_BLOCK] for s in tests}
    assert placements == {p.second_block_pose(*pl) for pl in p.OBJECT_OBJECT_TEST_PLACEMENTS}
    assert all(s.action == p.PUSH_ACTION and s.frames == 150 for s in plan)
    assert p.push_plan("object_object", 2) == plan


def test_second_block_pose_puts_its_near_edge_the_gap_behind_the_first_block():
    x, y, yaw = p.second_block_pose(0.2, 0.1)
    assert (x, yaw) == (pytest.approx(0.2), 0.0)
    assert y - 0.15 == pytest.approx(0.25 + 0.05 + 0.1)


def _outcome(red_end, red_predicted, blue_end=(0.0, 0.5), fold=0):
    start = world(0, actuator(0.0, 0.0), block(0.0, 0.25),
                  block(0.0, 0.55, name="red", oid=2, size=(0.3, 0.3, 0.1)))
    end = world(150, actuator(0.0, 0.75), block(*blue_end),
                block(*red_end, name="red", oid=2, size=(0.3, 0.3, 0.1)))
    predicted = world(150, actuator(0.0, 0.75), block(0.0, 0.5),
                      block(*red_predicted, name="red", oid=2, size=(0.3, 0.3, 0.1)))
    return PushOutcome(offset=0.0, fold=fold, interacting=True,
                       errors=prediction_errors(predicted, end), predicted_end=predicted,
                       actual_end=end, start=start)


def test_entry_splits_the_second_block_into_moved_and_static_runs():
    moved = _outcome((0.0, 0.65, 0.2), (0.0, 0.55, 0.0))  # reality pushed it, predicted not
    turned = _outcome((0.0, 0.55, 0.06), (0.0, 0.55, 0.0))  # only turned, 0.06 rad
    static = _outcome((0.0, 0.552, 0.0), (0.0, 0.562, 0.0), blue_end=(0.0, 0.49))
    row = {"experiment": "object_object", "variant": "", "model": "gating/default", "n": 30,
           "folds": 1, "node_counts": {"actuator": {"mean": 2.0}, "gate": {"mean": 0.0},
                                       "predictor:blue": {"mean": 80.0}}}
    entry = oo.entry(row, [moved, turned, static])
    assert entry["test_runs"] == {"second_moved": 2, "second_static": 1}
    assert entry["second_moved_position_m"] == pytest.approx(0.05)
    assert entry["second_moved_orientation_rad"] == pytest.approx(0.13)
    assert entry["second_static_position_m"] == pytest.approx(0.01)
    assert entry["first_position_m"] == pytest.approx(0.01 / 3)
    assert entry["nodes"] == pytest.approx(82.0)
    assert {"model", "train_runs", "folds", "second_moved_position_m",
            "second_moved_orientation_rad", "second_static_position_m", "first_position_m",
            "first_orientation_rad", "nodes"} <= set(entry)


def test_goals_name_what_is_met_and_what_is_missed():
    item = {"model": "gating/default", "train_runs": 30, "second_moved_position_m": 0.02,
            "second_moved_orientation_rad": 0.2, "second_static_position_m": 0.001,
            "first_position_m": 0.1, "second_position_m": 0.01}
    texts = oo.goal_texts(item, {})
    assert "second_moved_position_m met" in texts[0]
    assert "**second_moved_orientation_rad missed**" in texts[1]
    assert "second_static_position_m met" in texts[2]
    assert "**first_position_m missed**" in texts[3]
    assert oo.goal_texts({**item, "model": "gating/thesis"}, {}) == []
    five = {**item, "train_runs": 5}
    baseline = {"second_position_m": 0.1}
    assert oo.goal_texts(five, {("nearest_neighbour", 5): baseline}) == [
        "second_position_m met (≤ 0.0600)"]


def test_the_red_block_is_pushed_by_the_blue_block_on_the_physics_core():
    """In-process runs of the test grid: the red block behind the centre moves at a central
    push and stays at an outer one; the simulator names the blue-red contact."""
    from pushlearn_models.evaluation.inprocess import make_world, place, simulate_run

    plan = [s for s in p.object_object_plan(0, train_runs=0)
            if s.objects[p.RED_BLOCK] == p.second_block_pose(0.0, 0.1)]
    central = next(s for s in plan if s.offset == 0.0)
    outer = next(s for s in plan if s.offset == 0.35)
    physics = make_world("object_object")
    try:
        runs = [simulate_run(physics, spec) for spec in (central, outer)]
        place(physics, central)
        contacts = set()
        for _ in range(150):
            physics.step(0.0, 0.5)
            contacts |= {frozenset((c.object_a, c.object_b))
                         for c in physics.snapshot().contacts}
    finally:
        physics.close()
    pushed, untouched = runs
    red_start, red_end = pushed.worlds[0].get("red"), pushed.worlds[-1].get("red")
    assert math.hypot(red_end.x - red_start.x, red_end.y - red_start.y) > 0.05
    red_end = untouched.worlds[-1].get("red")
    assert math.hypot(red_end.x - red_start.x, red_end.y - red_start.y) < 1e-3
    assert frozenset(("blue", "red")) in contacts


def test_evaluate_simulate_object_object_writes_the_results_contract(tmp_path):
    """A small run of the CLI (one fold, 5 training runs, the baseline and one learner):
    results.json holds the "object_object" list, the report its table and a figure."""
    from pushlearn_models.evaluation.cli import main

    out = tmp_path / "out"
    assert main(["--simulate", "object_object", "--folds", "1", "--train-runs", "5",
                 "--models", "gating/thesis,nearest_neighbour", "--workers", "1",
                 "--out", str(out)]) == 0
    results = json.loads((out / "results.json").read_text())
    entries = {(e["model"], e["train_runs"]): e for e in results["object_object"]}
    assert set(entries) == {("gating/thesis", 5), ("nearest_neighbour", 5)}
    thesis = entries[("gating/thesis", 5)]
    assert thesis["folds"] == 1 and thesis["test_runs"]["second_moved"] > 0
    assert thesis["test_runs"]["second_static"] > 0
    for key in ("second_moved_position_m", "second_moved_orientation_rad",
                "second_static_position_m", "first_position_m", "first_orientation_rad"):
        assert math.isfinite(thesis[key]) and thesis[key] >= 0.0
    # a real push of the red block is never predicted exactly after 5 training runs
    assert thesis["second_moved_position_m"] > 0.01
    report = (out / "report.md").read_text()
    assert "Object-object interactions" in report and "§6.1.4" in report
    assert any(f.name.startswith("end_configurations_object_object") for f in out.iterdir())
