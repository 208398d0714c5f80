"""AITM (thesis §4.4.2): interpolation, insertion thresholds, deletion, pruning,
classification, the default-preset switches, the cell index, snapshots of the state."""

import math
from dataclasses import replace

import numpy as np
import pytest
from pushlearn_models.core.aitm import AITM, insertion_threshold
from pushlearn_models.core.config import AITMConfig, preset

THESIS = preset("thesis").aitm
DEFAULT = preset("default").aitm


def test_third_input_between_two_nodes_is_interpolated_not_inserted():
    net = AITM(2, 1, config=THESIS)
    assert net.learn_one([0.0, 0.0], [0.0])
    assert net.learn_one([0.1, 0.0], [1.0])
    # x = (0.03, 0): |x - w0|^2 = 0.0009, |x - w1|^2 = 0.0049, sigma^2 = 0.0025, so
    # k0 = exp(-0.36), k1 = exp(-1.96) and y = k1 / (k0 + k1) = 1 / (1 + e^1.6) = 0.167982.
    assert net.predict_one([0.03, 0.0])[0] == pytest.approx(0.167982, abs=1e-6)
    # |y| = 0.17 -> eps_ITM = 0.1; the error 0.002 is below it: no node.
    assert not net.learn_one([0.03, 0.0], [0.17])
    assert net.n_nodes == 2 and net.n_updates == 3
    assert net.predict_one([0.03, 0.0])[0] == pytest.approx(0.167982, abs=1e-6)
    # The same input with |y| = 0.5 (eps_ITM = 0.1, error 0.33) is inserted.
    assert net.learn_one([0.03, 0.0], [0.5])
    assert net.n_nodes == 3
    # ... and is still mixed with its second, node 0: 0.5 / (1 + e^-0.36) = 0.294520.
    assert net.predict_one([0.03, 0.0])[0] == pytest.approx(0.294520, abs=1e-6)


def test_empty_network_predicts_zeros_and_label_zero():
    assert np.array_equal(AITM(3, 2).predict_one([1.0, 2.0, 3.0]), [0.0, 0.0])
    assert AITM(3, 1, mode="classification").predict_one([1.0, 2.0, 3.0]) == 0


@pytest.mark.parametrize(("norm", "threshold"), [
    (0.0, 1e-3),        # d = -k, k = 3
    (0.0004, 1e-4),     # floor(log10 0.0004) = -4
    (0.05, 1e-2),
    (0.5, 1e-1),
    (1.0, 1e-1),        # d = -1 on 1 <= |y| < 10 (reference)
    (5.0, 1e-1),
    (9.99, 1e-1),
    (10.0, 10.0),
    (42.0, 10.0),
    (250.0, 100.0),
])
def test_insertion_threshold_eq_4_16(norm, threshold):
    assert insertion_threshold(norm) == pytest.approx(threshold)


def test_zero_output_exponent_sets_threshold_of_zero_outputs():
    assert insertion_threshold(0.0, zero_output_exponent=5) == pytest.approx(1e-5)


@pytest.mark.parametrize(("norm", "ceiling", "threshold"), [
    (0.0093, 0.001, 1e-3),   # below the decade step: eq. 4.16's 0.001, the ceiling no lower
    (0.016, 0.001, 1e-3),    # eq. 4.16 gives 0.01 here; the ceiling holds it at 0.001
    (0.016, 0.002, 2e-3),
    (0.016, 0.05, 1e-2),     # a ceiling above eps_ITM changes nothing
    (0.0, 0.0001, 1e-4),     # also for a zero output (footnote 13's 10^-k)
])
def test_insertion_threshold_ceiling(norm, ceiling, threshold):
    assert insertion_threshold(norm, ceiling=ceiling) == pytest.approx(threshold)


@pytest.mark.parametrize(("ceiling", "inserted"), [
    (None, False),  # |y| = 1.05: eps_ITM = 0.1 above the error 0.05, as eq. 4.13
    (0.2, False),
    (0.04, True),   # the error 0.05 exceeds the ceiling
])
def test_insertion_threshold_max_caps_eps_itm(ceiling, inserted):
    net = _two_node_net(replace(THESIS, insertion_threshold_max=ceiling))
    assert net.learn_one([0.01], [1.05]) == inserted
    assert net.n_nodes == (3 if inserted else 2)


