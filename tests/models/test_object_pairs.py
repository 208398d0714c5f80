"""Object-object pairs of the gating model (``core.object_pairs``; thesis §3.3 "gated per
pair", the open problem of §3.3.3 / §6.1.4) on a scripted chain of pushes (no physics).

The scripted world: the actuator pushes the blue block straight up (as in test_gating), and
once the blue block's far edge would overlap the red block (0.3 x 0.3 m) behind it, the red
block is carried along by the same displacement.
"""

import dataclasses
import math

import numpy as np
import pytest
from pushlearn_models.core.config import preset
from pushlearn_models.core.gating import GatingModel
from pushlearn_models.core.object_pairs import nearest_cause
from pushlearn_models.core.state import SHAPE_BOX, Action, ObjectState, WorldState
from streams import DT, HALF_DEPTH, PUSH, RADIUS, learn_run, make_world, rollout

RED_HALF = 0.15


def chain_run(offset, red_xy, frames=150, run=0):
    """Actuator -> blue block -> red block, pure translations along +y."""
    ax, ay, bx, by = offset, 0.0, 0.0, 0.25
    rx, ry = red_xy
    states = []
    block_v = red_v = (0.0, 0.0)
    for frame in range(frames + 1):
        if frame:
            ax, ay = ax + PUSH.vx * DT, ay + PUSH.vy * DT
            block_v = red_v = (0.0, 0.0)
            gap = (by - HALF_DEPTH) - (ay + RADIUS)
            if abs(ax - bx) < 0.25 + RADIUS * 0.5 and gap < -1e-9 and ay < by:
                by += -gap
                block_v = (0.0, -gap / DT)
            overlap = (by + HALF_DEPTH) - (ry - RED_HALF)
            if abs(rx - bx) < 0.25 + RED_HALF and overlap > 1e-9 and by < ry:
                ry += overlap
                red_v = (0.0, overlap / DT)
        world = make_world(frame, run, (ax, ay), (bx, by), (PUSH.vx, PUSH.vy), block_v)
        red = ObjectState("red", 2, SHAPE_BOX, (0.3, 0.3, 0.1), rx, ry, 0.0, *red_v)
        states.append(WorldState(frame=frame, objects=(*world.objects, red), run=run,
                                 time=frame * DT))
    return states


def paired(enabled: bool):
    config = preset("default")
    return dataclasses.replace(config, gating=dataclasses.replace(config.gating,
                                                                  object_pairs=enabled))


def trained(config, runs):
    model = GatingModel(config)
    for i, (offset, red) in enumerate(runs):
        model.reset_episode()
        learn_run(model, chain_run(offset, red, run=i))
    return model


TRAINING = ((0.0, (0.0, 0.55)), (0.1, (0.1, 0.6)), (-0.1, (-0.1, 0.5)))


def test_presets_switch_object_pairs():
    assert preset("thesis").gating.object_pairs is False
    assert preset("default").gating.object_pairs is True


def test_nearest_cause_is_the_closest_outline_after_the_move():
    actuator = np.zeros(8)
    actuator[2] = 0.1
    near, far = np.zeros(8), np.zeros(8)
    near[2], far[2] = 0.01, 0.5
    assert nearest_cause(actuator, {"blue": near, "green": far}) == "blue"
    assert nearest_cause(actuator, {"green": far}) is None
    assert nearest_cause(actuator, {}) is None


def test_the_red_block_pushed_by_the_blue_one_is_learned_and_predicted():
    model = trained(paired(True), TRAINING)
    counts = model.node_counts()
    assert counts["pair_predictor:red<-blue"] >= 1
    assert "pair_predictor:blue<-red" not in counts  # red never pushed blue
    test = chain_run(0.05, (0.05, 0.57), run=9)
    predicted = rollout(model, test[0], 150)[-1]
    actual = test[-1]
    moved = actual.get("red").y - test[0].get("red").y
    assert moved > 0.2
    assert abs(predicted.get("red").y - actual.get("red").y) < 0.02
    assert abs(predicted.get("blue").y - actual.get("blue").y) < 0.01


