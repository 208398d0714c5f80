"""The interaction-state model (thesis §3.2, §4.2, Alg. 4.1) on scripted streams: no
simulator, every expected value follows from the definitions."""

import dataclasses
import math

import numpy as np
import pytest
from pushlearn_models.core.aim import Preconditions
from pushlearn_models.core.config import preset
from pushlearn_models.core.interaction import CLOSING, DISTANCE, GAP, InteractionModel
from pushlearn_models.core.interaction_state import REFERENCE_POSE_FEATURES, interaction_states
from pushlearn_models.core.registry import create_model
from pushlearn_models.core.snapshot import SnapshotError
from pushlearn_models.core.state import (
    SHAPE_BOX,
    SHAPE_SPHERE,
    Action,
    ObjectState,
    Target,
    WorldState,
)
from streams import PUSH, STEP, learn_run, make_world, push_run, rollout

PRESETS = ("thesis", "default")


def config(name):
    # ε_noise at 100 Hz as the reference implementation runs it (0.001; Table 5.3's 0.01
    # belongs to its 10 Hz setting, where a 0.005 m actuator step would never count).
    cfg = preset(name)
    return dataclasses.replace(
        cfg, interaction=dataclasses.replace(cfg.interaction, noise_threshold=0.001))


def test_second_identical_push_is_predicted_open_loop():
    model = InteractionModel(config("default"))
    learn_run(model, push_run(run=0))
    second = push_run(run=1)
    end = rollout(model, second[0], 150)[-1]
    actual = second[-1]
    # The block really moved: contact after 0.175 m, then carried 0.075 m ahead.
    assert actual.get("blue").y == pytest.approx(0.75 + 0.075, abs=1e-9)
    for obj in ("blue", "actuator"):
        p, a = end.get(obj), actual.get(obj)
        assert math.hypot(p.x - a.x, p.y - a.y) < 0.01, obj
    assert abs(end.get("blue").yaw) < 0.01
    assert end.frame == 150


def test_thesis_selector_answers_with_the_nearest_node():
    """The thesis's ACS (reference: nearest node, 10-vector unscaled) learns the free
    approach from its first two samples (other_y = -0.25, -0.245) and the push from the
    first contact sample (other_y = -0.075); every later sample is classified correctly, so
    no node is added. Open loop, the push AC therefore wins from the midpoint -0.16 on,
    17 frames before contact: the block ends 17 x 0.005 = 0.085 m too far, the actuator
    where it should be (the default preset's replay of AC switches fixes this)."""
    model = InteractionModel(config("thesis"))
    learn_run(model, push_run(run=0))
    assert model.node_counts()["selector"] == 3
    second = push_run(run=1)
    end = rollout(model, second[0], 150)[-1]
    assert end.get("blue").y - second[-1].get("blue").y == pytest.approx(0.085, abs=1e-6)
    assert end.get("actuator").y == pytest.approx(second[-1].get("actuator").y, abs=1e-6)


def test_thesis_collections_are_the_changed_feature_sets():
    model = InteractionModel(config("thesis"))
    learn_run(model, push_run())
    # Free approach: only the actuator's y in the block frame changes (S = {other_y});
    # pushing: both move 0.005 m along y of the old block frame: S = {ref_y, other_y}.
    assert [features for features, _ in model.collections()] == [(6,), (3, 6)]
    episodes = dict(model.collections())
    # Contact once the actuator (radius 0.025) reaches the front face at 0.2: 35 frames.
    assert episodes[(6,)] == 35 and episodes[(3, 6)] == 115
    assert set(model.node_counts()) == {"selector", "ac[other_y]", "ac[ref_y,other_y]"}


def turning_run(frames=20, turn=0.01):
    """The block turns by ``turn`` rad per frame about its centre, where the actuator rests
    (its position relative to the block does not change, its orientation does)."""
    return [make_world(frame, 0, (0.0, 0.25), (0.0, 0.25), yaw=round(frame * turn, 9))
            for frame in range(frames + 1)]


def _predicted_change(model, world):
    state = interaction_states(world, "actuator")[("blue", "actuator")]
    return model._collections[0].predict(model._situation(state, world, PUSH.vector))