@pytest.mark.parametrize(("reach", "inserted"), [
    (None, False),  # eq. 4.13 alone: the network already answers 1.0 at x = 1.5 (error 0)
    (2.0, False),   # the winner (x = 0) lies within reach
    (1.5, False),   # ... on its boundary
    (1.2, True),    # beyond reach: a node whatever the error
])
def test_insertion_reach_makes_a_far_sample_a_node(reach, inserted):
    net = AITM(1, 1, config=replace(THESIS, insertion_reach=reach))
    net.learn_one([0.0], [1.0])
    net.learn_one([5.0], [1.0])
    assert net.learn_one([1.5], [1.0]) == inserted
    assert net.n_nodes == (3 if inserted else 2)
    # a sample beside a node stays within reach: no node, as eq. 4.13 (error 0)
    assert not net.learn_one([0.1], [1.0])


@pytest.mark.parametrize(("target", "below", "above"), [
    (0.05, 0.009, 0.011),   # eps_ITM = 0.01
    (0.5, 0.09, 0.11),      # eps_ITM = 0.1
    (3.0, 0.09, 0.11),      # eps_ITM = 0.1 (1 <= |y| < 10)
    (20.0, 9.0, 11.0),      # eps_ITM = 10
])
def test_insertion_happens_exactly_above_eps_itm(target, below, above):
    def network():
        net = AITM(1, 1, config=THESIS)
        net.learn_one([0.0], [target])
        net.learn_one([10.0], [target])  # far away: no influence at x = 1
        return net

    near_miss = network()
    assert not near_miss.learn_one([1.0], [target + below])
    assert near_miss.n_nodes == 2
    hit = network()
    assert hit.learn_one([1.0], [target + above])
    assert hit.n_nodes == 3


def test_too_close_sample_moves_winner_halfway_eq_4_15():
    net = AITM(1, 1, config=THESIS)
    net.learn_one([0.0], [1.0])
    net.learn_one([5.0], [0.0])
    assert not net.learn_one([0.0005], [2.0])  # |x - w| = 0.0005 <= eps_max = 0.001
    assert net.n_nodes == 2
    assert net.predict_one([0.0])[0] == pytest.approx(1.5)
    net.learn_one([0.0], [2.0])
    assert net.predict_one([0.0])[0] == pytest.approx(1.75)


def test_close_update_mean_keeps_running_mean():
    net = AITM(1, 1, config=replace(THESIS, close_update="mean"))
    net.learn_one([0.0], [1.0])
    net.learn_one([5.0], [0.0])
    net.learn_one([0.0], [2.0])
    assert net.predict_one([0.0])[0] == pytest.approx(1.5)
    net.learn_one([0.0], [3.0])
    assert net.predict_one([0.0])[0] == pytest.approx(2.0)  # (1 + 2 + 3) / 3


def test_second_winner_closer_than_eps_max_is_deleted():
    net = AITM(2, 1, config=THESIS)
    net.learn_one([0.0, 0.0], [0.0])
    net.learn_one([0.0, 0.0], [0.0])  # the first two samples always become nodes
    assert net.n_nodes == 2
    # winner and second are the two nodes at the origin: a node is inserted at (1, 0),
    # then the second winner, 0 < eps_max from the winner, is deleted.
    assert net.learn_one([1.0, 0.0], [1.0])
    inputs, outputs = net.nodes()
    assert net.n_nodes == 2
    assert inputs.tolist() == [[0.0, 0.0], [1.0, 0.0]]
    assert outputs.tolist() == [[0.0], [1.0]]
    assert net.edges() == [(0, 1)]


def test_never_deletes_below_two_nodes():
    net = AITM(1, 1, config=THESIS)
    for _ in range(5):
        net.learn_one([0.3], [0.2])
    assert net.n_nodes == 2


def test_moving_winner_next_to_second_deletes_it():
    net = AITM(1, 1, config=replace(THESIS, eps_max=0.6))
    for x in (0.0, 1.0, 3.0):
        assert net.learn_one([x], [x])
    state = net.state_dict()
    state["config"]["lr_in"] = 1.0
    net = AITM.from_state_dict(state)
    # winner 0.0 moves onto x = 0.45 (lr_in = 1) and lies 0.55 < eps_max from its second
    # (1.0), which is deleted; the network keeps its minimum of two nodes.
    net.learn_one([0.45], [1.0])
    assert net.nodes()[0].ravel().tolist() == [0.45, 3.0]


