"""The generalisation suite: drawn conditions and targets, their worlds, the paired
per-fold comparison with the baseline, the goals, and the report."""

import json
import math

import pytest
from evaluation_helpers import actuator, block, world
from pushlearn_models.evaluation import generalisation as suite
from pushlearn_models.evaluation import protocol
from pushlearn_models.evaluation.generalisation_report import (
    EDGE_FIGURE,
    edge_figure,
    write_suite_report,
    write_suite_results,
)
from pushlearn_models.evaluation.generalisation_run import (
    suite_goals,
    summarise_push,
    summarise_targets,
)
from pushlearn_models.evaluation.metrics import PredictionErrors, PushOutcome, TargetOutcome
from pushlearn_models.evaluation.offline import BASELINE, ModelSpec


def test_benchmark_condition_is_the_thesis_protocol_geometry():
    benchmark = suite.draw_conditions()[0]
    assert benchmark.name == "benchmark"
    assert benchmark.block_pose == protocol.BLUE_BLOCK_POSE
    assert suite.test_offsets(benchmark) == pytest.approx(protocol.push_test_offsets(),
                                                          abs=1e-9)
    offsets = suite.train_offsets(benchmark, 0, 3, 30)
    assert all(-0.25 <= o <= 0.25 for o in offsets)
    assert suite.train_offsets(benchmark, 0, 3, 5) == offsets[:5]  # a prefix: one fold, all N


def test_conditions_are_drawn_from_their_ranges_and_the_draws_differ():
    for draw in (suite.REPORT_DRAW, suite.TUNING_DRAW):
        conditions = {c.name: c for c in suite.draw_conditions(draw)}
        assert list(conditions) == ["benchmark", "red", "size_1", "size_2", "yaw_1", "yaw_2",
                                    "friction_low", "friction_high"]
        assert conditions["red"].size == (0.3, 0.3, 0.1)
        for name in ("size_1", "size_2"):
            width, depth, _ = conditions[name].size
            assert 0.15 <= width <= 0.6 and 0.08 <= depth <= 0.3
        assert 0 <= conditions["yaw_1"].yaw < math.pi / 4 <= conditions["yaw_2"].yaw <= \
            math.pi / 2
        assert 0.5 <= conditions["friction_low"].friction_factor <= 0.8
        assert 1.25 <= conditions["friction_high"].friction_factor <= 2.0
        for condition in conditions.values():  # near edge 0.2 m ahead of the start line
            assert condition.block_pose[1] - condition.half_along == pytest.approx(0.2, abs=1e-6)
    assert suite.draw_conditions(0) == suite.draw_conditions(0)
    assert suite.draw_conditions(0)[2] != suite.draw_conditions(1)[2]


def test_a_rotated_block_spans_its_projected_footprint():
    square = suite.Condition("c", size=(0.2, 0.2, 0.1), yaw=math.pi / 4)
    assert square.half_across == pytest.approx(0.1 * math.sqrt(2))
    assert suite.test_offsets(square)[-1] == pytest.approx(0.1 * math.sqrt(2) + 0.1, abs=1e-6)
    assert suite.is_edge_contact(square, 0.1 * math.sqrt(2) - 0.02)
    assert not suite.is_edge_contact(square, 0.0)


def test_targets_cover_the_workspace_and_one_pair_mirrors_around_pi():
    targets = suite.draw_targets(0)
    first, second = suite.mirrored_pair(targets)
    assert len(targets) == suite.N_TARGETS + 2
    assert targets[first][:2] == targets[second][:2]
    assert targets[first][2] == pytest.approx(-targets[second][2])
    assert math.pi - 0.1 <= targets[first][2] < math.pi
    for x, y, _ in targets:
        assert -0.7 <= x <= 0.7 and -0.7 <= y <= 0.8
        assert math.hypot(x, y - 0.25) >= 0.3
    assert suite.draw_targets(0) != suite.draw_targets(1)


