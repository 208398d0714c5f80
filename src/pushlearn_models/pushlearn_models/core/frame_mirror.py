"""The mirror symmetry of a box's own frame, for learners whose inputs and outputs live in it.

A box on a plane with the same friction everywhere is symmetric about both axes of its own
frame (the symmetry group of a rectangle). Pushed at a point mirrored about its x axis
(y -> -y) it moves the mirrored way: the same forward speed, the opposite sideways speed
and the opposite turn. The thesis expresses the relative interaction features in the
object's frame for the same reason, so that one learned push serves every pose of the
object (§3.2.2, §4.3.1 "transformed into the local coordinate frame of the reference
object"); mirroring goes one step further and lets a push learned on one side of the block
serve the other side as well.

``FrameMirror.canonical`` maps an input into its canonical half (or quadrant): the one where
the chosen key inputs (the actuator's position in the object's frame) are not negative.
A learner then learns and predicts in that half only; each observed transition is learned
once, expressed in the mirrored frame, so nothing is learned that did not happen. A
reflection is its own inverse: the output signs it returns take a change from the real
frame into the canonical one and back.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

# "x": about the object's x axis (y -> -y), "y": about its y axis (x -> -x), "xy": both
MIRROR_AXES = ("none", "x", "y", "xy")


class Reflection:
    """One reflection of the object's frame: applied where ``inputs[key] < 0``;
    ``inputs`` / ``outputs``: the columns that change sign under it."""

    def __init__(self, n_inputs: int, n_outputs: int, key: int, inputs: Sequence[int],
                 outputs: Sequence[int]):
        if key not in inputs:
            raise ValueError("a reflection's key input must change sign under it")
        self.key, self.n_inputs, self.n_outputs = key, n_inputs, n_outputs
        self.flipped_inputs, self.flipped_outputs = tuple(inputs), tuple(outputs)
        self.input_signs = np.ones(n_inputs)
        self.input_signs[list(inputs)] = -1.0
        self.output_signs = np.ones(n_outputs)
        self.output_signs[list(outputs)] = -1.0

    def extended(self, n_more: int, flipped: Sequence[int]) -> Reflection:
        """The same reflection for inputs with ``n_more`` columns appended, of which
        ``flipped`` (0 = the first appended) change sign as well."""
        return Reflection(self.n_inputs + n_more, self.n_outputs, self.key,
                          (*self.flipped_inputs, *(self.n_inputs + i for i in flipped)),
                          self.flipped_outputs)


class FrameMirror:
    """The reflections of an object's frame a learner folds its inputs with."""

    def __init__(self, reflections: Sequence[Reflection]):
        self.reflections = tuple(reflections)
        self._identity = np.ones(self.reflections[0].n_outputs)

    def canonical(self, inputs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``inputs`` in the canonical half (quadrant) and the output signs of the
        reflections applied (multiply a real change by them to get the canonical one, and a
        canonical prediction by them to get the real one)."""
        in_signs, out_signs = None, self._identity
        for reflection in self.reflections:
            if inputs[reflection.key] < 0.0:
                in_signs = (reflection.input_signs if in_signs is None
                            else in_signs * reflection.input_signs)
                out_signs = out_signs * reflection.output_signs
        if in_signs is None:
            return inputs, out_signs
        return inputs * in_signs, out_signs

    def extended(self, n_more: int, flipped: dict[int, Sequence[int]]) -> FrameMirror:
        """The mirror for inputs with ``n_more`` columns appended; ``flipped[key]``: the
        appended columns that change sign under the reflection keyed on input ``key``."""
        return FrameMirror([r.extended(n_more, flipped.get(r.key, ()))
                            for r in self.reflections])


def folded(mirror: FrameMirror | None, inputs: np.ndarray):
    """``inputs`` in a learner's half (quadrant) of the object's frame and the signs that
    take its outputs there and back: ``mirror.canonical``, or the inputs as they are and 1
    without a mirror."""
    return (inputs, 1.0) if mirror is None else mirror.canonical(inputs)


def axis_mirror(axes: str, n_inputs: int, n_outputs: int,
                flips: dict[str, tuple[int, Sequence[int], Sequence[int]]]) -> FrameMirror | None:
    """The mirror about the object's axes named in ``axes`` (``MIRROR_AXES``) that
    ``flips`` holds; None where none is left. ``flips[axis]``: (key input, inputs, outputs
    that change sign) of the reflection about that axis ("x": y -> -y, "y": x -> -x)."""
    if axes not in MIRROR_AXES:
        raise ValueError(f"mirror axes must be one of {', '.join(MIRROR_AXES)}, not {axes!r}")
    reflections = [Reflection(n_inputs, n_outputs, *flips[axis])
                   for axis in ("x", "y") if axis in axes and axis in flips]
    return FrameMirror(reflections) if reflections else None


def local_change_mirror(inputs: Sequence[int], positions: tuple[int, int],
                        velocities: tuple[int, int], axes: str) -> FrameMirror | None:
    """The mirror of a learner from the relative features at ``inputs`` (feature indices,
    ``core.features``) to a local change [dx, dy, dyaw] (eq. 4.4). ``positions`` /
    ``velocities``: the feature indices of the actuator's (rel_x, rel_y) / (rel_vx, rel_vy)
    in the object's frame; the position's sign decides each reflection. None for "none"."""
    column = {feature: i for i, feature in enumerate(inputs)}
    flips = {}
    # about the x axis: y, vy, dy and dyaw change sign; about the y axis: x, vx, dx, dyaw
    for axis, position, velocity, changed in (("x", positions[1], velocities[1], (1, 2)),
                                              ("y", positions[0], velocities[0], (0, 2))):
        if axis not in axes:
            continue
        if position not in column:
            raise ValueError(f"mirroring about the {axis} axis needs feature {position} "
                             "among the inputs")
        flipped = [column[f] for f in (position, velocity) if f in column]
        flips[axis] = (column[position], flipped, changed)
    return axis_mirror(axes, len(inputs), 3, flips)
