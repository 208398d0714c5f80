"""The nearest-neighbour baseline (§2.3.2) on scripted streams."""

import math

import pytest
from evaluation_helpers import actuator, block, world
from pushlearn_models.core.state import Action, Target
from pushlearn_models.evaluation.baseline import NearestNeighbourModel

PUSH = Action(0.0, 0.5)


def _scripted_push(run=0, contact_frame=5, frames=12):
    """Actuator moves 5 mm per frame; from ``contact_frame`` on the block moves with it and
    turns by 0.01 rad per frame."""
    states = []
    for f in range(frames):
        pushed = max(0, f - contact_frame)
        states.append(world(f, actuator(0.0, 0.005 * f),
                            block(0.0, 0.25 + 0.005 * pushed, 0.01 * pushed), run=run))
    return states


def _train(model, states, action=PUSH):
    for a, b in zip(states, states[1:], strict=False):
        model.learn(a, action, b)


def test_untrained_baseline_predicts_no_change():
    model = NearestNeighbourModel()
    start = _scripted_push()[0]
    nxt = model.predict(start, PUSH)
    assert nxt.frame == 1
    assert [(o.x, o.y, o.yaw) for o in nxt.objects] == [(o.x, o.y, o.yaw)
                                                        for o in start.objects]


def test_open_loop_replay_of_a_seen_push_reproduces_it():
    model = NearestNeighbourModel()
    states = _scripted_push()
    _train(model, states)
    assert model.node_counts() == {"actuator transitions": 11, "object 1 transitions": 11}
    predicted = states[0]
    for _ in range(len(states) - 1):
        predicted = model.predict(predicted, PUSH)
    actual = states[-1].get("blue")
    got = predicted.get("blue")
    assert math.hypot(got.x - actual.x, got.y - actual.y) < 1e-9
    assert got.yaw == pytest.approx(actual.yaw)
    assert predicted.get("actuator").y == pytest.approx(0.055)


def test_nearest_situation_wins():
    model = NearestNeighbourModel()
    _train(model, _scripted_push())
    far = world(0, actuator(0.0, -1.0), block(0.0, 0.25))
    assert model.predict(far, PUSH).get("blue").y == 0.25  # like the free frames
    touching = world(0, actuator(0.0, 0.06), block(0.0, 0.25))
    moved = model.predict(touching, PUSH).get("blue")
    assert moved.y == pytest.approx(0.255) and moved.yaw == pytest.approx(0.01)


def test_resets_are_not_learned():
    model = NearestNeighbourModel()
    first, second = _scripted_push(run=0), _scripted_push(run=1)
    model.learn(first[-1], PUSH, second[0])  # the jump of a reset
    assert model.node_counts() == {"actuator transitions": 0}


def test_act_pushes_with_the_stored_push_when_at_its_start():
    model = NearestNeighbourModel()
    _train(model, _scripted_push())
    target = Target("blue", 0.0, 0.5, 0.0)
    at_start = world(0, actuator(0.0, 0.025), block(0.0, 0.25))  # a stored push start
    action = model.act(at_start, target)
    assert (action.vx, action.vy) == pytest.approx((0.0, 0.3))


def test_act_detours_around_the_block_instead_of_crossing_it():
    model = NearestNeighbourModel()
    _train(model, _scripted_push())
    target = Target("blue", 0.0, 0.5, 0.0)
    behind = world(0, actuator(0.0, 0.55), block(0.0, 0.25))  # far side of the block
    action = model.act(behind, target)
    assert abs(action.vx) > abs(action.vy)  # sideways, not straight through the block
    assert math.hypot(action.vx, action.vy) == pytest.approx(0.4)


def test_equally_near_transitions_are_averaged():
    """Every frame of a constant action is equally near: the actuator's predicted step is
    their mean, not the first one (a late first command must not bias every prediction)."""
    model = NearestNeighbourModel()
    steps = (0.0025, 0.005, 0.005, 0.005)
    y = 0.0
    for f, step in enumerate(steps):
        model.learn(world(f, actuator(0.0, y), block(0.0, 2.0)), PUSH,
                    world(f + 1, actuator(0.0, y + step), block(0.0, 2.0)))
        y += step
    nxt = model.predict(world(0, actuator(0.0, 0.0), block(0.0, 2.0)), PUSH)
    assert nxt.get("actuator").y == pytest.approx(sum(steps) / len(steps))


def test_detour_goes_round_the_grown_outline_via_its_corners():
    from pushlearn_models.evaluation.baseline import _detour

    obj = block(0.0, 0.25)
    # free straight path: no waypoint
    assert _detour(obj, actuator(-0.5, 0.0), (0.5, 0.0)) is None
    # behind the block, goal in front of it: first to a near corner of the outline grown
    # by radius 0.025 + clearance 0.02 + corner margin 0.005
    x, y = _detour(obj, actuator(0.0, 0.45), (0.0, 0.1))
    assert abs(x) == pytest.approx(0.3) and y == pytest.approx(0.35)
    # from that corner the way down the side is free up to the next corner
    x2, y2 = _detour(obj, actuator(x, y), (0.0, 0.1))
    assert (x2, y2) == pytest.approx((x, 0.15))


def test_a_repeated_query_is_answered_again_after_new_transitions():
    """The last answer is reused only until the memory grows: the actuator's move for the
    constant action is the mean over every stored frame of it, old and new."""
    model = NearestNeighbourModel()
    _train(model, _scripted_push())  # 11 frames of 5 mm
    start = _scripted_push()[0]
    assert model.predict(start, PUSH).get("actuator").y == pytest.approx(0.005)
    assert model.predict(start, PUSH).get("actuator").y == pytest.approx(0.005)
    longer = world(1, actuator(0.0, 0.016), block(0.0, 0.25))
    model.learn(start, PUSH, longer)  # one frame of 16 mm
    assert model.predict(start, PUSH).get("actuator").y == pytest.approx((11 * 0.005 + 0.016)
                                                                         / 12)
    sideways = Action(0.5, 0.0)
    model.learn(start, sideways, world(1, actuator(0.005, 0.0), block(0.0, 0.25)))
    moved = model.predict(start, sideways).get("actuator")
    assert (moved.x, moved.y) == pytest.approx((0.005, 0.0))  # another query, its own row