def test_thesis_turn_changes_the_relative_yaw_of_the_second_object():
    # Reference implementation: the actuator's orientation relative to the turning block
    # changes by -0.01 per frame, so S = {ref_yaw, other_yaw} and the AC
    # learns d_7 = -d_4; predicted open loop, the actuator keeps its yaw 0.
    model = InteractionModel(config("thesis"))
    learn_run(model, turning_run())
    assert [features for features, _ in model.collections()] == [(4, 7)]
    start = turning_run()[0]
    assert _predicted_change(model, start)[[4, 7]] == pytest.approx([0.01, -0.01])
    end = rollout(model, start, 5)[-1]
    assert end.get("blue").yaw == pytest.approx(0.05)
    assert end.get("actuator").yaw == pytest.approx(0.0, abs=1e-12)


def test_default_turn_keeps_the_own_yaw_of_the_second_object():
    model = InteractionModel(config("default"))
    learn_run(model, turning_run())
    change = _predicted_change(model, turning_run()[0])
    assert change[4] == pytest.approx(0.01)
    assert change[7] == pytest.approx(0.0, abs=1e-12)


def test_default_collections_are_per_object():
    model = InteractionModel(config("default"))
    learn_run(model, push_run())
    assert [features for features, _ in model.collections()] == [(5, 6, 7), (2, 3, 4, 5, 6, 7)]


def test_noise_threshold_decides_what_changed():
    cfg = config("thesis")
    coarse = dataclasses.replace(cfg, interaction=dataclasses.replace(cfg.interaction,
                                                                       noise_threshold=0.01))
    model = InteractionModel(coarse)
    learn_run(model, push_run())
    # 0.005 m per frame is below 0.01: every episode falls into the AC of the empty set.
    assert model.collections() == [((), 150)]
    assert model.node_counts() == {"selector": 2}


def test_non_continuation_pairs_are_ignored():
    model = InteractionModel(config("default"))
    states = push_run()
    model.learn(states[5], PUSH, states[7])              # a skipped frame
    model.learn(states[5], PUSH, push_run(run=1)[6])     # a reset in between
    assert model.collections() == []
    # Nothing learned yet: the prediction keeps every object where it is.
    predicted = model.predict(states[0], PUSH)
    assert predicted.get("actuator").y == 0.0 and predicted.frame == 1


def test_selector_chooses_between_free_motion_and_push():
    model = InteractionModel(config("default"))
    learn_run(model, push_run())
    far = model.predict(make_world(0, 0, (0.0, 0.0), (0.0, 0.25)), PUSH)
    assert far.get("blue").y == pytest.approx(0.25)
    assert far.get("actuator").y == pytest.approx(STEP, abs=1e-4)
    touching = model.predict(make_world(0, 0, (0.0, 0.3), (0.0, 0.375)), PUSH)
    assert touching.get("blue").y == pytest.approx(0.375 + STEP, abs=1e-4)
    assert touching.get("actuator").y == pytest.approx(0.3 + STEP, abs=1e-4)


def test_predictions_work_in_any_frame():
    """Local features (§4.1.4): the push learned along +y predicts a push of a block
    turned by 90 deg along -x, from the action turned with it."""
    model = InteractionModel(config("default"))
    learn_run(model, push_run())
    turned = WorldState(0, (
        ObjectState("actuator", 0, SHAPE_SPHERE, (0.025,) * 3, 1.0 - 0.3, 2.0),
        ObjectState("blue", 1, SHAPE_BOX, (0.5, 0.1, 0.1), 1.0 - 0.375, 2.0, math.pi / 2)))
    predicted = model.predict(turned, Action(-0.5, 0.0))
    block = predicted.get("blue")
    assert (block.x, block.y) == pytest.approx((1.0 - 0.375 - STEP, 2.0), abs=1e-4)
    assert block.yaw == pytest.approx(math.pi / 2, abs=1e-6)


@pytest.mark.parametrize("name", PRESETS)
def test_same_stream_same_model(name):
    a, b = InteractionModel(config(name)), InteractionModel(config(name))
    for model in (a, b):
        learn_run(model, push_run(0.0, run=0))
        learn_run(model, push_run(0.1, run=1))
    assert a.node_counts() == b.node_counts()
    start = push_run(0.05, run=2)[0]
    pa, pb = rollout(a, start, 150)[-1], rollout(b, start, 150)[-1]
    assert pa == pb


def test_registered_and_default_preset():
    model = create_model("interaction")
    assert isinstance(model, InteractionModel) and model.config.name == "default"
    with pytest.raises(TypeError, match="ModelConfig"):
        InteractionModel(config={"name": "thesis"})
    with pytest.raises(ValueError, match="frame_period"):
        InteractionModel(frame_period=0.0)