def _three_in_a_row():
    """Nodes 0 at (0,0) and 1 at (1,0) linked; node 2 at (0.5,0) linked to node 0."""
    net = AITM(2, 1, config=THESIS)
    net.learn_one([0.0, 0.0], [0.0])
    net.learn_one([1.0, 0.0], [1.0])
    # nearest is a tie of nodes 0 and 1 (the lower row wins); y_net = 0.5, error 4.5
    assert net.learn_one([0.5, 0.0], [5.0])
    assert net.edges() == [(0, 1), (0, 2)]
    return net


def test_edge_pruning_eq_4_18_and_isolated_node_deleted():
    net = _three_in_a_row()
    # winner 0, second 2: (w0 - w2).(w1 - w2) = (-0.5)(0.5) < 0 -> edge (0, 1) goes,
    # node 1 has no edge left and is deleted.
    assert not net.learn_one([0.1, 0.0], [0.0])
    inputs, _ = net.nodes()
    assert inputs.tolist() == [[0.0, 0.0], [0.5, 0.0]]
    assert net.edges() == [(0, 1)]


def test_edge_pruning_keeps_node_that_has_other_neighbours():
    net = AITM(2, 1, config=THESIS)
    net.learn_one([0.0, 0.0], [0.0])
    net.learn_one([1.0, 0.0], [1.0])
    assert net.learn_one([1.5, 0.0], [9.0])   # node 2, linked to node 1
    assert net.learn_one([0.5, 0.0], [5.0])   # node 3, linked to node 0
    assert not net.learn_one([0.1, 0.0], [0.0])
    assert net.n_nodes == 4
    assert net.edges() == [(0, 3), (1, 2)]


def test_edge_pruning_relinks_through_the_node_between():
    net = _three_in_a_row()
    # winner 1 at (1,0), second 2 at (0.5,0), neighbour 0: (w1 - w2).(w0 - w2) < 0, so edge
    # (1, 0) goes; node 0 keeps its edge to node 2 and survives.
    net.learn_one([2.0, 0.0], [1.0])
    assert net.edges() == [(0, 2), (1, 2)]
    assert net.n_nodes == 3


def test_edge_kept_when_second_is_outside_thales_sphere():
    net = AITM(2, 1, config=THESIS)
    net.learn_one([0.0, 0.0], [0.0])
    net.learn_one([1.0, 0.0], [1.0])
    assert net.learn_one([0.0, 0.5], [5.0])  # node 2, linked to node 0
    # winner 0, second 2, neighbour 1: (w0 - w2).(w1 - w2) = (0,-0.5).(1,-0.5) = 0.25 > 0
    net.learn_one([0.0, 0.1], [0.0])
    assert net.edges() == [(0, 1), (0, 2)]


def test_classification_answers_winner_label_and_inserts_on_wrong_label():
    net = AITM(2, 1, mode="classification", config=DEFAULT)
    assert net.learn_one([0.0, 0.0], 0)
    assert net.learn_one([1.0, 0.0], 1)
    assert net.predict_one([0.4, 0.0]) == 0 and net.predict_one([0.6, 0.0]) == 1
    assert not net.learn_one([0.2, 0.0], 0)  # right label: nothing to insert
    assert net.learn_one([0.45, 0.0], 1)     # wrong label (0): new node
    assert net.predict_one([0.4, 0.0]) == 1
    assert isinstance(net.predict_one([0.4, 0.0]), int)


def test_classification_labels_of_ten_and_more():
    ours = AITM(1, 1, mode="classification", config=DEFAULT)
    reference = AITM(1, 1, mode="classification", config=THESIS)
    for net in (ours, reference):
        net.learn_one([0.0], 12)
        net.learn_one([1.0], 30)
    # predicted 12 for label 11: |12 - 11| = 1 is below eps_ITM(11) = 10 in the reference
    assert ours.learn_one([0.2], 11) and ours.predict_one([0.2]) == 11
    assert not reference.learn_one([0.2], 11) and reference.predict_one([0.2]) == 12
    # labels below 10 insert in both (eps_ITM = 0.1 or 0.001 < an error of >= 1)
    assert reference.learn_one([0.8], 3) and reference.predict_one([0.8]) == 3


def test_classification_labels_stay_whole_with_an_output_learning_rate():
    net = AITM(1, 1, mode="classification", config=replace(DEFAULT, lr_out=0.5))
    net.learn_one([0.0], 2)
    net.learn_one([1.0], 0)
    # wrong label far enough from the winner: a new node; the winner keeps label 2 (a
    # regression-style output step would have moved it halfway to 1, i.e. to label 1)
    assert net.learn_one([0.3], 0)
    assert net.predict_one([0.0]) == 2
    assert net.n_nodes == 3


