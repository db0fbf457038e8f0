"""Every cache armrank keeps, and the rules they follow.

Four kinds, each with one discipline:

- **The disk cache** (:class:`DiskCache`; today the typeset equations of reports/mathsvg.py).  Where:
  ``$ARMRANK_CACHE_DIR`` (set and empty: no disk cache), else ``$XDG_CACHE_HOME/armrank`` (an absolute
  path), else ``~/.cache/armrank`` (:func:`cache_root`).  Directories: made ``0700``; a directory of the
  cache (the root, the area, the two-character fan-out) is used only when it is a real directory (not a
  symlink) owned by this user and writable by nobody else, and the root's parent not world-writable
  without the sticky bit; anything else turns the disk cache off for that call (a miss, nothing written).
  A directory that others can write gives nothing anyway: only this user's (or root's) files are read.
  Writes: the bytes go to a fresh temporary file made by :func:`tempfile.mkstemp` in the entry's own
  directory (``O_EXCL``, mode ``0600``: never an existing name, never through a planted symlink), then
  :func:`os.replace` puts it in place (atomic; it replaces a planted symlink or FIFO, never what one points
  at).  No fsync: a torn entry after a power cut is caught by the entry format's own check.  Reads: opened
  with ``O_RDONLY | O_NOFOLLOW | O_NONBLOCK``; used only when ``fstat`` says a regular file owned by this
  user or root of at most the area's size cap.  A symlink, FIFO, device, directory or oversized file is a
  miss, never followed, never read, and left for the next write to replace.  Every ``OSError`` (read-only or
  full disk, permissions) is a miss or a skipped write: the cache never fails a run.  What an entry holds,
  and whether it is intact, is the caller's format (mathsvg: a checksum and an SVG allow-list).
- **In-memory caches of state** (:class:`LRU`; the model cache of core/arms/engine.py, the LEL parts of
  core/nonlinear/exact_linearization.py): bounded, least recently used evicted, thread-safe, registered.
- **Memos of pure functions** (:func:`memo`, a registered :func:`functools.lru_cache`): same arguments, same
  value, so a memo can only be stale if the code changes; registered so tests and benchmarks can start cold.
- **Per-object values** (:func:`attached`, :func:`functools.cached_property`; a model's compiled
  ``kernels``, its mpmath kernels): kept in the object's ``__dict__``, they live and die with the object
  and are shared by its ``with_params`` copies; not registered, as there is nothing global to clear.

:func:`clear_caches` empties every registered in-memory cache and memo (not the disk cache).
"""

from __future__ import annotations

import contextlib
import functools
import os
import re
import stat
import sys
import tempfile
import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Generic, TypeVar

__all__ = ["LRU", "DiskCache", "attached", "cache_root", "clear_caches", "memo", "private_dir", "read_file", "register",
           "registered", "write_file"]

K = TypeVar("K", bound=Hashable)
V = TypeVar("V")
T = TypeVar("T")

# --- the registry ----------------------------------------------------------------------------------------------------

_REGISTRY: dict[str, Callable[[], None]] = {}
_UNREGISTERED_MEMOS = ("armrank.core.linear.distance._remembered",)
"""Pure-function ``lru_cache`` memos in modules this one's owners do not edit yet (core/linear is another slice of
issue 23): :func:`clear_caches` clears them when their module is loaded; they move to :func:`memo` with that slice."""


def register(name: str, clear: Callable[[], None]) -> None:
    """Let :func:`clear_caches` empty the cache ``name`` by calling ``clear`` (a later registration replaces)."""
    _REGISTRY[name] = clear


def registered() -> tuple[str, ...]:
    """The names of the in-memory caches and memos :func:`clear_caches` empties, sorted."""
    return tuple(sorted({*_REGISTRY, *_UNREGISTERED_MEMOS}))


def clear_caches() -> None:
    """Empty every registered in-memory cache and memo (the disk cache is kept)."""
    for clear in list(_REGISTRY.values()):
        clear()
    for dotted in _UNREGISTERED_MEMOS:
        module, _, name = dotted.rpartition(".")
        fn = getattr(sys.modules.get(module), name, None)  # never imported from here: core.cache stays at the bottom
        if fn is not None:
            fn.cache_clear()


