"""``scripts/bench/bench_gating_variants.py --goals``: the issue-16 checks a variant misses
(``generalisation_run.suite_goals``), with their margins, on hand-made suite rows."""

import importlib.util
import sys
from pathlib import Path

import pytest
from pushlearn_models.evaluation.offline import BASELINE

_SPEC = importlib.util.spec_from_file_location(
    "bench_gating_variants",
    Path(__file__).resolve().parents[2] / "scripts" / "bench" / "bench_gating_variants.py")
bench = importlib.util.module_from_spec(_SPEC)
sys.modules[_SPEC.name] = bench  # its dataclass looks its module up there
_SPEC.loader.exec_module(bench)


def _model(n5_position, n5_orientation, diff_position=None, diff_orientation=None,
           nodes=50):
    n30 = {"position": {"mean": 0.01}, "orientation": {"mean": 0.02}, "nodes": nodes}
    if diff_position is not None:
        n30["vs_baseline"] = {"position": {"mean": diff_position},
                              "orientation": {"mean": diff_orientation}}
    return {"n5": {"position": {"mean": n5_position}, "orientation": {"mean": n5_orientation}},
            "n30": n30}


def _row(condition, preset):
    return {"condition": condition,
            "models": {BASELINE.label: _model(0.1, 0.2, nodes=9000), "preset": preset}}


PUSH = [
    # meets all five checks
    _row("benchmark", _model(0.05, 0.1, -0.002, -0.01)),
    # misses the N30 paired position difference by 0.00113 m and the N5 orientation share
    # (0.14 / 0.2 = 0.7 > 0.6)
    _row("yaw_1", _model(0.05, 0.14, 0.00113, -0.01)),
]


def test_missed_checks_lists_each_miss_with_its_margin():
    missed, total = bench.missed_checks(PUSH, {}, "preset")
    assert total == 10  # 5 checks per condition (N5 shares, N30 differences, node share)
    by_check = {(condition, check): (value, limit, margin)
                for condition, check, value, limit, margin in missed}
    assert set(by_check) == {("yaw_1", "n30_position_paired_diff"),
                             ("yaw_1", "n5_orientation_share")}
    value, limit, margin = by_check["yaw_1", "n30_position_paired_diff"]
    assert (value, limit) == (0.00113, 0.0)
    assert margin == pytest.approx(0.00113, abs=1e-12)
    value, limit, margin = by_check["yaw_1", "n5_orientation_share"]
    assert value == pytest.approx(0.7, abs=1e-12)
    assert margin == pytest.approx(0.1, abs=1e-12)


def test_missed_checks_include_move_to_target():
    moves = {"models": {"preset": {"exact": {"reached": 5, "runs": 6, "frames": 820.0,
                                             "mirrored_gap": None}}}}
    missed, total = bench.missed_checks(PUSH, moves, "preset")
    assert total == 13
    checks = {(condition, check) for condition, check, *_ in missed}
    assert {("move_to_target", "exact_reached"), ("move_to_target", "exact_frames"),
            ("move_to_target", "exact_mirrored_gap")} <= checks
    gap = next(m for m in missed if m[1] == "exact_mirrored_gap")
    assert gap[2] is None and gap[4] is None  # no pair reached: no margin to print


def test_print_goals_prints_the_count_and_the_misses(capsys):
    bench.print_goals(PUSH, {}, ["preset"])
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "preset: 2 of 10 checks missed"
    assert any("yaw_1" in line and "n30_position_paired_diff" in line
               and "margin +0.001130" in line for line in out[1:])
    assert not any("benchmark" in line for line in out)
