"""Evaluation criteria of §5.2.2 and §5.3.2 on hand-made states."""

import math

import pytest
from evaluation_helpers import actuator, block, world
from pushlearn_models.core.state import Target
from pushlearn_models.evaluation import metrics as m


def test_prediction_errors_euclidean_and_wrapped_yaw():
    actual = world(150, actuator(0.0, 0.75), block(0.0, 0.8, 3.1))
    predicted = world(150, actuator(0.003, 0.754), block(0.03, 0.84, -3.1))
    errors = m.prediction_errors(predicted, actual)
    assert errors.position == pytest.approx(0.05)
    assert errors.orientation == pytest.approx(2 * math.pi - 6.2)  # across ±pi, not 6.2
    assert errors.actuator == pytest.approx(0.005)


def test_prediction_errors_take_the_worst_object():
    actual = world(1, actuator(0, 0), block(0, 0.25), block(-0.6, 0.35, name="red", oid=2))
    predicted = world(1, actuator(0, 0), block(0, 0.25), block(-0.6, 0.45, 0.2, "red", 2))
    errors = m.prediction_errors(predicted, actual)
    assert errors.position == pytest.approx(0.1) and errors.orientation == pytest.approx(0.2)
    assert errors.per_object["blue"] == (0.0, 0.0)


def test_moved_objects():
    start = world(0, actuator(0, 0), block(0, 0.25), block(-0.6, 0.35, name="red", oid=2))
    end = world(150, actuator(0, 0.75), block(0, 0.7, 0.3), block(-0.6, 0.3505, name="red",
                                                                  oid=2))
    assert m.moved_objects(start, end) == ("blue",)


def _outcome(offset, fold, position, orientation, interacting=True):
    return m.PushOutcome(offset, fold, interacting, m.PredictionErrors(
        position, orientation, 0.001, {"blue": (position, orientation)}))


def test_summary_pools_folds_and_separates_interacting_positions():
    outcomes = [_outcome(0.0, 0, 0.1, 0.2), _outcome(0.0, 1, 0.3, 0.4),
                _outcome(0.35, 0, 0.0, 0.0, False), _outcome(0.35, 1, 0.2, 0.0, False)]
    s = m.summarize_push(outcomes)
    assert s["all"]["position"]["mean"] == pytest.approx(0.15)
    assert s["all"]["position"]["std"] == pytest.approx(math.sqrt(0.0125))
    assert s["interacting"]["position"]["mean"] == pytest.approx(0.2)
    assert s["interacting"]["orientation"] == pytest.approx({"mean": 0.3, "std": 0.1, "n": 2})
    assert [p["offset"] for p in s["per_position"]] == [0.0, 0.35]
    assert s["per_position"][1]["position"]["mean"] == pytest.approx(0.1)
    assert s["per_position"][1]["interacting"] is False
    assert s["folds"] == 2 and s["runs"] == 4
    assert s["objects"]["blue"]["position"]["mean"] == pytest.approx(0.15)
    with pytest.raises(ValueError):
        m.summarize_push([])


def test_target_run_reached_at_first_frame_within_tolerance():
    target = Target("blue", 0.0, 0.3, 0.0)
    worlds = [world(i, actuator(0, 0), block(0.0, 0.25 + 0.01 * i)) for i in range(10)]
    out = m.score_target_run(target, worlds, 0, 0, tolerance=0.01, max_frames=3000)
    assert out.reached and out.frames == 5  # 0.3 - 0.25 - 0.01*5 = 0 < 0.01; frame 4: 0.01
    assert out.trace[0] == pytest.approx((0.05, 0.0))


def test_target_run_missed_records_residual_errors():
    target = Target("blue", 0.6, 0.7, 3.1415)
    worlds = [world(i, actuator(0, 0), block(0.0, 0.25, -3.1415)) for i in range(5)]
    out = m.score_target_run(target, worlds, 3, 1, tolerance=0.01, max_frames=4)
    assert not out.reached and out.frames == 4
    assert out.position_error == pytest.approx(math.hypot(0.6, 0.45))
    assert out.orientation_error == pytest.approx(2 * math.pi - 6.283, abs=1e-9)


def test_target_summary_matches_table_5_7_layout():
    outs = [m.TargetOutcome(0, r, r < 4, 2000 if r < 4 else 3000, 0.01, 0.002) for r in range(5)]
    outs += [m.TargetOutcome(1, r, True, 1000 + r, 0.0, 0.0) for r in range(5)]
    s = m.summarize_targets(outs, max_frames=3000)
    row = s["targets"][0]
    assert row["target"] == 1 and row["reached"] == 4
    assert row["residual_position"]["mean"] == pytest.approx(0.01)
    assert row["frames_all"]["mean"] == pytest.approx(2200.0)
    assert row["frames_reached"]["mean"] == pytest.approx(2000.0)
    assert s["reached"] == 9 and s["runs"] == 10
    assert s["targets"][1]["residual_position"]["n"] == 0
