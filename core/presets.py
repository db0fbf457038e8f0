"""Built-in arms by name.  Paper models are verbatim; the others are derived from geometry."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

from .errors import InputError

if TYPE_CHECKING:
    from .model import ArmModel
    from .spec import ArmSpec

MAX_N = 30


@dataclass(frozen=True)
class Preset:
    name: str
    description: str
    kind: str  # "verbatim" | "derived"
    takes_n: bool
    build: Callable[..., "ArmModel"]
    default_n: int | None = None
    spec: Callable[..., "ArmSpec"] | None = None  # derived presets: the spec (pure data) the model is built from
    default_actuated: tuple[int, ...] | None = None  # 1-based joints with a motor when --actuated is omitted (None: all)


def _lazy(name: str) -> Callable[..., "ArmModel"]:
    """Import the model code (and sympy) only when the arm is built, not when presets are listed."""

    def build(*args):
        from . import paper_models

        return getattr(paper_models, name)(*args)

    return build


def _paper():
    return [
        Preset("scara", "SCARA R-R-P, the paper's printed model eq. (35), Table 2 (verbatim)", "verbatim", False, _lazy("scara")),
        Preset("two-link", "two-link R-R in a vertical plane, printed model eq. (52), Table 3 (verbatim)", "verbatim", False, _lazy("two_link")),
        Preset("hao", "n-link all-rotational chain, model eq. (9), absolute angles from upright (verbatim, --n)", "verbatim", True, _lazy("hao"), 3),
    ]


_EXTRA: list[Preset] = []


def register(preset: Preset) -> None:
    """Add a preset (used by the geometry module for the derived arms)."""
    _EXTRA.append(preset)


def all_presets() -> list[Preset]:
    try:  # derived presets live with the geometry code, when present
        from . import derived_presets  # noqa: F401
    except ImportError:
        pass
    seen: dict[str, Preset] = {}
    for p in _paper() + _EXTRA:
        seen.setdefault(p.name, p)
    return list(seen.values())


def get_preset(name: str) -> Preset:
    presets = {p.name: p for p in all_presets()}
    if name not in presets:
        raise InputError("TARGET", f"no preset or spec file named {name!r}", ", ".join(presets) + ", or a path to a .toml spec or a .urdf file")
    return presets[name]


def check_n(n: int | None, preset: Preset) -> int | None:
    if n is None:
        return preset.default_n
    if not preset.takes_n:
        raise InputError("--n", f"preset {preset.name!r} has a fixed number of links",
                         "omit --n, or use a preset that takes it: " + ", ".join(p.name for p in all_presets() if p.takes_n))
    if not 1 <= n <= MAX_N:
        raise InputError("--n", f"{n} links is out of range", f"1..{MAX_N}")
    return n


def build_preset(name: str, n: int | None = None) -> "ArmModel":
    p = get_preset(name)
    n = check_n(n, p)
    return p.build(n) if p.takes_n else p.build()
