"""Files that appear only when complete: write to a temporary beside PATH, fsync, rename onto PATH."""

import os
import uuid
from contextlib import contextmanager


def _fsync_directory(directory: str) -> None:
    """Make the rename itself durable (POSIX); not possible on every platform."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextmanager
def atomic_path(path):
    """Yield a temporary path beside `path`; on success it replaces `path`, on failure it is removed.

    The caller writes the whole file to the yielded path; a crash midway leaves any previous
    `path` untouched and no temporary behind. The temporary's name is unique
    (PATH.<pid>-<random>.tmp), so that two writers of the same path never share one.
    """
    path = os.fspath(path)
    tmp = f"{path}.{os.getpid()}-{uuid.uuid4().hex[:8]}.tmp"
    try:
        yield tmp
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    _fsync_directory(os.path.dirname(os.path.abspath(path)))
