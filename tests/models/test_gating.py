"""Gating (object-state) model, thesis §3.3, §4.3, Alg. 4.2, on scripted streams (no physics).

The scripted world: the actuator (radius 0.025 m) moves at a constant velocity; once its
new position would overlap the blue block (0.5 x 0.1 m), the block is carried along by the
same displacement — a pure translation, so every push from below moves the block straight
up by 0.005 m per frame.
"""

import dataclasses
import math

import numpy as np
import pytest
from pushlearn_models.core.config import ModelConfig, preset
from pushlearn_models.core.gating import GatingModel
from pushlearn_models.core.registry import create_model
from pushlearn_models.core.snapshot import SnapshotError, save_snapshot
from pushlearn_models.core.state import (
    Action,
    Target,
    WorldState,
)
from streams import (
    DT,
    HALF_DEPTH,
    PUSH,
    RADIUS,
    learn_run,
    make_world,
    mirrored_about_the_block,
    rollout,
)

PRESETS = ("thesis", "default")


def scripted_run(offset, frames=150, run=0, action=PUSH, block=(0.0, 0.25)):
    """States of one push run: straight translation of the block once touched from below."""
    ax, ay = offset, 0.0
    bx, by = block
    states = [make_world(0, run, (ax, ay), (bx, by))]
    for frame in range(1, frames + 1):
        ax, ay = ax + action.vx * DT, ay + action.vy * DT
        inside_x = abs(ax - bx) < 0.25 + RADIUS * 0.5
        gap = (by - HALF_DEPTH) - (ay + RADIUS)
        block_v = (0.0, 0.0)
        if inside_x and gap < -1e-9 and ay < by:
            by += -gap
            block_v = (0.0, -gap / DT)
        states.append(make_world(frame, run, (ax, ay), (bx, by), (action.vx, action.vy),
                                 block_v))
    return states


@pytest.mark.parametrize("name, pushes", [("default", 1), ("thesis", 2)])
def test_identical_push_is_predicted_within_a_centimetre(name, pushes):
    # The thesis's gate (AITM classifier, §4.3) stores only the samples it got wrong: after
    # one push its contact boundary lies halfway between the first approach samples and the
    # contact, so it needs a second push; the default DistanceGate learns it from one.
    model = GatingModel(preset(name))
    for run in range(pushes):
        learn_run(model, scripted_run(0.0, run=run))
    truth = scripted_run(0.0, run=pushes)
    final = rollout(model, truth[0], 150)[-1]
    actual, guess = truth[-1].get("blue"), final.get("blue")
    assert math.hypot(actual.x - guess.x, actual.y - guess.y) < 0.01
    assert abs(guess.yaw) < 0.01
    # The block really moved (this is not the trivial "nothing changes" prediction).
    assert actual.y - 0.25 > 0.5
    act_true, act_guess = truth[-1].get("actuator"), final.get("actuator")
    assert math.hypot(act_true.x - act_guess.x, act_true.y - act_guess.y) < 0.005


@pytest.mark.parametrize("name, pushes", [("default", 1), ("thesis", 2)])
def test_contact_starts_in_the_predicted_run_when_it_started_in_training(name, pushes):
    # Training pairs the old block with the new actuator (§4.3): the gate then fires on the
    # frame whose action brings the actuator into contact, not one frame later.
    model = GatingModel(preset(name))
    for run in range(pushes):
        learn_run(model, scripted_run(0.0, run=run))
    truth = scripted_run(0.0, run=pushes)
    first_true = next(i for i, s in enumerate(truth) if s.get("blue").y > 0.25)
    predicted = rollout(model, truth[0], 60)
    first_predicted = next(i for i, s in enumerate(predicted) if s.get("blue").y > 0.25 + 1e-9)
    assert first_predicted == first_true


@pytest.mark.parametrize("name", PRESETS)
def test_actuator_passing_beside_the_block_leaves_it_in_place(name):
    model = GatingModel(preset(name))
    learn_run(model, scripted_run(0.0, run=0))
    learn_run(model, scripted_run(0.4, run=1))        # passes to the right, never touches
    final = rollout(model, scripted_run(0.4, run=2)[0], 150)[-1]
    assert final.get("blue").y == pytest.approx(0.25)
    assert final.get("actuator").y == pytest.approx(0.75, abs=0.005)


