"""The model a sweep evaluates, built once per process.

A worker process (of the local pool or of a Dask cluster) gets the sweep's
:class:`~armrank.core.analysis.request.Request`, not the model: it builds the arm once (:func:`model_for`, the
pipeline's own build) and reuses it for every chunk it evaluates.
"""

from __future__ import annotations

from typing import Any

from armrank.core.analysis.pipeline import Arm, build, with_params
from armrank.core.analysis.request import Request
from armrank.core.model.protocol import ArmDynamics

_ARMS: dict[Any, Arm] = {}  # per process: the request's arm (Request.key) -> the built arm, built once per worker
_ARMS_MAX = 8


def arm_for(request: Request) -> Arm:
    """The built arm of ``request``, once per process (its kernels compiled by what evaluates them)."""
    key = request.key()
    arm = _ARMS.get(key)
    if arm is None:
        arm = build(request)
        if len(_ARMS) >= _ARMS_MAX:
            _ARMS.pop(next(iter(_ARMS)))
        _ARMS[key] = arm
    return arm


def model_for(request: Request, model: ArmDynamics | None = None) -> ArmDynamics:
    """``model`` when given (an in-process run on a model already built), else the request's model (its
    ``params`` set), built once per process."""
    if model is not None:
        return model
    return with_params(arm_for(request).model, dict(request.params))
