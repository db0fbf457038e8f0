"""armrank.core.cache: the disk cache's write and read disciplines under attack, its directory rule, and the
in-memory caches (the model cache, the registry behind clear_caches)."""

from __future__ import annotations

import errno
import itertools
import os
import stat
import tempfile
import threading

import pytest

from armrank.core import cache
from armrank.core.arms import engine

LATEX = r"W_{11} = \begin{bmatrix} a & b \\ c & d \end{bmatrix}"
OTHER = '<svg xmlns="http://www.w3.org/2000/svg" width="1" height="1"><rect x="0" y="0" width="1" height="1" fill="red" /></svg>'
POSIX = pytest.mark.skipif(not hasattr(os, "O_NOFOLLOW") or not hasattr(os, "geteuid"), reason="POSIX only")
pytestmark = POSIX


@pytest.fixture
def mathsvg(monkeypatch):
    from armrank.reports import mathsvg

    mathsvg.latex_svg.cache_clear()
    yield mathsvg
    mathsvg.latex_svg.cache_clear()


def _fresh(mathsvg, monkeypatch) -> str:
    """The drawing typeset with no disk cache."""
    monkeypatch.setenv("ARMRANK_CACHE_DIR", "")
    mathsvg.latex_svg.cache_clear()
    svg = mathsvg.latex_svg(LATEX)
    mathsvg.latex_svg.cache_clear()
    return svg


def _use(monkeypatch, mathsvg, root) -> None:
    monkeypatch.setenv("ARMRANK_CACHE_DIR", str(root))
    mathsvg.latex_svg.cache_clear()


def _entry(mathsvg, monkeypatch, root):
    """``(fresh drawing, entry path)`` after one run that stored the entry under ``root``."""
    fresh = _fresh(mathsvg, monkeypatch)
    _use(monkeypatch, mathsvg, root)
    assert mathsvg.latex_svg(LATEX) == fresh
    (entry,) = root.rglob("*.svg")
    mathsvg.latex_svg.cache_clear()
    return fresh, entry


def _victim(tmp_path, name="victim.txt"):
    v = tmp_path / name
    v.write_bytes(b"precious, not armrank's")
    v.chmod(0o644)
    return v


def _untouched(v) -> None:
    assert v.read_bytes() == b"precious, not armrank's" and stat.S_IMODE(v.stat().st_mode) == 0o644


def _foreign_uid() -> int:
    if os.geteuid() != 0:
        pytest.skip("needs root to make a file or directory another user owns")
    return 65534  # nobody


# --- the location rule ---------------------------------------------------------------------------------------------

def test_location_rule(monkeypatch, tmp_path):
    from armrank.reports import mathsvg

    monkeypatch.setenv("ARMRANK_CACHE_DIR", "")
    assert cache.cache_root() is None and mathsvg.cache_dir() is None
    monkeypatch.setenv("ARMRANK_CACHE_DIR", str(tmp_path))
    assert cache.cache_root() == str(tmp_path) and mathsvg.cache_dir() == str(tmp_path / "math")
    monkeypatch.delenv("ARMRANK_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache.cache_root() == str(tmp_path / "xdg" / "armrank")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/dir")  # the XDG rule: ignored
    assert cache.cache_root() == str(tmp_path / "home" / ".cache" / "armrank")
    with pytest.raises(ValueError):
        mathsvg.DISK.get("../../etc/passwd")


def test_directories_are_private_and_entries_0600(mathsvg, monkeypatch, tmp_path):
    root = tmp_path / "cache"
    fresh, entry = _entry(mathsvg, monkeypatch, root)
    for d in (root, root / "math", entry.parent):
        assert stat.S_IMODE(d.lstat().st_mode) == 0o700, d
    assert stat.S_IMODE(entry.stat().st_mode) == 0o600 and entry.read_text() == mathsvg.entry_text(fresh)
    assert [p.name for p in entry.parent.iterdir()] == [entry.name]  # no temporary file left


# --- the write discipline: planted symlinks --------------------------------------------------------------------------