def test_a_red_block_out_of_reach_is_predicted_to_stay_exactly():
    model = trained(paired(True), TRAINING)
    test = chain_run(0.0, (0.0, 1.2), run=9)
    assert test[-1].get("red").y == test[0].get("red").y
    predicted = rollout(model, test[0], 150)[-1]
    assert predicted.get("red").y == test[0].get("red").y
    assert predicted.get("red").x == test[0].get("red").x


def test_without_pairs_the_actuator_is_blamed_for_the_red_blocks_change():
    """The thesis's model: the red block's change is learned against the actuator, whose
    gate then reaches as far as the red block was pushed from (§3.3.3)."""
    model = trained(paired(False), TRAINING)
    assert not any(name.startswith("pair_") for name in model.node_counts())
    # the red block changed while the actuator was a block's depth (0.1 m) away from it
    assert model._gate.boundary > 0.05
    assert abs(trained(paired(True), TRAINING)._gate.boundary) < 0.01


def test_single_block_streams_are_learned_exactly_as_without_pairs():
    """Reuse of the single-block model: with one block there is no pair, and the switch
    changes no prediction (bit-identical on this machine)."""
    from test_gating import scripted_run

    models = [GatingModel(paired(enabled)) for enabled in (True, False)]
    for model in models:
        for i, offset in enumerate((0.0, 0.15, -0.2)):
            learn_run(model, scripted_run(offset, run=i))
    start = scripted_run(0.05, run=7)[0]
    with_pairs, without = (rollout(m, start, 150) for m in models)
    assert [w.objects for w in with_pairs] == [w.objects for w in without]
    assert models[0].node_counts() == models[1].node_counts()


def test_a_blocked_block_learns_apart_from_the_free_one():
    """While the red block is within BLOCKING_RANGE of the blue one, the actuator's change
    of the blue block goes to its blocked predictor; the free pushes of the same runs to the
    blue block's own predictor, which predicts a free push as a model trained on the free
    frames alone does."""
    from pushlearn_models.core.object_pairs import BLOCKING_RANGE

    model = trained(paired(True), TRAINING)
    counts = model.node_counts()
    assert counts["blocked_predictor:blue"] >= 1 and counts["predictor:blue"] >= 1
    free_only = GatingModel(paired(True))
    for i, (offset, red) in enumerate(TRAINING):
        free_only.reset_episode()
        states = chain_run(offset, red, run=i)
        blocked_from = next(k for k, w in enumerate(states)
                            if w.get("red").y - RED_HALF - (w.get("blue").y + HALF_DEPTH)
                            < BLOCKING_RANGE)
        learn_run(free_only, states[:blocked_from])
    assert free_only.node_counts()["predictor:blue"] == counts["predictor:blue"]
    assert "blocked_predictor:blue" not in free_only.node_counts()
    # a free push (red far away): both predict the same blue block, to the last bit
    alone = chain_run(0.05, (0.0, 1.5), run=9)[0]
    assert rollout(model, alone, 60)[-1].get("blue") == rollout(free_only, alone, 60)[-1].get(
        "blue")


@pytest.mark.parametrize(("key", "field", "value", "fallback"), [
    ("blocked_sigma", "sigma", 0.2, lambda config: config.gating.predictor_sigma),
    ("blocked_support", "support_exponent", 2.0, lambda config: config.aitm.support_exponent),
])
def test_the_blocked_predictor_has_its_own_setting(key, field, value, fallback):
    """``gating.blocked_sigma`` (σ) and ``gating.blocked_support`` (the support exponent,
    ``aitm.support_exponent``) set that setting of the blocked predictors alone: the free
    block's and the pairs' predictors keep theirs (``predictor_sigma``, the ``aitm``
    section's); null = theirs."""
    base = paired(True)
    assert getattr(base.gating, key) != fallback(base)
    for setting, expected in ((value, value), (None, fallback(base))):
        config = dataclasses.replace(base, gating=dataclasses.replace(
            base.gating, **{key: setting}))
        model = trained(config, TRAINING)
        assert model._pairs.blocked and model._pairs.predictors and model._predictors
        assert {getattr(p.config, field) for p in model._pairs.blocked.values()} == {expected}
        for predictor in (*model._pairs.predictors.values(), *model._predictors.values()):
            assert getattr(predictor.config, field) == fallback(base)


