"""Offline evaluation of damaged, unfinished and cut bags: one line each, no traceback."""

import dataclasses
import json

import pytest
from evaluation_helpers import write_bag
from pushlearn_models.evaluation import inprocess, protocol
from pushlearn_models.evaluation.cli import main as evaluate_main

SHORT = 40  # frames per run


@pytest.fixture(scope="module")
def runs():
    plan = [dataclasses.replace(s, frames=SHORT) for s in protocol.fixed_training_plan(0)]
    return inprocess.simulate_plan(plan)


def _evaluate(bag, out, *options):
    return evaluate_main([str(bag), "--out", str(out), "--models", "nearest_neighbour",
                          "--workers", "1", "--no-figures", *options])


def _flip_a_chunk(bag):
    from pushlearn_bag.storage import scan_file

    (mcap_file,) = bag.glob("*.mcap")
    chunk = scan_file(mcap_file).chunks[0]
    data = bytearray(mcap_file.read_bytes())
    data[chunk.offset + chunk.length // 2] ^= 0xFF
    mcap_file.write_bytes(bytes(data))
    return chunk.number


def test_a_damaged_chunk_stops_the_evaluation_naming_it(tmp_path, runs, capsys):
    bag = tmp_path / "bag"
    write_bag(bag, runs)
    number = _flip_a_chunk(bag)
    assert _evaluate(bag, tmp_path / "out") == 2
    err = capsys.readouterr().err
    assert "damaged chunk(s)" in err and f"chunk {number} at byte" in err
    assert "Traceback" not in err and not (tmp_path / "out" / "results.json").exists()
    _evaluate(bag, tmp_path / "skipped", "--skip-damaged")
    err = capsys.readouterr().err
    assert f"skipped damaged chunk {number}" in err and "messages left out" in err


def test_a_bag_cut_before_the_test_runs_is_one_line(tmp_path, runs, capsys):
    bag = tmp_path / "bag"
    write_bag(bag, [r for r in runs if r.spec.role == protocol.TRAIN])
    assert _evaluate(bag, tmp_path / "out") == 2
    err = capsys.readouterr().err
    assert "incomplete experiment: no test run recorded for fixed_training fold 0" in err
    assert "nothing left to evaluate" in err and "Traceback" not in err


def test_a_run_cut_by_the_end_of_the_recording_is_left_out(tmp_path, runs, capsys):
    last = runs[-1]
    cut = dataclasses.replace(last, worlds=last.worlds[:11], actions=last.actions[:10])
    bag = tmp_path / "bag"
    write_bag(bag, [*runs[:-1], cut])
    assert _evaluate(bag, tmp_path / "out") == 0
    err = capsys.readouterr().err
    assert (f"the recording ends during run {last.spec.index} of fixed_training fold 0 "
            f"(10 of {SHORT} frames)") in err
    (row,) = json.loads((tmp_path / "out" / "results.json").read_text())["results"]
    assert row["metrics"]["runs"] == 20  # 21 test runs, the cut one left out


def test_a_single_mcap_file_evaluates_like_its_bag(tmp_path, runs):
    bag = tmp_path / "bag"
    write_bag(bag, runs)
    assert _evaluate(bag, tmp_path / "dir") == 0
    assert _evaluate(bag / "bag_0.mcap", tmp_path / "file") == 0
    rows = [json.loads((tmp_path / name / "results.json").read_text())["results"]
            for name in ("dir", "file")]
    assert [r["metrics"] for r in rows[0]] == [r["metrics"] for r in rows[1]]
