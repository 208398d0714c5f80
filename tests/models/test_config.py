"""Config tree: the Table 5.3 values of the thesis preset, presets, dict round trips,
clear errors for unknown keys and wrong types."""

import dataclasses
import json

import pytest
from pushlearn_models.core.config import (
    AITMConfig,
    ConfigError,
    ModelConfig,
    preset,
    preset_names,
)


def test_thesis_preset_holds_table_5_3_and_reference_thresholds():
    config = preset("thesis")
    assert config.name == "thesis"
    aitm = config.aitm
    assert (aitm.sigma, aitm.eps_max) == (0.05, 0.001)
    assert (aitm.lr_in, aitm.lr_out, aitm.lr_linear) == (0.0, 0.0, 0.0)
    assert aitm.zero_output_exponent == 3 and aitm.neighbours == 2
    assert aitm.close_update == "half" and not aitm.label_insertion
    assert aitm.input_scale == () and aitm.linear_regularisation == 0.0
    aim = config.aim
    assert (aim.change_threshold, aim.zero_threshold, aim.sticky_threshold) == \
        (0.002, 0.001, 0.01)
    assert aim.max_differing_dims == 1 and aim.alternative_ratio == 0.5
    assert config.gating.change_threshold == 0.0
    assert config.move_to_target.seam_margin == 0.0  # the first frame's wrapped yaw difference
    assert (config.interaction.noise_threshold, config.interaction.min_episodes) == (0.001, 1)
    move = config.move_to_target
    assert (move.circle_min_distance, move.circle_max_distance) == (0.04, 0.06)
    assert (move.close_distance, move.close_enough) == (0.1, 0.01)
    assert (move.push_speed, move.circling_speed) == (0.3, 0.4)
    assert not move.straight_approach
    assert (move.approach_standoff, move.push_line_band) == (0.0, 0.0)
    sim = config.simulation
    assert (sim.step_size, sim.real_time_update_rate, sim.model_rate_hz, sim.decimals) == \
        (0.001, 500.0, 100.0, 3)


def test_default_preset_turns_improvements_on():
    aitm = preset("default").aitm
    assert aitm.lr_linear > 0 and aitm.linear_regularisation > 0 and aitm.inherit_linear_map
    assert aitm.label_insertion and aitm.close_update == "mean"
    assert aitm.eps_max > preset("thesis").aitm.eps_max
    assert preset("default").aim == preset("thesis").aim
    assert preset("default").name == "default"
    assert set(preset_names()) == {"thesis", "default"}


@pytest.mark.parametrize("name", ["thesis", "default"])
def test_round_trip_through_plain_data(name):
    config = preset(name)
    data = json.loads(json.dumps(config.to_dict()))
    assert ModelConfig.from_dict(data) == config


def test_from_dict_partial_keeps_defaults_and_converts_types():
    config = ModelConfig.from_dict({"aitm": {"sigma": 1, "input_scale": [1, 2.5]},
                                    "aim": {"choice_dims": [0, 1]}})
    assert config.aitm.sigma == 1.0 and isinstance(config.aitm.sigma, float)
    assert config.aitm.input_scale == (1.0, 2.5)
    assert config.aim.choice_dims == (0, 1)
    assert config.aitm.eps_max == 0.001


def test_from_dict_fills_missing_keys_from_the_named_preset():
    default = preset("default")
    assert ModelConfig.from_dict({"name": "default"}) == default
    config = ModelConfig.from_dict({"name": "default", "aitm": {"sigma": 0.125}})
    assert config.aitm.sigma == 0.125
    assert config.aitm.lr_linear == default.aitm.lr_linear > 0  # not the thesis's 0
    assert config.gating == default.gating != preset("thesis").gating
    with pytest.raises(ConfigError, match="aitm.sigmaa: unknown key"):
        ModelConfig.from_dict({"name": "default", "aitm": {"sigmaa": 0.1}})
    # a name that is no preset: the field defaults, as for a dict without a name
    assert ModelConfig.from_dict({"name": "mine"}).aitm == preset("thesis").aitm


def test_configs_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        preset("thesis").aitm.sigma = 1.0


