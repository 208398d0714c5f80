"""Scripted streams shared by the model tests (no physics): the actuator sphere (radius
0.025 m) and the blue block (0.5 x 0.1 m), world states built directly from poses, and the
learn / open-loop helpers of the Push Task (§5.2.1)."""

from itertools import pairwise

from pushlearn_models.core.state import SHAPE_BOX, SHAPE_SPHERE, Action, ObjectState, WorldState

DT = 0.01
RADIUS = 0.025
HALF_DEPTH = 0.05
PUSH = Action(0.0, 0.5)
STEP = 0.005  # 0.5 m/s for 0.01 s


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


def push_run(offset=0.0, frames=150, run=0):
    """The actuator moves +y at 0.5 m/s from (offset, 0); from contact on it carries the
    block (front face at y = 0.2) along, 0.075 m ahead of its centre (0.05 + 0.025)."""
    ax, ay, by = offset, 0.0, 0.25
    states = []
    for frame in range(frames + 1):
        states.append(make_world(frame, run, (ax, ay), (0.0, by)))
        ay = round(ay + STEP, 9)
        by = max(by, round(ay + 0.075, 9))
    return states


def mirrored_about_the_block(state, centre_y=0.25):
    """``state`` reflected about the line y = ``centre_y`` (the block's axis at rest)."""
    actuator, block = state.get("actuator"), state.get("blue")
    return make_world(state.frame, state.run, (actuator.x, 2 * centre_y - actuator.y),
                      (block.x, 2 * centre_y - block.y), (actuator.vx, -actuator.vy),
                      (block.vx, -block.vy))