def test_classification_too_close_sample_takes_new_label():
    net = AITM(1, 1, mode="classification", config=DEFAULT)
    net.learn_one([0.0], 0)
    net.learn_one([1.0], 1)
    assert not net.learn_one([0.0004], 2)
    assert net.n_nodes == 2 and net.predict_one([0.0]) == 2


def test_classification_too_close_sample_moves_the_label_halfway_in_the_reference():
    net = AITM(1, 1, mode="classification", config=THESIS)
    net.learn_one([0.0], 0)
    net.learn_one([1.0], 1)
    # 0.0004 from the winner (eps_max 0.001), error |0 - 1| above eps_ITM(1) = 0.1: eq. 4.15
    # moves the stored label to 0.5, 0.75, 0.875, 0.9375; then the error 0.0625 is below
    # eps_ITM and nothing moves. Read back truncated, the label stays 0 throughout.
    for stored in (0.5, 0.75, 0.875, 0.9375, 0.9375):
        assert not net.learn_one([0.0004], 1)
        assert net.nodes()[1][0, 0] == pytest.approx(stored)
        assert net.predict_one([0.0]) == 0
    assert net.n_nodes == 2


def test_k_neighbour_interpolation_mixes_three_nodes():
    net = AITM(1, 1, config=replace(THESIS, neighbours=3))
    for x, y in ((0.0, 0.0), (0.1, 1.0), (0.2, 2.0)):
        net.learn_one([x], [y])
    assert net.n_nodes == 3
    # x = 0.05: squared distances 0.0025, 0.0025, 0.0225 -> weights e^-1, e^-1, e^-9
    k = [math.exp(-1), math.exp(-1), math.exp(-9)]
    expected = (k[1] * 1.0 + k[2] * 2.0) / sum(k)
    assert net.predict_one([0.05])[0] == pytest.approx(expected, rel=1e-12)
    two = AITM(1, 1, config=THESIS)
    for x, y in ((0.0, 0.0), (0.1, 1.0), (0.2, 2.0)):
        two.learn_one([x], [y])
    assert two.predict_one([0.05])[0] == pytest.approx(0.5)


def test_support_counts_the_samples_each_node_learned_from():
    """``AITM.support``: 1 for the sample a node was inserted for, +1 for each sample it won
    since (absorbed or well predicted), and a deleted too close second's."""
    net = AITM(1, 1, config=replace(THESIS, close_update="mean"))
    net.learn_one([0.0], [1.0])
    net.learn_one([5.0], [0.0])
    assert net.support().tolist() == [1.0, 1.0]
    assert not net.learn_one([0.0005], [2.0])  # absorbed by the node at 0
    assert not net.learn_one([5.0], [0.0])  # predicted exactly: the node at 5 wins it
    assert net.support().tolist() == [2.0, 2.0]
    assert net.learn_one([2.5], [3.0])  # a new node: its own sample only
    assert net.support().tolist() == [2.0, 2.0, 1.0]
    merged = AITM(2, 1, config=THESIS)
    for x, y in (([0.0, 0.0], [0.0]), ([0.0, 0.0], [0.0]), ([1.0, 0.0], [1.0])):
        merged.learn_one(x, y)
    # the node inserted at (1, 0) deleted the second node at the origin (eq. 4.17), whose
    # sample is the winner's now
    assert merged.nodes()[0].tolist() == [[0.0, 0.0], [1.0, 0.0]]
    assert merged.support().tolist() == [2.0, 1.0]


@pytest.mark.parametrize(("exponent", "expected"), [
    (None, 0.5), (0.0, 0.5), (1.0, 1.0 / 4.0), (2.0, 1.0 / 10.0)])
def test_support_exponent_weighs_the_output_mix(exponent, expected):
    """``aitm.support_exponent``: each mixed node's eq. 4.10 weight times its support to that
    power. Nodes at 0 (y = 0, 3 samples) and 0.1 (y = 1, 1 sample), queried halfway: equal
    eq. 4.10 weights, so y = 1 / (1 + 3^p); null mixes as eq. 4.9."""
    net = AITM(1, 1, config=replace(THESIS, support_exponent=exponent))
    for x, y in ((0.0, 0.0), (0.1, 1.0), (0.0, 0.0), (0.0, 0.0)):
        net.learn_one([x], [y])
    assert net.support().tolist() == [3.0, 1.0]
    assert net.predict_one([0.05])[0] == pytest.approx(expected, rel=1e-12)