@pytest.mark.parametrize(("data", "key"), [
    ({"aitm": {"sigmaa": 0.1}}, "aitm.sigmaa"),
    ({"learner": {}}, "learner"),
    ({"move_to_target": {"push_speed": "fast"}}, "move_to_target.push_speed"),
    ({"aitm": {"neighbours": 2.0}}, "aitm.neighbours"),
    ({"aitm": {"label_insertion": 1}}, "aitm.label_insertion"),
    ({"aitm": {"sigma": True}}, "aitm.sigma"),
    ({"aitm": {"input_scale": 2.0}}, "aitm.input_scale"),
    ({"aitm": {"input_scale": [1.0, "x"]}}, r"aitm.input_scale\[1\]"),
    ({"aim": 3}, "aim"),
    ({"aitm": {"sigma": -1.0}}, "aitm.sigma"),
    ({"aitm": {"close_update": "third"}}, "aitm.close_update"),
    ({"aitm": {"adapt_tolerance": -1e-9}}, "aitm.adapt_tolerance"),
    ({"aitm": {"label_absorption": "average"}}, "aitm.label_absorption"),
    ({"aitm": {"insertion_factor": 0.0}}, "aitm.insertion_factor"),
    ({"aitm": {"support_exponent": -0.5}}, "aitm.support_exponent"),
    ({"interaction": {"insertion_factor": -1.0}}, "interaction.insertion_factor"),
    ({"aitm": {"insertion_threshold_max": 0.0}}, "aitm.insertion_threshold_max"),
    ({"interaction": {"insertion_threshold_max": -1e-3}},
     "interaction.insertion_threshold_max"),
    ({"gating": {"insertion_threshold_max": 0.0}}, "gating.insertion_threshold_max"),
    ({"interaction": {"insertion_scope": "block"}}, "interaction.insertion_scope"),
    ({"aitm": {"insertion_reach": 0.0}}, "aitm.insertion_reach"),
    ({"interaction": {"insertion_reach": -0.1}}, "interaction.insertion_reach"),
    ({"aitm": {"insertion_factor_nodes": -1}}, "aitm.insertion_factor_nodes"),
    ({"interaction": {"insertion_factor_nodes": -2}}, "interaction.insertion_factor_nodes"),
    ({"move_to_target": {"circle_min_distance": 0.1}}, "move_to_target.circle_min_distance"),
    ({"move_to_target": {"push_line_band": -0.01}}, "move_to_target.push_line_band"),
    ({"move_to_target": {"seam_margin": 0.6}}, "move_to_target.seam_margin"),
    ({"move_to_target": {"seam_direction": 2}}, "move_to_target.seam_direction"),
])
def test_bad_dicts_name_the_key(data, key):
    with pytest.raises(ConfigError, match=key):
        ModelConfig.from_dict(data)


def test_unknown_preset():
    with pytest.raises(ConfigError, match="unknown preset 'fast'.*thesis"):
        preset("fast")


def test_invalid_values_on_construction():
    with pytest.raises(ConfigError, match="aitm.lr_linear"):
        AITMConfig(lr_linear=2.0)
    with pytest.raises(ConfigError, match="aitm.input_scale"):
        AITMConfig(input_scale=(1.0, 0.0))


def test_model_representation_lives_in_the_config_tree():
    from pushlearn_models.core import features
    from pushlearn_models.core import interaction as inter
    from pushlearn_models.core.config import (
        ALL_PRECONDITIONS,
        N_RELATIVE_FEATURES,
        N_SITUATION,
    )

    assert N_RELATIVE_FEATURES == features.N_FEATURES
    assert N_SITUATION == len(inter.SITUATION_NAMES)
    assert ALL_PRECONDITIONS == tuple(range(inter.N_PRECONDITIONS))
    thesis, default = preset("thesis"), preset("default")
    # thesis: the reference's full, unscaled, rounded inputs and its move-to-target rules
    assert thesis.gating.gate == "aitm" and thesis.gating.decimals == 3
    assert thesis.gating.predictor_inputs == tuple(range(8)) and not thesis.gating.gate_scale
    assert thesis.gating.direct_push_rule == "target" and not thesis.gating.nearest_alternative
    assert thesis.interaction.forward_neighbours == 1 and thesis.interaction.decimals == 3
    assert not (thesis.interaction.object_changes or thesis.interaction.replay_switches)
    # default: named features, the noise floor as ε_change
    assert default.gating.change_threshold == 1e-4 and default.gating.decimals is None
    assert default.gating.predictor_inputs == (features.CLOSING, features.REL_X,
                                               features.REL_Y, features.REL_VX,
                                               features.REL_VY)
    assert default.interaction.selector_inputs == (
        inter.ID_REF, inter.ID_OTHER, inter.GAP, inter.ACTION_X, inter.ACTION_Y)
    assert default.interaction.other_inputs == (inter.ID_REF, inter.ID_OTHER,
                                                inter.ACTION_X, inter.ACTION_Y)


