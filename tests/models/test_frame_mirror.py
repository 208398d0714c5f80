"""core.frame_mirror: the mirror symmetry of a box's frame (the reflections of a rectangle)."""

from __future__ import annotations

import numpy as np
import pytest
from pushlearn_models.core.config import ConfigError, ModelConfig
from pushlearn_models.core.features import REL_VX, REL_VY, REL_X, REL_Y
from pushlearn_models.core.frame_mirror import (
    FrameMirror,
    Reflection,
    folded,
    local_change_mirror,
)

# the default gating predictor's inputs: closing, rel_x, rel_y, rel_vx, rel_vy
INPUTS = (3, 4, 5, 6, 7)


def mirror(axes):
    return local_change_mirror(INPUTS, (REL_X, REL_Y), (REL_VX, REL_VY), axes)


def test_an_input_on_the_canonical_side_is_kept():
    inputs = np.array([0.004, -0.06, 0.02, 0.005, -0.001])
    folded, signs = mirror("x").canonical(inputs)
    assert folded is inputs
    np.testing.assert_array_equal(signs, [1.0, 1.0, 1.0])


def test_mirroring_about_the_x_axis_flips_lateral_inputs_sideways_motion_and_turn():
    # actuator below the block's x axis, moving up: mirrored it stands above, moving down;
    # the closing speed and everything along x stay.
    inputs = np.array([0.004, -0.06, -0.02, 0.005, -0.001])
    folded, signs = mirror("x").canonical(inputs)
    np.testing.assert_array_equal(folded, [0.004, -0.06, 0.02, 0.005, 0.001])
    np.testing.assert_array_equal(signs, [1.0, -1.0, -1.0])
    change = np.array([0.003, 0.001, -0.02])
    np.testing.assert_array_equal(change * signs, [0.003, -0.001, 0.02])


def test_both_reflections_are_a_half_turn_that_keeps_the_turn():
    inputs = np.array([0.004, -0.06, -0.02, 0.005, -0.001])
    folded, signs = mirror("xy").canonical(inputs)
    np.testing.assert_array_equal(folded, [0.004, 0.06, 0.02, -0.005, 0.001])
    np.testing.assert_array_equal(signs, [-1.0, -1.0, 1.0])


def test_mirror_about_the_y_axis_is_keyed_on_rel_x():
    folded, signs = mirror("y").canonical(np.array([0.0, -0.06, -0.02, 0.005, -0.001]))
    np.testing.assert_array_equal(folded, [0.0, 0.06, -0.02, -0.005, -0.001])
    np.testing.assert_array_equal(signs, [-1.0, 1.0, -1.0])


def test_a_folded_input_is_folded_again_to_itself():
    rng = np.random.default_rng(3)
    fold = mirror("xy")
    for inputs in rng.normal(size=(50, 5)):
        once, _ = fold.canonical(inputs)
        twice, signs = fold.canonical(once)
        np.testing.assert_array_equal(twice, once)
        np.testing.assert_array_equal(signs, [1.0, 1.0, 1.0])
        assert once[1] >= 0.0 and once[2] >= 0.0


def test_extended_inputs_flip_the_appended_columns_named_per_reflection():
    fold = mirror("xy").extended(3, {2: (2,), 1: (1,)})  # (free, bx, by) appended
    inputs = np.array([0.0, -0.06, -0.02, 0.005, -0.001, 0.2, 0.1, -0.15])
    folded, signs = fold.canonical(inputs)
    np.testing.assert_array_equal(folded, [0.0, 0.06, 0.02, -0.005, 0.001, 0.2, -0.1, 0.15])
    np.testing.assert_array_equal(signs, [-1.0, -1.0, 1.0])


def test_none_is_no_mirror_and_missing_inputs_are_a_clear_error():
    assert mirror("none") is None
    with pytest.raises(ValueError, match="feature 5"):
        local_change_mirror((3, 4, 6, 7), (REL_X, REL_Y), (REL_VX, REL_VY), "x")
    with pytest.raises(ValueError, match="mirror axes"):
        mirror("z")
    with pytest.raises(ValueError, match="key input"):
        FrameMirror([Reflection(3, 3, 0, (1,), (1,))])


@pytest.mark.parametrize("section, key", [
    ({"mirror": "z"}, "gating.mirror"),
    ({"mirror": "x", "predictor_inputs": [3, 4, 6, 7]}, "gating.mirror"),
    ({"mirror": "y", "predictor_inputs": [3, 5, 6, 7]}, "gating.mirror"),
])
def test_bad_mirror_settings_name_the_key(section, key):
    with pytest.raises(ConfigError, match=key):
        ModelConfig.from_dict({"gating": section})


def test_folded_without_a_mirror_keeps_the_inputs_and_their_signs():
    inputs = np.array([0.0, -0.06, -0.02, 0.005, -0.001])
    same, signs = folded(None, inputs)
    assert same is inputs and signs == 1.0
    np.testing.assert_array_equal(folded(mirror("x"), inputs)[0],
                                  mirror("x").canonical(inputs)[0])
