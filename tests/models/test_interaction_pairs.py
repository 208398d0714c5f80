"""Object-object pairs of the interaction-state model (``core.interaction_pairs``,
``interaction.object_pairs``; thesis §3.2 "pairs of objects", the open problem of §3.3.3 /
§6.1.4) on the scripted chain of pushes of test_object_pairs (no physics): the actuator
pushes the blue block straight up and the blue block carries the red block along."""

import dataclasses
from itertools import pairwise

import numpy as np
import pytest
from pushlearn_models.core.aitm import AITM
from pushlearn_models.core.config import ConfigError, ModelConfig, preset
from pushlearn_models.core.interaction import (
    ACTION_X,
    BLOCK_FREE,
    BLOCK_X,
    BLOCK_Y,
    REF_X,
    AbstractCollection,
    InteractionModel,
)
from pushlearn_models.core.interaction_pairs import InteractionPairs
from pushlearn_models.core.interaction_state import REFERENCE_POSE_FEATURES
from pushlearn_models.core.state import SHAPE_BOX, SHAPE_SPHERE, ObjectState, WorldState
from streams import learn_run, rollout
from test_object_pairs import TRAINING, chain_run


def paired(enabled: bool, blocked_forward: bool | None = None):
    """The default preset with ``object_pairs`` switched (and ``blocked_forward`` with it,
    unless given; without the pairs no ``separation_share``, which needs them, and without
    ``blocked_forward`` no ``blocked_memory``)."""
    config = preset("default")
    blocked = enabled if blocked_forward is None else blocked_forward
    share = config.interaction.separation_share if enabled else None
    memory = config.interaction.blocked_memory if blocked else None
    return dataclasses.replace(config, interaction=dataclasses.replace(
        config.interaction, object_pairs=enabled, blocked_forward=blocked,
        separation_share=share, blocked_memory=memory))


def trained(config, runs):
    """An interaction model that learned the chain runs (actuator offset, red block's
    position) ``runs``."""
    model = InteractionModel(config)
    for states in (chain_run(offset, red, run=i) for i, (offset, red) in enumerate(runs)):
        learn_run(model, states)
    return model


def test_presets_switch_object_pairs():
    assert preset("thesis").interaction.object_pairs is False
    assert preset("default").interaction.object_pairs is True


def test_the_red_block_pushed_by_the_blue_one_is_learned_and_predicted():
    model = trained(paired(True), TRAINING)
    # red never pushed blue: only the pair red <- blue learned a change
    assert [k for k in model.node_counts() if k.startswith("pair_predictor")] == [
        "pair_predictor:red<-blue"]
    reality = chain_run(0.05, (0.05, 0.57), run=9)
    predicted = rollout(model, reality[0], 150)
    assert reality[-1].get("red").y - reality[0].get("red").y > 0.2
    # the largest error over the 150 open-loop frames, per block and coordinate; the
    # scripted red block moves 0.23 m, the pair learned three runs of the chain: 0.02 m is
    # a tenth of its way, and it moves straight (x within 5 mm)
    worst = {(name, axis): max(abs(getattr(p.get(name), axis) - getattr(r.get(name), axis))
                               for p, r in zip(predicted, reality, strict=True))
             for name in ("red", "blue") for axis in ("x", "y")}
    assert worst[("red", "y")] < 0.02
    assert worst[("red", "x")] < 0.005
    assert worst[("blue", "y")] < 0.01


def test_a_red_block_out_of_reach_is_predicted_to_stay_exactly():
    model = trained(paired(True), TRAINING)
    test = chain_run(0.0, (0.0, 1.2), run=9)
    assert test[-1].get("red").y == test[0].get("red").y
    predicted = rollout(model, test[0], 150)[-1]
    red = test[0].get("red")
    assert (predicted.get("red").x, predicted.get("red").y, predicted.get("red").yaw) == (
        red.x, red.y, red.yaw)


