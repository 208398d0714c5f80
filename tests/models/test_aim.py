"""AIM (thesis §3.4, §4.4.1, Alg. 4.3/4.4): sign keys, filtering, merging, the
two-alternative averaging, the greedy sticky dimension and the alternative choice.

Preconditions in these tests follow Fig. 3.8/4.2 and Tables 4.5/4.6: (x, y, vx, vy) of the
actuator in the block's frame; changes are (dx, dy, dtheta) of the block."""

from dataclasses import replace

import numpy as np
import pytest
from pushlearn_models.core.aim import AIM
from pushlearn_models.core.config import AIMConfig, preset

THESIS = preset("thesis").aim

# Fig. 3.8 / Table 4.6: pushed upwards from below at three positions, the centre moves most.
BELOW_LEFT = ([-0.1, -0.1, 0.0, 0.3], [0.0, 0.01, -0.01])
BELOW_CENTRE = ([0.0, -0.1, 0.0, 0.3], [0.0, 0.02, 0.0])
BELOW_RIGHT = ([0.1, -0.1, 0.0, 0.3], [0.0, 0.01, 0.01])
# Fig. 4.2 / Table 4.5: two opposite corner pushes that both turn the block positively.
TURN_1 = ([0.2, -0.1, 0.0004, 0.3], [0.0, 0.0, 0.05])
TURN_2 = ([-0.2, 0.1, -0.0006, -0.3], [0.0, 0.0, 0.05])
# pushed to +x from the left
FROM_LEFT = ([-0.2, 0.0, 0.3, 0.0], [0.02, 0.0, 0.0])


def trained(*samples, config=THESIS):
    aim = AIM(3, config)
    for pre, change in samples:
        aim.learn_one(pre, change)
    return aim


def test_sign_keys_prototypes_and_weighted_sums():
    aim = AIM(3, THESIS)
    aim.learn_one([0.05, -0.0005, -0.2], [0.01, -0.001, -0.003])
    # |d| > 0.002 on dims 0 (+) and 2 (-); dim 1 (0.001) is below the change threshold
    assert aim.prototype_keys() == [(0, 1), (2, -1)]
    # sign 0 where |x| <= 0.001: key (+, 0, -)
    combos = aim.combinations(0, 1)
    assert list(combos) == [(1, 0, -1)]
    weight, total, count = combos[(1, 0, -1)]
    assert weight == pytest.approx(0.01) and count == 1
    assert total == pytest.approx([0.0005, -0.000005, -0.002])
    weight, _, _ = aim.combinations(2, -1)[(1, 0, -1)]
    assert weight == pytest.approx(0.003)


def test_a_value_at_the_zero_threshold_has_sign_zero():
    # Features rounded to 3 decimals are often exactly ±0.001 = ε_Node; the reference
    # implementation gives them sign 0 (a sign only above the threshold), so a push with a
    # 1 mm/frame sideways component lands in the combination of the straight push.
    aim = AIM(3, THESIS)
    aim.learn_one([0.001, -0.001, 0.0011], [0.0, 0.005, 0.0])
    aim.learn_one([0.0, 0.0, 0.0011], [0.0, 0.005, 0.0])
    aim.learn_one([-0.0011, 0.0, 0.0011], [0.0, 0.005, 0.0])
    combos = aim.combinations(1, 1)
    assert sorted(combos) == [(-1, 0, 1), (0, 0, 1)]
    assert combos[(0, 0, 1)][2] == 2
    # the same boundary for the signs of a difference: |d| = 0.001 is no direction
    assert aim.query([0.0, 0.001, 0.0]) is None
    assert aim.query([0.0, 0.0011, 0.0]).dimension == 1


def test_change_at_threshold_does_not_count():
    aim = AIM(2, THESIS)
    aim.learn_one([0.1, 0.1], [0.002, -0.002])
    assert aim.prototype_keys() == [] and aim.n_updates == 1
    assert aim.query([1.0, 1.0]) is None


