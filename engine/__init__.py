"""Compiled MPC core: an SRD / SRD+a fluid with embedded spheroidal squirmers."""

import os

import numba.core.config as _numba_config

__version__ = "0.1.0"


def _source_hash_and_numba_cache():
    """Point numba's on-disk cache at a folder named by the hash of the engine's sources.

    numba checks a cached kernel only against the file that defines it: a kernel that
    inlines functions from another module (collide inlines the wall ghosts, which inline
    the random numbers) would keep running its old code after that module changed. One
    cache folder per source hash makes every change of the engine's behaviour a fresh
    compile (an edit of comments, docstrings or messages only keeps the folder: numba
    recompiles the edited file's own kernels, the code of the others is unchanged).
    The folder lies under $NUMBA_CACHE_DIR if set, else under engine/__pycache__/.
    """
    from .provenance import ENGINE_DIR, source_hash  # needs only engine.__file__ here

    digest = source_hash()
    base = os.environ.get("NUMBA_CACHE_DIR") or str(ENGINE_DIR / "__pycache__" / "numba")
    _numba_config.CACHE_DIR = os.path.join(base, "engine-" + digest[:16])
    return digest


# The hash of the sources this process runs (taken at import, before any kernel compiles):
# run files and checkpoints carry it, so that a run is traced to its exact code.
SOURCE_HASH = _source_hash_and_numba_cache()
