"""The recorder's message accounting by publisher sequence numbers
(pushlearn_bag.sequence_gaps.SequenceGaps)."""

from pushlearn_bag.metadata import SEQUENCE_ACCOUNTING_PREFIX
from pushlearn_bag.sequence_gaps import SequenceGaps


def _received(*numbers, topic="/prediction"):
    sequence = SequenceGaps(topic)
    for number in numbers:
        sequence.add(number)
    return sequence


def test_consecutive_numbers_miss_nothing_and_the_first_number_is_the_start():
    sequence = _received(41, 42, 43, 44)  # subscribed after the publisher's first 40
    assert (sequence.last, sequence.gaps) == (44, 0)
    assert sequence.summary() == ("0 messages missing (gaps in the publisher's sequence "
                                  "numbers)")


def test_every_skipped_number_is_one_missing_message():
    assert _received(1, 2, 4, 5).gaps == 1
    assert _received(1, 2, 6, 7, 9).gaps == 4
    assert _received(1, 2, 4).custom_data() == {f"{SEQUENCE_ACCOUNTING_PREFIX}/prediction": "1"}


def test_a_restarted_publisher_starts_a_new_sequence_without_a_gap():
    sequence = _received(10, 11, 1, 2, 4)  # the node came back: 1 after 11; then 3 missing
    assert (sequence.last, sequence.gaps) == (4, 1)


def test_an_unreported_number_is_ignored():
    assert _received(5, 0, 6, 0, 7).gaps == 0


def test_several_publishers_stop_the_count_instead_of_guessing():
    sequence = _received(1, 2)
    sequence.publishers_matched(1)
    sequence.add(4)
    sequence.publishers_matched(2)  # the numbers of two publishers would interleave
    for number in (1, 5, 2, 9):
        sequence.add(number)
    assert (sequence.counted, sequence.gaps) == (False, 1)
    assert sequence.summary() == "missing messages not counted (several publishers)"
    assert sequence.custom_data() == {
        f"{SEQUENCE_ACCOUNTING_PREFIX}/prediction": "not counted"}