def test_symlinks_at_every_temp_name_and_at_the_entry_leave_their_targets_untouched(mathsvg, monkeypatch, tmp_path):
    root = tmp_path / "cache"
    fresh, entry = _entry(mathsvg, monkeypatch, root)
    entry.unlink()
    victims = []
    # the old predictable temporary name, then every name mkstemp will try (its candidate names made known)
    names = [f"{entry}.{os.getpid()}.tmp"] + [str(entry.parent / f".t{k:04d}.tmp") for k in range(50)]
    for k, name in enumerate(names):
        v = _victim(tmp_path, f"victim{k}.txt")
        os.symlink(v, name)
        victims.append(v)
    monkeypatch.setattr(tempfile, "_get_candidate_names", lambda: (f"t{k:04d}" for k in itertools.count()))
    # the entry itself a symlink to a valid entry of another drawing: not followed on read, replaced (not its target) on write
    planted = tmp_path / "planted.svg"
    planted.write_text(mathsvg.entry_text(OTHER))
    os.symlink(planted, entry)
    assert mathsvg.latex_svg(LATEX) == fresh
    for v in victims:
        _untouched(v)
    assert planted.read_text() == mathsvg.entry_text(OTHER)
    assert not entry.is_symlink() and entry.read_text() == mathsvg.entry_text(fresh)
    assert all(os.path.islink(n) for n in names)  # left alone, not written through


def test_write_file_never_writes_through_a_planted_symlink(tmp_path, monkeypatch):
    d = tmp_path / "d"
    d.mkdir(mode=0o700)
    v = _victim(tmp_path)
    for k in range(20):
        os.symlink(v, d / f".n{k}.tmp")
    seq = iter([f"n{k}" for k in range(20)] + ["free"])
    monkeypatch.setattr(tempfile, "_get_candidate_names", lambda: seq)
    assert cache.write_file(str(d), "entry", b"data")
    _untouched(v)
    assert (d / "entry").read_bytes() == b"data" and not (d / ".free.tmp").exists()


# --- the read discipline: a FIFO, oversized, foreign and corrupted entries -----------------------------------------------

def _with_deadline(fn, seconds=10.0):
    out: list = []
    t = threading.Thread(target=lambda: out.append(fn()), daemon=True)
    t.start()
    t.join(seconds)
    assert not t.is_alive(), f"still blocked after {seconds} s"
    return out[0]


def test_a_fifo_planted_as_an_entry_does_not_hang_a_report(mathsvg, monkeypatch, tmp_path):
    root = tmp_path / "cache"
    fresh, entry = _entry(mathsvg, monkeypatch, root)
    entry.unlink()
    os.mkfifo(entry)
    assert cache.read_file(str(entry), 1 << 20) is None
    html = _with_deadline(lambda: mathsvg.math_html(LATEX))
    assert fresh in html
    assert stat.S_ISREG(entry.lstat().st_mode) and entry.read_text() == mathsvg.entry_text(fresh)  # replaced by the write


def test_read_file_refuses_what_is_not_a_regular_file(tmp_path):
    target = tmp_path / "t"
    target.write_bytes(b"x")
    os.symlink(target, tmp_path / "link")
    (tmp_path / "dir").mkdir()
    assert cache.read_file(str(target), 10) == b"x"
    assert cache.read_file(str(tmp_path / "link"), 10) is None
    assert cache.read_file(str(tmp_path / "dir"), 10) is None
    assert cache.read_file(str(tmp_path / "missing"), 10) is None
    assert cache.read_file(str(target), 0) is None  # over the cap
    assert _with_deadline(lambda: cache.read_file("/dev/zero", 10)) is None


def test_an_oversized_or_corrupted_entry_is_typeset_again(mathsvg, monkeypatch, tmp_path):
    root = tmp_path / "cache"
    fresh, entry = _entry(mathsvg, monkeypatch, root)
    good = entry.read_bytes()
    with open(entry, "wb") as f:  # sparse: takes no disk
        f.truncate(mathsvg.ENTRY_MAX_BYTES + 1)
    assert mathsvg.latex_svg(LATEX) == fresh and entry.read_bytes() == good
    for bad in (b"garbage", good[:-10], good.replace(b"<svg", b"<svx", 1)):
        entry.write_bytes(bad)
        mathsvg.latex_svg.cache_clear()
        assert mathsvg.latex_svg(LATEX) == fresh and entry.read_bytes() == good


def test_an_entry_another_user_owns_is_not_read(mathsvg, monkeypatch, tmp_path):
    uid = _foreign_uid()
    root = tmp_path / "cache"
    fresh, entry = _entry(mathsvg, monkeypatch, root)
    entry.write_text(mathsvg.entry_text(OTHER))  # a valid entry, but not ours
    os.chown(entry, uid, uid)
    assert mathsvg.latex_svg(LATEX) == fresh
    assert entry.stat().st_uid == os.geteuid() and entry.read_text() == mathsvg.entry_text(fresh)