def test_support_exponent_leaves_learning_as_eq_4_9():
    """The support weights apply to predictions only: a network with them learns the same
    nodes from the same stream as one without."""
    rng = np.random.default_rng(3)
    xs, ys = rng.normal(size=(300, 3)) * 0.1, rng.normal(size=(300, 2))
    plain, weighted = (AITM(3, 2, config=replace(DEFAULT, support_exponent=p))
                       for p in (None, 1.0))
    for x, y in zip(xs, ys, strict=True):
        assert plain.learn_one(x, y) == weighted.learn_one(x, y)
    a, b = plain.state_dict(), weighted.state_dict()
    for key in ("w_in", "w_out", "support", "edges", "linear_maps"):
        assert np.array_equal(a[key], b[key])
    answers = [(plain.predict_one(q), weighted.predict_one(q)) for q in xs[:20]]
    assert any(not np.allclose(p, w) for p, w in answers)


def test_state_dict_keeps_the_support():
    net = AITM(1, 1, config=replace(THESIS, support_exponent=1.0))
    for x, y in ((0.0, 0.0), (0.1, 1.0), (0.0, 0.0)):
        net.learn_one([x], [y])
    copy = AITM.from_state_dict(net.state_dict())
    assert copy.support().tolist() == net.support().tolist() == [2.0, 1.0]
    assert copy.predict_one([0.05])[0] == net.predict_one([0.05])[0]
    older = net.state_dict()
    del older["support"]  # saved before nodes counted their samples: one each
    assert AITM.from_state_dict(older).support().tolist() == [1.0, 1.0]


def test_input_scale_changes_the_metric():
    plain = AITM(2, 1, mode="classification", config=THESIS)
    scaled = AITM(2, 1, mode="classification", config=replace(THESIS, input_scale=(1.0, 100.0)))
    for net in (plain, scaled):
        net.learn_one([0.0, 0.0], 0)
        net.learn_one([0.1, 0.01], 1)
    assert plain.predict_one([0.1, 0.0]) == 1   # 0.01 away from node 1, 0.1 from node 0
    assert scaled.predict_one([0.1, 0.0]) == 0  # scaled: 1.0 from node 1, 0.1 from node 0
    assert scaled.nodes()[0].tolist() == [[0.0, 0.0], [0.1, 0.01]]


def test_far_query_does_not_underflow():
    net = AITM(1, 1, config=THESIS)
    net.learn_one([0.0], [1.0])
    net.learn_one([0.5], [3.0])
    # exp(-|x - w|^2 / sigma^2) underflows to 0 for both nodes at x = 100
    assert net.predict_one([100.0])[0] == pytest.approx(3.0)


def _linear_stream(rng, count):
    xs = rng.uniform(-0.5, 0.5, size=(count, 2))
    return xs, xs @ np.array([[2.0], [-1.0]])


def test_linear_maps_learn_a_linear_function():
    rng = np.random.default_rng(3)
    xs, ys = _linear_stream(rng, 800)
    learned = AITM(2, 1, config=replace(THESIS, lr_linear=0.5, linear_regularisation=0.05,
                                        inherit_linear_map=True))
    constant = AITM(2, 1, config=THESIS)
    for x, y in zip(xs, ys, strict=True):
        learned.learn_one(x, y)
        constant.learn_one(x, y)
    tests, truth = _linear_stream(np.random.default_rng(4), 200)
    error_learned = np.mean([abs(learned.predict_one(x)[0] - t[0])
                             for x, t in zip(tests, truth, strict=True)])
    error_constant = np.mean([abs(constant.predict_one(x)[0] - t[0])
                              for x, t in zip(tests, truth, strict=True)])
    maps = learned.state_dict()["linear_maps"]
    assert np.abs(maps).max() > 0.5          # A != 0: the maps learned the slope
    assert error_learned < 0.5 * error_constant
    assert learned.n_nodes < constant.n_nodes


def test_regularised_linear_map_steps_stay_bounded():
    config = replace(THESIS, lr_linear=1.0, linear_regularisation=0.05)
    net = AITM(1, 1, config=config)
    net.learn_one([0.0], [0.0])
    net.learn_one([1.0], [0.0])
    # a sample 1e-6 from the winner with an output error of 1: the printed eq. 4.12 would
    # step A by 1 / 1e-6 = 1e6; the regularised step is 1e-6 / (1e-12 + 0.0025) = 4e-4
    net.learn_one([1e-6], [1.0])
    assert abs(net.state_dict()["linear_maps"][0, 0, 0]) == pytest.approx(4e-4, rel=1e-3)


