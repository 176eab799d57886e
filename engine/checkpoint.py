"""Checkpoints: the full state of a run as an uncompressed .npz file, written atomically.

A checkpoint is a set of named numpy arrays (particle positions and velocities, body state,
accumulators, ...) plus a JSON-serialisable `meta` dict (step number, scene fingerprint, ...).
The file is written to a temporary beside `path` (engine.atomic), flushed, fsync'ed and moved onto `path` with os.replace, so a
crash mid-write leaves the previous checkpoint intact. Uncompressed because checkpoints are
large and written often: zip deflate of float noise costs time and saves little.

Keep checkpoints out of a Snakemake rule's declared outputs: Snakemake deletes those before a
job starts, which would destroy the checkpoint a restarted job needs.
"""

from __future__ import annotations

import json
import os
import zipfile
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from engine.atomic import atomic_path

__all__ = ["CheckpointError", "save_checkpoint", "load_checkpoint", "default_checkpoint_path"]

FORMAT_VERSION = 2  # 2: particles stored as (6 | 7, n) component rows (was (n, 6 | 7))
_META_KEY = "__meta__"  # reserved array name holding the JSON text of {"format": ..., "meta": ...}


class CheckpointError(ValueError):
    """A checkpoint that is missing, unreadable or not of this format; the message names the path."""


def default_checkpoint_path(out_path: str | os.PathLike) -> str | Path:
    """The checkpoint beside a run file: RUN.nc -> RUN.ckpt.npz (same type as given)."""
    stem, ext = os.path.splitext(os.fspath(out_path))
    checkpoint = (stem if ext == ".nc" else os.fspath(out_path)) + ".ckpt.npz"
    return Path(checkpoint) if isinstance(out_path, Path) else checkpoint


def save_checkpoint(path: str | os.PathLike, arrays: Mapping[str, np.ndarray], meta: Mapping[str, Any]) -> None:
    """Write `arrays` and `meta` to `path` atomically; the previous checkpoint survives a failure."""
    path = os.fspath(path)
    if _META_KEY in arrays:
        raise ValueError(f"array name {_META_KEY!r} is reserved for the checkpoint's metadata")
    checked = {}
    for name, value in arrays.items():
        array = np.asarray(value)
        if array.dtype.hasobject:
            raise ValueError(f"checkpoint array {name!r} has dtype {array.dtype}; object arrays cannot be stored")
        checked[name] = array
    try:
        meta_text = json.dumps({"format": FORMAT_VERSION, "meta": meta}, sort_keys=True, allow_nan=True)
    except TypeError as err:
        raise ValueError(f"checkpoint meta is not JSON-serialisable: {err}") from err
    checked[_META_KEY] = np.array(meta_text)

    with atomic_path(path) as tmp:
        with open(tmp, "wb") as f:
            np.savez(f, **checked)


def load_checkpoint(path: str | os.PathLike) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Read a checkpoint written by save_checkpoint: (arrays, meta).

    Arrays come back bit-exact (dtype, shape, memory order); meta comes back as JSON does
    (tuples as lists, dict keys as strings).
    """
    path = os.fspath(path)
    if not os.path.exists(path):
        raise CheckpointError(f"checkpoint {path} does not exist")
    try:
        loaded = np.load(path, allow_pickle=False)
        if not isinstance(loaded, np.lib.npyio.NpzFile):  # a bare .npy file
            raise ValueError("not an .npz archive")
        with loaded as npz:
            # reading every member checks its CRC, so a damaged file fails here, not later
            arrays = {name: npz[name] for name in npz.files}
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile) as err:
        raise CheckpointError(f"checkpoint {path} is unreadable (truncated or corrupt?): {err}") from err
    if _META_KEY not in arrays:
        raise CheckpointError(f"checkpoint {path} has no metadata: not written by save_checkpoint")
    try:
        header = json.loads(str(arrays.pop(_META_KEY)))
        version, meta = header["format"], header["meta"]
    except (ValueError, KeyError, TypeError) as err:
        raise CheckpointError(f"checkpoint {path} has unreadable metadata: {err}") from err
    if version != FORMAT_VERSION:
        raise CheckpointError(f"checkpoint {path} has format {version}; this engine reads format {FORMAT_VERSION} "
                              "(written by another engine version: delete it to start the run afresh)")
    return arrays, meta
