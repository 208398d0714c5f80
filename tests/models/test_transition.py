"""The rule that decides what a transition is learned with (core.transition), and the offline
replay obeying it."""

import pytest
from pushlearn_common.applied_status import (
    APPLIED_ANSWERED,
    APPLIED_CAPPED,
    APPLIED_NON_FINITE,
    APPLIED_NONE,
    APPLIED_RESTORED,
    APPLIED_TIMED_OUT,
    APPLIED_UNSUPPORTED,
)
from pushlearn_models.core.state import (
    CMD_GRAB,
    CMD_MOVE,
    CMD_NOTHING,
    CMD_RELEASE,
    SHAPE_SPHERE,
    Action,
    AppliedAction,
    ObjectState,
    WorldState,
)
from pushlearn_models.core.transition import (
    CAPPED,
    NOT_APPLIED,
    OTHER_ACTION,
    Learnable,
    learnable_action,
)
from pushlearn_models.evaluation import protocol
from pushlearn_models.evaluation.offline import RecordedRun, predict_open_loop, train

PUSH = Action(0.0, 0.5, CMD_MOVE)


def _world(frame, y=0.0, applied=None):
    actuator = ObjectState("actuator", 0, SHAPE_SPHERE, (0.025,) * 3, 0.0, y)
    return WorldState(frame=frame, objects=(actuator,), applied=applied)


def _after(status, action):
    return _world(1, 0.005, AppliedAction(action, status))


def test_without_a_reported_applied_action_the_command_is_learned():
    assert learnable_action(PUSH, _world(1)) == Learnable(PUSH)
    assert learnable_action(None, _world(1)) == Learnable(None)


def test_an_answered_command_is_learned_with_the_applied_action():
    assert learnable_action(PUSH, _after(APPLIED_ANSWERED, PUSH)) == Learnable(PUSH)
    stop = Action(0.0, 0.0, CMD_NOTHING)
    assert learnable_action(stop, _after(APPLIED_ANSWERED, stop)) == Learnable(stop)
    # the command is not known yet (it comes after the frame): the applied action counts
    assert learnable_action(None, _after(APPLIED_ANSWERED, PUSH)) == Learnable(PUSH)


def test_a_capped_move_is_learned_with_the_capped_velocity():
    capped = Action(0.0, 0.5, CMD_MOVE)
    assert learnable_action(Action(0.0, 999.0), _after(APPLIED_CAPPED, capped)) == \
        Learnable(capped, CAPPED)


def test_another_applied_action_than_the_commanded_one_is_learned_as_applied():
    other = Action(0.3, 0.0, CMD_MOVE)
    assert learnable_action(PUSH, _after(APPLIED_ANSWERED, other)) == \
        Learnable(other, OTHER_ACTION)
    # NOTHING with a velocity: the actuator stood still
    stop = Action(0.0, 0.0, CMD_NOTHING)
    assert learnable_action(Action(0.0, 0.5, CMD_NOTHING), _after(APPLIED_ANSWERED, stop)) == \
        Learnable(stop, OTHER_ACTION)


@pytest.mark.parametrize("status, action", [
    (APPLIED_TIMED_OUT, Action(0.0, 0.0, CMD_NOTHING)),
    (APPLIED_UNSUPPORTED, Action(0.0, 0.0, CMD_GRAB)),
    (APPLIED_UNSUPPORTED, Action(0.0, 0.0, CMD_RELEASE)),
    (APPLIED_NON_FINITE, Action(0.0, 0.0, CMD_MOVE)),
    (APPLIED_NONE, Action(0.0, 0.0, CMD_NOTHING)),
    (APPLIED_RESTORED, Action(0.5, 0.0, CMD_MOVE)),  # the world was put back: nothing moved
    (APPLIED_ANSWERED, Action(0.0, 0.0, CMD_GRAB)),  # no simulator of ours answers so
])
def test_a_frame_the_command_did_not_move_is_not_learned(status, action):
    assert learnable_action(PUSH, _after(status, action)) == Learnable(None, NOT_APPLIED)


class RecordingModel:
    def __init__(self):
        self.learned = []

    def reset_episode(self):
        pass

    def learn(self, before, action, after):
        self.learned.append((before.frame, action, after.frame))

    def predict(self, world, action):
        return world


def _run(worlds, actions):
    spec = protocol.learning_curve_plan(0)[0]
    return RecordedRun(spec=spec, worlds=tuple(worlds), actions=tuple(actions))


def test_offline_training_and_online_prediction_learn_only_what_was_applied():
    worlds = [_world(0), _world(1, 0.005, AppliedAction(PUSH, APPLIED_ANSWERED)),
              _world(2, 0.005, AppliedAction(Action(0.0, 0.0, CMD_NOTHING), APPLIED_TIMED_OUT)),
              _world(3, 0.01, AppliedAction(PUSH, APPLIED_CAPPED)),
              _world(4, 0.01, AppliedAction(Action(0.0, 0.0, CMD_GRAB), APPLIED_UNSUPPORTED))]
    actions = [PUSH, PUSH, Action(0.0, 999.0), Action(0.0, 0.5, CMD_GRAB)]
    expected = [(0, PUSH, 1), (2, PUSH, 3)]
    model = RecordingModel()
    train(model, _run(worlds, actions))
    assert model.learned == expected
    model = RecordingModel()
    predict_open_loop(model, _run(worlds, actions), learn=True)
    assert model.learned == expected
    # a bag recorded before the applied action was reported: every command is learned
    model = RecordingModel()
    train(model, _run([_world(k) for k in range(5)], actions))
    assert [a for _, a, _ in model.learned] == actions