# --- the directory rule --------------------------------------------------------------------------------------------------

def _refused(mathsvg, monkeypatch, root, fresh, watch) -> None:
    """``root`` is not used: the drawing is right and nothing is written under ``watch``."""
    before = sorted(p.relative_to(watch) for p in watch.rglob("*"))
    _use(monkeypatch, mathsvg, root)
    assert mathsvg.latex_svg(LATEX) == fresh
    assert sorted(p.relative_to(watch) for p in watch.rglob("*")) == before


def test_a_symlinked_or_shared_cache_dir_is_not_used(mathsvg, monkeypatch, tmp_path):
    fresh = _fresh(mathsvg, monkeypatch)
    real = tmp_path / "real"
    real.mkdir(mode=0o700)
    os.symlink(real, tmp_path / "link")
    _refused(mathsvg, monkeypatch, tmp_path / "link", fresh, real)  # the root a symlink
    for mode in (0o770, 0o777, 0o1777):  # writable by the group or by everyone (sticky or not)
        shared = tmp_path / f"shared{mode:o}"
        shared.mkdir()
        shared.chmod(mode)
        _refused(mathsvg, monkeypatch, shared, fresh, shared)
    good = tmp_path / "good"
    good.mkdir(mode=0o700)
    os.symlink(real, good / "math")  # an area planted as a symlink
    _refused(mathsvg, monkeypatch, good, fresh, real)
    open_parent = tmp_path / "open"
    open_parent.mkdir()
    open_parent.chmod(0o777)  # the root's parent world-writable without the sticky bit: the root could be swapped
    _refused(mathsvg, monkeypatch, open_parent / "cache", fresh, open_parent)
    sticky = tmp_path / "sticky"
    sticky.mkdir()
    sticky.chmod(0o1777)  # like /tmp: fine
    _use(monkeypatch, mathsvg, sticky / "cache")
    assert mathsvg.latex_svg(LATEX) == fresh and len(list((sticky / "cache").rglob("*.svg"))) == 1


def test_a_cache_dir_another_user_owns_is_not_used(mathsvg, monkeypatch, tmp_path):
    uid = _foreign_uid()
    fresh = _fresh(mathsvg, monkeypatch)
    theirs = tmp_path / "theirs"
    theirs.mkdir(mode=0o700)
    os.chown(theirs, uid, uid)
    _refused(mathsvg, monkeypatch, theirs, fresh, theirs)
    os.symlink(theirs, tmp_path / "link")
    _refused(mathsvg, monkeypatch, tmp_path / "link", fresh, theirs)
    mine = tmp_path / "mine"
    (mine / "math").mkdir(parents=True, mode=0o700)
    mine.chmod(0o700)
    os.chown(mine / "math", uid, uid)  # an area directory of another user inside ours
    _refused(mathsvg, monkeypatch, mine, fresh, mine)


# --- a read-only or full disk --------------------------------------------------------------------------------------------

def test_a_read_only_cache_dir_still_serves_and_never_fails(mathsvg, monkeypatch, tmp_path):
    root = tmp_path / "cache"
    fresh, entry = _entry(mathsvg, monkeypatch, root)
    entry.write_text(mathsvg.entry_text(OTHER))
    dirs = [root, root / "math", entry.parent]
    for d in reversed(dirs):
        d.chmod(0o500)
    try:
        assert mathsvg.latex_svg(LATEX) == OTHER  # read back: a read-only cache is still a cache
        def erofs(*a, **k):  # root writes through 0500: the file system says read-only instead
            raise OSError(errno.EROFS, "Read-only file system")
        monkeypatch.setattr(tempfile, "mkstemp", erofs)
        mathsvg.latex_svg.cache_clear()
        assert mathsvg.latex_svg("x^{2}") == mathsvg.latex_svg.__wrapped__("x^{2}")  # typeset, not stored, no error
        assert len(list(root.rglob("*.svg"))) == 1
    finally:
        for d in dirs:
            d.chmod(0o700)