def test_target_plan_trains_as_the_thesis_then_pursues_the_drawn_target():
    targets = suite.draw_targets(0)
    exact = suite.target_plan(targets, 2, 0, 0.0, 0, 3000)
    jittered = suite.target_plan(targets, 2, 1, 0.005, 0, 3000)
    assert [s.start for s in exact[:-1]] == [s for s, _ in protocol.TARGET_TRAINING_RUNS]
    assert exact[-1].target == targets[2] and exact[-1].start == (0.0, 0.0)
    assert jittered[-1].variant == "jitter" and jittered[-1].start != (0.0, 0.0)
    assert all(abs(v) <= 0.005 for v in jittered[-1].start)


@pytest.mark.cpu_kernels
def test_condition_worlds_carry_the_block_and_its_friction():
    from pushlearn_models.evaluation.generalisation_run import _simulate_task

    red = suite.Condition("red", size=suite.RED_SIZE)
    slippery = suite.Condition("low", friction_factor=0.5)
    scenario = suite.condition_scenario(slippery)
    blue = {s.name: s for s in scenario.objects}["blue"]
    assert blue.friction == pytest.approx(0.45) and blue.size == suite.BLUE_SIZE
    ends = {}
    for condition in (red, slippery, suite.Condition("benchmark")):
        spec = suite.condition_plan(condition, 0, 0, train_runs=1)[0]
        spec = protocol.RunSpec(**{**spec.__dict__, "start": (0.0, 0.0)})  # centre push
        run = _simulate_task((condition, [spec]))[0]
        first, last = run.worlds[0].get("blue"), run.worlds[-1].get("blue")
        assert first.scale == pytest.approx(condition.size)
        assert (first.x, first.y) == pytest.approx(condition.block_pose[:2], abs=1e-3)
        ends[condition.name] = last.y
    # every centre push carries the block along +y, its near edge starting at y = 0.2
    for name, y in ends.items():
        assert y > 0.4, name


def _outcome(offset, fold, position, orientation=0.1):
    end = world(150, actuator(offset, 0.75), block(0.0, 0.8))
    return PushOutcome(offset, fold, abs(offset) < 0.25,
                       PredictionErrors(position, orientation, 0.0), end, end)


def _push_results(condition, errors):
    """errors: label -> (per-fold N5 position, per-fold N30 position)."""
    results = []
    for label, (n5, n30) in errors.items():
        kind, _, preset = label.partition("/")
        spec = ModelSpec(kind, preset or None)
        for fold in range(len(n5)):
            key = ("learning_curve", condition.name, fold, None)
            nodes = 10_000 if spec == BASELINE else 50
            points = [{"n": n, "node_counts": {"a": nodes},
                       "outcomes": [_outcome(o, fold, e) for o in (-0.27, 0.0, 0.27)]}
                      for n, e in ((5, n5[fold]), (30, n30[fold]))]
            results.append((key, spec, points))
    return results


def test_paired_differences_and_goals_per_condition():
    condition = suite.Condition("benchmark")
    errors = {"gating/default": ((0.02, 0.04), (0.010, 0.013)),
              BASELINE.label: ((0.05, 0.05), (0.012, 0.012))}
    rows = summarise_push([condition], _push_results(condition, errors))
    mine = rows[0]["models"]["gating/default"]
    assert mine["n30"]["position"]["per_fold"] == pytest.approx([0.010, 0.013])
    paired = mine["n30"]["vs_baseline"]["position"]
    assert paired["per_fold"] == pytest.approx([-0.002, 0.001])
    assert paired["mean"] == pytest.approx(-0.0005) and paired["folds_not_worse"] == 1
    assert mine["n30"]["nodes"] == 50
    edges = [p["offset"] for p in mine["n30"]["per_offset"] if p["edge"]]
    assert edges == [-0.27, 0.27]  # |offset| within one actuator radius of 0.25
    goals = suite_goals(rows, {}, "gating/default")["benchmark"]
    assert goals["n30_position_paired_diff"]["met"]
    assert goals["n30_orientation_paired_diff"]["met"]  # equal orientation errors
    assert goals["n30_node_share"]["value"] == pytest.approx(0.005)
    assert goals["n5_position_share"]["value"] == pytest.approx(0.6)
    assert goals["n5_position_share"]["met"]
    assert not goals["n5_orientation_share"]["met"]  # 1.0 x the baseline's
    worse = summarise_push([condition], _push_results(condition, {
        "gating/default": ((0.02, 0.02), (0.02, 0.013)), BASELINE.label: errors[
            BASELINE.label]}))
    assert not suite_goals(worse, {}, "gating/default")["benchmark"][
        "n30_position_paired_diff"]["met"]


