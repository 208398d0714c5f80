"""pushlearn_common.files: a file is replaced whole or not at all."""

import pytest
from pushlearn_common.files import write_atomically


def test_the_file_is_replaced_and_no_temporary_file_stays(tmp_path):
    path = tmp_path / "model.npz"
    path.write_bytes(b"old")
    assert write_atomically(path, b"new") == path
    assert path.read_bytes() == b"new"
    assert [p.name for p in tmp_path.iterdir()] == ["model.npz"]


def test_a_failed_write_leaves_the_old_file_and_no_temporary_file(tmp_path, monkeypatch):
    path = tmp_path / "metadata.yaml"
    path.write_bytes(b"old")

    def full_disk(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("pushlearn_common.files.os.fsync", full_disk)
    with pytest.raises(OSError, match="No space left"):
        write_atomically(path, b"new", "metadata.yaml.tmp")
    assert path.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["metadata.yaml"]
