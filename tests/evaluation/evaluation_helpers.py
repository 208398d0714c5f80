"""Hand-made world states for the evaluation tests."""

from pushlearn_models.core.state import SHAPE_BOX, SHAPE_SPHERE, ObjectState, WorldState


def actuator(x, y):
    return ObjectState("actuator", 0, SHAPE_SPHERE, (0.025,) * 3, x, y)


def block(x, y, yaw=0.0, name="blue_block", oid=1, size=(0.5, 0.1, 0.1)):
    return ObjectState(name, oid, SHAPE_BOX, size, x, y, yaw)


def world(frame, *objects, run=0):
    return WorldState(frame=frame, objects=tuple(objects), run=run, time=0.01 * frame)
