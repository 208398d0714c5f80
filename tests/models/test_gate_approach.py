"""``gating.gate_approach`` (docs/tuning.md "friction_high after 30 runs"): in prediction a
block at rest is touched only where the actuator's step enters its outline; an actuator
passing along an edge or a corner within the gate's contact distance does not push it. Move
to target's candidate actions keep the gate alone."""

import pytest
from pushlearn_models.core.config import ModelConfig
from pushlearn_models.core.gating import GatingModel
from streams import PUSH, RADIUS, STEP, learn_run, make_world, push_run

END_X = 0.25  # the blue block's half width: its end face, the block centred on x = 0


def _pushed_model(gate_approach):
    """gating ``default`` (with ``gate_approach``) after three scripted head-on pushes."""
    config = ModelConfig.from_dict({"name": "default",
                                    "gating": {"gate_approach": gate_approach}})
    model = GatingModel(config)
    for run, offset in enumerate((-0.1, 0.0, 0.1)):
        learn_run(model, push_run(offset, run=run), PUSH)
    return model


def _pass_along_the_end(block_v=(0.0, 0.0)):
    """The actuator beside the block's end face, 4 mm into it (past the learned contact
    boundary, -0.0025 m), moving along it (+y)."""
    return make_world(0, 9, (END_X + RADIUS - 0.004, 0.22), (0.0, 0.25), (0.0, 0.5), block_v)


def _block(world):
    return next(o for o in world.objects if o.name != "actuator")


def test_a_pass_along_the_end_face_of_a_block_at_rest_is_not_a_push():
    world = _pass_along_the_end()
    before = _block(world)
    plain, approach = _pushed_model(None), _pushed_model(0.2)
    features, *_ = _gate_call(plain, world)
    assert plain._gate_says_contact(features)  # the distance alone: contact
    after = _block(approach.predict(world, PUSH))
    assert (after.x, after.y, after.yaw) == (before.x, before.y, before.yaw)
    moved = _block(plain.predict(world, PUSH))
    assert abs(moved.y - before.y) > 1e-4  # without the rule the pass is predicted a push


def test_a_head_on_push_of_a_block_at_rest_is_still_a_push():
    world = push_run(0.0)[35]  # the block at rest, the actuator's next step touches it
    before = _block(world)
    plain = _block(_pushed_model(None).predict(world, PUSH))
    after = _block(_pushed_model(0.2).predict(world, PUSH))
    assert after.y - before.y > 0.5 * STEP
    assert (after.x, after.y, after.yaw) == (plain.x, plain.y, plain.yaw)


def test_the_rule_leaves_a_moving_block_to_the_gate():
    # the block already moves (a push under way): the gate's distance decides alone
    model = _pushed_model(0.2)
    _, block, moved, step = _gate_call(model, _pass_along_the_end())
    assert model._passes_by(block, moved, step)
    _, block, moved, step = _gate_call(model, _pass_along_the_end(block_v=(0.0, 0.5)))
    assert not model._passes_by(block, moved, step)


def test_move_to_target_still_counts_such_a_pass_as_a_contact():
    # a candidate action of the planner: the pass is predicted as the gate alone predicts it
    world = _pass_along_the_end()
    model, plain = _pushed_model(0.2), _pushed_model(None)
    _, block, moved, step = _gate_call(model, world)
    planned = model._predict_object(block, moved, step, (0.0, 0.0), world, planning=True)
    unruled = plain._predict_object(block, moved, step, (0.0, 0.0), world)
    assert abs(planned.y - block.y) > 1e-4
    assert (planned.x, planned.y, planned.yaw) == (unruled.x, unruled.y, unruled.yaw)


def _gate_call(model, world):
    """The arguments of the gate's query for the actuator's next step in ``world``."""
    block, actuator = _block(world), next(o for o in world.objects if o.name == "actuator")
    moved, step = model._predict_actuator(actuator, PUSH)
    features = model._features(block, moved, step, model._displacement(block))
    return features, block, moved, step


@pytest.mark.parametrize("value", [-0.1, 1.5])
def test_gate_approach_is_checked(value):
    with pytest.raises(ValueError, match="gate_approach"):
        ModelConfig.from_dict({"name": "default", "gating": {"gate_approach": value}})
