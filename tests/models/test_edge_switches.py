"""The measurement switches of docs/tuning.md "Edge and grazing contacts" (issue 16):
``aitm.linear_reach``, ``gating.gate_boundary``, ``gating.closing_at_rest`` and
``gating.closing_at_contact``, ``gating.relative_velocity``."""

import numpy as np
import pytest
from pushlearn_models.core.aitm import AITM
from pushlearn_models.core.config import AITMConfig, ModelConfig
from pushlearn_models.core.gating import DistanceGate, GatingModel
from pushlearn_models.core.state import SHAPE_BOX, SHAPE_SPHERE, ObjectState


def _sloped_network(reach: float) -> AITM:
    """Two nodes on y = 2 x whose linear maps learned the slope."""
    net = AITM(1, 1, config=AITMConfig(lr_linear=0.5, eps_max=0.01, neighbours=1,
                                       linear_reach=reach))
    for _ in range(200):
        for x in (0.0, 0.1, 0.05, 0.02, 0.08):
            net.learn_one([x], [2.0 * x])
    return net


def test_linear_reach_limits_the_extrapolation_beyond_the_nodes():
    free, limited = _sloped_network(0.0), _sloped_network(0.05)
    inputs, _ = free.nodes()
    edge = float(inputs[:, 0].max())
    far = edge + 1.0
    assert free.predict_one([far])[0] == pytest.approx(2.0 * far, rel=0.05)
    # at most 0.05 beyond the node: the map's value there, 2 (edge + 0.05)
    assert limited.predict_one([far])[0] == pytest.approx(2.0 * (edge + 0.05), abs=0.02)
    inside = 0.5 * edge
    assert limited.predict_one([inside])[0] == pytest.approx(free.predict_one([inside])[0])


@pytest.mark.parametrize("place, boundary", [(0.5, 0.002), (0.0, 0.0), (1.0, 0.004)])
def test_gate_boundary_places_the_boundary_between_contact_and_free(place, boundary):
    gate = DistanceGate(place=place)
    gate.learn_one(0.0, True)
    gate.learn_one(0.004, False)
    assert gate.boundary == pytest.approx(boundary)


def test_gate_boundary_is_checked():
    with pytest.raises(ValueError, match="gate_boundary"):
        ModelConfig.from_dict({"name": "default", "gating": {"gate_boundary": 1.5}})


@pytest.mark.parametrize("switch", ["closing_at_rest", "closing_at_contact"])
def test_closing_switches_take_the_object_velocity_the_switch_names(switch):
    model = GatingModel(ModelConfig.from_dict({"name": "default", "gating": {switch: True}}))
    block = ObjectState("blue", 1, SHAPE_BOX, (0.5, 0.1, 0.1), 0.0, 0.0, 0.0,
                        vx=0.0, vy=0.2, wz=1.0)
    actuator = ObjectState("actuator", 0, SHAPE_SPHERE, (0.025, 0.025, 0.025), 0.2, -0.076,
                           0.0)
    step = (0.0, 0.005)
    obj_step = (0.0, 0.2 * model.frame_period)
    closing = model._features(block, actuator, step, obj_step)[3]
    if switch == "closing_at_rest":
        assert closing == pytest.approx(-0.005)  # the actuator's speed into the face
    else:  # the block's face under the actuator moves by 0.002 + 1.0 * 0.01 * 0.2 = 0.004
        assert closing == pytest.approx(-(0.005 - 0.002 - 0.002), abs=1e-9)


def test_relative_velocity_takes_the_object_step_off_the_velocity_inputs():
    model = GatingModel(ModelConfig.from_dict({"name": "default",
                                               "gating": {"relative_velocity": True}}))
    block = ObjectState("blue", 1, SHAPE_BOX, (0.5, 0.1, 0.1), 0.0, 0.0, np.pi / 2)
    features = np.zeros(8)
    features[6:8] = (0.001, 0.005)
    selected = model._predictor_input(block, features, (0.0, 0.002))
    # the block's world step (0, 0.002) is (0.002, 0) in its frame turned by +90°
    velocity = selected[[3, 4]]  # rel_vx, rel_vy among the default inputs (3, 4, 5, 6, 7)
    assert velocity == pytest.approx((0.001 - 0.002, 0.005))