def test_a_change_caused_by_a_block_is_not_learned_against_the_actuator():
    """The red block's pushed frames go to its pair: the ACs learn the two blocks' states
    with the actuator, the red block's only while nothing moved it (without pairs: every
    state, the two blocks' pairs included)."""
    runs = [chain_run(offset, red, run=i) for i, (offset, red) in enumerate(TRAINING)]
    transitions = sum(len(states) - 1 for states in runs)
    red_pushed = sum(after.get("red").y != before.get("red").y
                     for states in runs for before, after in pairwise(states))
    assert red_pushed > 50

    def episodes(model):
        return sum(n for _, n in model.collections())

    assert episodes(trained(paired(False), TRAINING)) == 4 * transitions
    assert episodes(trained(paired(True), TRAINING)) == 2 * transitions - red_pushed


def _pairs():
    return InteractionPairs("actuator", lambda: pytest.fail("no pair should learn a change"),
                            "none", lambda: 0.01)


def _world(frame, actuator_y, blue_y, red_y):
    actuator = ObjectState("actuator", 0, SHAPE_SPHERE, (0.025,) * 3, 0.0, actuator_y, 0.0)
    blue = ObjectState("blue", 1, SHAPE_BOX, (0.5, 0.1, 0.1), 0.0, blue_y, 0.0)
    red = ObjectState("red", 2, SHAPE_BOX, (0.3, 0.3, 0.1), 0.0, red_y, 0.0)
    return WorldState(frame=frame, objects=(actuator, blue, red), run=0, time=frame * 0.01)


def test_the_nearest_cause_after_its_move_takes_the_change():
    # the blue block (far edge 0.3) moves 5 mm into the red block (near edge 0.3); the
    # actuator stays 0.125 m below the red block's edge
    world, next_world = _world(0, 0.15, 0.25, 0.45), _world(1, 0.155, 0.255, 0.455)
    change = np.array([0.0, 0.005, 0.0])
    learned = []
    pairs = InteractionPairs("actuator", lambda: _Recorder(learned), "none", lambda: 0.01)
    assert pairs.learn(world, next_world, "red", True, change) is False
    assert len(learned) == 1
    inputs, output = learned[0]
    # closing (the blue block's 5 mm step towards red: negative, along minus the normal
    # from red to blue), its new position (0, -0.195) and its step (0, 0.005) in the red
    # block's frame, relative yaw 0 and no turn
    np.testing.assert_allclose(inputs, [-0.005, 0.0, -0.195, 0.0, 0.005, 0.0, 0.0],
                               atol=1e-12)
    np.testing.assert_allclose(output, change)
    gate = pairs.learners.gates[(2, 1)]
    assert gate.contact_max == pytest.approx(-0.005)  # the 5 mm overlap, signed


def test_the_actuator_keeps_its_changes_and_unchanged_blocks_teach_the_gate():
    pairs = _pairs()
    # the red block is 0.2 m from the blue one: out of range, no pair at all
    world, next_world = _world(0, 0.15, 0.25, 0.7), _world(1, 0.155, 0.255, 0.7)
    assert pairs.learn(world, next_world, "blue", True, np.array([0.0, 0.005, 0.0]))
    assert pairs.learners.gates == {}
    # within range and unchanged: the pair's gate learns "no contact" at 0.045 m
    world, next_world = _world(0, 0.15, 0.25, 0.5), _world(1, 0.155, 0.255, 0.5)
    assert pairs.learn(world, next_world, "red", False, np.zeros(3))
    assert pairs.learners.gates[(2, 1)].free_min == pytest.approx(0.045)
    # the blue block changed with the actuator touching it: the actuator is the cause
    assert pairs.learn(world, next_world, "blue", True, np.array([0.0, 0.005, 0.0]))


class _Recorder:
    """A stand-in pair AITM that records what it is taught."""

    def __init__(self, learned):
        self.learned = learned

    def learn_one(self, inputs, output):
        self.learned.append((np.array(inputs), np.array(output)))


def test_single_block_streams_are_learned_exactly_as_without_pairs():
    """Reuse of the single-block model: with one block there is no pair, and the switch
    changes no prediction and no learner (bit-identical on this machine)."""
    from test_gating import scripted_run

    runs = [scripted_run(offset, run=i) for i, offset in enumerate((0.0, 0.15, -0.2))]
    start = scripted_run(0.05, run=7)[0]
    predictions, counts = [], []
    for enabled in (True, False):
        model = InteractionModel(paired(enabled))
        for states in runs:
            learn_run(model, states)
        predictions.append([w.objects for w in rollout(model, start, 150)])
        counts.append(model.node_counts())
    assert predictions[0] == predictions[1]
    assert counts[0] == counts[1]
    assert predictions[0][-1][1].y > start.get("blue").y + 0.2  # it learned the push


