"""The models reproduce, bit for bit, what they predicted on a recorded stream (both models,
both presets): speed work on the learners must not change a single result."""

import dataclasses
import json

import pytest
from golden_stream import OUTPUTS, load_stream, model_outputs
from pushlearn_models.core.config import preset
from pushlearn_models.core.registry import create_model


@pytest.fixture(scope="module")
def outputs():
    return model_outputs(load_stream())


@pytest.fixture(scope="module")
def expected():
    return json.loads(OUTPUTS.read_text())


def test_the_fixture_covers_every_model_and_experiment(expected):
    assert sorted(expected) == sorted(
        f"{kind}/{name}/{experiment}" for kind in ("gating", "interaction")
        for name in ("thesis", "default") for experiment in ("learning_curve", "two_objects"))
    # the stream makes every model learn something and move the blocks in its predictions
    for entry in expected.values():
        assert sum(entry["node_counts"].values()) > 4
        assert len({run["frames_sha256"] for run in entry["open_loop"]}) == len(
            entry["open_loop"])


@pytest.mark.parametrize("key", sorted(json.loads(OUTPUTS.read_text())))
def test_predictions_and_node_counts_are_unchanged(outputs, expected, key):
    got, want = outputs[key], expected[key]
    assert got["node_counts"] == want["node_counts"]
    assert got["online_node_counts"] == want["online_node_counts"]
    for run_got, run_want in zip(got["open_loop"], want["open_loop"], strict=True):
        assert run_got["end"] == run_want["end"]
        assert run_got["frames_sha256"] == run_want["frames_sha256"]
    assert got["online"] == want["online"]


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
