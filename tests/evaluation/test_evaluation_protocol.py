"""Protocol values of thesis §5.2 and §5.3."""

import pytest
from pushlearn_models.evaluation import protocol as p


def test_push_test_offsets_are_the_21_positions_of_5_2_4():
    offsets = p.push_test_offsets()
    assert len(offsets) == 21
    assert offsets[0] == pytest.approx(-0.35) and offsets[-1] == pytest.approx(0.35)
    assert offsets[10] == pytest.approx(0.0)
    steps = [b - a for a, b in zip(offsets, offsets[1:], strict=False)]
    assert steps == pytest.approx([0.035] * 20)


def test_two_object_offsets_run_from_minus_0_8_to_0_4_in_0_06_steps():
    offsets = p.two_object_test_offsets()
    assert len(offsets) == 21
    assert offsets[0] == pytest.approx(-0.8) and offsets[-1] == pytest.approx(0.4)
    assert offsets[1] - offsets[0] == pytest.approx(0.06)


def test_random_training_offsets_are_uniform_in_range_and_prefix_consistent():
    long = p.random_train_offsets(seed=7, count=30)
    assert all(-0.25 <= o <= 0.25 for o in long)
    for n in p.LEARNING_CURVE_RUNS:
        assert p.random_train_offsets(seed=7, count=n) == long[:n]
    assert p.random_train_offsets(seed=8, count=30) != long
    assert len(set(long)) == 30


def test_learning_curve_plan_trains_then_tests_with_the_push_action():
    plan = p.learning_curve_plan(fold=3, train_runs=30)
    roles = [r.role for r in plan]
    assert roles == [p.TRAIN] * 30 + [p.TEST] * 21
    assert [r.index for r in plan] == list(range(51))
    assert all(r.action == (0.0, 0.5) and r.frames == 150 and r.start[1] == 0.0 for r in plan)
    assert [r.offset for r in plan[:30]] == list(p.random_train_offsets(3, 30))
    assert all(r.objects == {p.BLUE_BLOCK: (0.0, 0.25, 0.0)} for r in plan)


def test_fixed_online_and_two_object_plans():
    fixed = p.fixed_training_plan(0)
    assert [r.offset for r in fixed if r.role == p.TRAIN] == [-0.18, 0.0, 0.18]
    online = p.online_plan(0)
    assert len(online) == 21 and all(r.role == p.TEST for r in online)
    two = p.two_object_plan(0)
    assert len([r for r in two if r.role == p.TRAIN]) == 6
    assert two[0].objects[p.RED_BLOCK] == (-0.6, 0.35, 0.0)
    seven = p.two_object_plan(0, separating_run=True)
    assert [r.offset for r in seven if r.role == p.TRAIN][-1] == -0.35


def test_move_to_target_plan_has_eight_training_runs_and_the_target():
    plan = p.move_to_target_plan(target_index=3, repetition=2)
    assert [r.role for r in plan] == [p.TRAIN] * 8 + [p.TARGET]
    assert plan[1].start == (0.3, 0.25) and plan[1].action == (-0.5, 0.0)
    assert all(abs(r.action[0]) + abs(r.action[1]) == pytest.approx(0.5) for r in plan[:8])
    last = plan[-1]
    assert last.target == (0.6, -0.7, 3.1415) and last.start == (0.0, 0.0)
    assert last.frames == 3000 and last.fold == 2


def test_jitter_moves_the_start_within_5_mm_reproducibly():
    starts = {p.move_to_target_plan(0, rep, jitter=0.005)[-1].start for rep in range(10)}
    assert len(starts) == 10
    assert all(abs(x) <= 0.005 and abs(y) <= 0.005 for x, y in starts)
    assert p.move_to_target_plan(0, 4, jitter=0.005) == p.move_to_target_plan(0, 4, jitter=0.005)


def test_run_spec_json_round_trip_and_rejections():
    spec = p.move_to_target_plan(1, 0)[-1]
    assert p.RunSpec.from_json(spec.to_json()) == spec
    assert p.parse_run_info(spec.to_json(run=12)) == (spec, 12)
    assert p.parse_run_info(spec.to_json()) == (spec, None)
    with pytest.raises(p.ProtocolError, match="not a run description"):
        p.RunSpec.from_json("{broken")
    with pytest.raises(p.ProtocolError, match="unknown experiment"):
        p.RunSpec(experiment="dance", role=p.TRAIN, index=0, fold=0, start=(0, 0))
    with pytest.raises(p.ProtocolError, match="target index"):
        p.move_to_target_plan(4, 0)
    with pytest.raises(p.ProtocolError, match="unknown push experiment"):
        p.push_plan("move_to_target", 0)