def test_a_full_disk_leaves_no_temporary_file(mathsvg, monkeypatch, tmp_path):
    root = tmp_path / "cache"
    fresh, entry = _entry(mathsvg, monkeypatch, root)
    entry.unlink()
    real_fdopen = os.fdopen

    class Full:
        def __init__(self, fd, *a, **k):
            self.f = real_fdopen(fd, *a, **k)

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.f.close()

        def write(self, data):
            raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fdopen", Full)
    assert mathsvg.latex_svg(LATEX) == fresh
    assert list(entry.parent.iterdir()) == []


# --- in memory: the model cache and the registry -------------------------------------------------------------------------

def _specs(k):
    from armrank.core.arms.arm_specs import planar_chain_spec

    return [planar_chain_spec(n) for n in range(1, k + 1)]


def test_the_model_cache_is_bounded_and_evicts_the_least_recently_used():
    engine.clear_cache()
    specs = _specs(engine.CACHE_MAX + 3)
    for s in specs[: engine.CACHE_MAX]:
        engine.model_for_spec(s, "numeric")
    assert engine.cached(specs[0], "numeric") is not None  # used again: now the most recent
    for s in specs[engine.CACHE_MAX:]:
        engine.model_for_spec(s, "numeric")
    assert len(engine._MODELS) == engine.CACHE_MAX
    assert engine.cached(specs[0], "numeric") is not None
    assert [engine.cached(s, "numeric") is None for s in specs[1:4]] == [True, True, True]
    assert all(engine.cached(s, "numeric") is not None for s in specs[4:])


def test_the_model_cache_hands_out_copies_and_clears():
    from armrank.core.arms.spec import apply_sets

    engine.clear_cache()
    (spec,) = _specs(1)
    first = engine.model_for_spec(spec, "numeric")
    again = engine.model_for_spec(spec, "numeric")
    heavy = engine.model_for_spec(apply_sets(spec, {"m1": "7.5"}), "numeric")
    base = engine._MODELS.get(engine.geometry_key(spec, "numeric"))
    assert len({id(first), id(again), id(heavy), id(base)}) == 4  # nobody holds the cached instance
    first.engine_reason = "changed by a caller"
    assert engine.model_for_spec(spec, "numeric").engine_reason != "changed by a caller"
    m1 = first.param_values()["m1"]
    assert m1 != 7.5 and heavy.param_values()["m1"] == 7.5 and engine.model_for_spec(spec, "numeric").param_values()["m1"] == m1
    engine.clear_cache()
    assert engine.cached(spec, "numeric") is None
    engine.model_for_spec(spec, "numeric")
    cache.clear_caches()
    assert engine.cached(spec, "numeric") is None and len(engine._MODELS) == 0


def test_clear_caches_empties_every_registered_cache_and_memo():
    from armrank.core.arms import lagrange
    from armrank.core.linear import distance
    from armrank.core.nonlinear import exact_linearization
    from armrank.reports import mathsvg, precision

    names = cache.registered()
    for name in ("armrank.core.arms.engine.models", "armrank.core.nonlinear.exact_linearization.parts", "armrank.core.arms.lagrange._planar",
                 "armrank.core.arms.lagrange._dh", "armrank.core.linear.distance._remembered",
                 "armrank.reports.mathsvg.latex_svg", "armrank.reports.precision.rule_for"):
        assert name in names, name
    mathsvg.latex_svg.__wrapped__  # noqa: B018 - a memo keeps lru_cache's interface
    precision.rule_for("techniques.linear.A0.#.#")
    distance.distance([[0.0]], [[1.0]])
    exact_linearization._PARTS.put(("k",), {})
    assert precision.rule_for.cache_info().currsize and distance._remembered.cache_info().currsize
    cache.clear_caches()
    assert precision.rule_for.cache_info().currsize == 0 and distance._remembered.cache_info().currsize == 0
    assert len(exact_linearization._PARTS) == 0 and lagrange._planar.cache_info().currsize == 0


def test_lru():
    lru: cache.LRU[str, int] = cache.LRU("tests.lru", 2)
    lru.put("a", 1)
    lru.put("b", 2)
    assert lru.get("a") == 1  # b is now the least recent
    lru.put("c", 3)
    assert "b" not in lru and lru.get("a") == 1 and lru.get("c") == 3 and len(lru) == 2
    cache.clear_caches()
    assert len(lru) == 0
    with pytest.raises(ValueError):
        cache.LRU("tests.empty", 0)
