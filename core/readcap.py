"""Bounded reads of the files a user hands to armrank (spec, URDF, report and sweep JSON).

A path may name anything (``/dev/zero``, a 10 GB log, a FIFO): each kind of file is read with a size cap, so
a wrong argument ends at once with a message naming the field instead of filling the memory; a FIFO or a socket,
which would block for ever, is refused without waiting.
"""

from __future__ import annotations

from armrank.core.errors import InputError

MiB = 1 << 20
SPEC_MAX_BYTES = 1 * MiB
"""TOML spec files (30 links take a few kB)."""
URDF_MAX_BYTES = 16 * MiB
"""URDF files (meshes are not read, only the XML)."""
JSON_MAX_BYTES = 64 * MiB
"""Reports and sweep grids given to ``diff`` and ``report GRID.json``."""
JSON_MAX_MEMORY = 320 * MiB
"""What a JSON document may take once parsed, estimated from its text (:func:`json_memory`): 60 MiB of ``{},``
would take 1.3 GB of Python objects.  A 64 MiB sweep grid estimates at about 270 MiB (it parses to about 190)."""


def read_capped(path: str, field: str, limit: int, what: str = "file") -> bytes:
    """The bytes of ``path``, at most ``limit``; ``InputError(field)`` when missing, unreadable or larger."""
    import os
    import stat

    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))  # a FIFO with no writer must not block the open
        with open(fd, "rb") as f:
            kind = os.fstat(fd).st_mode
            if stat.S_ISFIFO(kind) or stat.S_ISSOCK(kind):
                raise InputError(field, f"{path!r} is a {'FIFO' if stat.S_ISFIFO(kind) else 'socket'}, not a {what}",
                                 f"a regular {what}")
            data = f.read(limit + 1)
    except FileNotFoundError:
        raise InputError(field, f"{what} {path!r} does not exist (not found)") from None
    except IsADirectoryError:
        raise InputError(field, f"{path!r} is a directory, not a {what}") from None
    except OSError as e:
        raise InputError(field, f"cannot read the file {path!r}: {e.strerror or e}") from None
    if len(data) > limit:
        raise InputError(field, f"cannot read the file: {path!r} is larger than the {limit // MiB} MiB armrank reads for a {what}")
    return data


def read_capped_text(path: str, field: str, limit: int, what: str = "file") -> str:
    """:func:`read_capped` decoded as UTF-8 (``InputError(field)`` when it is not)."""
    data = read_capped(path, field, limit, what)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError(field, f"cannot read the file: {path!r} is not UTF-8 text (byte {e.start})") from None


def json_memory(text: str) -> int:
    """An estimate, from above for armrank's documents, of the bytes ``json.loads(text)`` allocates: objects and
    arrays, and a slot and a value per ``,`` or ``:`` (strings inside the text are counted as if structure)."""
    return 64 * text.count("{") + 56 * text.count("[") + 40 * (text.count(",") + text.count(":"))


def read_capped_json_text(path: str, field: str, what: str) -> str:
    """:func:`read_capped_text` of a JSON document, at most :data:`JSON_MAX_BYTES`, refused (``InputError(field)``)
    when parsing it would take more than :data:`JSON_MAX_MEMORY`."""
    text = read_capped_text(path, field, JSON_MAX_BYTES, what)
    need = json_memory(text)
    if need > JSON_MAX_MEMORY:
        raise InputError(field, f"cannot read the file: {path!r} would take about {need // MiB} MiB of memory to parse",
                         f"a {what} that parses in at most {JSON_MAX_MEMORY // MiB} MiB")
    return text


TOML_MAX_KEY_PARTS = 64
"""Parts of one dotted TOML key (``a.b.c`` has 3): a spec's deepest is ``links`` tables of 2.  Python's tomllib is
quadratic in them (a 60 kB key of 30,000 parts takes 1.8 GB), so longer chains are refused before parsing."""

_TOML_STRING = None


def check_toml_keys(text: str, field: str) -> None:
    """``InputError(field)`` when ``text`` holds a dotted key (or any dotted chain of bare or quoted words) of more
    than :data:`TOML_MAX_KEY_PARTS` parts; strings are read as one word each, so dots inside them do not count."""
    import re

    global _TOML_STRING
    if _TOML_STRING is None:
        _TOML_STRING = (re.compile(r'"(?:[^"\\\n]|\\.)*"|\'[^\'\n]*\''), re.compile(r"[\w-]+(?:[ \t]*\.[ \t]*[\w-]+)+"))
    strings, chain = _TOML_STRING
    if text.count(".") <= TOML_MAX_KEY_PARTS:
        return
    for m in chain.finditer(strings.sub("s", text)):
        parts = m.group(0).count(".") + 1
        if parts > TOML_MAX_KEY_PARTS:
            raise InputError(field, f"a dotted key of {parts} parts (at offset {m.start()}) is too deep to read",
                             f"TOML keys of at most {TOML_MAX_KEY_PARTS} parts")