def test_insertion_threshold_max_is_the_free_predictors_alone():
    """``gating.insertion_threshold_max`` (eq. 4.16's ceiling) reaches the free blocks'
    predictors; the blocked and pair predictors keep the ``aitm`` section's (null): they
    lost with it on the object-object folds (docs/tuning.md "The decade step of eps_ITM in
    the gating predictors")."""
    base = paired(True)
    assert base.gating.insertion_threshold_max == 0.003
    assert base.aitm.insertion_threshold_max is None
    model = trained(base, TRAINING)
    assert model._pairs.blocked and model._pairs.predictors and model._predictors
    assert {p.config.insertion_threshold_max for p in model._predictors.values()} == {0.003}
    for predictor in (*model._pairs.predictors.values(), *model._pairs.blocked.values()):
        assert predictor.config.insertion_threshold_max is None


def with_blocked_memory(neighbours, sigma=None):
    config = paired(True)
    return dataclasses.replace(config, gating=dataclasses.replace(
        config.gating, blocked_memory=neighbours, blocked_memory_sigma=sigma))


def test_a_blocked_memory_keeps_every_blocked_sample_and_nothing_else_changes():
    """``gating.blocked_memory``: the blocked predictor is a ``SampleMemory`` of every
    sample the blocked AITM would learn from (its ``n_updates``), counted in node_counts;
    the free block's predictor, the gate and the pairs learn the same as with the AITM."""
    from pushlearn_models.core.sample_memory import SampleMemory

    aitm = trained(with_blocked_memory(None), TRAINING)
    memory = trained(with_blocked_memory(5), TRAINING)
    blocked = memory._pairs.blocked[1]
    assert isinstance(blocked, SampleMemory) and blocked.neighbours == 5
    assert blocked.n_nodes == aitm._pairs.blocked[1].n_updates > 10
    counts, aitm_counts = memory.node_counts(), aitm.node_counts()
    assert counts.pop("blocked_predictor:blue") == blocked.n_nodes
    assert aitm_counts.pop("blocked_predictor:blue") < blocked.n_nodes
    assert counts == aitm_counts
    free = chain_run(0.05, (0.0, 1.5), run=9)[0]  # nothing blocks the blue block
    assert rollout(memory, free, 60)[-1].get("blue") == rollout(aitm, free, 60)[-1].get("blue")


def test_a_one_neighbour_blocked_memory_predicts_a_learned_blocked_frame_exactly():
    """Asked one step ahead from a training run's blocked frame, a memory with one
    neighbour answers with the change learned there (equally near frames of the steady
    push changed alike); the chain still pushes the red block ahead of the blue one."""
    model = trained(with_blocked_memory(1), TRAINING)
    states = chain_run(*TRAINING[0], run=0)
    blocked = [k for k in range(len(states) - 1)
               if model._blocking(states[k].get("blue"), states[k]) is not None]
    assert len(blocked) > 10
    for k in blocked[::7]:
        predicted = model.predict(states[k], PUSH).get("blue")
        assert predicted.y == pytest.approx(states[k + 1].get("blue").y, abs=1e-9)
        assert predicted.x == pytest.approx(states[k + 1].get("blue").x, abs=1e-9)
    test = chain_run(0.05, (0.05, 0.57), run=9)
    predicted = rollout(model, test[0], 150)[-1]
    assert abs(predicted.get("blue").y - test[-1].get("blue").y) < 0.01
    assert abs(predicted.get("red").y - test[-1].get("red").y) < 0.02


def test_snapshot_keeps_a_blocked_memory(tmp_path):
    model = trained(with_blocked_memory(3, sigma=0.2), TRAINING[:1])
    path = tmp_path / "model.npz"
    model.save(path)
    loaded = GatingModel.load(path)
    assert loaded.node_counts() == model.node_counts()
    assert loaded._pairs.blocked[1].sigma == 0.2
    test = chain_run(0.0, (0.0, 0.55), run=9)
    a, b = rollout(model, test[0], 150)[-1], rollout(loaded, test[0], 150)[-1]
    assert a.get("blue") == b.get("blue") and a.get("red") == b.get("red")


