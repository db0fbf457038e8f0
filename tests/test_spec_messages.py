"""Messages and engine choices of issue 18: a mass must be > 0, and absolute-rate friction with every
friction zero is F = 0, which the numeric chain represents."""

from __future__ import annotations

import numpy as np
import pytest

from armrank.core.arms.engine import model_for_spec, numeric_supported
from armrank.core.arms.spec import spec_from_dict
from armrank.core.errors import InputError
from armrank.core.linear.reference import reference
from armrank.core.model.io import IO
from armrank.core.operating.point import parse_at


def test_missing_mass_says_strictly_positive():
    with pytest.raises(InputError) as e:
        spec_from_dict({"kind": "planar", "links": [{"joint": "R", "length": 0.5}]})
    assert "allowed: mass in kg, > 0" in str(e.value)
    with pytest.raises(InputError) as e:
        spec_from_dict({"kind": "planar", "links": [{"joint": "R", "mass": 0.0, "length": 0.5}]})
    assert "links.1.mass" in str(e.value)


def _chain(friction: float):
    links = [{"joint": "R", "mass": 0.4, "length": 0.3, "friction": friction}, {"joint": "R", "mass": 0.2, "length": 0.25,
                                                                                "friction": friction}]
    return spec_from_dict({"kind": "planar", "zero": "down", "friction_model": "absolute", "links": links})


def test_numeric_engine_takes_absolute_friction_when_every_friction_is_zero():
    assert numeric_supported(_chain(0.0)) is None
    assert "F is not diagonal" in numeric_supported(_chain(0.1))
    num, sym = model_for_spec(_chain(0.0), "numeric", cache=False), model_for_spec(_chain(0.0), "symbolic", cache=False)
    assert num.engine == "numeric" and sym.engine == "symbolic"
    io = IO([0], ["q1"])
    a, b = (reference(m, parse_at("q=0.4,-0.3", m, io), io) for m in (num, sym))
    np.testing.assert_allclose(a.A0, b.A0, atol=1e-9)
    np.testing.assert_allclose(a.B0, b.B0, atol=1e-9)
    with pytest.raises(InputError, match="F is not diagonal"):
        model_for_spec(_chain(0.1), "numeric", cache=False)