@pytest.mark.parametrize("name", PRESETS)
def test_snapshot_round_trip(tmp_path, name):
    model = InteractionModel(config(name))
    learn_run(model, push_run(0.0, run=0))
    learn_run(model, push_run(-0.1, run=1))
    path = tmp_path / "interaction.npz"
    model.save(path)
    loaded = InteractionModel.load(path)
    assert loaded.node_counts() == model.node_counts()
    assert loaded.collections() == model.collections()
    start = push_run(0.05, run=2)[0]
    assert rollout(loaded, start, 150)[-1] == rollout(model, start, 150)[-1]
    target = Target("blue", 0.3, 0.9, 0.5)
    assert loaded.act(start, target) == model.act(start, target)


def test_bad_snapshot_file(tmp_path):
    path = tmp_path / "broken.npz"
    path.write_bytes(b"not a snapshot")
    with pytest.raises(SnapshotError):
        InteractionModel.load(path)
    gating = create_model("gating")
    gating.save(tmp_path / "gating.npz")
    with pytest.raises(SnapshotError):
        InteractionModel.load(tmp_path / "gating.npz")


def test_invalid_state_dict_is_a_clear_error():
    state = InteractionModel(config("default")).state_dict()
    state["collections"] = [{"features": [99], "episodes": 1, "parts": []}]
    with pytest.raises(ValueError, match="changed-feature set"):
        InteractionModel.from_state_dict(state)


# -- move to target (§4.2.3) ------------------------------------------------------------


@pytest.fixture(params=PRESETS)
def pusher(request):
    model = InteractionModel(config(request.param))
    learn_run(model, push_run())
    return model


def test_reached_target_stops_also_across_pi(pusher):
    here = make_world(0, 0, (0.0, 0.0), (0.0, 0.25), yaw=-math.pi + 0.004)
    assert pusher.act(here, Target("blue", 0.0, 0.25, math.pi)) == Action(0.0, 0.0)


def test_push_from_the_learned_preconditions(pusher):
    # Block to be moved +y: the AIM's preconditions are "actuator 0.075 m behind the block's
    # centre, moving +y" (the push learned above); standing there, the action is that push.
    target = Target("blue", 0.0, 0.6, 0.0)
    at_goal = make_world(0, 0, (0.0, 0.25 - 0.075), (0.0, 0.25))
    action = pusher.act(at_goal, target)
    speed = pusher.config.move_to_target.push_speed
    assert (action.vx, action.vy) == pytest.approx((0.0, speed), abs=1e-9)


def test_far_from_the_preconditions_the_actuator_circles(pusher):
    # Actuator beside the block's right end, in the middle of the circling band (Alg. A.1:
    # 0.04-0.06 m from its outline): it circles along the tangent, clockwise towards the
    # goal point behind the block, instead of heading straight through the block.
    target = Target("blue", 0.0, 0.6, 0.0)
    settings = pusher.config.move_to_target
    gap = 0.5 * (settings.circle_min_distance + settings.circle_max_distance)
    beside = make_world(0, 0, (0.25 + 0.025 + gap, 0.25), (0.0, 0.25))
    action = pusher.act(beside, target)
    speed = pusher.config.move_to_target.circling_speed
    assert (action.vx, action.vy) == pytest.approx((0.0, -speed), abs=1e-9)


def test_thesis_plans_from_the_rounded_observation():
    # Reference implementation: it plans from its observed states, poses rounded to 3
    # decimals. The actuator at (0.0304, 0.1454) is observed at (0.030, 0.145), 0.03 m to
    # the right of and below the goal point (0, 0.175) behind the block: it approaches it
    # along (-1, 1) (not along the unrounded offset (-0.0304, 0.0296)).
    model = InteractionModel(config("thesis"))
    learn_run(model, push_run())
    near = make_world(0, 0, (0.0304, 0.1454), (0.0, 0.25))
    action = model.act(near, Target("blue", 0.0, 0.6, 0.0))
    speed = model.config.move_to_target.push_speed / math.sqrt(2.0)
    assert (action.vx, action.vy) == pytest.approx((-speed, speed), abs=1e-6)


