"""interaction.mirror: the interaction-state model's situation and difference vectors
mirrored about the reference block's axes (interaction.situation_mirror, core.frame_mirror),
on known vectors, on worlds reflected in the plane, and on a push learned on one side only."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pushlearn_models.core.config import ConfigError, ModelConfig
from pushlearn_models.core.interaction import InteractionModel, situation_mirror
from pushlearn_models.core.interaction_state import (
    OTHER_YAW,
    episode_difference,
    interaction_states,
)
from pushlearn_models.core.state import Action, WorldState
from streams import PUSH, learn_run, make_world, mirrored_about_the_block, push_run, rollout

# [id_ref, id_other, ref_x, ref_y, ref_yaw, other_x, other_y, other_yaw, action_x, action_y,
#  distance, closing, gap]
BELOW_LEFT = np.array([1.0, 0.0, 0.0, 0.0, 0.0, -0.1, -0.075, 0.3, 0.2, 0.5,
                       0.01, -0.005, 0.005])
CHANGE = np.array([0.0, 0.0, 0.003, 0.004, -0.02, -0.001, 0.005, 0.02])
SITUATION, DIFFERENCE = tuple(range(13)), tuple(range(8))


def whole(axes):
    """The mirror of a learner from the whole situation to the whole of d."""
    return situation_mirror(axes, SITUATION, DIFFERENCE)


def model(mirror: str) -> InteractionModel:
    return InteractionModel(ModelConfig.from_dict(
        {"name": "default", "interaction": {"mirror": mirror}}))


def test_about_the_x_axis_the_lateral_coordinates_and_orientations_change_sign():
    folded, signs = whole("x").canonical(BELOW_LEFT)
    np.testing.assert_array_equal(folded, [1.0, 0.0, 0.0, -0.0, -0.0, -0.1, 0.075, -0.3,
                                           0.2, -0.5, 0.01, -0.005, 0.005])
    np.testing.assert_array_equal(CHANGE * signs,
                                  [0.0, 0.0, 0.003, -0.004, 0.02, -0.001, -0.005, -0.02])


def test_about_the_y_axis_the_coordinates_along_the_block_and_orientations_change_sign():
    folded, signs = whole("y").canonical(BELOW_LEFT)
    np.testing.assert_array_equal(folded, [1.0, 0.0, -0.0, 0.0, -0.0, 0.1, -0.075, -0.3,
                                           -0.2, 0.5, 0.01, -0.005, 0.005])
    np.testing.assert_array_equal(CHANGE * signs,
                                  [0.0, 0.0, -0.003, 0.004, 0.02, 0.001, 0.005, -0.02])


def test_both_axes_are_a_half_turn_that_keeps_the_orientations():
    folded, signs = whole("xy").canonical(BELOW_LEFT)
    np.testing.assert_array_equal(folded[[5, 6, 7, 8, 9]], [0.1, 0.075, 0.3, -0.2, -0.5])
    np.testing.assert_array_equal(signs, [1.0, 1.0, -1.0, -1.0, 1.0, -1.0, -1.0, 1.0])


def test_a_second_object_on_the_canonical_side_is_kept_and_none_is_no_mirror():
    above_right = BELOW_LEFT.copy()
    above_right[[5, 6]] = (0.1, 0.075)
    folded, signs = whole("xy").canonical(above_right)
    assert folded is above_right
    np.testing.assert_array_equal(signs, np.ones(8))
    assert whole("none") is None
    with pytest.raises(ValueError, match="mirror axes"):
        whole("z")


def test_a_learner_without_the_position_is_folded_on_the_action():
    """The actuator's own motion (ids, action -> other_x, other_y, other_yaw) and the ACS
    (ids, gap, action) do not see where the actuator stands: they fold on the action's
    sign, so that the same action is learned once whichever side it was taken on."""
    motion = situation_mirror("xy", (0, 1, 8, 9), (5, 6, 7))
    folded, signs = motion.canonical(np.array([0.0, 1.0, -0.2, -0.5]))
    np.testing.assert_array_equal(folded, [0.0, 1.0, 0.2, 0.5])
    np.testing.assert_array_equal(signs, [-1.0, -1.0, 1.0])
    selector = situation_mirror("x", (0, 1, 12, 8, 9))
    folded, _ = selector.canonical(np.array([1.0, 0.0, 0.004, -0.2, -0.5]))
    np.testing.assert_array_equal(folded, [1.0, 0.0, 0.004, -0.2, 0.5])
    # the position decides where the learner sees it, whatever the action
    block = situation_mirror("x", (0, 1, 5, 6, 8, 9, 11), (2, 3, 4))
    folded, signs = block.canonical(np.array([1.0, 0.0, 0.1, -0.075, 0.0, 0.5, -0.005]))
    np.testing.assert_array_equal(folded, [1.0, 0.0, 0.1, 0.075, 0.0, -0.5, -0.005])
    np.testing.assert_array_equal(signs, [1.0, -1.0, -1.0])
    assert situation_mirror("xy", (0, 1, 10, 11), (2, 3, 4)) is None  # nothing flips


def _reflect(world: WorldState, centre, axis_yaw: float, block_yaw: float) -> WorldState:
    """``world`` reflected in the plane about the line through ``centre`` at ``axis_yaw``;
    every position and velocity reflected, a box's yaw mapped to 2 * block_yaw - yaw (its
    reflected pose, up to the half turn that maps a box to itself), the actuator's yaw to
    its true reflection 2 * axis_yaw - yaw."""
    c, s = math.cos(2 * axis_yaw), math.sin(2 * axis_yaw)

    def point(x, y):
        dx, dy = x - centre[0], y - centre[1]
        return centre[0] + c * dx + s * dy, centre[1] + s * dx - c * dy

    objects = []
    for obj in world.objects:
        yaw = (2 * axis_yaw - obj.yaw if obj.name == "actuator" else 2 * block_yaw - obj.yaw)
        vx, vy = c * obj.vx + s * obj.vy, s * obj.vx - c * obj.vy
        objects.append(obj.with_motion(*point(obj.x, obj.y), yaw, vx, vy, -obj.wz))
    return world.with_objects(tuple(objects))


def _pair(world, psi, act_xy, act_v, block_xy=(0.3, 0.2), block_v=(0.0, 0.0)):
    world = make_world(world, 0, act_xy, block_xy, act_v=act_v, block_v=block_v, yaw=psi)
    return world, interaction_states(world, "actuator")[("blue", "actuator")]


@pytest.mark.parametrize("axis, offset", [("x", 0.0), ("y", math.pi / 2)])
def test_a_world_reflected_about_the_blocks_axis_has_the_same_canonical_situation(axis, offset):
    """The mirror is the reflection of the plane about the block's own axis: the situation
    of the reflected world (computed from scratch, contact features included) folds onto
    the same canonical vector; the actuator's orientation up to a half turn (its mirror
    about the y axis is pi - theta, taken as -theta)."""
    psi = 0.7
    learner = model(axis)
    world, state = _pair(0, psi, (0.45, -0.05), (0.1, 0.45), block_v=(0.05, 0.1))
    mirrored_world = _reflect(world, (0.3, 0.2), psi + offset, psi)
    mirrored_state = interaction_states(mirrored_world, "actuator")[("blue", "actuator")]
    action = (0.1, 0.45)  # the actuator's velocity, reflected with it
    mirrored_action = mirrored_world.get("actuator").vx, mirrored_world.get("actuator").vy
    original = learner._situation(state, world, action)
    image = learner._situation(mirrored_state, mirrored_world, mirrored_action)
    folded, _ = whole(axis).canonical(original)
    folded_image, _ = whole(axis).canonical(image)
    key = 5 if axis == "y" else 6
    assert np.sign(original[key]) != np.sign(image[key])
    keep = [i for i in range(13) if i != OTHER_YAW]
    np.testing.assert_allclose(folded[keep], folded_image[keep], rtol=0, atol=1e-12)
    half_turns = (folded[OTHER_YAW] - folded_image[OTHER_YAW]) / math.pi
    assert half_turns == pytest.approx(round(half_turns), abs=1e-12)


@pytest.mark.parametrize("relative_other_yaw", [False, True])
@pytest.mark.parametrize("axis, offset", [("x", 0.0), ("y", math.pi / 2)])
def test_a_reflected_episode_has_the_mirrored_difference(axis, offset, relative_other_yaw):
    """d of the reflected episode = d of the episode times the mirror's output signs
    (eqs. 4.4, 4.5): the block moved and turned, the actuator moved."""
    psi = -0.4
    before, pre = _pair(0, psi, (0.2, 0.08), (0.0, 0.0))
    after = before.with_objects((before.get("actuator").moved(0.203, 0.086, 0.0),
                                 before.get("blue").moved(0.304, 0.207, psi + 0.03)))
    reflected = [_reflect(w, (0.3, 0.2), psi + offset, psi) for w in (before, after)]
    pre_r, post_r = (interaction_states(w, "actuator")[("blue", "actuator")]
                     for w in reflected)
    post = interaction_states(after, "actuator")[("blue", "actuator")]
    difference = episode_difference(pre, post, relative_other_yaw)
    _, signs = whole(axis).canonical(model(axis)._situation(pre, before, (0, 0)))
    assert np.any(signs < 0)
    np.testing.assert_allclose(episode_difference(pre_r, post_r, relative_other_yaw),
                               difference * signs, rtol=0, atol=1e-12)


def test_a_mirrored_model_predicts_the_mirrored_push_it_never_saw():
    # interaction.mirror "x": a push from below, learned once, serves a push from above;
    # without it the model knows no push that moves the block down.
    down = Action(PUSH.vx, -PUSH.vy)
    truth = [mirrored_about_the_block(s) for s in push_run(0.05, run=1)]
    finals = {}
    for mirror in ("x", "none"):
        learner = model(mirror)
        learn_run(learner, push_run(offset=0.05, run=0))
        finals[mirror] = rollout(learner, truth[0], 150, action=down)[-1]
    actual = truth[-1].get("blue")
    assert 0.25 - actual.y > 0.5  # pushed down by more than half a metre
    for name in ("blue", "actuator"):
        guess, real = finals["x"].get(name), truth[-1].get(name)
        assert math.hypot(guess.x - real.x, guess.y - real.y) < 0.01, name
    assert abs(finals["x"].get("blue").yaw) < 0.01
    assert finals["none"].get("blue").y > finals["x"].get("blue").y + 0.4


@pytest.mark.cpu_kernels  # equal node counts: the same insertions from inputs equal to ~1e-17
def test_learning_mirrored_halves_the_inputs_the_learners_store():
    """Pushes at +-0.1 from below and their mirror images from above: mirrored about
    both axes they are one push, so the learners hold no more nodes than for one."""
    runs = [push_run(offset=0.1, run=0), push_run(offset=-0.1, run=1)]
    runs += [[mirrored_about_the_block(s) for s in r] for r in runs]
    counts = {}
    for mirror in ("xy", "none"):
        learner = model(mirror)
        for i, states in enumerate(runs):
            learn_run(learner, states, action=PUSH if i < 2 else Action(0.0, -0.5))
        counts[mirror] = sum(learner.node_counts().values())
    single = model("xy")
    learn_run(single, push_run(offset=0.1, run=0))
    assert counts["xy"] == sum(single.node_counts().values())
    assert counts["none"] > counts["xy"]


@pytest.mark.parametrize("section", [
    {"mirror": "z"},
    {"mirror": "x", "forward_inputs": [0, 1, 5, 6, 7], "forward_scale": []},
    {"mirror": "y", "selector_inputs": [0, 1, 7, 12], "selector_scale": []},
])
def test_bad_mirror_settings_name_the_key(section):
    with pytest.raises(ConfigError, match="interaction.mirror"):
        ModelConfig.from_dict({"name": "default", "interaction": section})


def test_the_thesis_inputs_are_refused_with_a_mirror_and_the_presets_mirror():
    with pytest.raises(ConfigError, match="other_yaw"):
        ModelConfig.from_dict({"name": "thesis", "interaction": {"mirror": "x"}})
    assert ModelConfig.from_dict({"name": "thesis"}).interaction.mirror == "none"
    assert ModelConfig.from_dict({"name": "default"}).interaction.mirror == "y"


def test_a_mirrored_model_round_trips_through_its_state_dict():
    learner = model("xy")
    learn_run(learner, push_run(0.1, run=0))
    restored = InteractionModel.from_state_dict(learner.state_dict())
    assert restored.config.interaction.mirror == "xy"
    start = mirrored_about_the_block(push_run(-0.1, run=1)[0])
    down = Action(0.0, -0.5)
    chain = rollout(learner, start, 60, down)
    assert chain[-1].get("blue").y < start.get("blue").y - 0.05  # the mirrored push
    assert [w.objects for w in rollout(restored, start, 60, down)] == [w.objects for w in chain]