def test_a_restored_model_keeps_its_pairs():
    model = trained(paired(True), TRAINING[:1])
    restored = InteractionModel.from_state_dict(model.state_dict())
    assert restored.node_counts() == model.node_counts()
    assert restored.node_counts()["pair_predictor:red<-blue"] >= 1
    start = chain_run(0.0, (0.0, 0.55), run=9)[0]
    ours, theirs = rollout(model, start, 150)[-1], rollout(restored, start, 150)[-1]
    # a state dict holds the learners' arrays as they are: the same arithmetic follows
    assert ours.get("red").y == theirs.get("red").y
    assert ours.get("red").y > start.get("red").y + 0.1


def test_blocked_forward_needs_the_pairs():
    config = preset("default").to_dict()
    config["interaction"].update(object_pairs=False, blocked_forward=True,
                                 separation_share=None)
    with pytest.raises(ConfigError, match="interaction.blocked_forward"):
        ModelConfig.from_dict(config)


def _collection(mirror="none"):
    """An AC of the reference block's x with a free and a blocked forward AITM."""
    config = preset("default")
    aitm = dataclasses.replace(config.aitm, input_scale=())
    free = [((REF_X,), (ACTION_X,), AITM(1, 1, config=aitm))]
    blocked = [((REF_X,), (ACTION_X, BLOCK_FREE, BLOCK_X, BLOCK_Y), AITM(4, 1, config=aitm))]
    return AbstractCollection(0, (REF_X,), free, mirror, blocked)


def _situation(action_x):
    situation = np.zeros(BLOCK_FREE)
    situation[ACTION_X] = action_x
    return situation


def test_a_blocked_episode_teaches_the_blocked_forward_model_only():
    collection = _collection()
    d = np.zeros(8)
    d[REF_X] = 0.004
    # before any blocked episode the free model answers for a blocked block too
    collection.learn(_situation(0.5), d)
    assert collection.predict(_situation(0.5), (0.2, 0.0, 0.3))[REF_X] == pytest.approx(0.004)
    d[REF_X] = 0.001
    collection.learn(_situation(0.5), d, (0.2, 0.0, 0.3))
    assert (collection.n_episodes, collection.n_blocked) == (2, 1)
    assert collection.predict(_situation(0.5))[REF_X] == pytest.approx(0.004)
    assert collection.predict(_situation(0.5), (0.2, 0.0, 0.3))[REF_X] == pytest.approx(0.001)
    assert collection.n_nodes() == 2


def test_the_blockers_centre_mirrors_with_the_situation():
    """About the block's y axis (x -> -x) the blocker's x changes sign with the action's x
    and the change of the block's x: a blocker at -bx answers as the mirrored one at +bx."""
    collection = _collection("y")
    d = np.zeros(8)
    d[REF_X] = 0.003
    collection.learn(_situation(0.5), d, (0.2, 0.1, 0.3))
    mirrored = collection.predict(_situation(-0.5), (0.2, -0.1, 0.3))
    assert mirrored[REF_X] == pytest.approx(-0.003)


def test_the_blue_block_held_by_the_red_one_is_learned_apart():
    model = trained(paired(True), TRAINING)
    blocked = sum(c.n_blocked for c in model._collections)
    free = trained(paired(True, blocked_forward=False), TRAINING)
    assert blocked > 50  # the frames the blue block pushes the red one
    assert all(c.n_blocked == 0 for c in free._collections)
    assert sum(c.n_episodes for c in model._collections) == sum(
        c.n_episodes for c in free._collections)


def separating(share):
    """``paired(True)`` with ``interaction.separation_share`` = ``share``."""
    config = paired(True)
    return dataclasses.replace(config, interaction=dataclasses.replace(
        config.interaction, separation_share=share))


def test_separation_share_needs_the_pairs_and_lies_in_the_unit_interval():
    for settings in ({"separation_share": 1.0}, {"object_pairs": True,
                                                 "separation_share": 1.5}):
        with pytest.raises(ConfigError, match="interaction.separation_share"):
            ModelConfig.from_dict({"interaction": settings})
    assert preset("thesis").interaction.separation_share is None


