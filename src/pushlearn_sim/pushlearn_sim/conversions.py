"""World snapshots (physics core) -> pushlearn_msgs/WorldState (thesis Appendix A.2, Table A.1).

``WorldStateBuilder`` fills the static fields of every ModelState (name, id, shape, scale)
once and only rewrites poses, velocities, contacts and the header per frame, which keeps the
lock-step loop fast. ``snapshot_to_world_state`` is the one-off version returning a new
message.
"""

from __future__ import annotations

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Vector3
from pushlearn_common.cdr import WORLD_FRAME, checked_pose_decimals, shape_code

from pushlearn_msgs.msg import Contact, ModelState, WorldState

from .physics import ObjectSpec, WorldSnapshot


def stamp_from_seconds(seconds: float) -> Time:
    """builtin_interfaces/Time of a simulated time in s (>= 0)."""
    nanoseconds = int(round(seconds * 1e9))
    return Time(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)


def model_state(spec: ObjectSpec) -> ModelState:
    """A ModelState with the static fields of one scenario object; pose at the origin."""
    sx, sy, sz = spec.scale
    return ModelState(name=spec.name, id=spec.id, is_static=spec.is_static,
                      shape=shape_code(spec.shape), scale=Vector3(x=sx, y=sy, z=sz))


class WorldStateBuilder:
    """Fills one WorldState message in place from each snapshot of the same world.

    ``pose_decimals`` rounds published positions and orientations (thesis §5.1.2 rounds to
    3 decimals); None publishes them unrounded. The message returned by ``build`` is reused
    by the next call: publish or copy it before building again.
    """

    def __init__(self, objects: tuple[ObjectSpec, ...], pose_decimals: int | None = None,
                 frame_id: str = WORLD_FRAME):
        self.objects = objects
        self.pose_decimals = checked_pose_decimals(pose_decimals)
        self.message = WorldState()
        self.message.header.frame_id = frame_id
        self.message.models = [model_state(spec) for spec in objects]

    def build(self, snapshot: WorldSnapshot) -> WorldState:
        if snapshot.objects is not self.objects and snapshot.objects != self.objects:
            raise ValueError("snapshot comes from a world with other objects than this builder")
        msg = self.message
        msg.header.stamp = stamp_from_seconds(snapshot.time)
        msg.frame = snapshot.frame
        msg.run = snapshot.run
        state = snapshot.state
        if self.pose_decimals is not None:
            state = state.copy()
            state[:, :7] = np.round(state[:, :7], self.pose_decimals)
        for model, row in zip(msg.models, state.tolist(), strict=True):
            position, orientation = model.pose.position, model.pose.orientation
            lin, ang = model.lin_vel, model.ang_vel
            (position.x, position.y, position.z, orientation.x, orientation.y, orientation.z,
             orientation.w, lin.x, lin.y, lin.z, ang.x, ang.y, ang.z) = row
        msg.contacts = [_contact(c) for c in snapshot.contacts]
        return msg


def _contact(point) -> Contact:
    contact = Contact(object_a=point.object_a, object_b=point.object_b,
                      normal_force=float(point.normal_force), distance=float(point.distance))
    contact.position.x, contact.position.y, contact.position.z = map(float, point.position)
    contact.normal.x, contact.normal.y, contact.normal.z = map(float, point.normal)
    return contact


def snapshot_to_world_state(snapshot: WorldSnapshot, pose_decimals: int | None = None,
                            frame_id: str = WORLD_FRAME) -> WorldState:
    """A new pushlearn_msgs/WorldState holding one snapshot."""
    return WorldStateBuilder(snapshot.objects, pose_decimals, frame_id).build(snapshot)
