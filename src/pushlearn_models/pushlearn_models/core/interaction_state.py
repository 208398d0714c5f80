"""Pairwise interaction states, episodes and changed-feature sets (thesis §3.2, §4.2.1, §4.2.2).

An interaction state describes one object pair in the coordinate frame of its *reference*
object (Table 4.2)::

    [id_ref, id_other, ref_x, ref_y, ref_yaw, other_x, other_y, other_yaw]

A freshly computed state has ``ref_x = ref_y = ref_yaw = 0``; the fields exist because the
forward models predict how they change. Besides the features, a state keeps the transform
``T`` of its reference frame (eq. 4.1), its inverse and the reference's global yaw, which is
everything needed to turn a predicted state back into object states (eq. 4.3).

Every orientation feature and difference is wrapped to (-pi, pi] (the thesis's features are
not, §6.2).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .state import ObjectState, WorldState, wrap_angle

FEATURE_NAMES = (
    "id_ref", "id_other", "ref_x", "ref_y", "ref_yaw", "other_x", "other_y", "other_yaw",
)
N_FEATURES = len(FEATURE_NAMES)
REF_POSITION = slice(2, 4)
REF_YAW = 4
OTHER_POSITION = slice(5, 7)
OTHER_YAW = 7
ORIENTATION_FEATURES = (REF_YAW, OTHER_YAW)
# The features that describe the reference object's own pose: a move-to-target goal only
# constrains these (§4.2.3).
REFERENCE_POSE_FEATURES = (2, 3, 4)


def _rigid(c: float, s: float, x: float, y: float) -> np.ndarray:
    """The homogeneous transform of a rotation (c = cos, s = sin) and a translation."""
    return np.array(((c, -s, x), (s, c, y), (0.0, 0.0, 1.0)))


def _inverse_translation(c: float, s: float, x: float, y: float) -> tuple[float, float]:
    """The translation -R^T p of T^-1 for T = (R(c, s), p = (x, y))."""
    return -(c * x + s * y), s * x - c * y


def frame_transform(x: float, y: float, yaw: float) -> np.ndarray:
    """Homogeneous transform T from a frame at (x, y, yaw) to the world frame (eq. 4.1)."""
    return _rigid(math.cos(yaw), math.sin(yaw), x, y)


def invert_transform(transform: np.ndarray) -> np.ndarray:
    """T^-1 of a rigid planar transform, in closed form (R^T, -R^T p)."""
    (c, _, x), (s, _, y), _ = transform.tolist()
    return _rigid(c, -s, *_inverse_translation(c, s, x, y))


def _apply(transform: np.ndarray, x: float, y: float) -> tuple[float, float]:
    """Transform the point (x, y) with homogeneous coordinates (eqs. 4.2, 4.3). Plain
    floats: the same products and sums as on the array's elements, without numpy scalars."""
    (a, b, tx), (c, d, ty), _ = transform.tolist()
    return a * x + b * y + tx, c * x + d * y + ty