def test_act_without_experience_heads_for_the_object():
    model = InteractionModel(config("default"))
    action = model.act(make_world(0, 0, (0.0, 0.0), (0.0, 0.25)), Target("blue", 0.0, 0.6, 0.0))
    assert math.hypot(action.vx, action.vy) == \
        pytest.approx(model.config.move_to_target.push_speed)
    assert action.vy > 0.0


def test_actuator_target_moves_straight():
    model = InteractionModel(config("default"))
    action = model.act(make_world(0, 0, (0.0, 0.0), (0.0, 0.25)),
                       Target("actuator", 0.3, -0.4, 0.0))
    speed = model.config.move_to_target.push_speed
    assert (action.vx, action.vy) == pytest.approx((0.6 * speed, -0.8 * speed))


class _TwoAlternatives:
    """An AIM stand-in answering every query with the two alternative preconditions of a
    positive turn (Fig. 4.2): push +y at the block's left end from below, or -y at its
    right end from above, as [interaction state, local action]; the AIM chose the first."""

    def __init__(self):
        below_left = np.zeros(10)
        below_left[[5, 6, 8, 9]] = (-0.2, -0.075, 0.0, 0.5)
        above_right = np.zeros(10)
        above_right[[5, 6, 8, 9]] = (0.2, 0.075, 0.0, -0.5)
        self.answer = Preconditions(values=below_left, mask=np.ones(10, bool),
                                    signs=np.sign(below_left), dimension=4, direction=1,
                                    alternatives=(below_left, above_right), chosen=0)

    def query(self, difference, current=None):
        return self.answer


@pytest.mark.parametrize(("name", "expected_speed"),
                         [("thesis", "circling_speed"), ("default", "push_speed")])
def test_alternative_nearer_to_the_actuator(name, expected_speed):
    # The actuator stands at the second alternative's goal point, 0.4 m from the first:
    # the thesis's choice (the AIM's, the first) sends it circling; the default takes the
    # nearer alternative and pushes at once along its direction (-y, at push speed).
    model = InteractionModel(config(name))
    model._inverse = _TwoAlternatives()
    here = make_world(0, 0, (0.2, 0.25 + 0.075), (0.0, 0.25))
    action = model.act(here, Target("blue", 0.0, 0.25, 1.0))
    speed = getattr(model.config.move_to_target, expected_speed)
    assert math.hypot(action.vx, action.vy) == pytest.approx(speed)
    if name == "default":
        assert (action.vx, action.vy) == pytest.approx((0.0, -speed))


@pytest.mark.parametrize("keep_zero_dims", [False, True])
def test_aim_keep_zero_dims_keeps_the_centred_push(keep_zero_dims):
    # A centred push and one 0.2 m left of the centre move the block +y alike (the same
    # contact frames, |d_y| = 0.005 each): their sign combinations differ in other_x only
    # and merge (Alg. 4.3). The weighted average puts the goal point at x = -0.1, and an
    # actuator on the centred push line moves left to it; ``aim_keep_zero_dims`` keeps the
    # centred push's x = 0 (aim.keep_zero_dims) and the actuator pushes at once.
    cfg = config("default")
    model = InteractionModel(dataclasses.replace(cfg, interaction=dataclasses.replace(
        cfg.interaction, aim_keep_zero_dims=keep_zero_dims)))
    assert model._inverse.config.keep_zero_dims is keep_zero_dims
    learn_run(model, push_run(0.0, run=0))
    learn_run(model, push_run(-0.2, run=1))
    standoff = model.config.move_to_target.approach_standoff
    behind = make_world(0, 2, (0.0, 0.25 - 0.075 - standoff), (0.0, 0.25))
    action = model.act(behind, Target("blue", 0.0, 0.6, 0.0))
    speed = model.config.move_to_target.push_speed
    expected = (0.0, speed) if keep_zero_dims else (-speed, 0.0)
    assert (action.vx, action.vy) == pytest.approx(expected, abs=1e-9)


def test_aim_keep_zero_dims_null_is_the_aim_sections():
    cfg = preset("thesis")
    assert cfg.interaction.aim_keep_zero_dims is None
    for section_value in (False, True):
        model = InteractionModel(dataclasses.replace(
            cfg, aim=dataclasses.replace(cfg.aim, keep_zero_dims=section_value)))
        assert model._inverse.config.keep_zero_dims is section_value
    assert preset("default").interaction.aim_keep_zero_dims is True


