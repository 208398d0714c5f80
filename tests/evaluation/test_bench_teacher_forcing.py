"""``scripts/bench/bench_object_object_variants.py --force``: teacher forcing of one block
(a diagnostic of issue 17) for the gating and the interaction model, on in-process runs
of the physics core."""

import importlib.util
import math
from pathlib import Path

import pytest
from pushlearn_models.core.config import ModelConfig
from pushlearn_models.core.registry import create_model
from pushlearn_models.evaluation import protocol as p
from pushlearn_models.evaluation.object_object import FIRST, SECOND
from pushlearn_models.evaluation.offline import train

_SPEC = importlib.util.spec_from_file_location(
    "bench_object_object_variants",
    Path(__file__).resolve().parents[2] / "scripts" / "bench" / "bench_object_object_variants.py")
bench = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(bench)


@pytest.fixture(scope="module")
def central_run():
    """The central push of the test grid with the red block 0.1 m behind the blue one
    (reality pushes it)."""
    from pushlearn_models.evaluation.inprocess import make_world, simulate_run

    spec = next(s for s in p.object_object_plan(0, train_runs=0)
                if s.objects[p.RED_BLOCK] == p.second_block_pose(0.0, 0.1) and s.offset == 0.0)
    physics = make_world("object_object")
    try:
        return simulate_run(physics, spec)
    finally:
        physics.close()


def _distance(a, b):
    return math.hypot(a.x - b.x, a.y - b.y)


@pytest.mark.parametrize("kind", ["gating", "interaction"])
def test_the_forced_block_ends_where_reality_put_it_and_the_model_is_restored(kind,
                                                                               central_run):
    model = create_model(kind, ModelConfig.from_dict({"name": "default"}))
    train(model, central_run)
    plain = bench.scored(model, central_run, None)
    before = dict(vars(model))
    for force, name in (("first", FIRST), ("second", SECOND)):
        outcome = bench.scored(model, central_run, force)
        predicted, actual = outcome.predicted_end.get(name), outcome.actual_end.get(name)
        assert _distance(predicted, actual) < 1e-9
        assert abs(predicted.yaw - actual.yaw) < 1e-9
    assert vars(model) == before  # nothing of the forcing stays on the model
    # the open-loop prediction is the same as before the forced ones
    again = bench.scored(model, central_run, None)
    for name in (FIRST, SECOND):
        assert _distance(again.predicted_end.get(name), plain.predicted_end.get(name)) == 0.0


def test_the_interaction_models_chain_pushes_the_red_block_from_the_true_blue_one(
        central_run):
    """Trained on the run itself, the red block predicted from the blue block's true path
    is pushed as reality pushed it; the untrained model's red block stays (no pair has
    learned a push). Without the separation step, which would push the red block out of
    the true blue block whatever the pairs learned."""
    actual = central_run.worlds[-1].get(SECOND)
    start = central_run.worlds[0].get(SECOND)
    config = ModelConfig.from_dict({"name": "default",
                                    "interaction": {"separation_share": None}})
    idle = bench.scored(create_model("interaction", config), central_run,
                        "first").predicted_end.get(SECOND)
    assert _distance(idle, start) < 1e-9
    model = create_model("interaction", config)
    train(model, central_run)
    forced = bench.scored(model, central_run, "first").predicted_end.get(SECOND)
    assert _distance(actual, start) > 0.05
    # 0.0016 m of a 0.47 m push on this machine: a memory-based learner replays the run it
    # learned; 0.02 m leaves room for other kernels' rounding
    assert _distance(forced, actual) < 0.02


def test_force_refuses_a_model_without_a_chain_to_force(central_run):
    from pushlearn_models.evaluation.baseline import NearestNeighbourModel

    model = NearestNeighbourModel()
    with pytest.raises(SystemExit, match="gating and interaction"):
        bench.scored(model, central_run, "first")
