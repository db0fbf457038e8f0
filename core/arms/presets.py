"""Built-in arms by name.  The paper's models are verbatim; the others are derived from geometry.

Listing them imports no sympy: a preset's model is built (or its spec made) only when asked for.
Under-actuated presets carry their default actuation (``default_actuated``, 1-based), used when
``--actuated`` is not given.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from armrank.core.arms import arm_specs
from armrank.core.errors import InputError

if TYPE_CHECKING:
    from armrank.core.arms.spec import ArmSpec
    from armrank.core.model.symbolic import ArmModel

MAX_N = 30


@dataclass(frozen=True)
class Preset:
    name: str
    description: str
    kind: str  # "verbatim" | "derived"
    takes_n: bool
    build: Callable[..., ArmModel]
    default_n: int | None = None
    spec: Callable[..., ArmSpec] | None = None  # derived presets: the spec (pure data) the model is built from
    default_actuated: tuple[int, ...] | None = None  # 1-based joints with a motor when --actuated is omitted (None: all)


def _lazy(name: str) -> Callable[..., ArmModel]:
    """Import the model code (and sympy) only when the arm is built, not when presets are listed."""

    def build(*args):
        from armrank.core.arms import paper_models

        return getattr(paper_models, name)(*args)

    return build


def _paper():
    return [
        Preset("scara", "SCARA R-R-P, the paper's printed model eq. (35), Table 2 (verbatim)", "verbatim", False, _lazy("scara")),
        Preset("two-link", "two-link R-R in a vertical plane, printed model eq. (52), Table 3 (verbatim)", "verbatim", False, _lazy("two_link")),
        Preset("hao", "n-link all-rotational chain, model eq. (9), absolute angles from upright (verbatim, --n)", "verbatim", True, _lazy("hao"), 3),
    ]


def _derive(spec_fn: Callable[..., ArmSpec]) -> Callable[..., ArmModel]:
    def build(*args):
        from armrank.core.arms.lagrange import derive

        return derive(spec_fn(*args))

    return build


def _derived():
    s = arm_specs
    return [
        Preset("planar-chain", "n identical rods, vertical plane, hanging down, relative angles (derived, --n)", "derived", True,
               _derive(s.planar_chain_spec), 3, spec=s.planar_chain_spec),
        Preset("scara-dh", "SCARA R-R-P from DH geometry with Table 2's numbers (derived; compare with scara)", "derived", False,
               _derive(s.scara_dh_spec), spec=s.scara_dh_spec),
        Preset("lee-3link", "Lee's three-link arm, absolute angles from horizontal, joint friction eq. (31) (derived)", "derived",
               False, _derive(s.lee_3link_spec), spec=s.lee_3link_spec),
        Preset("pendubot", "two links, vertical plane, only joint 1 driven (derived)", "derived", False,
               _derive(s.pendubot_spec), spec=s.pendubot_spec, default_actuated=(1,)),
        Preset("acrobot", "two links, vertical plane, only joint 2 driven (derived)", "derived", False,
               _derive(s.acrobot_spec), spec=s.acrobot_spec, default_actuated=(2,)),
    ]


def all_presets() -> list[Preset]:
    return _paper() + _derived()


def get_preset(name: str) -> Preset:
    presets = {p.name: p for p in all_presets()}
    if name not in presets:
        raise InputError("target", f"no preset or spec file named {name!r}", ", ".join(presets) + ", or a path to a .toml spec or a .urdf file")
    return presets[name]


def check_n(n: int | None, preset: Preset) -> int | None:
    if n is None:
        return preset.default_n
    if not preset.takes_n:
        raise InputError("n", f"preset {preset.name!r} has a fixed number of links",
                         "omit --n, or use a preset that takes it: " + ", ".join(p.name for p in all_presets() if p.takes_n))
    if not 1 <= n <= MAX_N:
        raise InputError("n", f"{n} links is out of range", f"1..{MAX_N}")
    return n


def build_preset(name: str, n: int | None = None) -> ArmModel:
    p = get_preset(name)
    n = check_n(n, p)
    return p.build(n) if p.takes_n else p.build()