def test_garbage_is_rejected_before_anything_is_learned():
    model = InteractionModel(config("default"))
    states = push_run()
    bad = make_world(1, 0, (float("nan"), 0.005), (0.0, 0.25))
    with pytest.raises(ValueError, match="non-finite pose of 'actuator'"):
        model.learn(states[0], PUSH, bad)
    with pytest.raises(ValueError, match="non-finite action"):
        model.learn(states[0], Action(float("inf"), 0.0), states[1])
    assert model.collections() == [] and model.node_counts() == {"selector": 0}


def test_gap_is_the_distance_after_one_frame_of_the_action():
    """The gap (the gating model's contact feature, §4.3: old object, new actuator): the
    block's front face at y = 0.2, the actuator (radius 0.025) at y = 0.1 is 0.075 m away;
    one frame of +y at 0.5 m/s closes it by 0.005 m, a sideways action does not."""
    model = InteractionModel(config("default"))
    world = make_world(0, 0, (0.0, 0.1), (0.0, 0.25))
    state = interaction_states(world, "actuator")[("blue", "actuator")]
    ahead = model._situation(state, world, (0.0, 0.5))
    sideways = model._situation(state, world, (0.5, 0.0))
    assert ahead[DISTANCE] == pytest.approx(0.075, abs=1e-12)
    assert ahead[GAP] == pytest.approx(0.075 - STEP, abs=1e-12)
    assert sideways[GAP] == pytest.approx(0.075, abs=1e-12)
    # into the block: the gap is the penetration the action would cause (negative)
    touching = make_world(0, 0, (0.0, 0.175), (0.0, 0.25))
    state = interaction_states(touching, "actuator")[("blue", "actuator")]
    assert model._situation(state, touching, (0.0, 0.5))[GAP] == pytest.approx(-STEP, abs=1e-12)


def pass_beside(offset, frames=150, run=0):
    """The actuator moves +y past the block's end without touching it: the block rests."""
    return [make_world(frame, run, (offset, round(STEP * frame, 9)), (0.0, 0.25))
            for frame in range(frames + 1)]


def test_default_selector_predicts_no_push_beside_the_block():
    """The selector decides on the gap, not on where the actuator is: trained on pushes
    within the block's width only, a pass 0.01 m beside its end (offset 0.285, never
    seen) leaves the block where it is, and a push at an unseen offset still pushes."""
    model = InteractionModel(config("default"))
    for run, offset in enumerate((-0.2, 0.0, 0.2)):
        learn_run(model, push_run(offset, run=run))
    beside = rollout(model, pass_beside(0.285, run=3)[0], 150)[-1]
    assert (beside.get("blue").x, beside.get("blue").y) == pytest.approx((0.0, 0.25))
    assert beside.get("actuator").y == pytest.approx(0.75, abs=1e-3)
    pushed = rollout(model, push_run(0.1, run=4)[0], 150)[-1]
    assert pushed.get("blue").y == pytest.approx(0.825, abs=0.01)


def test_forward_rates_apply_to_the_reference_part_only():
    """forward_lr_linear / lr_in / sigma / lr_out reach the AITM of the block's change; the
    actuator's part learns with the shared aitm section (its linear map alone is exact)."""
    overrides = {"lr_linear": 0.2, "lr_in": 0.05, "sigma": 0.07, "lr_out": 0.04}
    cfg = config("default")
    cfg = dataclasses.replace(cfg, interaction=dataclasses.replace(
        cfg.interaction, **{f"forward_{k}": v for k, v in overrides.items()}))
    model = InteractionModel(cfg)
    learn_run(model, push_run())
    pushing = next(c for c in model._collections if 2 in c.features)
    (_, _, block_part), (_, _, actuator_part) = pushing.parts
    assert {k: getattr(block_part.config, k) for k in overrides} == overrides
    assert actuator_part.config == dataclasses.replace(
        cfg.aitm, input_scale=cfg.interaction.other_scale,
        neighbours=cfg.interaction.forward_neighbours)


def test_closing_is_relative_to_the_moving_reference_object():
    """eq. 4.6: closing = n . (v_actuator - v_block) per frame. An actuator pushing a block
    that already moves with it closes nothing; against a resting block it closes one step."""
    model = InteractionModel(config("default"))
    resting = make_world(0, 0, (0.0, 0.175), (0.0, 0.25))
    moving = make_world(0, 0, (0.0, 0.175), (0.0, 0.25), act_v=(0.0, 0.5), block_v=(0.0, 0.5))
    closings = []
    for world in (resting, moving):
        state = interaction_states(world, "actuator")[("blue", "actuator")]
        closings.append(model._situation(state, world, (0.0, 0.5))[CLOSING])
    assert closings == pytest.approx([-STEP, 0.0], abs=1e-12)


