"""Provenance of a run: which engine, at which revision, from which source.

- ``engine_version()``: the package version (engine.__version__).
- ``git_revision()``: short hash of the HEAD of the repository holding the engine, with
  "-dirty" when engine/ has uncommitted (or untracked, not ignored) changes; "unknown" when
  there is no git or no repository. Never raises: provenance must not stop a run.
- ``source_hash()``: sha256 over the engine's *.py and *.json files. Snakemake reruns a rule
  only when the rule's own files or params change, not the modules it imports, so the
  pipeline puts this hash into the rules' params: a change of the engine's code then
  invalidates old runs, while an edit elsewhere in the repository does not.
"""

from __future__ import annotations

import hashlib
import subprocess
from pathlib import Path

import engine

__all__ = ["engine_version", "git_revision", "source_hash", "source_files", "ENGINE_DIR"]

ENGINE_DIR = Path(engine.__file__).resolve().parent


def engine_version() -> str:
    return engine.__version__


def _git(*args: str) -> str:
    result = subprocess.run(
        ["git", "-C", str(ENGINE_DIR), *args],
        capture_output=True,
        text=True,
        check=True,
        timeout=30,
    )
    return result.stdout.strip()


def git_revision() -> str:
    """Short HEAD hash, + "-dirty" if engine/ has uncommitted changes; "unknown" outside git."""
    try:
        revision = _git("rev-parse", "--short", "HEAD")
        # pathspec "." is relative to -C ENGINE_DIR: only the engine's own files count
        dirty = _git("status", "--porcelain", "--untracked-files=normal", "--", ".")
    except (OSError, subprocess.SubprocessError, UnicodeDecodeError):
        return "unknown"
    if not revision:
        return "unknown"
    return revision + ("-dirty" if dirty else "")


def source_files() -> list[Path]:
    """The engine's *.py and *.json sources, sorted by path relative to engine/."""
    files = [p for pattern in ("*.py", "*.json") for p in ENGINE_DIR.rglob(pattern) if "__pycache__" not in p.parts]
    return sorted(files, key=lambda p: p.relative_to(ENGINE_DIR).as_posix())


def source_hash() -> str:
    """sha256 hex over the contents of source_files(), in order.

    Content only (no names, no mtimes): each file contributes the sha256 of its bytes, so file
    boundaries are unambiguous; renaming a file without changing any content keeps the hash.
    """
    total = hashlib.sha256()
    for path in source_files():
        total.update(hashlib.sha256(path.read_bytes()).digest())
    return total.hexdigest()