def test_resting_jitter_is_not_taken_for_contact():
    # A resting simulated block moves by a few micrometres after a reset; the default gate
    # must not learn "contact" at 0.17 m from that (ε_change floor, §4.3).
    model = GatingModel(preset("default"))
    truth = scripted_run(0.0)
    jittered = [make_world(s.frame, s.run, (s.get("actuator").x, s.get("actuator").y),
                           (s.get("blue").x, s.get("blue").y + (5e-6 if s.frame == 1 else 0.0)),
                           (s.get("actuator").vx, s.get("actuator").vy))
                if s.frame < 5 else s for s in truth]
    learn_run(model, jittered)
    predicted = rollout(model, scripted_run(0.0, run=1)[0], 30)
    assert predicted[-1].get("blue").y == pytest.approx(0.25)


def test_reset_pairs_are_not_learned():
    model = GatingModel(preset("default"))
    run0, run1 = scripted_run(0.0, run=0), scripted_run(0.1, run=1)
    learn_run(model, run0)
    before = model.node_counts()
    state = model.state_dict()
    # The jump from the end of run 0 to the start of run 1 is a reset, not a push.
    model.learn(run0[-1], PUSH, run1[0])
    # A repeated frame and a skipped frame are no interactions either.
    model.learn(run1[3], PUSH, run1[3])
    model.learn(run1[3], PUSH, run1[5])
    assert model.node_counts() == before
    after = model.state_dict()
    assert after["gate"] == state["gate"]
    for key in ("w_in", "w_out"):
        np.testing.assert_equal(after["groups"][0]["predictor"][key],
                                state["groups"][0]["predictor"][key])
        np.testing.assert_equal(after["actuator_model"][key], state["actuator_model"][key])


def test_a_stream_with_resets_trains_the_same_model_as_separate_runs():
    runs = [scripted_run(o, run=i) for i, o in enumerate((0.0, -0.1, 0.15))]
    separate = GatingModel(preset("default"))
    for states in runs:
        learn_run(separate, states)
    stream = GatingModel(preset("default"))
    flat = [s for states in runs for s in states]
    learn_run(stream, flat)
    probe = scripted_run(0.05, run=9)[0]
    assert stream.node_counts() == separate.node_counts()
    assert rollout(stream, probe, 100)[-1] == rollout(separate, probe, 100)[-1]


def test_same_stream_same_model_same_predictions():
    models = [GatingModel(preset("default")) for _ in range(2)]
    for model in models:
        learn_run(model, scripted_run(0.0))
        learn_run(model, scripted_run(0.12, run=1))
    probe = scripted_run(0.06, run=2)[0]
    assert rollout(models[0], probe, 150)[-1] == rollout(models[1], probe, 150)[-1]
    target = Target("blue", 0.3, 0.8, 0.0)
    assert models[0].act(probe, target) == models[1].act(probe, target)


def test_node_counts_name_every_aitm():
    model = create_model("gating", config=preset("thesis"))
    assert model.node_counts() == {"actuator": 0, "gate": 0}
    learn_run(model, scripted_run(0.0))
    counts = model.node_counts()
    assert set(counts) == {"actuator", "gate", "predictor:blue"}
    # A constant action needs the minimum of two actuator nodes (§6.1.1).
    assert counts["actuator"] == 2
    assert counts["gate"] >= 2 and counts["predictor:blue"] >= 1


def test_predictor_learning_rates_override_the_shared_aitm_section():
    base = preset("default")
    config = dataclasses.replace(base, gating=dataclasses.replace(
        base.gating, predictor_lr_linear=0.25, predictor_lr_out=0.04, predictor_lr_in=0.02,
        predictor_sigma=0.07))
    model = GatingModel(config)
    learn_run(model, scripted_run(0.0))
    predictor = model._predictors[next(iter(model._predictors))]
    assert (predictor.config.lr_linear, predictor.config.lr_out, predictor.config.lr_in,
            predictor.config.sigma) == (0.25, 0.04, 0.02, 0.07)
    # the actuator model keeps the shared section's rates and sigma
    actuator = model._actuator_model.config
    assert (actuator.lr_linear, actuator.lr_out, actuator.lr_in, actuator.sigma) == \
        (base.aitm.lr_linear, base.aitm.lr_out, base.aitm.lr_in, base.aitm.sigma)


