"""Evaluating bags while further ones are recorded (evaluation.follow) gives the results of
evaluating all bags at once."""

import dataclasses
import json
import os
import subprocess
from pathlib import Path

import pytest
from evaluation_helpers import write_bag
from pushlearn_common.starter_watch import process_alive
from pushlearn_models.evaluation import follow, inprocess, offline, protocol
from pushlearn_models.evaluation.cli import _read_bag as read_bag
from pushlearn_models.evaluation.cli import main as evaluate_main

SHORT = 60  # frames per run


@pytest.fixture(scope="module")
def fixed_runs():
    plan = [dataclasses.replace(s, frames=SHORT) for s in protocol.fixed_training_plan(0)]
    return inprocess.simulate_plan(plan)


def _learning_curve_fold(runs, fold, model="", tests=True):
    """The fixed-training runs relabelled as one learning-curve fold; without tests, the
    training runs at 0.0 and 0.18 only (a stream of its own)."""
    chosen = runs if tests else [r for r in runs if r.spec.role == protocol.TRAIN][1:]
    return [dataclasses.replace(r, spec=dataclasses.replace(
        r.spec, experiment="learning_curve", fold=fold, model=model)) for r in chosen]


class _Done:
    def __init__(self, value):
        self.value = value

    def ready(self):
        return True

    def get(self):
        return self.value


class _InlinePool:
    """apply_async that runs the task at once (the order of events is the test's)."""

    def __init__(self):
        self.tasks = []

    def apply_async(self, function, args):
        self.tasks.append(args[0])
        return _Done(function(*args))


def _batch(runs, models):
    return offline.evaluate_push_groups(offline.share_test_runs(offline.group_runs(runs)),
                                        models, (1, 3), workers=1)


def _errors(results):
    return [(key, model.label, point["n"], [(o.fold, o.errors) for o in point["outcomes"]])
            for key, model, points in results for point in points]


def test_bag_list_yields_complete_lines_until_end(tmp_path):
    path = tmp_path / "bags"
    bags = follow.BagList(path)
    assert bags.new_entries() == [] and not bags.ended  # no list yet
    path.write_text("a/bag\nb/ba")
    assert bags.new_entries() == [Path("a/bag")]  # "b/ba" waits for its newline
    with open(path, "a") as stream:
        stream.write("g\n\nEND\nc/bag\n")
    assert bags.new_entries() == [Path("b/bag")]  # nothing after END
    assert bags.ended


def test_folds_are_evaluated_as_their_bags_arrive_and_reused(fixed_runs, monkeypatch):
    bags = {"fold0": _learning_curve_fold(fixed_runs, 0),
            "fold1": _learning_curve_fold(fixed_runs, 1, tests=False)}
    pool = _InlinePool()
    evaluation = follow._Evaluation(pool, lambda task: (task[0], bags[task[0]], None),
                                    [offline.BASELINE], (1, 3), None)
    evaluation.add_bag("fold1")
    evaluation.collect()
    assert [t[0] for t in pool.tasks] == ["fold1"]  # read; no test runs to share yet
    evaluation.add_bag("fold0")
    evaluation.collect()
    evaluation.collect()
    evaluated = sorted(t[0][2] for t in pool.tasks if isinstance(t[0], tuple))
    assert evaluated == [0, 1]  # fold 1 with fold 0's test runs
    assert not evaluation.busy
    runs = evaluation.runs()
    assert [r.spec.fold for r in runs] == [0] * 24 + [1] * 2  # by bag path

    def no_evaluation(*args, **kwargs):
        raise AssertionError("a fold was evaluated twice")

    monkeypatch.setattr(offline, "run_tasks", no_evaluation)
    groups = offline.share_test_runs(offline.group_runs(runs))
    reused = offline.evaluate_push_groups(groups, [offline.BASELINE], (1, 3), workers=1,
                                          known=evaluation.known)
    monkeypatch.undo()
    assert _errors(reused) == _errors(_batch(runs, [offline.BASELINE]))