def _two_node_net(config):
    """Nodes at x = 0 (output 1) and x = 1 (output 0): at x = 0 the second's eq. 4.10
    weight is exp(-1 / 0.0025) ~ 1e-174, so the network answers 1.0 there."""
    net = AITM(1, 1, config=config)
    net.learn_one([0.0], [1.0])
    net.learn_one([1.0], [0.0])
    return net


@pytest.mark.parametrize(("tolerance", "adapted_output"), [
    (0.0, 1.025),   # eq. 4.12 on every sample: w_out += 0.5 * (1.05 - 1.0)
    (0.01, 1.025),  # the error 0.05 is above the tolerance
    (0.1, 1.0),     # ... and below this one: the winner stays as it was
])
def test_adaptation_dead_zone(tolerance, adapted_output):
    net = _two_node_net(replace(THESIS, lr_out=0.5, adapt_tolerance=tolerance))
    version = net.version
    # |y| = 1.05 -> eps_ITM = 0.1 > the error 0.05: no node either way
    assert not net.learn_one([0.0], [1.05])
    assert net.n_nodes == 2 and net.n_updates == 3
    assert net.predict_one([0.0])[0] == pytest.approx(adapted_output, abs=1e-12)
    assert (net.version == version) == (adapted_output == 1.0)


@pytest.mark.parametrize(("factor", "target", "inserted"), [
    (1.0, 1.15, True),    # error 0.15 > eps_ITM = 0.1
    (2.0, 1.15, False),   # ... but below 2 eps_ITM
    (2.0, 1.25, True),    # error 0.25 > 0.2
])
def test_insertion_factor_scales_eps_itm(factor, target, inserted):
    net = _two_node_net(replace(THESIS, insertion_factor=factor))
    assert net.learn_one([0.01], [target]) == inserted
    assert net.n_nodes == (3 if inserted else 2)


@pytest.mark.parametrize(("from_nodes", "inserted"), [
    (0, False),   # the factor 2 from the start: the error 0.15 is below 2 eps_ITM
    (2, False),   # the network holds 2 nodes: the factor applies
    (3, True),    # not yet: eq. 4.13 as printed, 0.15 > eps_ITM = 0.1
])
def test_insertion_factor_applies_from_insertion_factor_nodes_on(from_nodes, inserted):
    net = _two_node_net(replace(THESIS, insertion_factor=2.0,
                                insertion_factor_nodes=from_nodes))
    assert net.learn_one([0.01], [1.15]) == inserted
    assert net.n_nodes == (3 if inserted else 2)


def test_repeated_queries_of_an_unchanged_network_give_its_current_answer():
    net = _two_node_net(replace(THESIS, lr_out=0.5))
    first = net.predict_one([0.0])
    first[0] = 7.0  # the caller owns what it got: the next answer is unaffected
    version = net.version
    assert net.predict_one([0.0])[0] == 1.0 and net.version == version
    assert not net.learn_one([0.0], [1.05])  # adapts the winner: the version moves on
    assert net.version != version
    assert net.predict_one([0.0])[0] == pytest.approx(1.025, abs=1e-12)
    assert net.learn_one([0.5], [3.0])       # an insertion as well
    assert net.predict_one([0.5])[0] == pytest.approx(3.0, abs=1e-9)


@pytest.mark.parametrize("config", [
    DEFAULT,
    replace(THESIS, lr_in=0.2, eps_max=0.05),  # moving winners and deletions
], ids=["default", "moving"])
def test_cell_index_gives_the_same_network_as_brute_force(config):
    rng = np.random.default_rng(7)
    latent = rng.uniform(-1, 1, size=(800, 3))
    xs = latent @ rng.normal(size=(3, 6))
    ys = np.sin(3 * latent)
    brute = AITM(6, 3, config=replace(config, index_min_nodes=10**9))
    indexed = AITM(6, 3, config=replace(config, index_min_nodes=50))
    for x, y in zip(xs, ys, strict=True):
        assert brute.learn_one(x, y) == indexed.learn_one(x, y)
    assert indexed._index is not None and brute.n_nodes > 150
    assert brute.n_nodes == indexed.n_nodes
    assert np.array_equal(brute.nodes()[0], indexed.nodes()[0])
    for q in rng.uniform(-1.5, 1.5, size=(200, 3)) @ rng.normal(size=(3, 6)):
        assert np.array_equal(brute.predict_one(q), indexed.predict_one(q))