def test_a_dict_fully_describes_a_model():
    data = preset("default").to_dict()
    data["name"] = "custom"
    config = ModelConfig.from_dict(data)
    assert config.gating == preset("default").gating
    assert config.interaction == preset("default").interaction
    assert ModelConfig.from_dict({"gating": {"decimals": None}}).gating.decimals is None
    assert ModelConfig.from_dict({"gating": {"predictor_lr_linear": 1}}) \
        .gating.predictor_lr_linear == 1.0


@pytest.mark.parametrize(("data", "key"), [
    ({"gating": {"gate": "magic"}}, "gating.gate"),
    ({"gating": {"predictor_inputs": [8]}}, "gating.predictor_inputs"),
    ({"gating": {"gate_scale": [1.0, 2.0]}}, "gating.gate_scale"),
    ({"gating": {"decimals": -1}}, "gating.decimals"),
    ({"gating": {"decimals": 2.5}}, "gating.decimals"),
    ({"gating": {"direct_push_rule": "any"}}, "gating.direct_push_rule"),
    ({"gating": {"predictor_lr_linear": 1.5}}, "gating.predictor_lr_linear"),
    ({"gating": {"predictor_lr_out": -0.1}}, "gating.predictor_lr_out"),
    ({"gating": {"predictor_lr_in": 1.2}}, "gating.predictor_lr_in"),
    ({"gating": {"predictor_sigma": 0.0}}, "gating.predictor_sigma"),
    ({"gating": {"blocked_sigma": -0.1}}, "gating.blocked_sigma"),
    ({"gating": {"blocked_support": -1.0}}, "gating.blocked_support"),
    ({"interaction": {"blocked_support": -1.0}}, "interaction.blocked_support"),
    ({"gating": {"blocked_memory": 0}}, "gating.blocked_memory"),
    ({"gating": {"blocked_memory": 2.5}}, "gating.blocked_memory"),
    ({"gating": {"blocked_memory": True}}, "gating.blocked_memory"),
    ({"gating": {"blocked_memory": "5"}}, "gating.blocked_memory"),
    ({"gating": {"blocked_memory": 5, "blocked_memory_sigma": 0.0}},
     "gating.blocked_memory_sigma"),
    ({"gating": {"blocked_memory": None, "blocked_memory_sigma": 0.1}},
     "gating.blocked_memory_sigma: needs gating.blocked_memory"),
    ({"gating": {"separation_share": 1.5}}, "gating.separation_share"),
    ({"gating": {"separation_share": "half"}}, "gating.separation_share"),
    ({"gating": {"gate_approach": 1.5}}, "gating.gate_approach"),
    ({"interaction": {"selector_inputs": []}}, "interaction.selector_inputs"),
    ({"interaction": {"other_inputs": [13]}}, "interaction.other_inputs"),
    ({"interaction": {"forward_neighbours": 0}}, "interaction.forward_neighbours"),
    ({"interaction": {"forward_lr_out": 2.0}}, "interaction.forward_lr_out"),
    ({"interaction": {"forward_lr_linear": -0.5}}, "interaction.forward_lr_linear"),
    ({"interaction": {"forward_lr_in": 1.5}}, "interaction.forward_lr_in"),
    ({"interaction": {"forward_sigma": 0.0}}, "interaction.forward_sigma"),
])
def test_bad_model_sections_name_the_key(data, key):
    with pytest.raises(ConfigError, match=key):
        ModelConfig.from_dict(data)


def test_only_the_thesis_interaction_model_stops_on_a_zero_push():
    assert preset("thesis").interaction.zero_push_stops
    assert not preset("default").interaction.zero_push_stops
