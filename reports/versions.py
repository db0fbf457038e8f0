"""The version stamp of armrank and its key libraries, for report footers."""

from __future__ import annotations

from importlib import metadata

PACKAGES = ("armrank", "sympy", "numpy", "scipy", "slycot", "Jinja2", "ziamath", "matplotlib", "weasyprint")


def versions() -> dict[str, str]:
    out = {}
    for p in PACKAGES:
        try:
            out[p] = metadata.version(p)
        except metadata.PackageNotFoundError:
            out[p] = "not installed"
    return out


def stamp() -> str:
    """``armrank 0.1.0 · sympy 1.14.0 · ...`` (no date: reports are deterministic)."""
    return " · ".join(f"{k} {v}" for k, v in versions().items())
