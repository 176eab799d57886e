"""Provenance of a run: which engine, at which revision, from which source.

- ``engine_version()``: the package version (engine.__version__).
- ``git_revision()``: short hash of the HEAD of the repository holding the engine, with
  "-dirty" when engine/ has uncommitted (or untracked, not ignored) changes; "unknown" when
  there is no git or no repository. Never raises: provenance must not stop a run.
- ``source_hash()``: sha256 over what the engine's *.py and *.json files *do*. Snakemake
  reruns a rule only when the rule's own files or params change, not the modules it
  imports, so the pipeline puts this hash into the rules' params: a change of the engine's
  code invalidates old runs and checkpoints, while an edit elsewhere in the repository, or
  an edit of the engine that changes no behaviour (comments, docstrings, the wording of
  messages, warnings and logs, the schema's descriptions), does not.
"""

from __future__ import annotations

import ast
import hashlib
import json
import re
import subprocess
import sys
from pathlib import Path

import engine
from engine.atomic import atomic_path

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


_PROSE = re.compile(r"[A-Za-z]{2,}\W+[A-Za-z]{2,}")  # two words: a message, not a key or a name
_SCHEMA_PROSE = {"description", "title", "$comment", "examples"}


class _WithoutProse(ast.NodeTransformer):
    """Docstrings out, and every string of two or more words (messages, warnings, log
    lines; also inside f-strings) replaced by one placeholder. Identifiers, keys and option
    names ("srd+a", "body_C") have no space between words, so they still count."""

    def visit_Constant(self, node):
        if isinstance(node.value, str) and _PROSE.search(node.value):
            return ast.copy_location(ast.Constant("<prose>"), node)
        return node

    def _drop_docstring(self, node):
        body = node.body
        if body and isinstance(body[0], ast.Expr) and isinstance(getattr(body[0], "value", None), ast.Constant) \
                and isinstance(body[0].value.value, str):
            node.body = body[1:] or [ast.Pass()]
        return self.generic_visit(node)

    visit_Module = visit_FunctionDef = visit_AsyncFunctionDef = visit_ClassDef = _drop_docstring


def _without_schema_prose(value):
    if isinstance(value, dict):
        return {k: _without_schema_prose(v) for k, v in value.items() if k not in _SCHEMA_PROSE}
    if isinstance(value, list):
        return [_without_schema_prose(v) for v in value]
    return value


def behaviour_text(path: Path) -> bytes:
    """What of a source file can change a run: a Python file's syntax tree without comments,
    docstrings and prose; a JSON file's content without descriptions, canonically ordered.
    A file that does not parse counts byte for byte."""
    text = path.read_bytes()
    try:
        if path.suffix == ".json":
            return json.dumps(_without_schema_prose(json.loads(text)), sort_keys=True).encode()
        tree = _WithoutProse().visit(ast.parse(text))
        return ast.dump(tree, annotate_fields=True, include_attributes=False).encode()
    except (SyntaxError, ValueError, UnicodeDecodeError):
        return text


def source_hash() -> str:
    """sha256 over behaviour_text() of source_files(), in order.

    Content only (no names, no mtimes): each file contributes the sha256 of its behaviour
    text, so file boundaries are unambiguous; renaming a file without changing any content
    keeps the hash. The syntax tree is Python's own (`ast.dump`), so another Python minor
    version may give another hash for the same sources.
    """
    cache_path = ENGINE_DIR / "__pycache__" / "behaviour-hashes.json"
    # the cached digests hold only for this very algorithm and Python: both name the cache
    algorithm = hashlib.sha256(Path(__file__).read_bytes() + sys.version.encode()).hexdigest()
    try:
        stored = json.loads(cache_path.read_text())
        cache = stored["files"] if stored.get("algorithm") == algorithm else {}
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        cache = {}
    total = hashlib.sha256()
    fresh = {}
    for path in source_files():
        # parsing every file costs about half a second; a file's bytes name its result
        key = hashlib.sha256(path.read_bytes()).hexdigest()
        digest = cache.get(key) or hashlib.sha256(behaviour_text(path)).hexdigest()
        fresh[key] = digest
        total.update(bytes.fromhex(digest))
    if fresh != cache:
        try:
            cache_path.parent.mkdir(exist_ok=True)
            with atomic_path(cache_path) as tmp:
                Path(tmp).write_text(json.dumps({"algorithm": algorithm, "files": fresh}))
        except OSError:
            pass  # a read-only installation recomputes every time
    return total.hexdigest()