@pytest.mark.parametrize("carries", [False, True])
def test_predicted_velocity_is_the_one_the_change_implies(carries):
    cfg = config("default")
    model = InteractionModel(dataclasses.replace(cfg, interaction=dataclasses.replace(
        cfg.interaction, predicted_velocity=carries)))
    learn_run(model, push_run())
    touching = make_world(0, 0, (0.0, 0.3), (0.0, 0.375))
    predicted = model.predict(touching, PUSH)
    block, actuator = predicted.get("blue"), predicted.get("actuator")
    if carries:  # both moved by one step of 0.005 m in 0.01 s
        assert (block.vx, block.vy) == pytest.approx((0.0, 0.5), abs=0.01)
        assert actuator.vy == pytest.approx(0.5, abs=0.01)
        assert block.vy == pytest.approx((block.y - 0.375) / 0.01, rel=1e-9)
    else:  # the velocities of the state it was predicted from
        assert (block.vx, block.vy, actuator.vy) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize(("key", "value"), [
    ("insertion_factor", 1.7),
    ("insertion_factor_nodes", 12),
    ("insertion_threshold_max", 0.002),
    ("insertion_reach", 0.3),
])
def test_insertion_rule_is_the_interaction_models_own(key, value):
    # interaction.insertion_factor / insertion_threshold_max / insertion_reach set the aitm
    # section's key (eq. 4.13 scaled, eq. 4.16 capped, far samples inserted: test_aitm) for
    # every AITM of this model alone;
    # null keeps the aitm section's
    cfg = config("default")
    cfg = dataclasses.replace(cfg, interaction=dataclasses.replace(
        cfg.interaction, insertion_factor=None, insertion_factor_nodes=None,
        insertion_threshold_max=None, insertion_reach=None, insertion_scope=None))
    section = getattr(cfg.aitm, key)
    for setting, expected in ((None, section), (value, value)):
        model = InteractionModel(dataclasses.replace(cfg, interaction=dataclasses.replace(
            cfg.interaction, **{key: setting})))
        learn_run(model, push_run())
        learners = [model._selector] + [forward for collection in model._collections
                                        for _, _, forward in collection.parts]
        assert len(learners) == 4  # the selector, the actuator's AC, the push AC's 2 parts
        assert {getattr(learner.config, key) for learner in learners} == {expected}
    # the shared section (the gating model's) keeps the thesis's rule
    assert section == getattr(config("thesis").aitm, key) != value


def test_insertion_scope_reference_sets_the_rule_of_the_reference_objects_parts_alone():
    # insertion_scope "reference": the factor (eq. 4.13), the ceiling (eq. 4.16) and the
    # insertion reach apply to the ACs' forward AITMs of the reference object's features
    # (free and blocked) alone; the selector and the second object's (actuator's) parts
    # keep the aitm section's (the blocked reference part an AITM too: no blocked_memory)
    cfg = config("default")
    model = InteractionModel(dataclasses.replace(cfg, interaction=dataclasses.replace(
        cfg.interaction, insertion_factor=1.7, insertion_threshold_max=0.002,
        insertion_reach=0.4, insertion_scope="reference", blocked_memory=None)))
    learn_run(model, push_run())
    parts = [part for collection in model._collections
             for part in (*collection.parts, *collection.blocked_parts)]
    reference = [forward for features, _, forward in parts
                 if set(features) & set(REFERENCE_POSE_FEATURES)]
    others = [model._selector] + [forward for features, _, forward in parts
                                  if not set(features) & set(REFERENCE_POSE_FEATURES)]
    # the push AC's block part, free and blocked; the selector, the actuator's AC and the
    # push AC's actuator part (free and blocked each)
    assert len(reference) == 2 and len(others) == 5
    assert {(f.config.insertion_factor, f.config.insertion_threshold_max,
             f.config.insertion_reach) for f in reference} == {(1.7, 0.002, 0.4)}
    assert {(f.config.insertion_factor, f.config.insertion_threshold_max,
             f.config.insertion_reach) for f in others} == {
        (cfg.aitm.insertion_factor, cfg.aitm.insertion_threshold_max, cfg.aitm.insertion_reach)}