def test_snapshot_keeps_the_pairs(tmp_path):
    model = trained(paired(True), TRAINING[:1])
    path = tmp_path / "model.npz"
    model.save(path)
    loaded = GatingModel.load(path)
    assert loaded.node_counts() == model.node_counts()
    assert loaded.node_counts()["blocked_predictor:blue"] >= 1
    test = chain_run(0.0, (0.0, 0.55), run=9)
    a, b = rollout(model, test[0], 150)[-1], rollout(loaded, test[0], 150)[-1]
    assert a.get("red").y == pytest.approx(b.get("red").y, abs=1e-12)
    assert math.isfinite(a.get("red").y)


def test_blocking_is_the_gap_to_the_nearest_other_block_and_where_it_stands():
    from pushlearn_models.core.object_pairs import BLOCKING_RANGE, Neighbours, blocking

    neighbours = Neighbours("actuator")

    def blocked(world):
        return blocking(world.get("blue"), world, neighbours.of(world)["blue"])

    far = chain_run(0.0, (0.0, 1.0))[0]  # bounding circles (0.255, 0.212 m) 0.28 m apart
    assert neighbours.of(far)["blue"] == () and blocked(far) == (1.0, 0.0, 0.0)
    state = chain_run(0.0, (0.0, 0.55))[0]  # 0.1 m: within the bounding circles' reach
    assert neighbours.of(state) == {"blue": ("red",), "red": ("blue",)}
    assert blocked(state) == (1.0, 0.0, 0.0)  # the outlines are 0.1 m apart: out of range
    # half the range away, 0.1 m to the side: half free, the red centre (0.1, 0.225) in
    # blue's frame times 1 - free
    near = chain_run(0.0, (0.1, 0.45 + 0.5 * BLOCKING_RANGE))[0]
    assert blocked(near) == pytest.approx((0.5, 0.05, 0.5 * (0.2 + 0.5 * BLOCKING_RANGE)))
    touching = chain_run(0.0, (0.0, 0.45))[0]  # red's near edge on blue's far edge
    assert blocked(touching) == pytest.approx((0.0, 0.0, 0.2), abs=1e-12)
    into = chain_run(0.0, (0.0, 0.44))[0]  # 0.01 m into it: still no gap (signed distance)
    assert blocked(into) == pytest.approx((0.0, 0.0, 0.19), abs=1e-12)
    alone = WorldState(frame=0, objects=state.objects[:2])
    assert neighbours.of(alone) == {"blue": ()} and blocked(alone) == (1.0, 0.0, 0.0)


def test_pair_input_adds_the_relative_yaw_modulo_a_half_turn_and_the_turn():
    from pushlearn_models.core.object_pairs import YAW_STEP_SCALE, pair_input

    state = chain_run(0.0, (0.0, 0.55))[0]
    red, blue = state.get("red"), state.get("blue")
    turned = blue.moved(blue.x, blue.y, math.pi - 0.2)
    inputs = pair_input(np.array([1.0, 2.0]), red, turned, 0.01)
    assert inputs[:2].tolist() == [1.0, 2.0]
    assert inputs[2] == pytest.approx(-0.2)  # pi - 0.2 is -0.2 for a box
    assert inputs[3] == pytest.approx(0.01 * YAW_STEP_SCALE)


