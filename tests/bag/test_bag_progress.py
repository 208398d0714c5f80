"""The recorder's frame accounting (pushlearn_bag.progress.FrameProgress)."""

from pushlearn_bag.progress import FrameProgress


def test_gaps_within_a_run_are_counted_and_repeats_are_not():
    progress = FrameProgress()
    assert progress.add(3, 10)  # the recording began during run 3: no gap before it
    assert progress.add(3, 11)
    assert not progress.add(3, 11)  # the awaited frame published again
    assert progress.add(3, 14)  # 12 and 13 missing
    assert not progress.add(3, 12)  # late and older: not newer, no gap
    assert (progress.run, progress.frame, progress.gaps) == (3, 14, 2)


def test_a_later_run_that_does_not_start_at_frame_0_lost_its_first_frames():
    progress = FrameProgress()
    progress.add(1, 0)
    progress.add(2, 0)
    progress.add(3, 4)  # frames 0..3 of run 3 missing
    assert not progress.add(2, 9)  # an older run
    assert progress.gaps == 4 and (progress.run, progress.frame) == (3, 4)


def test_lost_samples_are_reported_beside_the_gaps():
    progress = FrameProgress()
    progress.add(0, 0)
    progress.add(0, 3)
    progress.add_lost(5)
    progress.add_lost(-1)  # never negative
    assert (progress.gaps, progress.lost, progress.missing) == (2, 5, 5)
    assert progress.summary() == ("2 frames missing (gaps in the frame counter), "
                                  "5 samples reported lost by the middleware")