def test_a_fold_that_shared_the_wrong_tests_is_evaluated_again(fixed_runs):
    """Fold 2 first gets fold 1's test runs; once fold 0 arrives, all bags together give it
    fold 0's (recorded by another model, so another stream): the head start is dropped."""
    bags = {"a": _learning_curve_fold(fixed_runs, 1, model="interaction/default")
            + _learning_curve_fold(fixed_runs, 2, tests=False),
            "b": _learning_curve_fold(fixed_runs, 0, model="gating/default")}
    evaluation = follow._Evaluation(_InlinePool(), lambda task: (task[0], bags[task[0]], None),
                                    [offline.BASELINE], (3,), None)
    evaluation.add_bag("a")
    evaluation.collect()
    evaluation.add_bag("b")
    evaluation.collect()
    runs = evaluation.runs()
    groups = offline.share_test_runs(offline.group_runs(runs))
    unique, _ = offline.distinct_push_folds(groups)
    missing = [key for signature, (key, _) in unique.items()
               if (signature, offline.BASELINE.label) not in evaluation.known]
    assert missing == [("learning_curve", "", 2, None)]
    reused = offline.evaluate_push_groups(groups, [offline.BASELINE], (3,), workers=1,
                                          known=evaluation.known)
    batch = offline.evaluate_push_groups(groups, [offline.BASELINE], (3,), workers=1)
    assert _errors(reused) == _errors(batch)


def test_unreadable_bag_is_a_follow_error(tmp_path):
    evaluation = follow._Evaluation(_InlinePool(), lambda task: (task[0], [], "no runs"),
                                    [offline.BASELINE], (3,), None)
    evaluation.add_bag(tmp_path / "empty")
    with pytest.raises(follow.FollowError, match="empty: no runs"):
        evaluation.collect()


def test_evaluate_follow_writes_the_results_of_a_batch_evaluation(tmp_path, fixed_runs):
    write_bag(tmp_path / "fold0" / "bag", _learning_curve_fold(fixed_runs, 0))
    write_bag(tmp_path / "fold1" / "bag", _learning_curve_fold(fixed_runs, 1, tests=False))
    listed = tmp_path / "finished_bags"
    listed.write_text(f"{tmp_path / 'fold1' / 'bag'}\n{tmp_path / 'fold0' / 'bag'}\nEND\n")
    common = ["--models", "nearest_neighbour", "--n", "1,3", "--workers", "1", "--no-figures"]
    assert evaluate_main(["--follow", str(listed), "--out", str(tmp_path / "followed"),
                          *common]) == 0
    assert evaluate_main([str(tmp_path / "fold0" / "bag"), str(tmp_path / "fold1" / "bag"),
                          "--out", str(tmp_path / "batch"), *common]) == 0
    followed = json.loads((tmp_path / "followed" / "results.json").read_text())
    batch = json.loads((tmp_path / "batch" / "results.json").read_text())
    assert followed["results"] == batch["results"]
    assert followed["sources"] == batch["sources"]
    assert [(r["n"], r["folds"]) for r in batch["results"]] == [(1, 2), (3, 1)]


def test_evaluate_follow_reports_a_bad_listed_bag(tmp_path, capsys):
    listed = tmp_path / "finished_bags"
    listed.write_text(f"{tmp_path / 'missing'}\nEND\n")
    assert evaluate_main(["--follow", str(listed), "--out", str(tmp_path / "o"),
                          "--models", "nearest_neighbour", "--workers", "1"]) == 2
    assert f"evaluate: {tmp_path / 'missing'}:" in capsys.readouterr().err


def test_follow_stops_when_the_list_writer_ended_without_end(tmp_path, fixed_runs):
    """A killed reproduce.sh never writes END: the follower stops with an error at once
    instead of waiting for ever; a list that has its END line is read whole regardless."""
    write_bag(tmp_path / "fold0" / "bag", _learning_curve_fold(fixed_runs, 0))
    listed = tmp_path / "finished_bags"
    listed.write_text(f"{tmp_path / 'fold0' / 'bag'}\n")
    with pytest.raises(follow.FollowError, match="ended before its 'END' line"):
        follow.follow_bags(listed, read_bag, [offline.BASELINE], (3,), workers=1,
                           writer_alive=lambda: False)
    listed.write_text(f"{tmp_path / 'fold0' / 'bag'}\nEND\n")
    bags, runs, _ = follow.follow_bags(listed, read_bag, [offline.BASELINE], (3,),
                                       workers=1, writer_alive=lambda: False)
    assert bags == [tmp_path / "fold0" / "bag"] and runs


def test_evaluate_follow_with_a_dead_writer_pid_exits_with_an_error(tmp_path, capsys):
    gone = _ended_pid()
    listed = tmp_path / "finished_bags"
    listed.write_text("")
    assert evaluate_main(["--follow", str(listed), "--writer-pid", str(gone), "--out",
                          str(tmp_path / "o"), "--models", "nearest_neighbour",
                          "--workers", "1"]) == 2
    assert "ended before its 'END' line" in capsys.readouterr().err
    assert process_alive(os.getpid())


def _ended_pid() -> int:
    """The pid of a child that has exited and been reaped (not reused this soon)."""
    child = subprocess.Popen(["true"])
    child.wait()
    return child.pid