def test_insertion_threshold_max_is_the_predictors_own():
    # gating.insertion_threshold_max caps eq. 4.16's eps_ITM (test_aitm) in the free
    # predictors (not the blocked and pair ones: test_object_pairs); the actuator model keeps
    # the aitm section's rule (null = eq. 4.16 unbounded)
    base = preset("default")
    counts = {}
    for cap in (None, 0.003):
        config = dataclasses.replace(base, gating=dataclasses.replace(
            base.gating, insertion_threshold_max=cap))
        model = GatingModel(config)
        # 0.012 m per frame: the block's change has |y| >= 0.01, where eq. 4.16 gives
        # eps_ITM = 0.01 and the cap 0.003 makes the predictor insert where it absorbed
        for run, offset in enumerate((0.0, 0.1, -0.15)):
            learn_run(model, scripted_run(offset, run=run, action=Action(0.0, 1.2)))
        predictor = model._predictors[next(iter(model._predictors))]
        assert predictor.config.insertion_threshold_max == cap
        assert model._actuator_model.config.insertion_threshold_max == \
            base.aitm.insertion_threshold_max is None
        counts[cap] = model.node_counts()["predictor:blue"]
    assert counts[0.003] > counts[None]


def test_predicted_state_carries_the_implied_velocities():
    model = GatingModel(preset("default"))
    learn_run(model, scripted_run(0.0))
    start = scripted_run(0.0, run=1)[40]
    following = model.predict(start, PUSH)
    actuator = following.get("actuator")
    assert following.frame == start.frame + 1
    assert following.time == pytest.approx(start.time + DT)
    assert actuator.vy == pytest.approx(0.5, rel=1e-6)
    block_before, block_after = start.get("blue"), following.get("blue")
    assert block_after.vy == pytest.approx((block_after.y - block_before.y) / DT)


@pytest.mark.parametrize("name", PRESETS)
def test_act_pushes_from_below_to_move_the_block_up(name):
    model = GatingModel(preset(name))
    for i, offset in enumerate((0.0, -0.05, 0.05)):
        learn_run(model, scripted_run(offset, run=i))
    # Actuator right below the block, touching distance: the push goes up at push speed.
    world = make_world(0, 5, (0.0, 0.25 - HALF_DEPTH - RADIUS - 0.005), (0.0, 0.25))
    action = model.act(world, Target("blue", 0.0, 0.6, 0.0))
    assert action.vx == pytest.approx(0.0, abs=0.02)
    assert action.vy == pytest.approx(model.config.move_to_target.push_speed, abs=0.01)


def test_act_circles_when_the_goal_point_is_far():
    model = GatingModel(preset("default"))
    learn_run(model, scripted_run(0.0))
    # Actuator above the block; pushing up needs the actuator below: circle.
    world = make_world(0, 1, (0.0, 0.25 + HALF_DEPTH + RADIUS + 0.05), (0.0, 0.25))
    action = model.act(world, Target("blue", 0.0, 0.6, 0.0))
    assert math.hypot(action.vx, action.vy) == \
        pytest.approx(model.config.move_to_target.circling_speed)


def test_target_across_pi_is_already_reached():
    model = GatingModel(preset("default"))
    learn_run(model, scripted_run(0.0))
    world = make_world(0, 1, (0.0, 0.0), (0.0, 0.25), yaw=-math.pi + 0.005)
    assert model.act(world, Target("blue", 0.0, 0.25, math.pi)) == Action(0.0, 0.0)


def first_yaw_asked(name: str, target: Target) -> float:
    """The yaw difference the inverse model of a gating model of preset ``name`` (trained on
    one central push) is first asked to reduce when acting towards ``target`` from below."""
    model = GatingModel(preset(name))
    learn_run(model, scripted_run(0.0))
    asked = []
    inverse = next(iter(model._inverse.values()))
    query = inverse.query

    def recording_query(difference, current=None):
        asked.append(float(difference[2]))
        return query(difference, current)

    inverse.query = recording_query
    model.act(make_world(0, 1, (0.0, 0.0), (0.0, 0.25)), target)
    return asked[0]


