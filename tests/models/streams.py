"""Scripted streams shared by the model tests (no physics): the actuator sphere (radius
0.025 m) and the blue block (0.5 x 0.1 m), world states built directly from poses, and the
learn / open-loop helpers of the Push Task (§5.2.1)."""

from itertools import pairwise

from pushlearn_models.core.state import SHAPE_BOX, SHAPE_SPHERE, Action, ObjectState, WorldState

DT = 0.01
RADIUS = 0.025
HALF_DEPTH = 0.05
PUSH = Action(0.0, 0.5)


def make_world(frame, run, act_xy, block_xy, act_v=(0.0, 0.0), block_v=(0.0, 0.0), yaw=0.0):
    """Actuator at ``act_xy`` and the blue block at ``block_xy`` with yaw ``yaw``."""
    actuator = ObjectState("actuator", 0, SHAPE_SPHERE, (RADIUS,) * 3, act_xy[0], act_xy[1],
                           0.0, act_v[0], act_v[1])
    block = ObjectState("blue", 1, SHAPE_BOX, (0.5, 0.1, 0.1), block_xy[0], block_xy[1], yaw,
                        block_v[0], block_v[1])
    return WorldState(frame=frame, objects=(actuator, block), run=run, time=frame * DT)


def learn_run(model, states, action=PUSH):
    """Learn every consecutive pair of ``states`` under ``action``."""
    for before, after in pairwise(states):
        model.learn(before, action, after)


def rollout(model, start, frames, action=PUSH):
    """``start`` and ``frames`` open-loop predictions, each fed back as the next input."""
    predicted = [start]
    for _ in range(frames):
        predicted.append(model.predict(predicted[-1], action))
    return predicted
