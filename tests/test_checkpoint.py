"""Checkpoints: bit-exact round trip, clear errors, and a crash mid-write keeps the old one."""

import os
from pathlib import Path

import numpy as np
import pytest

from engine import checkpoint
from engine.checkpoint import CheckpointError, default_checkpoint_path, load_checkpoint, save_checkpoint


def state(seed=0):
    rng = np.random.default_rng(seed)
    return {
        "positions": rng.uniform(0, 90, (1000, 3)),
        "velocities": rng.standard_normal((1000, 3)).astype(np.float32),
        "cell_index": rng.integers(0, 2**31, 1000, dtype=np.int64),
        "rng_key": np.array([0xA4093822, 0x299F31D0], dtype=np.uint32),
        "fortran": np.asfortranarray(rng.standard_normal((4, 5))),
        "special": np.array([np.nan, -0.0, np.inf, -np.inf, 5e-324]),
        "step": np.int64(123456),
        "empty": np.zeros((0, 3)),
        "flags": np.array([True, False]),
    }


META = {
    "step": 123456,
    "scene_fingerprint": "ab" * 32,
    "engine_version": "0.1.0",
    "nested": {"bodies": [{"B1": 0.05, "beta": -4.0}], "none": None, "ok": True},
    "tiny": 5e-324,
}


def test_round_trip_is_bit_exact(tmp_path):
    path = tmp_path / "run.ckpt.npz"
    arrays = state()
    save_checkpoint(path, arrays, META)
    loaded, meta = load_checkpoint(path)
    assert meta == META
    assert set(loaded) == set(arrays)
    for name, original in arrays.items():
        original = np.asarray(original)
        got = loaded[name]
        assert got.dtype == original.dtype and got.shape == original.shape, name
        assert got.tobytes(order="A") == original.tobytes(order="A"), name  # bits, NaN and -0.0 included
    assert loaded["fortran"].flags.f_contiguous


def test_checkpoint_is_uncompressed_npz(tmp_path):
    import zipfile

    path = tmp_path / "c.npz"
    save_checkpoint(path, state(), META)
    with zipfile.ZipFile(path) as z:
        assert all(info.compress_type == zipfile.ZIP_STORED for info in z.infolist())


def test_missing_checkpoint_names_the_path(tmp_path):
    path = tmp_path / "nothere.ckpt.npz"
    with pytest.raises(CheckpointError, match=f"checkpoint {path} does not exist"):
        load_checkpoint(path)
    assert issubclass(CheckpointError, ValueError)


@pytest.mark.parametrize("damage", ["truncate", "flip", "empty", "text", "npy"])
def test_damaged_checkpoint_raises_checkpoint_error(tmp_path, damage):
    path = tmp_path / "run.ckpt.npz"
    save_checkpoint(path, state(), META)
    data = bytearray(path.read_bytes())
    if damage == "truncate":
        path.write_bytes(data[: len(data) // 2])
    elif damage == "flip":  # a bit flip inside the positions array: only the CRC can see it
        data[len(data) // 4] ^= 0x01
        path.write_bytes(bytes(data))
    elif damage == "empty":
        path.write_bytes(b"")
    elif damage == "text":
        path.write_text("this is not a checkpoint\n")
    else:
        with open(path, "wb") as f:
            np.save(f, np.arange(3))
    with pytest.raises(CheckpointError, match=str(path)):
        load_checkpoint(path)


def test_npz_without_metadata_is_refused(tmp_path):
    path = tmp_path / "foreign.npz"
    np.savez(path, a=np.arange(3))
    with pytest.raises(CheckpointError, match="no metadata"):
        load_checkpoint(path)


def test_crash_midway_keeps_the_previous_checkpoint(tmp_path, monkeypatch):
    path = tmp_path / "run.ckpt.npz"
    save_checkpoint(path, state(0), {"step": 1})
    before = path.read_bytes()
    real_savez = np.savez

    def savez_then_crash(file, **arrays):
        real_savez(file, **arrays)
        file.truncate(file.tell() // 2)  # half a file on disk ...
        raise KeyboardInterrupt  # ... and the job is killed

    monkeypatch.setattr(checkpoint.np, "savez", savez_then_crash)
    with pytest.raises(KeyboardInterrupt):
        save_checkpoint(path, state(1), {"step": 2})
    assert path.read_bytes() == before
    assert os.listdir(tmp_path) == [path.name]  # no temporary left behind
    monkeypatch.undo()
    arrays, meta = load_checkpoint(path)
    assert meta == {"step": 1} and np.array_equal(arrays["positions"], state(0)["positions"])


def test_save_is_durable_and_atomic(tmp_path, monkeypatch):
    """The data is fsync'ed before the temporary is renamed onto the final name."""
    events = []
    real_fsync, real_replace = os.fsync, os.replace
    monkeypatch.setattr(checkpoint.os, "fsync", lambda fd: (events.append("fsync"), real_fsync(fd))[1])
    monkeypatch.setattr(
        checkpoint.os, "replace", lambda a, b: (events.append(("replace", os.fspath(a), os.fspath(b))), real_replace(a, b))[1]
    )
    path = tmp_path / "c.npz"
    save_checkpoint(path, state(), META)
    assert events[0] == "fsync" and events[1][0] == "replace" and events[1][2] == str(path)
    temporary = events[1][1]  # unique per writer, beside the file
    assert temporary.startswith(str(path) + ".") and temporary.endswith(".tmp")


def test_bad_inputs_are_refused(tmp_path):
    with pytest.raises(ValueError, match="not JSON-serialisable"):
        save_checkpoint(tmp_path / "c.npz", state(), {"step": np.int64(3)})
    with pytest.raises(ValueError, match="object arrays"):
        save_checkpoint(tmp_path / "c.npz", {"x": np.array([{}, 1], dtype=object)}, {})
    with pytest.raises(ValueError, match="reserved"):
        save_checkpoint(tmp_path / "c.npz", {"__meta__": np.zeros(1)}, {})
    assert not os.listdir(tmp_path)


def test_checkpoint_of_another_format_is_refused(tmp_path, monkeypatch):
    path = tmp_path / "c.npz"
    monkeypatch.setattr(checkpoint, "FORMAT_VERSION", checkpoint.FORMAT_VERSION - 1)
    save_checkpoint(path, state(), META)
    monkeypatch.undo()
    with pytest.raises(CheckpointError, match=f"has format {checkpoint.FORMAT_VERSION - 1}.*delete it"):
        load_checkpoint(path)


def test_default_checkpoint_path():
    assert default_checkpoint_path("RUN.nc") == "RUN.ckpt.npz"
    assert default_checkpoint_path("results/runs/a~1/run.nc") == "results/runs/a~1/run.ckpt.npz"
    assert default_checkpoint_path(Path("out/run.nc")) == Path("out/run.ckpt.npz")
    assert default_checkpoint_path("out/run.h5") == "out/run.h5.ckpt.npz"