@pytest.mark.parametrize(("name", "target_x", "expected"), [
    ("default", -0.5, (1.0, 1.0)),   # target left of the push line: both counter-clockwise
    ("default", 0.5, (-1.0, -1.0)),  # right of it: both clockwise
    ("thesis", -0.5, (1.0, -1.0)),   # the thesis: the wrapped sign, as the first frame has it
])
def test_mirrored_targets_near_pi_turn_the_same_way(name, target_x, expected):
    """Targets at +-(pi - 0.05) (move_to_target.seam_margin, target_side); the
    actuator below the block pushes along +y."""
    turned = tuple(math.copysign(1.0, first_yaw_asked(name, Target("blue", target_x, 0.6, yaw)))
                   for yaw in (math.pi - 0.05, -math.pi + 0.05))
    assert turned == expected


def test_no_preconditions_falls_back_towards_the_object():
    model = GatingModel(preset("default"))         # nothing learned yet
    world = make_world(0, 0, (0.0, -1.0), (0.0, 0.25))
    action = model.act(world, Target("blue", 0.5, 0.5, 0.0))
    assert math.hypot(action.vx, action.vy) == \
        pytest.approx(model.config.move_to_target.push_speed)
    assert action.vy > 0.0


def test_world_without_the_actuator_is_a_clear_error():
    model = GatingModel(preset("default"))
    block_only = WorldState(frame=0, objects=(scripted_run(0.0)[0].get("blue"),))
    with pytest.raises(KeyError, match="no object named 'actuator'"):
        model.predict(block_only, PUSH)


def test_state_dict_round_trip_gives_identical_predictions():
    model = GatingModel(preset("default"))
    learn_run(model, scripted_run(0.0))
    learn_run(model, scripted_run(0.1, run=1))
    restored = GatingModel.from_state_dict(model.state_dict())
    probe = scripted_run(0.05, run=2)[0]
    assert restored.node_counts() == model.node_counts()
    assert rollout(restored, probe, 150)[-1] == rollout(model, probe, 150)[-1]


def test_snapshot_round_trip(tmp_path):
    model = GatingModel(preset("thesis"))
    learn_run(model, scripted_run(0.0))
    path = tmp_path / "gating.snapshot"
    model.save(path)
    restored = GatingModel.load(path)
    probe = scripted_run(-0.05, run=3)[0]
    assert restored.config == model.config
    assert rollout(restored, probe, 150)[-1] == rollout(model, probe, 150)[-1]


def test_corrupt_or_foreign_snapshot_is_a_clear_error(tmp_path):
    path = tmp_path / "broken.snapshot"
    path.write_bytes(b"not a snapshot")
    with pytest.raises(SnapshotError, match="not a readable pushlearn snapshot"):
        GatingModel.load(path)
    other = tmp_path / "other.snapshot"
    save_snapshot(other, "interaction", {"anything": 1})
    with pytest.raises(SnapshotError, match="expected 'gating'"):
        GatingModel.load(other)


@pytest.mark.parametrize("name", PRESETS)
def test_a_touching_approach_is_taken_when_the_predicted_push_helps(name):
    # The approach to the goal point itself (no standoff behind it on the push line).
    config = preset(name)
    model = GatingModel(dataclasses.replace(config, move_to_target=dataclasses.replace(
        config.move_to_target, approach_standoff=0.0)))
    for i, offset in enumerate((0.0, -0.02, 0.02)):
        learn_run(model, scripted_run(offset, run=i))
    # 2 mm below the lower face, 14 mm beside the goal point: the direct move touches the
    # block, and the gate + predictor say that push moves it up, towards the target.
    world = make_world(0, 5, (0.012, 0.25 - HALF_DEPTH - RADIUS - 0.002), (0.0, 0.25))
    action = model.act(world, Target("blue", 0.0, 0.6, 0.0))
    assert math.hypot(action.vx, action.vy) == \
        pytest.approx(model.config.move_to_target.push_speed)
    assert action.vx < 0.0 < action.vy


def test_default_pursues_the_alternative_nearest_to_the_actuator():
    from pushlearn_models.core.aim import Preconditions

    left = np.array([1, 0, 0.0, -0.005, -0.23, 0.07, 0.0, -0.005])
    right = np.array([1, 0, 0.0, -0.005, 0.23, -0.07, 0.0, 0.005])
    answer = Preconditions(values=left, mask=np.ones(8, bool), signs=np.sign(left),
                           dimension=2, direction=1, alternatives=(left, right), chosen=0)
    current = np.array([1, 0, 0.1, -0.005, 0.3, -0.1, 0.0, 0.005])   # near "right"
    assert GatingModel(preset("default"))._alternative(answer, current) is right
    assert GatingModel(preset("thesis"))._alternative(answer, current) is left


