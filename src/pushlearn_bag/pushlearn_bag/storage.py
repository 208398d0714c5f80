"""Verified access to one MCAP storage file: what it holds, which chunks are damaged, and its
messages from the intact chunks only.

    scan_file(path) -> FileScan      walks the file record by record, decompresses every chunk
                                     and checks its CRC (MCAP spec: Chunk.uncompressed_crc,
                                     CRC-32 of the decompressed records; 0 = not computed)
    iter_file_messages(path, scan, channel_ids=None, skip_damaged=False)
                                     -> (schema, channel, Message) in log-time order

A file is *finished* when it ends with the MCAP footer and magic (its writer closed it); an
unfinished file (writer killed) is read up to its last complete record. A chunk is *damaged*
when it cannot be decompressed, fails its CRC or its records do not parse; its messages are
never returned. Where the record framing itself is garbled, the walk resumes at the next
chunk the summary's chunk index names (finished files) or stops there (unfinished files).
"""

import contextlib
import heapq
import mmap
import os
import struct
import zlib
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path

from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, ChunkIndex, Footer, Header, Message, Schema
from mcap.stream_reader import get_chunk_data_stream

MCAP_MAGIC = b"\x89MCAP0\r\n"
ROS2_PROFILE = "ros2"
CDR = "cdr"
_FRAME = struct.Struct("<BQ")  # opcode, record length
_MESSAGE_HEAD = struct.Struct("<HIQQ")  # channel id, sequence, log time, publish time
_KNOWN_OPCODES = {int(op) for op in Opcode}
_FOOTER_SIZE = _FRAME.size + 8 + 8 + 4 + len(MCAP_MAGIC)


class NotABagFileError(ValueError):
    """A file that is no ROS 2 MCAP storage file (empty, random bytes, another format)."""


class DamagedBagError(ValueError):
    """A bag holds chunks that fail their CRC (or cannot be read); ``chunks`` lists them."""

    def __init__(self, path, chunks):
        self.chunks = list(chunks)
        lost = sum(c.message_count or 0 for c in self.chunks)
        super().__init__(f"{path}: {len(self.chunks)} damaged chunk(s) holding {lost} "
                         "messages (" + "; ".join(c.describe() for c in self.chunks) +
                         "); pass --skip-damaged to read the intact chunks only")


@dataclass
class ChunkRecord:
    """One chunk of a file: where it is, its message log-time range and count, and why it is
    damaged (None: intact)."""

    number: int  # 1-based position among the file's chunks
    offset: int
    length: int
    start_ns: int
    end_ns: int
    message_count: int | None = None  # None: unknown (damaged, without a message index)
    damage: str | None = None

    def describe(self):
        count = "unknown number of" if self.message_count is None else str(self.message_count)
        return (f"chunk {self.number} at byte {self.offset}: log time "
                f"{_seconds(self.start_ns)}-{_seconds(self.end_ns)} s, {count} messages, "
                f"{self.damage}")


@dataclass
class FileScan:
    """What scan_file found in one MCAP file."""

    path: Path
    profile: str = ""
    finished: bool = False
    schemas: dict = field(default_factory=dict)  # id -> Schema
    channels: dict = field(default_factory=dict)  # id -> Channel
    chunks: list[ChunkRecord] = field(default_factory=list)
    loose_messages: list = field(default_factory=list)  # Message records outside chunks
    counts: dict = field(default_factory=dict)  # channel id -> messages in intact chunks
    start_ns: int | None = None
    end_ns: int = 0
    readable_end: int = 0  # byte offset after the last complete record of the data section
    garbled_at: int | None = None  # byte offset where the framing became unreadable

    @property
    def damaged(self):
        return [c for c in self.chunks if c.damage]

    @property
    def message_count(self):
        """Messages that can be read (intact chunks and loose messages)."""
        return sum(self.counts.values())

    def note_time(self, start_ns, end_ns):
        self.start_ns = start_ns if self.start_ns is None else min(self.start_ns, start_ns)
        self.end_ns = max(self.end_ns, end_ns)


