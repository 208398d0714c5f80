"""What the recorder knows about the frames it has written: the newest (run, frame) of its
frame topic (world_state) and how many frames are missing.

A frame is missing when the frame counter of one run jumps (frame k followed by k + 3: two
missing), or when a later run's first recorded frame is not 0 (the simulator starts every
run at frame 0; the first run seen may have begun before the recording). Repeated frames
(the lock-step simulator publishes the awaited frame again for a new subscriber) and older
ones are no gaps. Samples the middleware reports lost are counted
apart (``lost``): they may be the same frames as the gaps, so the two are reported side by
side, not added.
"""

from dataclasses import dataclass


@dataclass
class FrameProgress:
    run: int | None = None
    frame: int = -1
    gaps: int = 0  # frames skipped within runs
    lost: int = 0  # samples the middleware reported lost (DDS sample-lost events)

    def add(self, run: int, frame: int) -> bool:
        """Count one written frame-topic message; True when it is newer than the newest."""
        if self.run is None or run > self.run:
            if self.run is not None:
                self.gaps += frame  # frames 0..frame-1 of the new run never arrived
            self.run, self.frame = run, frame
            return True
        if run < self.run or frame <= self.frame:
            return False
        self.gaps += frame - self.frame - 1
        self.frame = frame
        return True

    def add_lost(self, count: int):
        self.lost += max(int(count), 0)

    @property
    def missing(self) -> int:
        """A lower bound of the frames missing from the bag."""
        return max(self.gaps, self.lost)

    def summary(self) -> str:
        return (f"{self.gaps} frames missing (gaps in the frame counter), "
                f"{self.lost} samples reported lost by the middleware")