def test_distance_gate_puts_its_boundary_between_contact_and_free_samples():
    from pushlearn_models.core.gating import DistanceGate

    gate = DistanceGate()
    assert gate.predict_one(-1.0) == 0                 # nothing learned: never contact
    for d in (0.17, 0.1, 0.02, 0.004):                 # approach, no change
        gate.learn_one(d, False)
    gate.learn_one(-0.005, True)                       # first contact
    assert gate.boundary == pytest.approx((-0.005 + 0.004) / 2)
    assert gate.predict_one(-0.004) == 1 and gate.predict_one(0.001) == 0
    # A contact farther out than the nearest free sample makes that sample obsolete: the
    # boundary falls back to the contact until a free sample beyond it is seen.
    gate.learn_one(0.006, True)
    assert gate.boundary == pytest.approx(0.006)
    gate.learn_one(0.01, False)
    assert gate.boundary == pytest.approx(0.008)
    # Free samples inside the contact region (the actuator leaving) do not move it.
    gate.learn_one(-0.001, False)
    assert gate.boundary == pytest.approx(0.008)
    restored = DistanceGate.from_state_dict(gate.state_dict())
    assert restored.boundary == gate.boundary


def test_thesis_preset_rounds_observed_poses_like_the_reference_parser():
    # 0.2504 -> 0.2508 is a 0.4 mm step; parsed with 3 decimals it reads 0.250 -> 0.251, a
    # change of 1 mm, which is what the reference implementation learned from.
    before = make_world(0, 0, (1.0, 0.0), (0.0, 0.2504))
    after = make_world(1, 0, (1.0, 0.005), (0.0, 0.2508), (0.0, 0.5))
    thesis = GatingModel(preset("thesis"))
    thesis.learn(before, PUSH, after)
    assert "predictor:blue" in thesis.node_counts()
    inputs, outputs = thesis._predictors[1].nodes()
    assert outputs[0] == pytest.approx((0.0, 0.001, 0.0))


def turned(world, yaw, centre):
    """``world`` rotated by ``yaw`` about ``centre``: poses, velocities and orientations."""
    c, s = math.cos(yaw), math.sin(yaw)

    def turn(x, y):
        return c * x - s * y, s * x + c * y

    objects = []
    for o in world.objects:
        x, y = turn(o.x - centre[0], o.y - centre[1])
        vx, vy = turn(o.vx, o.vy)
        objects.append(o.with_motion(centre[0] + x, centre[1] + y, o.yaw + yaw, vx, vy, o.wz))
    return dataclasses.replace(world, objects=tuple(objects))


@pytest.mark.parametrize("name, expected", [("thesis", (-0.004, 0.004)),
                                            ("default", (-0.00354, 0.00354))])
def test_predicted_displacement_is_rounded_in_world_coordinates(name, expected):
    # The reference implementation turns a predicted change into world coordinates and
    # rounds it to 3 decimals before adding it: the learned 5 mm push along a block turned
    # by 45° moves it by (-0.0035, 0.0035) m, which the thesis preset predicts as
    # (-0.004, 0.004); the default preset (full precision) keeps it.
    model = GatingModel(preset(name))
    for run in range(2):
        learn_run(model, scripted_run(0.0, run=run))
    before, after = scripted_run(0.0, run=2)[100:102]
    centre = (before.get("blue").x, before.get("blue").y)
    before, after = turned(before, math.pi / 4, centre), turned(after, math.pi / 4, centre)
    old, new = before.get("actuator"), after.get("actuator")
    block = before.get("blue")
    predicted = model._predict_object(block, new, (new.x - old.x, new.y - old.y),
                                      model._displacement(block), before)
    assert (predicted.x - block.x, predicted.y - block.y) == \
        pytest.approx(expected, abs=1e-5 if name == "default" else 1e-12)


def pushed_without_velocities():
    """Three frames of a push from below, the block carried 5 mm per frame, while the world
    states report both objects at rest (vx = vy = 0)."""
    touching = 0.25 - HALF_DEPTH - RADIUS + 0.001
    return [make_world(frame, 0, (0.0, touching + 0.005 * frame), (0.0, 0.25 + 0.005 * frame))
            for frame in range(3)]