def test_a_pair_input_folds_with_the_cause_and_its_turn():
    """``gating.mirror`` for the pair predictors (``object_pairs.pair_mirror``): keyed on the
    cause's position in the object's frame; the cause's relative yaw and its turn change
    sign under either reflection, and under both (a half turn) they stay."""
    from pushlearn_models.core.features import REL_VX, REL_VY, REL_X, REL_Y
    from pushlearn_models.core.frame_mirror import local_change_mirror
    from pushlearn_models.core.object_pairs import pair_input, pair_mirror

    red = ObjectState("red", 2, SHAPE_BOX, (0.3, 0.3, 0.1), 0.0, 0.55, 0.1, 0.0, 0.0)
    blue = ObjectState("blue", 1, SHAPE_BOX, (0.5, 0.1, 0.1), 0.05, 0.25, 0.3, 0.0, 0.5)
    # closing, rel_x, rel_y, rel_vx, rel_vy of the blue block in the red one's frame
    selected = np.array([0.004, -0.06, -0.3, 0.001, 0.005])
    inputs = pair_input(selected, red, blue, 0.01)
    np.testing.assert_allclose(inputs[5:], [0.2, 0.4], atol=1e-12)

    def folded(axes):
        mirror = local_change_mirror((3, 4, 5, 6, 7), (REL_X, REL_Y), (REL_VX, REL_VY), axes)
        return pair_mirror(mirror).canonical(inputs)

    about_x, signs = folded("x")
    np.testing.assert_allclose(about_x, [0.004, -0.06, 0.3, 0.001, -0.005, -0.2, -0.4],
                               atol=1e-12)
    np.testing.assert_array_equal(signs, [1.0, -1.0, -1.0])
    about_y, signs = folded("y")
    np.testing.assert_allclose(about_y, [0.004, 0.06, -0.3, -0.001, 0.005, -0.2, -0.4],
                               atol=1e-12)
    np.testing.assert_array_equal(signs, [-1.0, 1.0, -1.0])
    half_turn, signs = folded("xy")
    np.testing.assert_allclose(half_turn, [0.004, 0.06, 0.3, -0.001, -0.005, 0.2, 0.4],
                               atol=1e-12)
    np.testing.assert_array_equal(signs, [-1.0, -1.0, 1.0])
    assert pair_mirror(None) is None


def reflected(states, centre_y=0.25):
    """``states`` reflected about the line y = ``centre_y`` (the blue block's axis at rest)."""
    return [WorldState(frame=s.frame, objects=tuple(
        dataclasses.replace(o, y=2 * centre_y - o.y, yaw=-o.yaw, vy=-o.vy, wz=-o.wz)
        for o in s.objects),
        run=s.run, time=s.time) for s in states]


def test_a_mirrored_pair_predicts_the_mirrored_chain_it_never_saw():
    """``gating.mirror`` "x": chains pushed up (the blue block below the red one), learned,
    serve a chain pushed down (the blue block above): the red block moves down as far as
    in reality. Unmirrored, the only chains the model knows move the blocks up."""
    down = Action(PUSH.vx, -PUSH.vy)
    # the actuator's own model learns the downward action on a pass beside the blocks
    beside = reflected(chain_run(0.6, (0.0, 0.55), run=len(TRAINING)))
    truth = reflected(chain_run(0.05, (0.05, 0.57), run=9))
    finals = {}
    for mirror in ("x", "none"):
        config = paired(True)
        model = trained(dataclasses.replace(config, gating=dataclasses.replace(
            config.gating, mirror=mirror)), TRAINING)
        learn_run(model, beside, action=down)
        finals[mirror] = rollout(model, truth[0], 150, action=down)[-1]
    start, actual, guess = truth[0].get("red"), truth[-1].get("red"), finals["x"].get("red")
    assert start.y - actual.y > 0.2  # pushed down by more than 0.2 m
    assert abs(guess.y - actual.y) < 0.02 and abs(guess.x - actual.x) < 0.01
    assert abs(guess.yaw) < 0.01
    assert abs(finals["x"].get("blue").y - truth[-1].get("blue").y) < 0.01
    # unmirrored, the red block is not predicted down with the blue one
    assert finals["none"].get("red").y > guess.y + 0.15


def separating(share):
    config = paired(True)
    return dataclasses.replace(config, gating=dataclasses.replace(config.gating,
                                                                  separation_share=share))