def test_move_to_target_summary_counts_misses_and_the_mirrored_gap():
    targets = ((0.5, 0.5, 1.0), (0.3, -0.4, 3.1), (0.3, -0.4, -3.1))
    spec = ModelSpec("gating", "default")
    results = [(spec, "", TargetOutcome(0, 0, True, 600, 0.0, 0.0)),
               (spec, "", TargetOutcome(1, 0, True, 700, 0.0, 0.0)),
               (spec, "", TargetOutcome(2, 0, False, 3000, 0.1, 0.2)),
               (spec, "jitter", TargetOutcome(0, 0, True, 500, 0.0, 0.0)),
               (spec, "jitter", TargetOutcome(1, 0, True, 800, 0.0, 0.0)),
               (spec, "jitter", TargetOutcome(2, 0, True, 900, 0.0, 0.0))]
    moves = summarise_targets(targets, results, 3000)
    exact = moves["models"]["gating/default"]["exact"]
    assert (exact["reached"], exact["runs"]) == (2, 3)
    assert exact["frames"] == pytest.approx((600 + 700 + 3000) / 3)
    assert exact["mirrored_frames"] == [700, 3000]
    jitter = moves["models"]["gating/default"]["jitter"]
    assert jitter["mirrored_gap"] == pytest.approx(100 / 800)
    goals = suite_goals([], moves, "gating/default")["move_to_target"]
    assert not goals["exact_reached"]["met"] and goals["jitter_reached"]["met"]
    assert goals["jitter_mirrored_gap"]["met"] and not goals["exact_mirrored_gap"]["met"]
    assert goals["jitter_frames"]["met"] and not goals["exact_frames"]["met"]
    assert goals["jitter_frames"]["value"] == pytest.approx(2200 / 3)


def test_report_shows_every_model_beside_the_baseline(tmp_path):
    condition = suite.Condition("red", size=suite.RED_SIZE)
    errors = {"gating/default": ((0.02, 0.04), (0.010, 0.013)),
              "interaction/thesis": ((0.08, 0.09), (0.03, 0.04)),
              BASELINE.label: ((0.05, 0.05), (0.012, 0.012))}
    rows = summarise_push([condition], _push_results(condition, errors))
    moves = summarise_targets(((0.5, 0.5, 3.1), (0.5, 0.5, -3.1)), [
        (ModelSpec("gating", "default"), "", TargetOutcome(i, 0, True, 700 + i, 0, 0))
        for i in range(2)], 3000)
    result = {"draw": 0, "folds": 2, "conditions": rows, "move_to_target": moves,
              "goals": {"gating/default": suite_goals(rows, moves, "gating/default")}}
    figure = edge_figure(tmp_path, rows)
    assert figure == EDGE_FIGURE and (tmp_path / figure).stat().st_size > 0
    text = write_suite_report(tmp_path, result, [figure]).read_text()
    assert "| nearest_neighbour | 0.0500 | – |" in text
    assert "| gating/default | 0.0300 | -0.0200 (2/2) | 0.0115 | -0.0005 (1/2) |" in text
    assert "| interaction/thesis |" in text
    assert "| gating/default | exact | 2/2 | 700.5 |" in text
    assert "n5_orientation_share" in text  # the missed goal is named
    saved = json.loads(write_suite_results(tmp_path, result).read_text())
    assert saved["conditions"][0]["models"]["gating/default"]["n5"]["position"][
        "per_fold"] == pytest.approx([0.02, 0.04])


def test_the_suite_refuses_bags_and_a_run_without_the_baseline(tmp_path, capsys):
    from pushlearn_models.evaluation.cli import main

    out = tmp_path / "out"
    assert main(["--suite", "generalisation", "--out", str(out), str(tmp_path)]) == 2
    assert "--suite runs on its own" in capsys.readouterr().err
    assert main(["--suite", "generalisation", "--out", str(out),
                 "--models", "gating/default"]) == 2
    assert "keep nearest_neighbour in --models" in capsys.readouterr().err
    assert not out.exists()