def test_predicted_blocks_are_pushed_apart_where_they_would_overlap():
    """An interaction model that learned single-block pushes only has no pair learner: the
    blue block it predicts to move drives into the red block (0.05 m in front of it), which
    moves only once the actuator itself reaches its outline (frame 66, the actuator at
    0.33 m) and then with the actuator's step, 0.1 m inside the blue one.
    ``interaction.separation_share`` keeps the outlines apart after the chain: 1 pushes the
    red block ahead of the blue one, which moves as without it; 0 holds the blue block at
    the red one, which moves as without it."""
    from pushlearn_models.core.features import signed_distance
    from test_object_pairs import RED_HALF, separation_rollouts

    start, rollouts = separation_rollouts(lambda share: InteractionModel(separating(share)))

    def first_move(worlds):
        return next(w.frame for w in worlds if w.get("red").y != start.get("red").y)

    free = rollouts[None]
    assert free[-1].get("blue").y > 0.75  # pushed ~0.5 m: into the red block (0.35-0.65)
    assert min(signed_distance(w.get("blue"), w.get("red"))[0] for w in free) < -0.05
    assert first_move(free) > 60
    for share in (1.0, 0.0):
        assert all(signed_distance(w.get("blue"), w.get("red"))[0] > -1e-9
                   for w in rollouts[share])
    pushed = rollouts[1.0]
    assert [w.get("blue") for w in pushed] == [w.get("blue") for w in free]
    assert first_move(pushed) < 50  # when the blue block's far edge reaches it
    red = pushed[-1].get("red")
    # the red block's near edge at the blue block's far edge (0.05 m from its centre)
    assert red.y - RED_HALF == pytest.approx(pushed[-1].get("blue").y + 0.05, abs=1e-9)
    assert red.x == start.get("red").x and red.yaw == 0.0
    held = rollouts[0.0]
    assert [w.get("red") for w in held] == [w.get("red") for w in free]
    assert held[-1].get("blue").y == pytest.approx(held[-1].get("red").y - RED_HALF - 0.05,
                                                   abs=1e-9)


def blocked_setting(**settings):
    """``paired(True)`` with the given ``interaction`` values."""
    config = paired(True)
    return dataclasses.replace(config, interaction=dataclasses.replace(
        config.interaction, **settings))


def test_blocked_learner_keys_need_blocked_forward_and_sane_values():
    for settings in ({"blocked_neighbours": 0}, {"blocked_range": 0.0},
                     {"blocked_support": -1.0}, {"blocked_support": float("inf")},
                     {"blocked_forward": False, "blocked_neighbours": 1},
                     {"blocked_forward": False, "blocked_range": 0.01},
                     {"blocked_forward": False, "blocked_support": 1.0},
                     {"blocked_memory": 0}, {"blocked_memory": True},
                     {"blocked_forward": False, "blocked_memory": 5}):
        key = next(k for k in settings if k != "blocked_forward")
        with pytest.raises(ConfigError, match=f"interaction.{key}"):
            blocked_setting(**settings)
    for key in ("blocked_neighbours", "blocked_range", "blocked_support", "blocked_memory"):
        assert getattr(preset("thesis").interaction, key) is None


def test_a_blocked_memory_keeps_the_blocked_blocks_episodes(tmp_path):
    """``interaction.blocked_memory``: the blocked forward learner of the reference block's
    features is a ``SampleMemory`` of every blocked episode it would learn (as many as the
    blocked AITM's updates), in its metric, with that many neighbours; the free parts and
    the actuator's blocked parts stay AITMs and learn the same; a snapshot restores it."""
    from pushlearn_models.core.sample_memory import SampleMemory

    aitm = trained(blocked_setting(blocked_memory=None), TRAINING)
    memory = trained(blocked_setting(blocked_memory=3), TRAINING)
    memories = 0
    for collection in memory._collections:
        twin = aitm._by_features[collection.features]
        for (_, _, ours), (_, _, theirs) in zip(collection.parts, twin.parts, strict=True):
            assert ours.n_nodes == theirs.n_nodes
        for (features, _, ours), (_, _, theirs) in zip(collection.blocked_parts,
                                                       twin.blocked_parts, strict=True):
            reference = any(f in REFERENCE_POSE_FEATURES for f in features)
            assert isinstance(ours, SampleMemory) == reference
            if reference:
                assert ours.n_nodes == theirs.n_updates == collection.n_blocked
                assert (ours.neighbours, ours.input_scale) == (3, theirs.config.input_scale)
                memories += ours.n_nodes
            else:
                assert ours.n_nodes == theirs.n_nodes
    assert memories > 50
    memory.save(tmp_path / "model.npz")  # a snapshot file, as the model node writes it
    restored = InteractionModel.load(tmp_path / "model.npz")
    assert restored.node_counts() == memory.node_counts()
    start = chain_run(0.0, (0.0, 0.55), run=9)[0]
    ours, theirs = rollout(memory, start, 150)[-1], rollout(restored, start, 150)[-1]
    assert ours.get("blue") == theirs.get("blue") and ours.get("red") == theirs.get("red")
    assert ours.get("red").y > start.get("red").y + 0.1