def test_merging_three_pushes_from_below_table_4_6():
    aim = trained(BELOW_LEFT, BELOW_CENTRE, BELOW_RIGHT)
    assert len(aim.combinations(1, 1)) == 3  # (+,-,0,+), (0,-,0,+), (-,-,0,+)
    result = aim.query([0.0, 0.5, 0.0])
    # all three merge (no opposing signs, each differs from (0,-,0,+) in x only); weighted
    # mean x = (0.01 * -0.1 + 0.02 * 0 + 0.01 * 0.1) / 0.04 = 0
    assert result.dimension == 1 and result.direction == 1
    assert result.values == pytest.approx([0.0, -0.1, 0.0, 0.3])
    assert result.alternatives == (pytest.approx([0.0, -0.1, 0.0, 0.3]),)
    assert result.signs.tolist() == [0, -1, 0, 1]
    assert result.mask.tolist() == [False, True, True, True]  # x was merged across signs


def test_keep_zero_dims_protects_a_centred_precondition():
    strong_left = ([-0.1, -0.1, 0.0, 0.3], [0.0, 0.03, 0.0])
    centre = ([0.0, -0.1, 0.0, 0.3], [0.0, 0.01, 0.0])
    thesis = trained(strong_left, centre).query([0.0, 1.0, 0.0])
    # weighted average: x = (0.03 * -0.1 + 0.01 * 0) / 0.04 = -0.075, the zero is lost
    assert thesis.values == pytest.approx([-0.075, -0.1, 0.0, 0.3])
    assert thesis.signs.tolist() == [-1, -1, 0, 1]
    kept = trained(strong_left, centre, config=replace(THESIS, keep_zero_dims=True))
    answer = kept.query([0.0, 1.0, 0.0])
    # x from the member agreeing with the most-zeros combination (the centre push) only
    assert answer.values == pytest.approx([0.0, -0.1, 0.0, 0.3])
    assert answer.signs.tolist() == [0, -1, 0, 1]
    assert answer.mask.tolist() == [False, True, True, True]


def test_combinations_differing_in_two_dimensions_stay_apart():
    centre = ([0.0, -0.1, 0.0, 0.3], [0.0, 0.02, 0.0])
    corner = ([0.1, -0.1, 0.2, 0.3], [0.0, 0.01, 0.0])  # differs in x and vx
    strict = trained(centre, corner)
    # two combinations; the corner's average contribution 0.01 is half of 0.02: alternative
    assert len(strict.query([0.0, 0.5, 0.0]).alternatives) == 2
    loose = trained(centre, corner, config=replace(THESIS, max_differing_dims=2))
    merged = loose.query([0.0, 0.5, 0.0])
    assert len(merged.alternatives) == 1
    # (0.02 * (0, -0.1, 0, 0.3) + 0.01 * (0.1, -0.1, 0.2, 0.3)) / 0.03
    assert merged.values == pytest.approx([1 / 30, -0.1, 2 / 30, 0.3])
    assert merged.signs.tolist() == [1, -1, 1, 1]


def test_rare_combinations_are_filtered_out():
    noise = ([0.1, 0.1, -0.3, 0.0], [0.0, 0.05, 0.0])  # seen once, heavy weight
    aim = trained(BELOW_CENTRE, BELOW_CENTRE, BELOW_CENTRE, noise)
    # counts 3 and 1, mean 2: the noise combination is dropped before merging
    result = aim.query([0.0, 1.0, 0.0])
    assert result.alternatives == (pytest.approx([0.0, -0.1, 0.0, 0.3]),)


def test_two_alternatives_averaged_by_alg_4_4():
    aim = trained(TURN_1, TURN_2)
    result = aim.query([0.0, 0.0, 1.0])
    assert result.dimension == 2 and result.direction == 1
    first, second = result.alternatives
    # opposing signs in x, y, vy: kept apart; vx has sign 0 in both and is pooled:
    # (0.05 * 0.0004 + 0.05 * -0.0006) / (0.05 + 0.05) = -0.0001
    assert first == pytest.approx([0.2, -0.1, -0.0001, 0.3])
    assert second == pytest.approx([-0.2, 0.1, -0.0001, -0.3])
    # equally good and nothing to plan for: the first (Sec. 4.4.1)
    assert result.chosen == 0 and result.values == pytest.approx(first)