@dataclass(frozen=True, eq=False)
class InteractionState:
    """One object pair seen from the reference object (Table 4.2, §4.2.1).

    ``features`` may hold a *predicted* state: then its poses are expressed in the frame of
    the state it was predicted from, whose ``transform``/``yaw`` it keeps (§3.2.2).
    """

    reference: str
    other: str
    features: np.ndarray
    transform: np.ndarray
    inverse: np.ndarray
    yaw: float

    @property
    def key(self) -> tuple[str, str]:
        return (self.reference, self.other)

    @classmethod
    def from_objects(cls, reference: ObjectState, other: ObjectState,
                     decimals: int | None = None) -> InteractionState:
        """The interaction state of ``other`` relative to ``reference`` (eqs. 4.1, 4.2);
        ``decimals`` rounds the relative position, as the reference implementation rounds
        every transformed position (§5.1.2: 3 decimals)."""
        # frame_transform, invert_transform and _apply(inverse, ...) on the same floats
        c, s = math.cos(reference.yaw), math.sin(reference.yaw)
        x, y = float(reference.x), float(reference.y)
        ix, iy = _inverse_translation(c, s, x, y)
        ox, oy = float(other.x), float(other.y)
        features = np.array((reference.id, other.id, 0.0, 0.0, 0.0, c * ox + s * oy + ix,
                             -s * ox + c * oy + iy, wrap_angle(other.yaw - reference.yaw)),
                            dtype=float)
        if decimals is not None:
            np.round(features[OTHER_POSITION], decimals, out=features[OTHER_POSITION])
        return cls(reference.name, other.name, features, _rigid(c, s, x, y),
                   _rigid(c, -s, ix, iy), float(reference.yaw))

    def with_features(self, features: np.ndarray) -> InteractionState:
        """The same pair and frame holding other (e.g. predicted) features."""
        return InteractionState(self.reference, self.other, np.asarray(features, dtype=float),
                                self.transform, self.inverse, self.yaw)

    def to_local(self, vx: float, vy: float) -> np.ndarray:
        """A global vector (e.g. an action's velocity) in the reference frame; translation
        does not apply to vectors (§4.2.3)."""
        return self.inverse[:2, :2] @ np.array([vx, vy], dtype=float)

    def to_global(self, local: Sequence[float]) -> np.ndarray:
        """A vector of the reference frame in world coordinates."""
        return self.transform[:2, :2] @ np.asarray(local, dtype=float)

    def point_to_global(self, local: Sequence[float]) -> np.ndarray:
        """A point of the reference frame in world coordinates (eq. 4.3)."""
        return np.array(_apply(self.transform, float(local[0]), float(local[1])))

    def reference_pose(self) -> tuple[float, float, float]:
        """Global (x, y, yaw) of the reference object held in the features (eq. 4.3)."""
        _, _, ref_x, ref_y, ref_yaw, _, _, _ = self.features.tolist()
        return (*_apply(self.transform, ref_x, ref_y), wrap_angle(ref_yaw + self.yaw))

    def other_pose(self, relative_yaw: bool = False) -> tuple[float, float, float]:
        """Global (x, y, yaw) of the second object held in the features (eq. 4.3).

        ``relative_yaw``: the orientation feature is relative to the reference object's
        (predicted) orientation, as ``episode_difference`` with ``relative_other_yaw``
        learns it; else relative to the frame's orientation ``yaw``."""
        _, _, _, _, ref_yaw, other_x, other_y, other_yaw = self.features.tolist()
        frame_yaw = self.yaw + ref_yaw if relative_yaw else self.yaw
        return (*_apply(self.transform, other_x, other_y), wrap_angle(other_yaw + frame_yaw))


def episode_difference(pre: InteractionState, post: InteractionState,
                       relative_other_yaw: bool = False) -> np.ndarray:
    """The difference vector d = Post* - Pre of an episode (eqs. 4.4, 4.5).

    ``Post`` is first brought into the frame of ``Pre``: positions via T_pre^-1 T_post,
    orientations by adding Post's and subtracting Pre's reference yaw (§4.2.2); orientation
    differences are wrapped to (-pi, pi].

    ``relative_other_yaw``: the second object's orientation (Table 4.2: "relative
    orientation of the second object") is compared as it is, relative to the reference
    object in each state, as the thesis's reference implementation computes its episodes
    (only the reference object's own orientation is brought into Pre's frame). A block
    turning by a pushes the actuator's relative orientation by -a, so d_7 = -d_4. Else the
    second object's orientation is brought into Pre's frame like the reference's, and
    d_7 is the change of its own orientation.
    """
    if pre.key != post.key:
        raise ValueError(f"episode between different pairs: {pre.key} and {post.key}")
    relative = pre.inverse @ post.transform
    pre_values, post_values = pre.features.tolist(), post.features.tolist()
    post_star = post.features.copy()
    post_star[REF_POSITION] = _apply(relative, *post_values[REF_POSITION])
    post_star[OTHER_POSITION] = _apply(relative, *post_values[OTHER_POSITION])
    difference = post_star - pre.features
    for index in ORIENTATION_FEATURES:
        if relative_other_yaw and index == OTHER_YAW:
            difference[index] = wrap_angle(post_values[index] - pre_values[index])
        else:
            difference[index] = wrap_angle(
                post_values[index] + post.yaw - pre.yaw - pre_values[index])
    return difference