def test_blocked_neighbours_set_the_blocked_blocks_forward_aitms_only():
    model = InteractionModel(blocked_setting(blocked_neighbours=1, forward_neighbours=4,
                                             blocked_memory=None))
    collection = model._collection((REF_X,))
    (_, free_inputs, free), = collection.parts
    (_, blocked_inputs, blocked), = collection.blocked_parts
    assert (free.config.neighbours, blocked.config.neighbours) == (4, 1)
    assert len(blocked_inputs) == len(free_inputs) + 3
    default = InteractionModel(blocked_setting(blocked_neighbours=None, forward_neighbours=4,
                                               blocked_memory=None))
    (_, _, blocked), = default._collection((REF_X,)).blocked_parts
    assert blocked.config.neighbours == 4


@pytest.mark.parametrize(("support", "expected"), [
    (None, 0.5), (0.0, 0.5), (1.0, 1.0 / 4.0), (2.0, 1.0 / 10.0)])
def test_blocked_support_weighs_the_blocked_forward_aitms_output(support, expected):
    """``interaction.blocked_support`` sets the support exponent of the blocked forward
    AITMs alone (``aitm.support_exponent``). Their nodes at 0 (y = 0, 3 samples) and 0.05 m
    along REF_X (y = 1, 1 sample), mixed as two output neighbours and queried halfway: equal
    eq. 4.10 weights, so y = 1 / (1 + 3^p); null mixes as eq. 4.9 (0.5)."""
    model = InteractionModel(blocked_setting(blocked_support=support, blocked_neighbours=2,
                                             blocked_memory=None))
    collection = model._collection((REF_X,))
    (_, _, free), = collection.parts
    (_, _, blocked), = collection.blocked_parts
    assert free.config.support_exponent is None
    assert blocked.config.support_exponent == support
    near, far = np.zeros(blocked.input_dim), np.zeros(blocked.input_dim)
    far[0] = 0.05
    for x, y in ((near, 0.0), (far, 1.0), (near, 0.0), (near, 0.0)):
        blocked.learn_one(x, [y])
    assert blocked.nodes()[1].ravel().tolist() == [0.0, 1.0]
    assert blocked.support().tolist() == [3.0, 1.0]
    assert blocked.predict_one((near + far) / 2)[0] == pytest.approx(expected, rel=1e-12)


def test_blocked_range_leaves_a_block_farther_off_free():
    """The blue block's far edge at 0.30 m, the red block's near edge 0.02 m / 0.005 m
    beyond it: blocked within the 0.05 m of ``object_pairs.BLOCKING_RANGE``, within a
    ``blocked_range`` of 0.01 m only at 0.005 m."""
    from pushlearn_models.core.interaction_state import interaction_states

    def blocking(model, red_y):
        world = _world(0, 0.15, 0.25, red_y)
        state = interaction_states(world, "actuator", None)[("blue", "actuator")]
        return model._blocking(state, world)

    wide = InteractionModel(blocked_setting(blocked_range=None))
    narrow = InteractionModel(blocked_setting(blocked_range=0.01))
    for red_y, gap in ((0.47, 0.02), (0.455, 0.005)):
        block = blocking(wide, red_y)
        assert block[0] == pytest.approx(gap / 0.05)
        assert block[1:] == pytest.approx((0.0, (1.0 - gap / 0.05) * (red_y - 0.25)))
    assert blocking(narrow, 0.47) is None
    assert blocking(narrow, 0.455) == blocking(wide, 0.455)
