"""``core.sample_memory.SampleMemory``: k-nearest-sample regression over every sample kept
(Lau et al.'s k-NN, thesis §2.3.2), on hand-made samples whose answers are worked out here."""

import math

import numpy as np
import pytest
from pushlearn_models.core.sample_memory import SampleMemory


def line_memory(**options) -> SampleMemory:
    """Samples on the x axis at 0, 1, 2, 3 and 10 with outputs (10 x, -x)."""
    memory = SampleMemory(2, 2, **options)
    for x in (0.0, 1.0, 2.0, 3.0, 10.0):
        memory.learn_one((x, 0.0), (10.0 * x, -x))
    return memory


def test_an_empty_memory_answers_none_or_zeros():
    memory = SampleMemory(2, 3)
    assert memory.predict((0.0, 0.0)) is None
    assert memory.predict_one((0.0, 0.0)).tolist() == [0.0, 0.0, 0.0]
    assert memory.n_nodes == 0


def test_one_neighbour_is_the_nearest_sample_and_equally_near_ones_average():
    memory = line_memory()
    assert memory.predict((1.2, 0.3)).tolist() == [10.0, -1.0]
    assert memory.predict((7.0, 0.0)).tolist() == [100.0, -10.0]
    # 1.5 lies as near to 1 as to 2: their mean
    assert memory.predict((1.5, 0.0)) == pytest.approx([15.0, -1.5], abs=1e-12)
    assert memory.n_nodes == 5


def test_k_neighbours_are_the_mean_of_the_k_nearest_samples():
    memory = line_memory(neighbours=3)
    # nearest to 0.9: 1, 0, 2
    assert memory.predict((0.9, 0.0)) == pytest.approx([10.0, -1.0], abs=1e-12)
    # nearest to 2.8: 3, 2, 1
    assert memory.predict((2.8, 0.0)) == pytest.approx([20.0, -2.0], abs=1e-12)
    # more neighbours than samples: every sample
    assert line_memory(neighbours=9).predict((0.0, 0.0)) == pytest.approx([32.0, -3.2])


def test_samples_as_near_as_the_kth_count_too():
    memory = SampleMemory(1, 1, neighbours=2)
    for x, y in ((0.0, 0.0), (1.0, 3.0), (-1.0, 6.0), (5.0, 100.0)):
        memory.learn_one((x,), (y,))
    # the 2nd nearest of 0 is at distance 1, where two samples stand: three averaged
    assert memory.predict((0.0,)) == pytest.approx([3.0], abs=1e-12)


def test_the_metric_is_the_inputs_times_input_scale():
    memory = SampleMemory(2, 1, input_scale=(1.0, 10.0))
    memory.learn_one((1.0, 0.0), (1.0,))
    memory.learn_one((0.0, 0.2), (2.0,))
    # unscaled (0, 0.2) is nearer to (0, 0); scaled it is 2 away, (1, 0) is 1 away
    assert memory.predict((0.0, 0.0)).tolist() == [1.0]
    unscaled = SampleMemory(2, 1)
    unscaled.learn_one((1.0, 0.0), (1.0,))
    unscaled.learn_one((0.0, 0.2), (2.0,))
    assert unscaled.predict((0.0, 0.0)).tolist() == [2.0]


def test_sigma_weighs_the_neighbours_as_eq_4_10():
    memory = line_memory(neighbours=2, sigma=1.0)
    # at 1.2: samples 1 (d² 0.04) and 2 (d² 0.64), weights 1 and exp(-0.6)
    far = math.exp(-(0.64 - 0.04))
    expected = (np.array([10.0, -1.0]) + far * np.array([20.0, -2.0])) / (1.0 + far)
    assert memory.predict((1.2, 0.0)) == pytest.approx(expected, rel=1e-12)
    # equally near samples weigh alike
    assert memory.predict((1.5, 0.0)) == pytest.approx([15.0, -1.5], abs=1e-12)
    # far away the weights do not underflow to 0/0
    assert np.isfinite(line_memory(neighbours=2, sigma=1e-3).predict((500.0, 0.0))).all()


def test_an_answer_is_not_shared_and_a_new_sample_is_seen():
    memory = line_memory()
    answer = memory.predict((0.1, 0.0))
    answer[0] = 99.0  # the caller's copy
    assert memory.predict((0.1, 0.0)).tolist() == [0.0, 0.0]
    memory.learn_one((0.1, 0.0), (5.0, 5.0))  # the cached answer must not survive this
    assert memory.predict((0.1, 0.0)).tolist() == [5.0, 5.0]


def test_the_memory_grows_beyond_its_first_capacity():
    memory = SampleMemory(1, 1)
    for i in range(200):
        memory.learn_one((float(i),), (float(-i),))
    assert memory.n_nodes == 200
    assert memory.predict((150.2,)).tolist() == [-150.0]
    assert memory.predict((0.0,)).tolist() == [0.0]


def test_a_state_dict_restores_the_same_memory():
    memory = line_memory(neighbours=2, input_scale=(3.0, 0.5), sigma=0.7)
    restored = SampleMemory.from_state_dict(memory.state_dict())
    for query in ((0.3, 0.1), (2.6, -1.0), (8.0, 4.0)):
        assert restored.predict(query).tobytes() == memory.predict(query).tobytes()
    restored.learn_one((2.5, 0.0), (1.0, 1.0))
    memory.learn_one((2.5, 0.0), (1.0, 1.0))
    assert restored.predict((2.6, 0.0)).tobytes() == memory.predict((2.6, 0.0)).tobytes()
    assert (restored.neighbours, restored.input_scale, restored.sigma) == (2, (3.0, 0.5), 0.7)


@pytest.mark.parametrize(("change", "message"), [
    ({"kind": "aitm"}, "kind"),
    ({"outputs": np.zeros((4, 2))}, "5 inputs but 4 outputs"),
    ({"inputs": np.full((5, 2), np.nan)}, "finite"),
    ({"neighbours": 0}, "neighbours"),
])
def test_a_bad_state_is_a_clear_error(change, message):
    state = {**line_memory().state_dict(), **change}
    with pytest.raises(ValueError, match=f"invalid sample memory state.*{message}"):
        SampleMemory.from_state_dict(state)


@pytest.mark.parametrize(("options", "message"), [
    ({"neighbours": 0}, "neighbours"),
    ({"neighbours": True}, "neighbours"),
    ({"input_scale": (1.0,)}, "input_scale"),
    ({"input_scale": (1.0, -1.0)}, "input_scale"),
    ({"sigma": 0.0}, "sigma"),
    ({"sigma": math.inf}, "sigma"),
])
def test_bad_settings_are_clear_errors(options, message):
    with pytest.raises(ValueError, match=message):
        SampleMemory(2, 2, **options)


def test_bad_samples_are_clear_errors_and_keep_nothing():
    memory = line_memory()
    with pytest.raises(ValueError, match="input"):
        memory.learn_one((math.nan, 0.0), (1.0, 1.0))
    with pytest.raises(ValueError, match="output"):
        memory.learn_one((0.0, 0.0), (1.0,))
    with pytest.raises(ValueError, match="input"):
        memory.predict((0.0, 0.0, 0.0))
    assert memory.n_nodes == 5