def test_second_alternative_needs_half_the_best_average_contribution():
    weak = ([-0.2, 0.1, 0.0, -0.3], [0.0, 0.0, 0.024])
    aim = trained(TURN_1, weak)  # 0.024 < 0.5 * 0.05
    assert len(aim.query([0.0, 0.0, 1.0]).alternatives) == 1
    enough = ([-0.2, 0.1, 0.0, -0.3], [0.0, 0.0, 0.025])
    assert len(trained(TURN_1, enough).query([0.0, 0.0, 1.0]).alternatives) == 2


def test_alternative_closest_to_next_dimension_is_chosen():
    aim = trained(TURN_1, TURN_2, BELOW_CENTRE, FROM_LEFT)
    # turn most, then move up: the push from below (0, -0.1, 0, 0.3) is closer to
    # alternative 1 (0.2, -0.1, ., 0.3) than to alternative 2 (-0.2, 0.1, ., -0.3)
    up = aim.query([0.0, 0.5, 1.0])
    assert up.dimension == 2 and up.chosen == 0
    aim.reset_query()
    # turn most, then move to +x: from the left (-0.2, 0, 0.3, 0) is closer to alternative 2
    # (distance 0.44 against 0.59)
    right = aim.query([0.5, 0.0, 1.0])
    assert right.dimension == 2 and right.chosen == 1
    assert right.values == pytest.approx([-0.2, 0.1, -0.0001, -0.3])


def test_next_dimension_is_fixed_while_the_dimension_sticks():
    # Reference implementation: the next dimension the choice prepares is the one that was
    # second biggest when the sticky dimension was selected. Re-ranked on every query, the
    # choice would flip to alternative 2 as soon as |dx| overtakes |dy|.
    aim = trained(TURN_1, TURN_2, BELOW_CENTRE, FROM_LEFT)
    assert aim.query([0.5, 0.6, 1.0]).chosen == 0             # turn, then up: alternative 1
    still = aim.query([0.6, 0.5, 0.9])                        # x now bigger than y
    assert still.dimension == 2 and still.chosen == 0
    aim.reset_query()
    assert aim.query([0.6, 0.5, 0.9]).chosen == 1             # selected anew: x is next
    copy = AIM.from_state_dict(aim.state_dict(), THESIS)
    assert copy.query([0.5, 0.6, 0.8]).chosen == 1            # the fixed x survives a restore


def test_choice_dims_restrict_the_closeness_metric():
    # over (x, y) only, FROM_LEFT (-0.2, 0) is 0.1 from alternative 2 and 0.42 from 1
    aim = trained(TURN_1, TURN_2, FROM_LEFT, config=replace(THESIS, choice_dims=(0, 1)))
    assert aim.query([0.5, 0.0, 1.0]).chosen == 1


def test_nearest_alternative_to_current_without_next_dimension():
    aim = trained(TURN_1, TURN_2, config=replace(THESIS, prefer_nearest_alternative=True))
    assert aim.query([0.0, 0.0, 1.0], current=[-0.1, 0.1, 0.0, 0.0]).chosen == 1
    thesis = trained(TURN_1, TURN_2)
    assert thesis.query([0.0, 0.0, 1.0], current=[-0.1, 0.1, 0.0, 0.0]).chosen == 0


