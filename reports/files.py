"""Atomic file output: a report is written to a temporary file beside the target, then renamed.

A :class:`Cancellation` lets another thread stop a report: before the rename the file is not written
(the old one stays), after it the cancel comes too late and says so.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
import threading
from collections.abc import Iterator
from pathlib import Path

from armrank.core.errors import Cancelled, InputError
from armrank.reports.escape import visible


class Cancellation:
    """A request to stop writing, shared by the thread that writes and the one that cancels.

    The writer checks :meth:`check` between its stages and renames its file inside :meth:`commit`;
    :meth:`cancel` and the rename exclude each other, so a cancel that returns True means no file was
    written, and one that returns False means the file had landed already."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self.requested = False
        self.committed = False

    def cancel(self) -> bool:
        """Ask to stop; False when it is too late (the file is written)."""
        with self._lock:
            if self.committed:
                return False
            self.requested = True
            return True

    def check(self) -> None:
        """Raise :class:`~armrank.core.errors.Cancelled` when a stop was asked for."""
        if self.requested:
            raise Cancelled()

    @contextlib.contextmanager
    def commit(self) -> Iterator[None]:
        """The rename of a written file: refused (``Cancelled``) after a cancel, and no cancel during it."""
        with self._lock:
            if self.requested:
                raise Cancelled()
            yield
            self.committed = True


TMP_EXTRA = len(".") + len(".") + 8 + len(".tmp")
"""What :func:`write_atomic`'s temporary name (``.NAME.XXXXXXXX.tmp``, from ``mkstemp``) adds to an output's name."""


def _name_max(parent: Path) -> int:
    try:
        return os.pathconf(parent, "PC_NAME_MAX")
    except (OSError, ValueError):
        return 255


def check_writable(path: str | os.PathLike, field: str = "output") -> Path:
    """The parent directory of ``path``, refused (``InputError(field)``) when it is missing or not writable,
    ``path`` is a directory or a read-only file (one the user protected; root would write it anyway), its name cannot
    be encoded for the file system or is too long for the temporary file written beside it: called before a long
    run, so a typo fails at once under its own option."""
    path = Path(path)
    try:
        raw_name = os.fsencode(path.name)
        os.fsencode(path)
    except UnicodeError:
        raise InputError(field, f"{visible(path)!r} cannot be encoded as a file name here",
                         "a name in the file system's encoding") from None
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(field, f"directory {str(parent)!r} does not exist")
    if path.is_dir():
        raise InputError(field, f"{str(path)!r} is a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InputError(field, f"cannot write in {str(parent)!r}: permission denied")
    limit = _name_max(parent) - TMP_EXTRA
    if len(raw_name) > limit:
        raise InputError(field, f"the file name {path.name[:40]!r}... is {len(raw_name)} bytes long",
                         f"at most {limit} bytes: the temporary file written beside it adds {TMP_EXTRA}")
    try:
        st = os.stat(path)
    except OSError:
        return parent
    if stat.S_ISREG(st.st_mode) and (not os.access(path, os.W_OK) or not st.st_mode & 0o222):
        raise InputError(field, f"{str(path)!r} is read-only (mode {stat.S_IMODE(st.st_mode):o}); it is not replaced",
                         "a writable file or a new name (chmod u+w to replace it)")
    return parent


def current_umask() -> int:
    """The process's umask (read from /proc where it is shown, else set and restored at once)."""
    try:
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass  # no /proc (not Linux) or an unreadable line: fall back to setting and restoring it
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def output_mode(path: str | os.PathLike) -> int:
    """The permission bits a written file gets: those of the file it replaces (less set-uid, set-gid and sticky),
    else ``0o666`` less the umask (what ``open()`` would give; the temporary file beside it is created 0600)."""
    try:
        return stat.S_IMODE(os.stat(path).st_mode) & 0o777  # never set-uid, set-gid or sticky: a report is no program
    except OSError:
        return 0o666 & ~current_umask()


def _utf8(text: str) -> bytes:
    """``text`` in UTF-8; a byte of a file name that is not UTF-8 (a lone surrogate, say in a sweep's target path)
    is written as U+FFFD, never a ``UnicodeEncodeError`` after the work is done."""
    try:
        return text.encode("utf-8")
    except UnicodeEncodeError:
        return text.encode("utf-8", "surrogateescape").decode("utf-8", "replace").encode("utf-8", "replace")


def write_atomic(path: str | os.PathLike, data: str | bytes, cancel: Cancellation | None = None, *, field: str = "output",
                 replace: bool = True) -> Path:
    """Write ``data`` to ``path`` so that a reader sees the old file or the whole new one, never a part.  A write
    that fails (a full disk, a quota, an I/O error) is ``InputError(field)`` naming the file; the old file stays.
    After ``cancel`` is cancelled nothing is renamed (``Cancelled``, the temporary file removed).  ``replace=False``:
    an existing ``path`` is never replaced (``FileExistsError``; the file is linked into place, atomically)."""
    path = Path(path)
    parent = check_writable(path, field)
    raw = _utf8(data) if isinstance(data, str) else data
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=parent)
    except OSError as e:
        raise InputError(field, f"cannot write in {str(parent)!r}: {e.strerror}") from None
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(raw)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, output_mode(path))
        with cancel.commit() if cancel is not None else contextlib.nullcontext():
            if replace:
                os.replace(tmp, path)
            else:
                os.link(tmp, path)  # fails when path exists, even one made a moment ago
                os.unlink(tmp)
    except BaseException as e:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(e, FileExistsError) and not replace:
            raise
        if isinstance(e, OSError):
            kept = "; the old file is kept" if path.exists() else ""
            raise InputError(field, f"cannot write {str(path)!r}: {e.strerror or e}{kept}") from None
        raise
    return path