def memo(maxsize: int) -> Callable[[Callable[..., T]], functools._lru_cache_wrapper[T]]:
    """:func:`functools.lru_cache` for a pure function, registered under its module and name."""
    def wrap(fn: Callable[..., T]) -> functools._lru_cache_wrapper[T]:
        cached = functools.lru_cache(maxsize=maxsize)(fn)
        register(f"{fn.__module__}.{fn.__qualname__}", cached.cache_clear)
        return cached
    return wrap


def attached(obj: object, key: str, make: Callable[[], T]) -> T:
    """The value kept in ``obj.__dict__[key]``, made by ``make()`` on first use (it lives as long as ``obj``)."""
    held = obj.__dict__
    value = held.get(key)
    if value is None:
        value = held[key] = make()
    return value


# --- in memory -------------------------------------------------------------------------------------------------------

class LRU(Generic[K, V]):
    """A bounded, thread-safe map that evicts the least recently used entry, registered under ``name``.

    It hands out what it holds: a cache of mutable state copies on the way out (the model cache hands
    out ``with_params`` copies, core/arms/engine.py)."""

    def __init__(self, name: str, maxsize: int) -> None:
        if maxsize < 1:
            raise ValueError(f"maxsize must be at least 1, not {maxsize}")
        self.name, self.maxsize = name, maxsize
        self._items: OrderedDict[K, V] = OrderedDict()
        self._lock = threading.Lock()
        register(name, self.clear)

    def get(self, key: K) -> V | None:
        """The value under ``key`` (now the most recently used), or None."""
        with self._lock:
            value = self._items.get(key)
            if value is not None:
                self._items.move_to_end(key)
            return value

    def put(self, key: K, value: V) -> None:
        """Keep ``value`` under ``key``, evicting the least recently used entry when full."""
        with self._lock:
            self._items[key] = value
            self._items.move_to_end(key)
            while len(self._items) > self.maxsize:
                self._items.popitem(last=False)

    def clear(self) -> None:
        """Forget every entry."""
        with self._lock:
            self._items.clear()

    def __len__(self) -> int:
        return len(self._items)

    def __contains__(self, key: object) -> bool:
        return key in self._items


# --- on disk ---------------------------------------------------------------------------------------------------------

_NAME = re.compile(r"[a-z0-9][a-z0-9_-]*")
_KEY = re.compile(r"[0-9a-f]{8,128}")
_SUPPORTED = all(hasattr(os, n) for n in ("O_NOFOLLOW", "O_NONBLOCK", "geteuid"))  # POSIX; elsewhere no disk cache
_READ_FLAGS = os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0) \
    | getattr(os, "O_CLOEXEC", 0)


def cache_root() -> str | None:
    """The disk cache's root: ``$ARMRANK_CACHE_DIR`` (empty: None, no disk cache), else
    ``$XDG_CACHE_HOME/armrank`` when that is absolute, else ``~/.cache/armrank`` (None without a home)."""
    d = os.environ.get("ARMRANK_CACHE_DIR")
    if d is None:
        base = os.environ.get("XDG_CACHE_HOME") or ""
        if not os.path.isabs(base):  # the XDG rule: a relative path is ignored
            base = os.path.join(os.path.expanduser("~"), ".cache")
        d = os.path.join(base, "armrank") if os.path.isabs(base) else ""
    return d if d and "\0" not in d else None


def _private_dir(path: str, create: bool) -> bool:
    """Whether ``path`` is (when ``create``, made ``0700`` if missing) a real directory of this user that
    nobody else can write."""
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        if not create:
            return False
        try:
            os.mkdir(path, 0o700)
            st = os.lstat(path)
        except OSError:  # made by another process meanwhile: check it again
            try:
                st = os.lstat(path)
            except OSError:
                return False
    except OSError:
        return False
    return stat.S_ISDIR(st.st_mode) and st.st_uid == os.geteuid() and not st.st_mode & 0o022


