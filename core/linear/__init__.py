"""The techniques of Rubio et al. (2022), section II, plus the exact reference linearization.

Every technique has the signature ``technique(model, point, io, *, options=DEFAULT) -> TechniqueResult``
(``options``: what its rank tests compute, :class:`~armrank.core.linear.options.RankOptions`) and never
raises for a model it does not apply to: it returns ``applicable=False`` with the reason.  Their
order, names and equations are in :mod:`armrank.core.linear.info` (importable without numpy, for
the command line's options) and, with their functions, in :mod:`armrank.core.linear.registry`.
``TECHNIQUES`` (id -> function) is built on first use, so importing ``info`` stays light; the
functions themselves are imported from their modules (``armrank.core.linear.reference``...).
"""

from __future__ import annotations

from typing import Any

__all__ = ["TECHNIQUES"]


def __getattr__(name: str) -> Any:
    if name == "TECHNIQUES":
        from armrank.core.linear.registry import REGISTRY

        return {t.id: t.run for t in REGISTRY}
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