def _seconds(ns):
    return f"{ns // 1_000_000_000}.{(ns // 1_000_000) % 1000:03d}"


def _stream(content):
    return ReadDataStream(BytesIO(content))


# ---------------------------------------------------------------------- the walk
def _frames(data, position, end):
    """(offset, opcode, content) of the records in data[position:end]; stops before a record
    that is cut off or has an unknown opcode, yielding (offset, None, None) there."""
    while position + _FRAME.size <= end:
        opcode, length = _FRAME.unpack_from(data, position)
        body = position + _FRAME.size
        if opcode not in _KNOWN_OPCODES or body + length > end:
            yield position, None, None
            return
        yield position, opcode, data[body:body + length]
        position = body + length
    if position < end:
        yield position, None, None


def is_finished(path):
    """Whether a file ends with the MCAP magic (its writer closed it), without reading it."""
    with open(path, "rb") as stream:
        size = os.fstat(stream.fileno()).st_size
        if size < len(MCAP_MAGIC) * 2 + _FOOTER_SIZE:
            return False
        stream.seek(size - len(MCAP_MAGIC))
        return stream.read() == MCAP_MAGIC


def _read_footer(data):
    """The Footer of a finished file, else None."""
    if len(data) < len(MCAP_MAGIC) + _FOOTER_SIZE or data[-len(MCAP_MAGIC):] != MCAP_MAGIC:
        return None
    position = len(data) - _FOOTER_SIZE
    opcode, length = _FRAME.unpack_from(data, position)
    if opcode != Opcode.FOOTER or length != 20:
        return None
    return Footer.read(_stream(data[position + _FRAME.size:len(data) - len(MCAP_MAGIC)]))


def _read_summary(scan, data, footer):
    """The chunk indexes of an intact summary section (its CRC checked when the writer
    computed one), else []; its schemas and channels go into ``scan``."""
    if footer is None or footer.summary_start == 0:
        return []
    summary_end = len(data) - _FOOTER_SIZE
    if not 0 < footer.summary_start <= summary_end:
        return []
    if footer.summary_crc:
        # The summary CRC covers the summary section and the footer up to the CRC itself.
        covered = data[footer.summary_start:summary_end + _FRAME.size + 16]
        if zlib.crc32(covered) != footer.summary_crc:
            return []
    indexes, schemas, channels = [], [], []
    for _, opcode, content in _frames(data, footer.summary_start, summary_end):
        if opcode is None:
            return []
        if opcode == Opcode.CHUNK_INDEX:
            indexes.append(ChunkIndex.read(_stream(content)))
        elif opcode == Opcode.SCHEMA:
            schemas.append(Schema.read(_stream(content)))
        elif opcode == Opcode.CHANNEL:
            channels.append(Channel.read(_stream(content)))
    scan.schemas.update((s.id, s) for s in schemas)
    scan.channels.update((c.id, c) for c in channels)
    return indexes


def _message_index_count(data, position, end):
    """Entries of the MessageIndex records that follow a chunk at ``position`` (None when
    there are none)."""
    total, found = 0, False
    for _, opcode, content in _frames(data, position, end):
        if opcode != Opcode.MESSAGE_INDEX:
            break
        found = True
        (records_length,) = struct.unpack_from("<I", content, 2)
        total += records_length // 16  # (timestamp uint64, offset uint64) pairs
    return total if found else None


