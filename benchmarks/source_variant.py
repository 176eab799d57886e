"""A variant of an engine module made from its source text, for the profiling scripts that
switch parts of a kernel off (`profile_body_cells.py`, `profile_wall_ghosts.py`,
`profile_flight.py`)."""

import importlib.util
import inspect
import sys
import tempfile
from pathlib import Path

# the variant lives outside the package and must not reuse the engine's kernel cache
PACKAGE_EDITS = [("from . import", "from engine import"), ("from .", "from engine."), ("cache=True", "cache=False")]


def variant_module(module, edits, script):
    """`module` with each (old, new) of `edits` replaced once in its source, as a new module;
    stops with a message naming `script` if the source no longer contains an `old`."""
    src = inspect.getsource(module)
    for old, new in edits:
        if old not in src:
            sys.exit(f"{script}: {module.__file__} no longer contains {old!r}; update the script")
        src = src.replace(old, new)
    for old, new in PACKAGE_EDITS:  # where the module has them
        src = src.replace(old, new)
    name = module.__name__.rsplit(".", 1)[-1] + "_variant"
    path = Path(tempfile.mkdtemp()) / f"{name}.py"
    path.write_text(src)
    spec = importlib.util.spec_from_file_location(name, path)
    variant = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(variant)
    return variant
