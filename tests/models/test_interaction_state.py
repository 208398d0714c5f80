"""Interaction states, episodes and changed-feature sets against hand-computed values
(thesis Table 4.2, eqs. 3.2, 4.1-4.5)."""

import math

import numpy as np
import pytest
from pushlearn_models.core.interaction_state import (
    Episode,
    InteractionState,
    changed_features,
    episode_difference,
    finalize,
    frame_transform,
    interaction_states,
    invert_transform,
)
from pushlearn_models.core.state import SHAPE_BOX, SHAPE_SPHERE, ObjectState, WorldState


def block(x, y, yaw=0.0, name="blue", id_=15):
    return ObjectState(name, id_, SHAPE_BOX, (0.5, 0.1, 0.1), x, y, yaw)


def actuator(x, y):
    return ObjectState("actuator", 8, SHAPE_SPHERE, (0.025, 0.025, 0.025), x, y)


def test_transform_eq_4_1_and_its_inverse():
    t = frame_transform(1.0, 2.0, math.pi / 2)
    np.testing.assert_allclose(t, [[0, -1, 1], [1, 0, 2], [0, 0, 1]], atol=1e-12)
    np.testing.assert_allclose(invert_transform(t) @ t, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(invert_transform(t), np.linalg.inv(t), atol=1e-12)


def test_interaction_state_table_4_2():
    # Block at (0, 0.5) turned by +90 deg; actuator at (0.1, 0.3): the offset (0.1, -0.2)
    # rotated by -90 deg is (-0.2, -0.1) in the block's frame.
    state = InteractionState.from_objects(block(0.0, 0.5, math.pi / 2), actuator(0.1, 0.3))
    np.testing.assert_allclose(
        state.features, [15, 8, 0, 0, 0, -0.2, -0.1, -math.pi / 2], atol=1e-12)
    assert state.key == ("blue", "actuator")
    assert state.yaw == pytest.approx(math.pi / 2)
    # Actions are vectors: rotated, not translated.
    np.testing.assert_allclose(state.to_local(0.0, 0.5), [0.5, 0.0], atol=1e-12)
    np.testing.assert_allclose(state.to_global([0.5, 0.0]), [0.0, 0.5], atol=1e-12)


def test_extraction_eq_4_3_recovers_both_objects():
    state = InteractionState.from_objects(block(0.3, -0.2, 2.5), actuator(0.1, 0.3))
    assert state.reference_pose() == pytest.approx((0.3, -0.2, 2.5))
    assert state.other_pose() == pytest.approx((0.1, 0.3, 0.0), abs=1e-12)


@pytest.mark.parametrize("yaw", [0.0, math.pi / 2, -2.0])
def test_episode_difference_eqs_4_4_4_5(yaw):
    # In the pre block's frame the block moves by (0.01, 0.02) and turns by 0.1 rad while the
    # actuator moves by (0, 0.005); the same episode is built in a world turned by ``yaw``.
    pre_block = block(0.2, 0.5, yaw)
    pre_act_local = np.array([0.0, -0.1])
    t = frame_transform(pre_block.x, pre_block.y, yaw)

    def world_point(local):
        return (t @ np.array([local[0], local[1], 1.0]))[:2]

    post_block_xy = world_point([0.01, 0.02])
    pre_act_xy = world_point(pre_act_local)
    post_act_xy = world_point(pre_act_local + [0.0, 0.005])
    pre = InteractionState.from_objects(pre_block, actuator(*pre_act_xy))
    post = InteractionState.from_objects(block(*post_block_xy, yaw + 0.1),
                                         actuator(*post_act_xy))
    d = episode_difference(pre, post)
    np.testing.assert_allclose(d, [0, 0, 0.01, 0.02, 0.1, 0.0, 0.005, 0.0], atol=1e-12)
    assert changed_features(d, 0.001) == (2, 3, 4, 6)
    assert changed_features(d, 0.015) == (3, 4)


def test_orientation_difference_is_wrapped():
    pre = InteractionState.from_objects(block(0, 0.5, 3.1), actuator(0, 0))
    post = InteractionState.from_objects(block(0, 0.5, -3.1), actuator(0, 0))
    d = episode_difference(pre, post)
    assert d[4] == pytest.approx(2 * math.pi - 6.2)
    # The actuator's yaw did not change, only the reference turned: d[7] stays 0.
    assert d[7] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("yaw", [0.0, 2.0])
def test_relative_other_yaw_is_compared_as_it_is(yaw):
    # The block turns by 0.1 rad and moves 0.01 m; the actuator (yaw 0) stays put. The
    # reference implementation's episode compares the actuator's orientation relative to
    # the block in each state: -(yaw + 0.1) - (-yaw) = -0.1, so feature 7 changed as well.
    pre = InteractionState.from_objects(block(0.0, 0.5, yaw), actuator(0.0, 0.3))
    post = InteractionState.from_objects(block(0.0, 0.51, yaw + 0.1), actuator(0.0, 0.3))
    relative = episode_difference(pre, post, relative_other_yaw=True)
    own = episode_difference(pre, post)
    assert relative[4] == pytest.approx(0.1) and own[4] == pytest.approx(0.1)
    assert relative[7] == pytest.approx(-0.1)
    assert own[7] == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(relative[:7], own[:7], atol=1e-15)
    assert changed_features(relative, 0.001)[-2:] == (4, 7)
    assert 7 not in changed_features(own, 0.001)
    # Wrapped like every orientation difference: relative yaw from -pi+0.05 to pi-0.05.
    pre = InteractionState.from_objects(block(0.0, 0.5, math.pi - 0.05), actuator(0.0, 0.3))
    post = InteractionState.from_objects(block(0.0, 0.5, -math.pi + 0.05), actuator(0.0, 0.3))
    assert episode_difference(pre, post, relative_other_yaw=True)[7] == pytest.approx(-0.1)


def test_relative_other_yaw_is_extracted_from_the_predicted_reference():
    # Predicted from a block at yaw 0.5: it turns by 0.1 and the actuator's relative
    # orientation by -0.1 (from -0.5 to -0.6): the actuator keeps its yaw 0 only when its
    # orientation is read relative to the block's predicted yaw 0.6.
    world = WorldState(0, (actuator(0.0, 0.3), block(0.0, 0.5, 0.5)))
    state = interaction_states(world, "actuator")[("blue", "actuator")]
    predicted = state.features.copy()
    predicted[[4, 7]] += [0.1, -0.1]
    predicted_state = state.with_features(predicted)
    assert predicted_state.other_pose(relative_yaw=True)[2] == pytest.approx(0.0, abs=1e-12)
    assert predicted_state.other_pose()[2] == pytest.approx(-0.1)
    result = finalize(world, {state.key: predicted_state}, "actuator", relative_other_yaw=True)
    assert result.get("actuator").yaw == pytest.approx(0.0, abs=1e-12)
    assert result.get("blue").yaw == pytest.approx(0.6)


def test_changed_features_rejects_bad_threshold():
    with pytest.raises(ValueError, match="noise"):
        changed_features(np.zeros(8), float("nan"))


def test_episode_between_different_pairs_is_an_error():
    a = InteractionState.from_objects(block(0, 0.5), actuator(0, 0))
    b = InteractionState.from_objects(block(0, 0.5, name="red", id_=27), actuator(0, 0))
    with pytest.raises(ValueError, match="different pairs"):
        Episode.observe(a, (0.0, 0.5), b)


def test_interaction_states_pair_every_object_with_every_other():
    world = WorldState(0, (actuator(0, 0), block(0, 0.5), block(-0.6, 0.35, name="red", id_=27)))
    assert sorted(interaction_states(world, "actuator")) == [
        ("blue", "actuator"), ("blue", "red"), ("red", "actuator"), ("red", "blue")]


def test_finalize_moves_objects_by_predicted_changes():
    world = WorldState(4, (actuator(0.0, 0.3), block(0.0, 0.5, math.pi / 2)))
    state = interaction_states(world, "actuator")[("blue", "actuator")]
    predicted = state.features.copy()
    # In the block's frame (x axis = world +y): block 0.01 forward and +0.1 rad; actuator
    # 0.005 forward as well.
    predicted[[2, 4, 5]] += [0.01, 0.1, 0.005]
    result = finalize(world, {state.key: state.with_features(predicted)}, "actuator")
    assert result.frame == 5
    b, a = result.get("blue"), result.get("actuator")
    assert (b.x, b.y, b.yaw) == pytest.approx((0.0, 0.51, math.pi / 2 + 0.1), abs=1e-12)
    assert (a.x, a.y, a.yaw) == pytest.approx((0.0, 0.305, 0.0), abs=1e-12)


def test_finalize_prefers_the_state_with_the_actuator():
    world = WorldState(0, (actuator(0.0, 0.0), block(0.0, 0.5), block(1.0, 0.5, name="red",
                                                                       id_=27)))
    predicted = {}
    for key, state in interaction_states(world, "actuator").items():
        f = state.features.copy()
        if key == ("blue", "red"):
            f[2] += 0.03  # a guess without the actuator: ignored for blue
        if key == ("red", "blue"):
            f[4] += 0.1
        predicted[key] = state.with_features(f)
    result = finalize(world, predicted, "actuator")
    assert result.get("blue").x == pytest.approx(0.0)
    assert result.get("red").yaw == pytest.approx(0.0)
    # Without an actuator state, the state that moves the object most wins.
    del predicted[("red", "actuator")]
    assert finalize(world, predicted, "actuator").get("red").yaw == pytest.approx(0.1)


def test_relative_position_rounded_to_3_decimals_as_the_reference_computes_it():
    # Block at (0, 0.25) turned by pi/2: the actuator at (0.01234, 0.05678) lies at
    # (-0.19322, -0.01234) in the block's frame.
    ref, other = block(0.0, 0.25, math.pi / 2), actuator(0.01234, 0.05678)
    exact = InteractionState.from_objects(ref, other)
    assert exact.features[5:7] == pytest.approx([-0.19322, -0.01234], abs=1e-12)
    rounded = InteractionState.from_objects(ref, other, decimals=3)
    assert rounded.features[5:7].tolist() == [-0.193, -0.012]
    assert rounded.features[7] == exact.features[7]
    world = WorldState(frame=0, objects=(ref, other))
    states = interaction_states(world, "actuator", decimals=3)
    assert states[("blue", "actuator")].features[5:7].tolist() == [-0.193, -0.012]
