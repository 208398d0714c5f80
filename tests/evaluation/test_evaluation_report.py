"""results.json rows and report.md: thesis numbers beside ours, missed goals quantified."""

import json

import pytest
from evaluation_helpers import actuator, block, world
from pushlearn_models.evaluation import report
from pushlearn_models.evaluation.metrics import PredictionErrors, PushOutcome, TargetOutcome
from pushlearn_models.evaluation.offline import ModelSpec
from pushlearn_models.evaluation.results import push_rows, target_rows


def _outcome(offset, fold, position, orientation):
    end = world(149, actuator(offset, 0.745), block(0.0, 0.8))
    return PushOutcome(offset, fold, abs(offset) < 0.275,
                       PredictionErrors(position, orientation, 0.0), end, end)


def _push_results():
    gating = ModelSpec("gating", "default")
    results = []
    for fold in range(2):
        key = ("learning_curve", "", fold, None)
        points = [{"n": 5, "outcomes": [_outcome(o, fold, 0.06, 0.2) for o in (-0.35, 0.0)],
                   "node_counts": {"gate": 10 + fold}},
                  {"n": 30, "outcomes": [_outcome(o, fold, 0.01, 0.03) for o in (-0.35, 0.0)],
                   "node_counts": {"gate": 20}}]
        results.append((key, gating, points))
    return results


def test_push_rows_pool_folds_per_model_and_n():
    rows, outcomes = push_rows(_push_results())
    assert [(r["model"], r["n"], r["folds"]) for r in rows] == [("gating/default", 5, 2),
                                                               ("gating/default", 30, 2)]
    assert rows[0]["metrics"]["all"]["position"]["mean"] == pytest.approx(0.06)
    assert rows[0]["metrics"]["interacting"]["position"]["n"] == 2
    assert rows[0]["node_counts"]["gate"] == {"mean": 10.5, "std": 0.5, "n": 2}
    assert len(outcomes[("learning_curve", "", "gating/default", 5)]) == 4


def test_report_puts_thesis_numbers_beside_ours_and_quantifies_misses(tmp_path):
    rows, outcomes = push_rows(_push_results())
    t_rows, t_outcomes = target_rows(
        [("", ModelSpec("gating", "default"),
          TargetOutcome(0, r, r > 0, 900 if r > 0 else 3000, 0.2, 0.1, ((0.3, 0.2),) * 3))
         for r in range(2)], max_frames=3000)
    meta = {"sources": ["bag_a"], "models": ["gating/default"]}
    figures = report.write_figures(tmp_path, rows, outcomes, t_outcomes)
    assert "learning_curve_gating.png" in figures and "target_traces_gating_default.png" in \
        figures
    assert "per_position_learning_curve_gating_default_n30.png" in figures  # largest N only
    assert "per_position_learning_curve_gating_default_n5.png" not in figures
    assert "end_configurations_learning_curve_N_30_gating_default.png" in figures
    text = report.write_report(tmp_path, rows + t_rows, meta, figures).read_text()
    assert "**missed by 0.010 m** (0.060 > 0.05)" in text  # N=5 goal: <= 0.05 m
    # both positions carry 0.06 m; -0.35 does not touch the block: half the error sum
    assert "- gating/default, N = 5: 50 % of the position error sum at positions without " \
        "contact; worst start offsets -0.350 m (0.060 m / 0.200 rad, no contact)" in text
    assert "met (≤ 0.015 m)" in text and "met (≤ 0.035 rad)" in text  # N=30
    assert "0.04 ± 0.03 / 0.1 ± 0.08" in text  # thesis §5.2.4, gating after 30 runs
    assert "0.029 / 0.074 (ours -0.019 / -0.044)" in text  # reference impl., 30 runs
    assert "| gating/default | 1 | 1/2 |" in text
    assert "4/5, 2271.0 (2088.8)" in text  # Table 5.7, target 1
    assert "| 19/20, 1678 frames on average | 20/20, ≈1120 frames |" in text  # Table 5.7
    assert "**1 runs short**" in text and "**missed by 100.0 frames**" in text
    path = report.write_results(tmp_path, rows + t_rows, meta)
    data = json.loads(path.read_text())
    assert data["sources"] == ["bag_a"]
    assert [r["experiment"] for r in data["results"]] == ["learning_curve"] * 2 + \
        ["move_to_target"]
    assert data["results"][2]["metrics"]["reached"] == 1
    # the target reached in all runs has no residual error: null, not NaN
    assert "NaN" not in path.read_text()
    assert data["results"][2]["metrics"]["targets"][0]["residual_position"]["mean"] == 0.2


def test_figures_drawn_on_two_workers_are_those_drawn_in_process(tmp_path):
    rows, outcomes = push_rows(_push_results())
    t_rows, t_outcomes = target_rows(
        [("", ModelSpec("gating", "default"),
          TargetOutcome(0, 0, True, 900, 0.2, 0.1, ((0.3, 0.2),) * 3))], max_frames=3000)
    (tmp_path / "one").mkdir()
    (tmp_path / "two").mkdir()
    alone = report.write_figures(tmp_path / "one", rows, outcomes, t_outcomes)
    shared = report.write_figures(tmp_path / "two", rows, outcomes, t_outcomes, workers=2)
    assert shared == alone and len(alone) == 4
    assert all((tmp_path / "two" / name).stat().st_size > 1000 for name in shared)


def test_push_rows_pair_every_learner_with_the_baseline_fold_by_fold(tmp_path):
    baseline = ModelSpec("nearest_neighbour")
    results = _push_results()
    for fold, position in enumerate((0.012, 0.008)):
        key = ("learning_curve", "", fold, None)
        results.append((key, baseline, [
            {"n": n, "outcomes": [_outcome(o, fold, e, 0.03) for o in (-0.35, 0.0)],
             "node_counts": {"object 1 transitions": 4500}}
            for n, e in ((5, 0.1), (30, position))]))
    rows, _ = push_rows(results)
    learner = next(r for r in rows if r["model"] == "gating/default" and r["n"] == 30)
    paired = learner["vs_baseline"]["position"]
    assert paired["per_fold"] == pytest.approx([0.01 - 0.012, 0.01 - 0.008])
    assert paired["folds_not_worse"] == 1 and paired["mean"] == pytest.approx(0.0)
    assert learner["vs_baseline"]["orientation"]["per_fold"] == pytest.approx([0.0, 0.0])
    assert "vs_baseline" not in next(r for r in rows if r["kind"] == "nearest_neighbour")
    text = report.write_report(tmp_path, rows, {"sources": [], "models": []}, []).read_text()
    assert "| +0.0000 / +0.0000 (1/2 folds not worse) |" in text
    assert "-0.0400 / +0.1700 (2/2 folds not worse)" in text  # N = 5: 0.06 vs 0.1 m
