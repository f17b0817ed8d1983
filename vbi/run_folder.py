"""Output folders that cannot mislead: a run is published whole or not at all.

A :class:`RunFolder` writes a run into a hidden temporary folder beside the final one
(``<parent>/.<name>.tmp-<pid>-<random>``, the same file system, so a rename is atomic) and
moves it into place only when every file is written and synced. An existing folder is swapped
out in one atomic step (Linux ``renameat2(RENAME_EXCHANGE)``) and then removed, so the final
name holds either the complete previous run or the complete new one, never a mixture, never a
half-written folder, whenever the process is killed. A folder that holds files is refused
unless ``overwrite=True``. The checks (the parent can be created and written, the folder is not
in the way) run when the folder is opened, before any computation.

Usage::

    with RunFolder(out, overwrite=args.overwrite) as folder:
        ...  # write files into folder.path
    # published at out on a clean exit; discarded (out untouched) on an exception
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import os
import re
import shutil
import tempfile
from pathlib import Path
from types import TracebackType


class OutputFolderError(ValueError):
    """The output folder cannot be used: not writable, in the way, or already holding files."""


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)  # signal 0: existence check only, nothing is sent
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _fsync(path: Path, directory: bool = False) -> None:
    flags = os.O_RDONLY | (getattr(os, "O_DIRECTORY", 0) if directory else 0)
    try:
        fd = os.open(path, flags)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass  # some file systems cannot sync directories
    finally:
        os.close(fd)


def _fsync_tree(root: Path) -> None:
    for dirpath, _, filenames in os.walk(root):
        for name in filenames:
            _fsync(Path(dirpath) / name)
        _fsync(Path(dirpath), directory=True)


_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _exchange(a: Path, b: Path) -> bool:
    """Atomically swap the entries ``a`` and ``b`` (Linux ``renameat2``); ``False`` if the
    system or the file system cannot."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    fn.restype = ctypes.c_int
    if fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.EOPNOTSUPP, errno.ENOTSUP):
        return False
    raise OSError(err, os.strerror(err), str(b))


class RunFolder:
    """Write a run into a temporary folder and publish it under ``final`` when complete.

    Parameters
    ----------
    final : path
        The output folder. Its parent folders are created.
    overwrite : bool
        Replace an existing folder that holds files (its whole contents: nothing of the old run
        stays beside the new one). Without it such a folder is refused.

    Attributes
    ----------
    final : Path
        Where the run is published (symbolic links resolved).
    path : Path
        The temporary folder to write into (after :meth:`open`).

    Raises
    ------
    OutputFolderError
        From :meth:`open`: ``final`` is a file, holds files without ``overwrite``, or its
        parent cannot be created or written.
    """

    def __init__(self, final: str | Path, *, overwrite: bool = False) -> None:
        self.given = Path(final)
        self.final = Path(os.path.realpath(final))
        self.overwrite = overwrite
        self._tmp: Path | None = None

    @property
    def path(self) -> Path:
        if self._tmp is None:
            raise RuntimeError("RunFolder.path before open()")
        return self._tmp

    def _check_final(self) -> None:
        final = self.final
        if final.exists() and not final.is_dir():
            raise OutputFolderError(
                f"output folder {str(self.given)!r} is an existing file, not a folder: choose "
                "another --out"
            )
        if final.is_dir() and not self.overwrite and any(final.iterdir()):
            raise OutputFolderError(
                f"output folder {str(self.given)!r} already holds files (an earlier run?): pass "
                "--overwrite to replace its contents, or choose another --out"
            )

    def _remove_stale(self) -> None:
        """Remove temporaries of this folder left by runs that were killed (their process is
        gone)."""
        pattern = re.compile(rf"^\.{re.escape(self.final.name)}\.(?:tmp|old)-(\d+)-")
        for entry in self.final.parent.iterdir():
            m = pattern.match(entry.name)
            if m and entry.is_dir() and not _pid_alive(int(m.group(1))):
                shutil.rmtree(entry, ignore_errors=True)

    def open(self) -> Path:
        """Check the output folder and create the temporary one; returns :attr:`path`."""
        self._check_final()
        parent = self.final.parent
        try:
            parent.mkdir(parents=True, exist_ok=True)
            self._remove_stale()
            self._tmp = Path(
                tempfile.mkdtemp(prefix=f".{self.final.name}.tmp-{os.getpid()}-", dir=parent)
            )
            os.chmod(self._tmp, 0o777 & ~_umask())  # mkdtemp makes it private (0700)
            probe = self._tmp / ".write_test"
            probe.write_bytes(b"ok")
            probe.unlink()
        except OSError as exc:
            self.discard()
            raise OutputFolderError(
                f"output folder {str(self.given)!r} cannot be written: {exc.strerror or exc} "
                f"({exc.filename or parent})"
            ) from None
        return self._tmp

    def commit(self) -> Path:
        """Publish the temporary folder under ``final`` (atomically) and return it."""
        tmp = self.path
        self._check_final()  # nothing appeared in the way meanwhile
        _fsync_tree(tmp)
        final = self.final
        if final.exists():
            if _exchange(tmp, final):
                shutil.rmtree(tmp, ignore_errors=True)  # now the previous run's files
            else:  # no atomic swap here: move the old folder aside first (a short window)
                old = Path(
                    tempfile.mkdtemp(prefix=f".{final.name}.old-{os.getpid()}-", dir=final.parent)
                )
                os.replace(final, old)
                os.rename(tmp, final)
                shutil.rmtree(old, ignore_errors=True)
        else:
            os.rename(tmp, final)
        _fsync(final.parent, directory=True)
        self._tmp = None
        return final

    def discard(self) -> None:
        """Remove the temporary folder; ``final`` is left as it was."""
        if self._tmp is not None:
            shutil.rmtree(self._tmp, ignore_errors=True)
            self._tmp = None

    def __enter__(self) -> RunFolder:
        self.open()
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if exc_type is None:
            self.commit()
        else:
            with contextlib.suppress(Exception):
                self.discard()
