"""SLICOT's ``AB01ND`` (the staircase form of :func:`~armrank.core.linear.rank.staircase`) from slycot, loaded lean.

``from slycot import ab01nd`` runs ``slycot/__init__.py``, which reads slycot's own version through
``importlib.metadata`` (email, zipfile, csv: about 25 ms) and loads every chapter of the library: some 30 ms of
the 0.75 s of ``armrank analyze scara``, for one routine.  When slycot is not loaded yet, its ``analysis`` module
is loaded here from slycot's own folder under the private package name :data:`PRIVATE` (its relative imports,
the compiled ``_wrapper`` and ``exceptions``, follow it there): the same code and the same compiled routine.
The name ``slycot`` is never bound, so a later ``import slycot`` (python-control, a notebook) loads the package
whole, as if armrank had not; where slycot is loaded already, or its folder cannot be read this way, the
routine comes from ``slycot`` itself.
"""

from __future__ import annotations

import sys
import threading
import types
from collections.abc import Callable
from typing import Any

PRIVATE = "_armrank_slycot"

_lock = threading.Lock()
_routine: Callable[..., Any] | None = None


def ab01nd() -> Callable[..., Any]:
    """``slycot.analysis.ab01nd`` (loaded once; ImportError when slycot is not installed, as ``import slycot``)."""
    global _routine
    with _lock:
        if _routine is None:
            _routine = _load()
        return _routine


def _load() -> Callable[..., Any]:
    if "slycot" not in sys.modules:
        import importlib.util

        spec = importlib.util.find_spec("slycot")
        if spec is not None and spec.submodule_search_locations:
            pkg = types.ModuleType(PRIVATE)
            pkg.__path__ = list(spec.submodule_search_locations)
            sys.modules[PRIVATE] = pkg
            try:
                return importlib.import_module(PRIVATE + ".analysis").ab01nd
            except ImportError:  # pragma: no cover - another slycot layout: its own import below
                for name in [k for k in sys.modules if k == PRIVATE or k.startswith(PRIVATE + ".")]:
                    del sys.modules[name]
    from slycot import ab01nd as routine

    return routine