def test_greedy_sticky_dimension():
    up = ([0.0, -0.1, 0.0, 0.3], [0.0, 0.02, 0.0])
    right = ([-0.2, 0.0, 0.3, 0.0], [0.02, 0.0, 0.0])
    left = ([0.2, 0.0, -0.3, 0.0], [-0.02, 0.0, 0.0])
    aim = trained(up, right, left)
    assert aim.query([0.5, 0.3, 0.0]).dimension == 0          # biggest difference
    assert aim.query([0.2, 0.3, 0.0]).dimension == 0          # sticks although y is bigger
    assert aim.query([0.02, 0.3, 0.0]).dimension == 0         # still >= 0.01
    assert aim.query([0.005, 0.3, 0.0]).dimension == 1        # below 0.01: greedy again
    assert aim.query([0.4, 0.3, 0.0]).dimension == 1          # sticks to y now
    flipped = aim.query([0.4, -0.3, 0.0])                     # y's sign flipped: greedy
    assert (flipped.dimension, flipped.direction) == (0, 1)
    aim.query([0.1, 0.3, 0.0])
    aim.reset_query()
    assert aim.query([0.1, 0.3, 0.0]).dimension == 1
    negative = aim.query([-0.5, 0.0, 0.0])
    assert (negative.dimension, negative.direction) == (0, -1)
    assert negative.values == pytest.approx([0.2, 0.0, -0.3, 0.0])


def test_missing_prototype_falls_back_to_next_dimension_or_none():
    aim = trained(BELOW_CENTRE)  # only (dy, +)
    assert aim.query([0.9, 0.5, 0.3]).dimension == 1
    assert aim.query([0.9, -0.5, 0.3]) is None
    assert aim.query([0.0, 0.0005, 0.0]) is None  # |difference| <= 0.001 has no sign
    assert AIM(3).query([1.0, 1.0, 1.0]) is None


def test_state_dict_round_trip_and_determinism():
    rng = np.random.default_rng(2)
    stream = [(rng.normal(size=4) * 0.1, rng.normal(size=3) * 0.01) for _ in range(300)]
    a, b = AIM(3, THESIS), AIM(3, THESIS)
    for aim in (a, b):
        for pre, change in stream:
            aim.learn_one(pre, change)
    assert a.state_dict() == b.state_dict()
    copy = AIM.from_state_dict(a.state_dict(), THESIS)
    for diff in rng.normal(size=(20, 3)):
        p, q = a.query(diff), copy.query(diff)
        assert np.array_equal(p.values, q.values) and p.dimension == q.dimension
        assert np.array_equal(p.mask, q.mask) and p.chosen == q.chosen


def test_preconditions_may_be_longer_than_change():
    aim = AIM(3, THESIS, n_preconditions=8)
    aim.learn_one(np.arange(8) * 0.1, [0.01, 0.0, 0.0])
    assert aim.query([1.0, 0.0, 0.0]).values == pytest.approx(np.arange(8) * 0.1)


@pytest.mark.parametrize(("call", "message"), [
    (lambda a: a.learn_one([0.0, 0.1, 0.2, 0.3], [0.01, 0.0]), "change"),
    (lambda a: a.learn_one([0.0, 0.1, 0.2, 0.3, 0.4], [0.01, 0.0, 0.0]), "preconditions"),
    (lambda a: a.learn_one([0.0, np.nan, 0.2, 0.3], [0.01, 0.0, 0.0]), "finite"),
    (lambda a: a.query([0.1, 0.2]), "difference"),
    (lambda a: a.query([[0.1, 0.2, 0.3]]), "difference"),
])
def test_bad_vectors_raise_clear_errors(call, message):
    aim = trained(BELOW_CENTRE)
    with pytest.raises(ValueError, match=message):
        call(aim)


def test_choice_dims_beyond_preconditions_raise():
    config = replace(THESIS, choice_dims=(0, 6))
    with pytest.raises(ValueError, match="choice_dims"):
        AIM(3, config, n_preconditions=4)
    with pytest.raises(ValueError, match="choice_dims"):
        AIM(3, config).learn_one([0.1, 0.2, 0.3, 0.4], [0.01, 0.0, 0.0])


def test_bad_construction_and_state_raise():
    with pytest.raises(ValueError, match="n_features"):
        AIM(0)
    with pytest.raises(ValueError, match="invalid AIM state"):
        AIM.from_state_dict({"n_features": 3})
    with pytest.raises(ValueError):
        AIMConfig(alternative_ratio=2.0)