def _chunk_records(chunk):
    """(schemas, channels, message count per channel, earliest, latest log time) of an
    intact chunk; raises on a damaged one."""
    stream, size = get_chunk_data_stream(chunk, validate_crc=True)
    data = stream.read(size)
    schemas, channels, counts = [], [], {}
    start, end = None, 0
    for _, opcode, content in _frames(data, 0, len(data)):
        if opcode is None:
            raise ValueError("records inside the chunk do not parse")
        if opcode == Opcode.SCHEMA:
            schemas.append(Schema.read(_stream(content)))
        elif opcode == Opcode.CHANNEL:
            channels.append(Channel.read(_stream(content)))
        elif opcode == Opcode.MESSAGE:
            channel_id, _, log_time, _ = _MESSAGE_HEAD.unpack_from(content)
            counts[channel_id] = counts.get(channel_id, 0) + 1
            start = log_time if start is None else min(start, log_time)
            end = max(end, log_time)
    return schemas, channels, counts, start, end


def _damage_of(error):
    text = str(error) or type(error).__name__
    return "CRC mismatch" if "crc" in text.lower() else f"unreadable ({text})"


def _scan_chunk(scan, data, offset, content, end_of_data):
    number = len(scan.chunks) + 1
    try:
        chunk = Chunk.read(_stream(content))
    except Exception as error:  # noqa: BLE001 - any parse failure means a damaged record
        scan.chunks.append(ChunkRecord(number, offset, _FRAME.size + len(content), 0, 0,
                                       None, _damage_of(error)))
        return
    record = ChunkRecord(number, offset, _FRAME.size + len(content), chunk.message_start_time,
                         chunk.message_end_time)
    scan.chunks.append(record)
    try:
        schemas, channels, counts, start, end = _chunk_records(chunk)
    except Exception as error:  # noqa: BLE001 - zstd/lz4/CRC/struct errors alike
        record.damage = _damage_of(error)
        record.message_count = _message_index_count(data, offset + record.length, end_of_data)
        return
    scan.schemas.update((s.id, s) for s in schemas)
    scan.channels.update((c.id, c) for c in channels)
    for channel_id, count in counts.items():
        scan.counts[channel_id] = scan.counts.get(channel_id, 0) + count
    record.message_count = sum(counts.values())
    if start is not None:
        scan.note_time(start, end)


def _lost_chunks(scan, data, indexes, garbled, resume):
    """Chunks the summary names between a garbled offset and where the walk resumes."""
    for index in indexes:
        if garbled <= index.chunk_start_offset < resume:
            count = _message_index_count(
                data, index.chunk_start_offset + index.chunk_length,
                index.chunk_start_offset + index.chunk_length + index.message_index_length)
            scan.chunks.append(ChunkRecord(
                len(scan.chunks) + 1, index.chunk_start_offset, index.chunk_length,
                index.message_start_time, index.message_end_time, count,
                "unreadable (garbled record framing)"))


@contextlib.contextmanager
def _mapped(path):
    """The bytes of a file, memory-mapped (read only)."""
    with open(path, "rb") as stream:
        if os.fstat(stream.fileno()).st_size == 0:
            yield b""
            return
        with mmap.mmap(stream.fileno(), 0, access=mmap.ACCESS_READ) as data:
            yield data


def scan_file(path):
    """Walk one MCAP file and verify every chunk (see the module docstring). Raises
    NotABagFileError for an empty file, random bytes or a file of another format."""
    path = Path(path)
    with _mapped(path) as data:
        return _scan(path, data)