def changed_features(difference: np.ndarray, noise: float) -> tuple[int, ...]:
    """The set S of feature indices with |Pre(f) - Post*(f)| > eps_noise (eq. 3.2)."""
    if not noise >= 0.0:
        raise ValueError(f"the noise threshold must be >= 0, got {noise}")
    return tuple(int(i) for i in np.flatnonzero(np.abs(difference) > noise))


@dataclass(frozen=True, eq=False)
class Episode:
    """Pre state, performed action and resulting state of one pair (§4.2.2)."""

    pre: InteractionState
    action: tuple[float, float]
    post: InteractionState
    difference: np.ndarray

    @classmethod
    def observe(cls, pre: InteractionState, action: tuple[float, float],
                post: InteractionState, relative_other_yaw: bool = False) -> Episode:
        return cls(pre, action, post, episode_difference(pre, post, relative_other_yaw))


def interaction_states(world: WorldState, actuator: str,
                       decimals: int | None = None) -> dict[tuple[str, str], InteractionState]:
    """All interaction states of a world: every object but the actuator is a reference object,
    paired with every other object, the actuator included (§4.2.1); ``decimals`` as in
    ``InteractionState.from_objects``."""
    states = {}
    for reference in world.objects:
        if reference.name == actuator:
            continue
        for other in world.objects:
            if other.name != reference.name:
                state = InteractionState.from_objects(reference, other, decimals)
                states[state.key] = state
    return states


def finalize(world: WorldState, predicted: dict[tuple[str, str], InteractionState],
             actuator: str, frame: int | None = None, time: float | None = None,
             relative_other_yaw: bool = False) -> WorldState:
    """Object states extracted from predicted interaction states (§4.2.1, eq. 4.3), as the
    world of ``frame`` (default: the next) at ``time`` (default: the world's);
    ``relative_other_yaw``: the states' second-object orientation is relative to the
    predicted reference orientation (``episode_difference``).

    An object is taken from the states in which it is the reference — from its state with
    the actuator where there is one: in the thesis's world only the actuator moves objects,
    and a pair of two blocks holds no information about it (§3.2.4) — and an object that is
    never a reference (the actuator) from those in which it is the second object. Where
    several states remain (the thesis keeps whichever came last, which depends on the
    order), the one that moves the object most wins (‖(dx, dy, dyaw)‖; ties: the first),
    since objects do not move without an interaction. Objects without any interaction
    state keep their current state.
    """
    as_reference: dict[str, list[tuple[float, float, float]]] = {}
    with_actuator: dict[str, list[tuple[float, float, float]]] = {}
    for state in predicted.values():
        pose = state.reference_pose()
        as_reference.setdefault(state.reference, []).append(pose)
        if state.other == actuator:
            with_actuator.setdefault(state.reference, []).append(pose)
    never_reference = {obj.name for obj in world.objects if obj.name not in as_reference}
    as_other: dict[str, list[tuple[float, float, float]]] = {}
    if never_reference:
        for state in predicted.values():
            if state.other in never_reference:
                as_other.setdefault(state.other, []).append(state.other_pose(relative_other_yaw))
    objects = []
    for obj in world.objects:
        poses = (with_actuator.get(obj.name) or as_reference.get(obj.name)
                 or as_other.get(obj.name))
        if not poses:
            objects.append(obj)
        else:
            objects.append(obj.moved(*(poses[0] if len(poses) == 1 else
                                       _largest_change(obj, poses))))
    return WorldState(frame=world.frame + 1 if frame is None else frame,
                      objects=tuple(objects), run=world.run,
                      time=world.time if time is None else time)


def _largest_change(obj: ObjectState, poses: list[tuple[float, float, float]]):
    def change(pose):
        return math.hypot(pose[0] - obj.x, pose[1] - obj.y, wrap_angle(pose[2] - obj.yaw))

    return max(poses, key=change)