@pytest.mark.parametrize("n_nodes", [2, 3, 7, 40])
@pytest.mark.parametrize("k", [1, 2, 4])
def test_nearest_nodes_are_the_closest_in_order(n_nodes, k):
    # eq. 4.11 on random networks (a two-node one takes a shortcut): the k rows of smallest
    # |x - w_in|^2 nearest first, with their exact squared distances.
    rng = np.random.default_rng(n_nodes * 10 + k)
    net = AITM(3, 1, config=replace(THESIS, eps_max=0.0))
    points = rng.uniform(-1, 1, (n_nodes, 3))
    for p in points:
        net._insert(p, np.zeros(1))
    for _ in range(50):
        x = rng.uniform(-1.2, 1.2, 3)
        rows, d2 = net._nearest(x, min(k, n_nodes))
        exact = ((points - x) ** 2).sum(axis=1)
        assert rows.tolist() == np.argsort(exact)[: min(k, n_nodes)].tolist()
        assert d2 == pytest.approx(exact[rows], rel=1e-12)
    # equidistant from both nodes of a two-node network: either order, both returned
    two = AITM(1, 1, config=THESIS)
    two.learn_one([0.0], [0.0])
    two.learn_one([1.0], [1.0])
    rows, d2 = two._nearest(np.array([0.5]), 2)
    assert sorted(rows.tolist()) == [0, 1] and d2.tolist() == [0.25, 0.25]
    assert two.predict_one([0.5])[0] == pytest.approx(0.5)


@pytest.mark.parametrize("index_min_nodes", [10**9, 50], ids=["brute", "indexed"])
def test_winner_is_the_first_of_the_nearest_and_answers_one_neighbour_queries(
        index_min_nodes):
    # Queries with one output neighbour (classifiers, the thesis's ACs) take the winner
    # without measuring its distance: the same row as _nearest(x, 1), and a one-neighbour
    # regression answers that node's output exactly.
    rng = np.random.default_rng(11)
    config = replace(THESIS, neighbours=1, eps_max=0.0, index_min_nodes=index_min_nodes)
    net = AITM(3, 2, config=config)
    points, outputs = rng.uniform(-1, 1, (120, 3)), rng.normal(size=(120, 2))
    for p, y in zip(points, outputs, strict=True):
        net._insert(p, y)
    assert (net._index is not None) == (index_min_nodes == 50)
    for x in rng.uniform(-1.2, 1.2, (100, 3)):
        winner = net._winner(x)
        assert winner == net._nearest(x, 1)[0][0]
        assert winner == int(np.argmin(((points - x) ** 2).sum(axis=1)))
        assert net.predict_one(x).tolist() == outputs[winner].tolist()


def test_second_winner_test_agrees_with_the_exact_distance():
    # Step 5 settles most pairs by the triangle inequality; the answer must be that of
    # |w_n - w_s| < eps_max, also for pairs just inside and just outside eps_max.
    rng = np.random.default_rng(3)
    net = AITM(2, 1, config=replace(THESIS, eps_max=0.01))
    for _ in range(2000):
        w_n = rng.uniform(-1, 1, 2)
        w_s = w_n + rng.normal(size=2) * rng.choice([0.002, 0.01, 0.1])
        x = w_n + rng.normal(size=2) * rng.choice([0.001, 0.01, 0.3])
        net._w_in[0], net._w_in[1] = w_n, w_s
        d2_n, d2_s = float((x - w_n) @ (x - w_n)), float((x - w_s) @ (x - w_s))
        if d2_n > d2_s:
            continue  # n is the nearer by definition
        exact = float((w_n - w_s) @ (w_n - w_s)) < 0.01**2
        assert net._second_too_close(0, 1, d2_n, d2_s) == exact


def test_same_stream_gives_same_model():
    rng = np.random.default_rng(11)
    xs, ys = rng.normal(size=(300, 4)) * 0.1, rng.normal(size=(300, 2))
    nets = [AITM(4, 2, config=DEFAULT) for _ in range(2)]
    for net in nets:
        for x, y in zip(xs, ys, strict=True):
            net.learn_one(x, y)
    a, b = (net.state_dict() for net in nets)
    for key in ("w_in", "w_out", "edges", "linear_maps"):
        assert np.array_equal(a[key], b[key])
    assert np.array_equal(nets[0].predict_one(xs[0]), nets[1].predict_one(xs[0]))


