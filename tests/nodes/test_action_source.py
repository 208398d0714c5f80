"""Action sources of the model node: constant primitives (§5.2.1) and target pursuit with
the wrapped reach criterion (§5.3.1)."""

import math

import pytest
from pushlearn_models.action_source import (
    ONLINE,
    TEST,
    TRAIN,
    LearningMode,
    ScriptedRun,
    TargetPursuit,
    target_errors,
    validate_goal,
)
from pushlearn_models.core.state import Action, ObjectState, Target, WorldState


def world(block=(0.0, 0.25, 0.0)):
    return WorldState(frame=0, objects=(
        ObjectState("actuator", 0, 0, (0.025,) * 3, 0.0, 0.0),
        ObjectState("blue", 1, 1, (0.5, 0.1, 0.1), *block)))


def test_modes():
    assert LearningMode.from_code(TRAIN) == LearningMode(learn=True, open_loop=False)
    assert LearningMode.from_code(TEST) == LearningMode(learn=False, open_loop=True)
    assert LearningMode.from_code(ONLINE) == LearningMode(learn=True, open_loop=True)
    with pytest.raises(ValueError, match="unknown mode 7"):
        LearningMode.from_code(7)


def test_scripted_run_gives_its_action_for_exactly_n_frames():
    run = ScriptedRun(Action(0.0, 0.5), 3)
    actions = [run.next_action(world()) for _ in range(3)]
    assert actions == [Action(0.0, 0.5)] * 3 and run.done
    with pytest.raises(RuntimeError):
        run.next_action(world())
    with pytest.raises(ValueError):
        ScriptedRun(Action(0.0, 0.5), 0)
    with pytest.raises(ValueError):
        ScriptedRun(Action(math.nan, 0.5), 5)


def test_target_errors_wrap_yaw():
    w = world(block=(0.0, 0.25, -math.pi + 0.01))
    pos, ori, dist = target_errors(w, Target("blue", 0.3, 0.65, math.pi))
    assert pos == pytest.approx(0.5) and ori == pytest.approx(0.01)
    assert dist == pytest.approx(math.sqrt(0.25 + 0.0001))


@pytest.mark.parametrize("target, tolerance, frames, text", [
    (Target("blue", math.nan, 0.0, 0.0), 0.01, 10, "x not finite"),
    (Target("blue", 0.0, 0.0, math.inf), 0.01, 10, "yaw not finite"),
    (Target("blue", 10.5, -11.0, 0.0), 0.01, 10,
     "goal x 10.5, y -11 outside the workspace [-10, 10] m"),
    (Target("blue", 0.0, 0.0, 0.0), 0.0, 10, "tolerance must be > 0"),
    (Target("blue", 0.0, 0.0, 0.0), 0.01, 0, "max_frames must be > 0"),
    (Target("green", 0.0, 0.0, 0.0), 0.01, 10, "unknown object 'green' (known: actuator, blue)"),
])
def test_bad_goals_have_a_reason(target, tolerance, frames, text):
    assert text in validate_goal(target, tolerance, frames, world())


def test_goal_needs_a_world_and_a_good_goal_passes():
    assert validate_goal(Target("blue", 0, 0, 0), 0.01, 10, None) == "no world state received yet"
    assert validate_goal(Target("blue", 0.6, 0.7, -2.1), 0.01, 3000, world()) == ""
    assert validate_goal(Target("blue", -10.0, 10.0, 0.0), 0.01, 3000, world()) == ""


def test_pursuit_reaches_within_tolerance_and_gives_up_after_max_frames():
    calls = []

    def act(w, target):
        calls.append(target)
        return Action(0.1, 0.0)

    pursuit = TargetPursuit(Target("blue", 0.0, 0.25, 0.005), tolerance=0.01, max_frames=2)
    step = pursuit.step(world(), act)
    assert step.finished and step.reached and step.action is None and not calls
    far = TargetPursuit(Target("blue", 0.6, 0.7, 0.0), tolerance=0.01, max_frames=2)
    assert far.step(world(), act).action == Action(0.1, 0.0)
    assert far.step(world(), act).action == Action(0.1, 0.0)
    last = far.step(world(), act)
    assert last.finished and not last.reached and far.frames == 2 and len(calls) == 2
    assert last.position_error == pytest.approx(math.hypot(0.6, 0.45))


def test_scripted_run_starts_at_its_start_state_and_skips_stale_ones():
    run = ScriptedRun(Action(0.0, 0.5), 2, start=(4, 0))
    stale_run = WorldState(frame=150, run=3, objects=world().objects)
    assert not run.answers(stale_run)
    assert run.answers(WorldState(frame=0, run=4, objects=world().objects))
    assert run.answers(WorldState(frame=1, run=4, objects=world().objects))
    late = ScriptedRun(Action(0.0, 0.5), 2, start=(4, 3))
    assert not late.answers(WorldState(frame=2, run=4, objects=world().objects))
    assert late.answers(WorldState(frame=5, run=4, objects=world().objects))


def test_scripted_run_never_carries_over_into_another_run():
    run = ScriptedRun(Action(0.0, 0.5), 5, start=(4, 0))
    assert not run.left_behind(WorldState(frame=0, run=5, objects=world().objects))  # not begun
    assert run.answers(WorldState(frame=0, run=4, objects=world().objects))
    run.next_action(world())
    after_reset = WorldState(frame=0, run=5, objects=world().objects)
    assert not run.answers(after_reset) and run.left_behind(after_reset)
    free = ScriptedRun(Action(0.0, 0.5), 5)  # bound to the run of the first state it sees
    assert free.answers(WorldState(frame=7, run=2, objects=world().objects))
    assert free.answers(WorldState(frame=8, run=2, objects=world().objects))
    assert not free.answers(WorldState(frame=0, run=3, objects=world().objects))
    assert free.left_behind(WorldState(frame=0, run=3, objects=world().objects))
