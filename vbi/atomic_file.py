"""One atomic writer: a file is replaced whole or not at all.

:func:`atomic_open` writes to a temporary file beside the target (``.<name>.<random>.tmp``, the
same file system), flushes and syncs it, renames it over the target (:func:`os.replace`,
atomic on POSIX and Windows) and syncs the folder, so a run killed at any point leaves the
previous file or the new one, never half of it; on an exception the temporary file is removed.
Used by the study tables (:mod:`studies.convergence`, :mod:`studies.sweep_store`) and the
result cache (:mod:`bridges.cache`).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

__all__ = ["atomic_open", "atomic_write_bytes"]


@contextlib.contextmanager
def atomic_open(path: str | Path, mode: str = "w", **kwargs: Any) -> Iterator[IO[Any]]:
    """A file object open for writing whose content replaces ``path`` atomically when the
    ``with`` block ends without an exception.

    Parameters
    ----------
    path : str or Path
        The target; its folder is created if missing.
    mode : {"w", "wb"}
        Text or binary.
    **kwargs
        Passed to :func:`open` (``newline``, ``encoding``).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, mode, **kwargs) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    with contextlib.suppress(OSError):  # the rename itself durable (POSIX; not on Windows)
        dfd = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (:func:`atomic_open`)."""
    with atomic_open(path, "wb") as fh:
        fh.write(data)
