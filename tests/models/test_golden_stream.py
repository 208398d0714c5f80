"""The models reproduce what they predicted on a recorded stream (both models, both presets):
speed work on the learners must not change a result. Predictions are compared within
``golden_stream.RTOL`` (the reason is given there), node counts exactly; only "two runs on
this machine" are compared bit for bit. ``scripts/test.sh`` runs these tests a second time
with other numpy / OpenBLAS kernels (marker ``cpu_kernels``)."""

import dataclasses

import numpy as np
import pytest
from golden_stream import (
    KERNEL_DEPENDENT,
    MODELS,
    OUTPUTS,
    load_outputs,
    load_stream,
    mismatches,
    model_outputs,
)
from pushlearn_models.core.config import preset
from pushlearn_models.core.registry import create_model

pytestmark = pytest.mark.cpu_kernels

KEYS = sorted(f"{kind}/{name}/{experiment}" for kind, name in MODELS
              for experiment in ("learning_curve", "two_objects"))


@pytest.fixture(scope="module")
def stream():
    return load_stream()


@pytest.fixture(scope="module")
def outputs(stream):
    return model_outputs(stream)


@pytest.fixture(scope="module")
def expected():
    return load_outputs(OUTPUTS)


def test_the_fixture_covers_every_model_and_experiment(expected):
    assert sorted(expected) == KEYS
    for key, entry in expected.items():
        stored = set(entry) | KERNEL_DEPENDENT.get(key, set())
        assert stored == {"node_counts", "online_node_counts", "online", "open_loop0",
                          "open_loop1", *(["open_loop2"] if "learning_curve" in key else [])}
        # the stream makes every model learn something and move the blocks in its predictions
        if "node_counts" in entry:
            assert sum(entry["node_counts"].values()) > 4
        runs = [v for part, v in entry.items() if part.startswith(("open_loop", "online"))
                and not part.endswith("counts")]
        assert all(np.ptp(run[:, :, :2], axis=0).max() > 0.01 for run in runs)
    # every model is pinned down by predictions of some part of the stream
    for kind, name in MODELS:
        assert any(part.startswith("open_loop") for key, entry in expected.items()
                   if key.startswith(f"{kind}/{name}/") for part in entry)


@pytest.mark.parametrize("key", KEYS)
def test_predictions_and_node_counts_are_unchanged(outputs, expected, key):
    assert mismatches(outputs[key], expected[key]) == []


def test_two_runs_in_one_process_agree_bit_for_bit(stream, outputs):
    # the kernel-dependent parts included: the models are deterministic on one machine
    again = model_outputs(stream)
    for key, entry in outputs.items():
        for part, value in entry.items():
            if isinstance(value, dict):
                assert again[key][part] == value, (key, part)
            else:
                assert again[key][part].tobytes() == value.tobytes(), (key, part)


def _scaled(config, section: str, field: str, factor: float):
    values = getattr(config, section)
    return dataclasses.replace(
        config, **{section: dataclasses.replace(values, **{field: getattr(values, field)
                                                            * factor})})


@pytest.mark.parametrize(("kind", "name", "section", "field"), [
    ("gating", "default", "gating", "predictor_lr_linear"),
    ("interaction", "default", "aitm", "lr_linear"),
    ("gating", "thesis", "aitm", "sigma"),
])
def test_the_tolerance_catches_a_learner_parameter_changed_by_one_millionth(
        stream, expected, kind, name, section, field):
    changed = model_outputs(stream, models=[(kind, name)],
                            configure=lambda c: _scaled(c, section, field, 1 + 1e-6))
    for key, entry in changed.items():
        found = mismatches(entry, expected[key])
        assert any(f.startswith(("open_loop", "online:")) for f in found), (key, found)


@pytest.mark.parametrize("kind", ["gating", "interaction"])
@pytest.mark.parametrize("name", ["thesis", "default"])
def test_a_stream_that_shares_worlds_teaches_what_separate_copies_teach(kind, name):
    # Consecutive transitions share a world object, and the models keep what they derived
    # from it (rounded poses, interaction states); copies of every world must give the
    # same model and the same predictions.
    run = load_stream()[0]
    shared, copied = create_model(kind, preset(name)), create_model(kind, preset(name))
    for before, action, after in zip(run.worlds[:-1], run.actions, run.worlds[1:],
                                     strict=True):
        shared.learn(before, action, after)
        copied.learn(dataclasses.replace(before), action, dataclasses.replace(after))
    assert shared.node_counts() == copied.node_counts()
    assert sum(shared.node_counts().values()) > 4
    start = load_stream()[3].worlds[0]
    for _ in range(60):
        a, b = shared.predict(start, run.actions[0]), copied.predict(start, run.actions[0])
        assert [(o.x, o.y, o.yaw) for o in a.objects] == [(o.x, o.y, o.yaw) for o in b.objects]
        start = a
