"""The recipe of a sweep's model, and the per-process cache of the models it builds.

A worker process (of the local pool or of a Dask cluster) gets the :class:`Recipe`, not the model: it
builds the model once (:func:`model_for`) and reuses it for every chunk it evaluates.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from armrank.core.errors import InputError
from armrank.core.model.protocol import ArmDynamics


@dataclass(frozen=True)
class Recipe:
    """How to build the model in any process: the CLI's TARGET and options."""

    target: str
    n: int | None = None
    sets: tuple[tuple[str, str], ...] = ()
    base: str | None = None
    tip: str | None = None

    def build(self):
        return self.resolve()[0]

    def resolve(self):
        """``(model, default_actuated, default_sensed)`` as :func:`~armrank.core.arms.targets.resolve` gives them
        (an under-actuated preset such as ``pendubot`` brings its own actuation)."""
        from armrank.core.arms.targets import resolve

        return resolve(self.target, self.n, dict(self.sets), base=self.base, tip=self.tip)


_MODELS: dict[Any, Any] = {}  # per-process cache: recipe -> (model, default actuated, default sensed), built once per worker


def resolved(recipe: Recipe):
    """The recipe's ``(model, default actuated, default sensed)``, resolved once per process."""
    r = _MODELS.get(recipe)
    if r is None:
        r = _MODELS[recipe] = recipe.resolve()
    return r


def model_for(recipe: Recipe | None, model: ArmDynamics | None = None) -> ArmDynamics:
    """``model`` when given (in-process runs), else the recipe's model, built once per process."""
    if model is not None:
        return model
    if recipe is None:
        raise InputError("TARGET", "a sweep needs a TARGET or a model")
    return resolved(recipe)[0]