def test_observed_steps_are_the_displacements_into_the_last_learned_world():
    from pushlearn_models.core.gating import ObservedSteps

    w0, w1, w2 = pushed_without_velocities()
    steps = ObservedSteps()
    assert steps.into(w0) == {}
    steps.observe(w0, w1)
    into = steps.into(w1)
    assert sorted(into) == ["actuator", "blue"]
    assert into["actuator"] == pytest.approx((0.0, 0.005))
    assert into["blue"] == pytest.approx((0.0, 0.005))
    assert steps.into(w2) == {}                                     # not observed yet
    assert steps.into(dataclasses.replace(w1, run=1)) == {}         # another run


@pytest.mark.parametrize("observed, closing_signs", [(True, [(-1, 1), (0, 1)]),
                                                     (False, [(-1, 2)])])
def test_thesis_features_take_the_block_velocity_from_its_observed_poses(observed,
                                                                         closing_signs):
    # §4.3.1: the velocity is "the finite difference of the current and last position".
    # The second transition's block moved 5 mm in the frame before, as fast as the actuator
    # now: closing 0 (the first, from a resting block, -0.005). Taken from the world states
    # (which report rest) both transitions close at -0.005.
    config = preset("thesis")
    config = dataclasses.replace(config, gating=dataclasses.replace(
        config.gating, observed_velocity=observed))
    model = GatingModel(config)
    learn_run(model, pushed_without_velocities())
    combos = model._inverse[1].combinations(1, 1)          # (dy, +) of the blue block
    assert sorted((key[3], count) for key, (_, _, count) in combos.items()) == closing_signs


def test_the_kept_actuator_step_follows_what_the_actuator_model_learns():
    # The actuator model's answer is kept per action between learns (an open-loop run asks
    # it every frame): after a learn the prediction is the changed model's (thesis: the
    # winner's output moves halfway to a sample within eps_max, eq. 4.15, and eq. 4.9 mixes
    # it with the other node at the same input: (0.005 + 0.0065) / 2, rounded to 0.006).
    model = GatingModel(preset("thesis"))
    far = (0.0, 5.0)  # the block out of reach: only the actuator moves
    steps = [make_world(k, 0, (0.0, 0.005 * k), far) for k in range(3)]
    learn_run(model, steps)
    assert model.predict(steps[-1], PUSH).get("actuator").y == pytest.approx(0.015)
    assert model.predict(steps[-1], PUSH).get("actuator").y == pytest.approx(0.015)
    faster = [make_world(k, 1, (0.0, 0.008 * k), far) for k in range(2)]
    learn_run(model, faster)
    moved = model.predict(steps[-1], PUSH).get("actuator").y
    assert moved == pytest.approx(0.01 + 0.006)
    # the same value as the actuator model's own answer, for every sign of a zero
    for action in (Action(0.0, 0.5), Action(-0.0, 0.5), Action(0.0, 0.5)):
        step = model._actuator_model.predict_one(action.vector)
        predicted = model.predict(steps[-1], action).get("actuator")
        assert (predicted.x, predicted.y) == (0.0 + float(np.round(step[0], 3)),
                                              0.01 + float(np.round(step[1], 3)))


def test_a_mirrored_predictor_predicts_the_mirrored_push_it_never_saw():
    # gating.mirror "x": a push from below, learned once, serves a push from above (the
    # block's frame mirrored about its x axis); without it the model has no such push.
    down = Action(PUSH.vx, -PUSH.vy)
    # the actuator's own model learns the downward action on a pass beside the block
    beside = [mirrored_about_the_block(s) for s in scripted_run(0.6, run=1)]
    truth = [mirrored_about_the_block(s) for s in scripted_run(0.0, run=2)]
    finals = {}
    for mirror in ("x", "none"):
        model = GatingModel(ModelConfig.from_dict(
            {"name": "default", "gating": {"mirror": mirror}}))
        learn_run(model, scripted_run(0.0, run=0))
        learn_run(model, beside, action=down)
        finals[mirror] = rollout(model, truth[0], 150, action=down)[-1].get("blue")
    actual, guess = truth[-1].get("blue"), finals["x"]
    assert 0.25 - actual.y > 0.5  # pushed down by more than half a metre
    assert math.hypot(actual.x - guess.x, actual.y - guess.y) < 0.01
    assert abs(guess.yaw) < 0.01
    # unmirrored, the only push it knows moves the block up
    assert finals["none"].y > guess.y + 0.4