@pytest.mark.parametrize("config", [THESIS, DEFAULT], ids=["thesis", "default"])
@pytest.mark.parametrize("mode", ["regression", "classification"])
def test_state_dict_round_trip_predicts_identically(config, mode):
    rng = np.random.default_rng(5)
    out_dim = 1 if mode == "classification" else 3
    net = AITM(3, out_dim, mode=mode, config=config)
    for x in rng.normal(size=(200, 3)) * 0.2:
        y = int(x[0] > 0) + 2 * int(x[1] > 0) if mode == "classification" else np.sin(x * 5)
        net.learn_one(x, y)
    copy = AITM.from_state_dict(net.state_dict())
    assert copy.n_nodes == net.n_nodes and copy.n_updates == net.n_updates
    assert copy.edges() == net.edges()
    for q in rng.normal(size=(50, 3)) * 0.2:
        assert np.array_equal(np.asarray(copy.predict_one(q)), np.asarray(net.predict_one(q)))
    x, y = np.full(3, 0.05), (1 if mode == "classification" else np.ones(3))
    assert copy.learn_one(x, y) == net.learn_one(x, y)


@pytest.mark.parametrize(("call", "message"), [
    (lambda n: n.learn_one([1.0, 2.0], [0.0]), "shape"),
    (lambda n: n.learn_one([1.0, np.nan, 0.0], [0.0]), "finite"),
    (lambda n: n.learn_one([1.0, 2.0, 3.0], [0.0, 1.0]), "shape"),
    (lambda n: n.learn_one([1.0, 2.0, 3.0], [np.inf]), "finite"),
    (lambda n: n.predict_one([[1.0, 2.0, 3.0]]), "shape"),
])
def test_bad_samples_raise_clear_errors(call, message):
    with pytest.raises(ValueError, match=message):
        call(AITM(3, 1))


@pytest.mark.parametrize("label", [-1, 1.5, True, "a"])
def test_bad_labels_raise(label):
    with pytest.raises(ValueError, match="labels"):
        AITM(1, 1, mode="classification").learn_one([0.0], label)


@pytest.mark.parametrize(("args", "kwargs", "message"), [
    ((0, 1), {}, "input_dim"),
    ((2, 0), {}, "output_dim"),
    ((2, 1), {"mode": "ranking"}, "mode"),
    ((2, 2), {"mode": "classification"}, "output_dim"),
    ((2, 1), {"config": AITMConfig(input_scale=(1.0,))}, "input_scale"),
])
def test_bad_construction_raises(args, kwargs, message):
    with pytest.raises(ValueError, match=message):
        AITM(*args, **kwargs)


def test_reloaded_network_continues_identically_after_deletions():
    rng = np.random.default_rng(9)
    xs, ys = rng.uniform(-1, 1, size=(600, 2)), rng.normal(size=(600, 1))
    net = AITM(2, 1, config=replace(THESIS, lr_in=0.5, eps_max=0.1))
    for x, y in zip(xs[:300], ys[:300], strict=True):
        net.learn_one(x, y)
    state = net.state_dict()
    assert len(state["free_rows"]) > 0  # holes left by deletions
    copy = AITM.from_state_dict(state)
    for x, y in zip(xs[300:], ys[300:], strict=True):
        assert net.learn_one(x, y) == copy.learn_one(x, y)
    after, after_copy = net.state_dict(), copy.state_dict()
    for key in ("alive", "free_rows", "w_in", "w_out", "edges"):
        assert np.array_equal(after[key], after_copy[key])


@pytest.mark.parametrize(("change", "message"), [
    (lambda s: s.pop("w_in"), "w_in"),
    (lambda s: s.update(free_rows=np.array([0])), "free_rows"),
    (lambda s: s.update(edges=np.array([[0, 5]])), "missing node"),
    (lambda s: s["w_out"].__setitem__((0, 0), np.nan), "finite"),
    (lambda s: s.update(config={"sigma": -1.0}), "aitm.sigma"),
])
def test_bad_state_dict_raises(change, message):
    net = AITM(2, 1)
    net.learn_one([0.0, 0.0], [0.0])
    net.learn_one([1.0, 0.0], [1.0])
    state = net.state_dict()
    change(state)
    with pytest.raises(ValueError, match=f"invalid AITM state.*{message}"):
        AITM.from_state_dict(state)