def _scan(path, data):
    if not len(data):
        raise NotABagFileError(f"{path} is empty")
    if data[:len(MCAP_MAGIC)] != MCAP_MAGIC:
        raise NotABagFileError(f"{path} is not an MCAP file (no MCAP magic at its start)")
    scan = FileScan(path)
    footer = _read_footer(data)
    scan.finished = footer is not None
    indexes = _read_summary(scan, data, footer)
    end_of_data = footer.summary_start if footer is not None and footer.summary_start else \
        len(data) - (_FOOTER_SIZE if footer is not None else 0)
    position = len(MCAP_MAGIC)
    while position < end_of_data:
        garbled = None
        for offset, opcode, content in _frames(data, position, end_of_data):
            if opcode is None:
                garbled = offset
                break
            position = offset + _FRAME.size + len(content)
            scan.readable_end = position
            if opcode == Opcode.HEADER:
                scan.profile = Header.read(_stream(content)).profile
            elif opcode == Opcode.SCHEMA:
                schema = Schema.read(_stream(content))
                scan.schemas[schema.id] = schema
            elif opcode == Opcode.CHANNEL:
                channel = Channel.read(_stream(content))
                scan.channels[channel.id] = channel
            elif opcode == Opcode.CHUNK:
                _scan_chunk(scan, data, offset, content, end_of_data)
            elif opcode == Opcode.MESSAGE:
                message = Message.read(_stream(content), len(content))
                scan.loose_messages.append(message)
                scan.counts[message.channel_id] = scan.counts.get(message.channel_id, 0) + 1
                scan.note_time(message.log_time, message.log_time)
            elif opcode == Opcode.DATA_END:
                position = end_of_data
                break
        else:
            break
        if garbled is None:
            break
        resume = min((i.chunk_start_offset for i in indexes if i.chunk_start_offset > garbled),
                     default=None)
        scan.garbled_at = garbled if scan.garbled_at is None else scan.garbled_at
        if scan.finished and resume is None:
            resume = end_of_data  # nothing more to find in the data section
        if resume is None:
            break  # an unfinished file: its writer stopped mid-record
        _lost_chunks(scan, data, indexes, garbled, resume)
        position = resume
    if scan.profile != ROS2_PROFILE and not any(
            c.message_encoding == CDR for c in scan.channels.values()):
        raise NotABagFileError(f"{path} is an MCAP file without ROS 2 content "
                               f"(profile {scan.profile!r}, no CDR channels)")
    return scan


# ---------------------------------------------------------------------- messages
def _chunk_messages(data, record, wanted):
    """(log time, position, Message) of an intact chunk's messages on ``wanted`` channels."""
    content = data[record.offset + _FRAME.size:record.offset + record.length]
    stream, size = get_chunk_data_stream(Chunk.read(_stream(content)), validate_crc=True)
    inner = stream.read(size)
    out = []
    for position, opcode, body in _frames(inner, 0, len(inner)):
        if opcode == Opcode.MESSAGE:
            (channel_id,) = struct.unpack_from("<H", body)
            if wanted is None or channel_id in wanted:
                message = Message.read(_stream(body), len(body))
                out.append((message.log_time, record.number, position, message))
    return out


def iter_file_messages(scan, channel_ids=None, skip_damaged=False):
    """(schema, channel, Message) of the intact chunks (and loose messages) of a scanned
    file, in log-time order (ties in file order). Raises DamagedBagError when the file has
    damaged chunks, unless ``skip_damaged``. Only chunks that overlap in time are held in
    memory at once."""
    if scan.damaged and not skip_damaged:
        raise DamagedBagError(scan.path, scan.damaged)
    with _mapped(scan.path) as data:
        yield from _merged_messages(scan, data, channel_ids)


def _merged_messages(scan, data, channel_ids):
    wanted = None if channel_ids is None else set(channel_ids)
    chunks = sorted((c for c in scan.chunks if not c.damage), key=lambda c: c.start_ns)
    heap = [(m.log_time, 0, i, m) for i, m in enumerate(scan.loose_messages)
            if wanted is None or m.channel_id in wanted]
    heapq.heapify(heap)
    next_chunk = 0
    while next_chunk < len(chunks) or heap:
        if next_chunk < len(chunks) and (not heap or chunks[next_chunk].start_ns <= heap[0][0]):
            for item in _chunk_messages(data, chunks[next_chunk], wanted):
                heapq.heappush(heap, item)
            next_chunk += 1
            continue
        message = heapq.heappop(heap)[3]
        channel = scan.channels.get(message.channel_id)
        if channel is None:
            continue  # its channel record was in a damaged chunk: nothing to decode it with
        yield scan.schemas.get(channel.schema_id), channel, message
