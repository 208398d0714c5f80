"""Snapshots: round trip of learned models, atomic replacement, every bad-file case."""

import io
import json
import zipfile

import numpy as np
import pytest
from pushlearn_models.core.aim import AIM
from pushlearn_models.core.aitm import AITM
from pushlearn_models.core.config import preset
from pushlearn_models.core.snapshot import (
    VERSION,
    SnapshotError,
    load_snapshot,
    save_snapshot,
)


def _trained_aitm():
    rng = np.random.default_rng(1)
    net = AITM(4, 3, config=preset("default").aitm)
    for x in rng.normal(size=(400, 4)) * 0.1:
        net.learn_one(x, np.sin(10 * x[:3]))
    return net


def test_aitm_round_trip_predicts_identically(tmp_path):
    net = _trained_aitm()
    path = save_snapshot(tmp_path / "aitm.npz", "aitm", net.state_dict())
    copy = AITM.from_state_dict(load_snapshot(path, "aitm"))
    assert copy.n_nodes == net.n_nodes > 10
    for q in np.random.default_rng(2).normal(size=(50, 4)) * 0.1:
        assert np.array_equal(copy.predict_one(q), net.predict_one(q))


def test_aim_round_trip_answers_identically(tmp_path):
    aim = AIM(3, preset("thesis").aim)
    rng = np.random.default_rng(3)
    for _ in range(200):
        aim.learn_one(rng.normal(size=5) * 0.1, rng.normal(size=3) * 0.01)
    path = save_snapshot(tmp_path / "aim.npz", "aim", aim.state_dict())
    copy = AIM.from_state_dict(load_snapshot(path, "aim"), preset("thesis").aim)
    for diff in rng.normal(size=(20, 3)):
        assert np.array_equal(copy.query(diff).values, aim.query(diff).values)


def test_nested_values_keep_types(tmp_path):
    state = {"a": np.arange(6, dtype=np.int64).reshape(2, 3), "b": [1, 2.5, None, True],
             "c": {"d": "text", "e": np.float64(0.25), "f": np.array([True, False])},
             "g": (np.zeros(2), 3)}
    loaded = load_snapshot(save_snapshot(tmp_path / "s.npz", "x", state), "x")
    assert loaded["a"].dtype == np.int64 and loaded["a"].tolist() == [[0, 1, 2], [3, 4, 5]]
    assert loaded["b"] == [1, 2.5, None, True]
    assert loaded["c"]["d"] == "text" and loaded["c"]["e"] == 0.25
    assert loaded["c"]["f"].tolist() == [True, False]
    assert loaded["g"][0].tolist() == [0.0, 0.0] and loaded["g"][1] == 3


def test_save_replaces_atomically_and_leaves_no_temporary(tmp_path):
    path = tmp_path / "m.npz"
    save_snapshot(path, "aitm", {"n": 1})
    save_snapshot(path, "aitm", {"n": 2})
    assert load_snapshot(path, "aitm") == {"n": 2}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.npz"]
    with pytest.raises(SnapshotError, match="state.bad"):
        save_snapshot(path, "aitm", {"bad": object()})
    assert load_snapshot(path, "aitm") == {"n": 2}  # the old snapshot is untouched


def test_truncated_file(tmp_path):
    path = save_snapshot(tmp_path / "m.npz", "aitm", _trained_aitm().state_dict())
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(SnapshotError, match="truncated or corrupt"):
        load_snapshot(path, "aitm")


def test_corrupted_bytes(tmp_path):
    path = save_snapshot(tmp_path / "m.npz", "aitm", _trained_aitm().state_dict())
    data = bytearray(path.read_bytes())
    data[len(data) // 3] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(SnapshotError, match="truncated or corrupt"):
        load_snapshot(path, "aitm")


def test_not_a_snapshot(tmp_path):
    path = tmp_path / "notes.npz"
    path.write_text("hello")
    with pytest.raises(SnapshotError, match="truncated or corrupt"):
        load_snapshot(path, "aitm")
    np.savez(tmp_path / "plain.npz", x=np.zeros(3))
    with pytest.raises(SnapshotError, match="not a pushlearn snapshot"):
        load_snapshot(tmp_path / "plain.npz", "aitm")
    with pytest.raises(SnapshotError, match="does not exist"):
        load_snapshot(tmp_path / "missing.npz", "aitm")


def _write_header(path, header):
    buffer = io.BytesIO()
    raw = np.frombuffer(json.dumps(header).encode(), dtype=np.uint8)
    np.savez(buffer, header=raw)
    path.write_bytes(buffer.getvalue())


def test_other_version(tmp_path):
    path = tmp_path / "future.npz"
    _write_header(path, {"format": "pushlearn-snapshot", "version": VERSION + 1,
                         "model_type": "aitm", "state": {}})
    with pytest.raises(SnapshotError, match=f"version {VERSION + 1}.*reads version {VERSION}"):
        load_snapshot(path, "aitm")


def test_other_model_type(tmp_path):
    path = save_snapshot(tmp_path / "m.npz", "gating", {"n": 1})
    with pytest.raises(SnapshotError, match="holds a 'gating' model, expected 'interaction'"):
        load_snapshot(path, "interaction")


def test_missing_array_member(tmp_path):
    path = tmp_path / "m.npz"
    _write_header(path, {"format": "pushlearn-snapshot", "version": VERSION,
                         "model_type": "aitm", "state": {"w": {"__array__": "a7"}}})
    with pytest.raises(SnapshotError, match="missing array"):
        load_snapshot(path, "aitm")


def test_archive_member_pickles_are_refused(tmp_path):
    path = tmp_path / "pickled.npz"
    np.savez(path, header=np.frombuffer(json.dumps(
        {"format": "pushlearn-snapshot", "version": VERSION, "model_type": "aitm",
         "state": {"w": {"__array__": "a0"}}}).encode(), dtype=np.uint8),
             a0=np.array([{"x": 1}], dtype=object))
    assert "a0.npy" in zipfile.ZipFile(path).namelist()
    with pytest.raises(SnapshotError, match="truncated or corrupt"):
        load_snapshot(path, "aitm")


@pytest.mark.parametrize(("model_type", "state", "message"), [
    ("", {}, "model_type"),
    ("aitm", [1, 2], "state must be a dict"),
    ("aitm", {1: 2}, "keys must be strings"),
    ("aitm", {"s": np.array(["a"])}, "dtype"),
])
def test_bad_save_arguments(tmp_path, model_type, state, message):
    with pytest.raises(SnapshotError, match=message):
        save_snapshot(tmp_path / "m.npz", model_type, state)


@pytest.mark.parametrize("kind", ["gating", "interaction"])
def test_state_that_does_not_fit_the_model_names_the_file(tmp_path, kind):
    from pushlearn_models.core.registry import create_model

    model = create_model(kind, preset("default"))
    path = tmp_path / "misfit.plsnap"
    save_snapshot(path, kind, {"unrelated": np.zeros(3)})
    with pytest.raises(SnapshotError, match="misfit.plsnap.*does not fit"):
        type(model).load(path)