def _safe_parent(root: str, create: bool) -> bool:
    """Whether the root's parent exists (made like ``mkdir -p`` when ``create``) and is not world-writable
    without the sticky bit (``/tmp`` is fine: nobody else can rename the root out of it)."""
    parent = os.path.dirname(os.path.abspath(root))
    try:
        if create:
            os.makedirs(parent, exist_ok=True)
        st = os.stat(parent)
    except OSError:
        return False
    return stat.S_ISDIR(st.st_mode) and not (st.st_mode & stat.S_IWOTH and not st.st_mode & stat.S_ISVTX)


def private_dir(*parts: str, create: bool = False) -> str | None:
    """The directory ``root/parts...`` of the disk cache when it and every cache directory above it are
    private (module docstring), made ``0700`` when ``create``; None when there is no usable disk cache."""
    root = cache_root()
    if root is None or not _SUPPORTED or not _safe_parent(root, create):
        return None
    dirs = [root]
    for p in parts:
        dirs.append(os.path.join(dirs[-1], p))
    return dirs[-1] if all(_private_dir(d, create) for d in dirs) else None


def read_file(path: str, max_bytes: int) -> bytes | None:
    """The bytes of ``path`` when it is a regular file owned by this user or root of at most ``max_bytes``;
    None otherwise (missing, a symlink, FIFO, device or directory, too large, unreadable: never followed,
    never blocks)."""
    try:
        if not stat.S_ISREG(os.lstat(path).st_mode):  # do not even open a device or FIFO
            return None
        fd = os.open(path, _READ_FLAGS)
    except (OSError, ValueError):
        return None
    try:
        st = os.fstat(fd)  # what was opened, whatever the name points at now
        if not stat.S_ISREG(st.st_mode) or st.st_uid not in (os.geteuid(), 0) or st.st_size > max_bytes:
            return None
        chunks, size = [], 0
        while size <= max_bytes:
            chunk = os.read(fd, max_bytes + 1 - size)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        return b"".join(chunks) if size <= max_bytes else None  # grew while read: not an entry
    except OSError:
        return None
    finally:
        os.close(fd)


def write_file(directory: str, name: str, data: bytes) -> bool:
    """Put ``data`` at ``directory/name`` through a fresh ``mkstemp`` file (``O_EXCL``, ``0600``) in the same
    directory and :func:`os.replace`; False (and no temporary file left) on any ``OSError``."""
    try:
        fd, tmp = tempfile.mkstemp(dir=directory, prefix=".", suffix=".tmp")
    except OSError:
        return False
    done = False
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, os.path.join(directory, name))
        done = True
    except OSError:
        pass
    finally:
        if not done:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
    return done


class DiskCache:
    """One area of the disk cache, ``root/name/``: entries ``<key[:2]>/<key><suffix>`` under hexadecimal keys,
    at most ``max_bytes`` each, read and written by the disciplines of the module docstring."""

    def __init__(self, name: str, max_bytes: int, suffix: str = "") -> None:
        if not _NAME.fullmatch(name) or (suffix and not _NAME.fullmatch(suffix.lstrip("."))):
            raise ValueError(f"not a cache area name: {name!r} {suffix!r}")
        self.name, self.max_bytes, self.suffix = name, max_bytes, suffix

    def _check(self, key: str) -> None:
        if not _KEY.fullmatch(key):
            raise ValueError(f"a cache key is 8 to 128 lowercase hexadecimal digits, not {key!r}")

    def path(self, key: str) -> str | None:
        """Where the entry of ``key`` lives (whether or not it exists), None without a disk cache."""
        self._check(key)
        root = cache_root()
        return os.path.join(root, self.name, key[:2], key + self.suffix) if root else None

    def get(self, key: str) -> bytes | None:
        """The entry of ``key``, or None (a miss: absent, unsafe, too large, or no usable disk cache)."""
        self._check(key)
        d = private_dir(self.name, key[:2])
        return read_file(os.path.join(d, key + self.suffix), self.max_bytes) if d else None

    def put(self, key: str, data: bytes) -> bool:
        """Store the entry of ``key``; False when it was not stored (too large, no usable cache, disk error)."""
        self._check(key)
        if len(data) > self.max_bytes:
            return False
        d = private_dir(self.name, key[:2], create=True)
        return write_file(d, key + self.suffix, data) if d else False
