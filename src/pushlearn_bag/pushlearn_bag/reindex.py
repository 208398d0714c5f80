"""`ros2 bag reindex`: regenerate a bag's metadata.yaml from what its storage file holds.

    reindex(bag) -> ReindexResult     bag: a bag directory or a single .mcap file

As rosbag2's reindex, it never rewrites, truncates or renames the storage file. A finished
file (MCAP footer present) only gets a new metadata.yaml (counts of the messages in its
intact chunks). An unfinished file (its writer was killed) cannot be read by other tools
without a summary, so a repaired copy `<name>.repaired.mcap` is written next to it (through
a temporary `.tmp` file, flushed to disk) and the bag is switched to it — metadata.yaml lists
the copy — only after the copy has been read back and holds exactly the messages the
original yields (topic, times, sequence number and bytes of each). The original stays as it
is; a later reindex uses the repaired copy. Empty files, random bytes and files of other
formats are refused (storage.NotABagFileError). Any OSError (e.g. ENOSPC) removes the
temporary files and leaves the bag as it was.
"""

import contextlib
import os
import zlib
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from mcap.writer import Writer

from pushlearn_bag.metadata import METADATA_FILENAME, BagMetadata, load_metadata
from pushlearn_bag.storage import iter_file_messages, scan_file
from pushlearn_bag.writer import COMPRESSIONS, DEFAULT_CHUNK_SIZE, LIBRARY, PROFILE

REPAIRED_SUFFIX = ".repaired.mcap"
TMP_SUFFIX = ".tmp"


class ReindexError(ValueError):
    """A bag that reindex refuses to touch (the reason is the message)."""


@dataclass
class ReindexResult:
    metadata: BagMetadata
    storage_file: Path  # the file metadata.yaml now lists
    original: Path  # the file that was read (never modified)
    damaged: list = field(default_factory=list)  # storage.ChunkRecord not in the metadata

    @property
    def repaired(self):
        return self.storage_file != self.original

    @property
    def message_count(self):
        return self.metadata.message_count


def _storage_file(bag):
    """(bag directory, the one storage file to reindex)."""
    if bag.is_file():
        if bag.suffix != ".mcap":
            raise ReindexError(f"{bag} is not a .mcap storage file")
        return bag.parent, bag
    if not bag.is_dir():
        raise FileNotFoundError(f"no such bag directory or file: {bag}")
    files = sorted(bag.glob("*.mcap"))
    repaired = {f for f in files if f.name.endswith(REPAIRED_SUFFIX)}
    originals = [f for f in files if f not in repaired and
                 f.with_name(f.name[:-len(".mcap")] + REPAIRED_SUFFIX) not in repaired]
    chosen = sorted(repaired) + originals
    if not chosen:
        raise FileNotFoundError(f"{bag}: no .mcap file to reindex")
    if len(chosen) > 1:
        raise ReindexError(f"{bag} holds {len(chosen)} storage files "
                           f"({', '.join(f.name for f in chosen)}); reindex one of them")
    return bag, chosen[0]


def _custom_data(bag_dir):
    """The custom_data of the bag's current metadata.yaml (the recorder's frame accounting),
    kept across a reindex; None when there is none or it cannot be read."""
    try:
        custom = load_metadata(bag_dir).get("custom_data")
    except (OSError, ValueError):
        return None
    return {str(k): str(v) for k, v in custom.items()} if isinstance(custom, dict) else None


def _check_metadata_owner(bag_dir, source):
    """A single file's reindex must not replace the metadata.yaml of another bag."""
    if not (bag_dir / METADATA_FILENAME).is_file():
        return
    try:
        listed = [str(p) for p in load_metadata(bag_dir).get("relative_file_paths") or []]
    except ValueError:
        return  # a malformed metadata.yaml is what reindex is for
    repaired = source.name[:-len(".mcap")] + REPAIRED_SUFFIX
    if listed and not set(listed) <= {source.name, repaired}:
        raise ReindexError(f"{bag_dir / METADATA_FILENAME} belongs to {', '.join(listed)}, "
                           f"not to {source.name}; reindex the bag directory instead")


@contextlib.contextmanager
def _temporary(path):
    """A path whose file is removed unless the block renames it away."""
    tmp = path.with_name(path.name + TMP_SUFFIX)
    with contextlib.suppress(FileNotFoundError):
        tmp.unlink()  # left by an interrupted reindex: ours, never the user's data
    try:
        yield tmp
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()


def _fingerprints(scan):
    return Counter((channel.topic, m.log_time, m.publish_time, m.sequence, len(m.data),
                    zlib.crc32(m.data))
                   for _, channel, m in iter_file_messages(scan, skip_damaged=True))


def _write_copy(scan, tmp, relative_name):
    """Every readable message of an unfinished file into a finished MCAP file ``tmp``."""
    metadata = BagMetadata.from_scan(scan, relative_name)
    with open(tmp, "xb") as out:
        writer = Writer(out, chunk_size=DEFAULT_CHUNK_SIZE, compression=COMPRESSIONS["zstd"])
        writer.start(profile=PROFILE, library=LIBRARY)
        schema_ids, channel_ids = {}, {}
        for schema_id, schema in sorted(scan.schemas.items()):
            schema_ids[schema_id] = writer.register_schema(schema.name, schema.encoding,
                                                           schema.data)
        for channel_id, channel in sorted(scan.channels.items()):
            if channel.schema_id in schema_ids:
                channel_ids[channel_id] = writer.register_channel(
                    channel.topic, channel.message_encoding, schema_ids[channel.schema_id],
                    dict(channel.metadata))
        for _, channel, message in iter_file_messages(scan, skip_damaged=True):
            if channel.id in channel_ids:
                writer.add_message(channel_ids[channel.id], message.log_time, message.data,
                                   message.publish_time, message.sequence)
        writer.add_metadata("rosbag2", {
            "serialized_metadata": metadata.serialized_information()})
        writer.finish()
        out.flush()
        os.fsync(out.fileno())
    return metadata


def _repair(scan, source):
    """Write and verify the repaired copy of an unfinished file; returns (metadata, path)."""
    final = source.with_name(source.name[:-len(".mcap")] + REPAIRED_SUFFIX)
    if final.exists():
        raise ReindexError(f"{final} exists already; move it away to repair {source.name} "
                           "again")
    with _temporary(final) as tmp:
        metadata = _write_copy(scan, tmp, final.name)
        copy = scan_file(tmp)
        if not copy.finished or copy.damaged or _fingerprints(copy) != _fingerprints(scan):
            raise ReindexError(f"the repaired copy of {source} does not hold every message "
                               "the original yields; nothing changed")
        os.replace(tmp, final)
    return metadata, final


def reindex(bag):
    """Regenerate metadata.yaml of a bag (see the module docstring)."""
    bag_dir, source = _storage_file(Path(bag))
    if Path(bag).is_file():
        _check_metadata_owner(bag_dir, source)
    scan = scan_file(source)
    if scan.finished:
        metadata, storage_file = BagMetadata.from_scan(scan, source.name), source
    else:
        metadata, storage_file = _repair(scan, source)
    metadata.custom_data = _custom_data(bag_dir)
    metadata.write(bag_dir)
    return ReindexResult(metadata, storage_file, source, scan.damaged)