def separation_rollouts(new_model):
    """(start, {share: 150 open-loop frames from start}) of the blue block pushed towards
    the red one 0.05 m in front of it, by ``new_model(share)`` for the separation shares
    None, 1 and 0, each trained on three single-block pushes (no pair learned)."""
    from test_gating import scripted_run

    start = chain_run(0.0, (0.0, 0.5), run=9)[0]
    rollouts = {}
    for share in (None, 1.0, 0.0):
        model = new_model(share)
        for i, offset in enumerate((0.0, 0.15, -0.2)):
            learn_run(model, scripted_run(offset, run=i))
        assert not any(name.startswith("pair_") for name in model.node_counts())
        rollouts[share] = rollout(model, start, 150)
    return start, rollouts


def test_predicted_blocks_are_pushed_apart_where_they_would_overlap():
    """A model that learned single-block pushes only has no pair predictor: the blue block
    it predicts to move drives into the red block (0.05 m in front of it) and the red one
    stays. ``separation_share`` keeps the outlines apart: 1 pushes the red block ahead of
    the blue one, which moves as without it; 0 holds the blue block at the red one."""
    from pushlearn_models.core.features import signed_distance

    start, rollouts = separation_rollouts(lambda share: GatingModel(separating(share)))
    free = rollouts[None][-1]
    assert free.get("blue").y > 0.75  # pushed ~0.5 m: through the red block (0.35-0.65)
    assert min(signed_distance(w.get("blue"), w.get("red"))[0] for w in rollouts[None]) < -0.05
    assert free.get("red").y == start.get("red").y
    for share in (1.0, 0.0):
        assert all(signed_distance(w.get("blue"), w.get("red"))[0] > -1e-9
                   for w in rollouts[share])
    pushed = rollouts[1.0]
    assert [w.get("blue") for w in pushed] == [w.get("blue") for w in rollouts[None]]
    red = pushed[-1].get("red")
    # the red block's near edge ahead of the blue block's far edge, touching it
    assert red.y - RED_HALF == pytest.approx(pushed[-1].get("blue").y + 0.05, abs=1e-9)
    assert red.vy > 0.0 and red.x == start.get("red").x and red.yaw == 0.0
    held = rollouts[0.0][-1]
    assert held.get("red") == start.get("red")
    assert held.get("blue").y == pytest.approx(0.5 - RED_HALF - 0.05, abs=1e-9)


def test_a_block_pushed_out_of_the_way_pushes_the_next_one():
    """Blue -> red -> green, none of the pairs learned: the blue block pushes the red one
    out of its way, and the red one the green one behind it (0.02 m apart)."""
    from pushlearn_models.core.features import signed_distance
    from test_gating import scripted_run

    model = GatingModel(separating(1.0))
    learn_run(model, scripted_run(0.0))
    start = chain_run(0.0, (0.0, 0.5), run=9)[0]
    green = ObjectState("green", 3, SHAPE_BOX, (0.3, 0.3, 0.1), 0.0, 0.82, 0.0)
    start = WorldState(frame=0, objects=(*start.objects, green), run=9, time=0.0)
    end = rollout(model, start, 150)[-1]
    blue, red, green = (end.get(name) for name in ("blue", "red", "green"))
    assert red.y - RED_HALF == pytest.approx(blue.y + 0.05, abs=1e-9)
    assert green.y - RED_HALF == pytest.approx(red.y + RED_HALF, abs=1e-9)
    assert green.y > 0.82 + 0.1
    assert signed_distance(red, green)[0] > -1e-9


def test_separation_leaves_an_overlap_nothing_was_predicted_to_move_into():
    """Two blocks that overlap in the world the model starts from, with the actuator far
    away, are predicted to stay as they are: the separation only corrects predicted
    moves."""
    from test_gating import scripted_run

    model = GatingModel(separating(1.0))
    learn_run(model, scripted_run(0.0))
    start = chain_run(0.0, (0.0, 0.42), run=9)[0]  # red's edge 0.03 m inside the blue one
    away = Action(0.0, -0.5)
    predicted = rollout(model, start, 20, action=away)[-1]
    assert predicted.get("red").x == start.get("red").x
    assert (predicted.get("red").y, predicted.get("blue").y) == (start.get("red").y,
                                                                 start.get("blue").y)
