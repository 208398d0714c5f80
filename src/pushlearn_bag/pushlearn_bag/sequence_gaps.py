"""Messages missing from a topic with one publisher, told by the publisher's own numbering.

The model node's ``prediction`` and ``actuator_command`` carry a frame, but not every frame
has one (frames nobody drives, frames answered by another controller, a prediction made again
for a republished frame), so their frame numbers cannot prove a message missing. The
middleware numbers every sample a publisher (DDS writer) sends, 1, 2, 3, … with no exception
(rmw ``publication_sequence_number``): a jump from n to n + 3 in what the recorder received
proves two samples of that publisher missing — lost on the way, or dropped from a full
queue before they were written.

The message info names no publisher, so the numbering is read only while the topic has one
publisher matched: once a second is matched the numbers of two publishers interleave and the
count stops (``counted`` False: the summary says so instead of a number). A number at or below
the last one starts a new sequence without counting (a publisher that came back, e.g. a
restarted node). The first number seen is the start: samples sent before the recorder
subscribed are not missing from the recording. A number of 0 is "not reported" (an rmw that
does not fill it) and is ignored.
"""

from dataclasses import dataclass

from pushlearn_bag.metadata import SEQUENCE_ACCOUNTING_PREFIX


@dataclass
class SequenceGaps:
    topic: str
    last: int | None = None  # last publication sequence number received
    gaps: int = 0  # samples of the one publisher that never arrived
    counted: bool = True  # False once more than one publisher was matched at a time

    def add(self, sequence_number: int):
        """Count one message received with the publisher's sequence number."""
        if sequence_number <= 0 or not self.counted:
            return
        if self.last is not None and sequence_number > self.last:
            self.gaps += sequence_number - self.last - 1
        self.last = sequence_number

    def publishers_matched(self, count: int):
        """The number of publishers matched now (a subscription-matched event)."""
        if count > 1:
            self.counted = False

    def summary(self) -> str:
        if not self.counted:
            return "missing messages not counted (several publishers)"
        return f"{self.gaps} messages missing (gaps in the publisher's sequence numbers)"

    def custom_data(self) -> dict:
        """This topic's accounting as metadata.yaml custom_data entries (str -> str)."""
        key = f"{SEQUENCE_ACCOUNTING_PREFIX}{self.topic}"
        return {key: str(self.gaps) if self.counted else "not counted"}
