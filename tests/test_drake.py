"""Drake as an oracle (issue 26): its own ``examples/acrobot/Acrobot.urdf`` (shipped in the ``drake`` wheel), read
by armrank as it is (an implicit ``world``, a transmission on the elbow), against Drake's ``MultibodyPlant`` and
``Linearize`` on the same file at its equilibria.  Skips without pydrake (``armrank[drake]``, installed by
``make test-slow``)."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from armrank.core.analysis.pipeline import analyze_request
from armrank.core.analysis.request import Request


@pytest.mark.oracle
@pytest.mark.parametrize("q", [(0.0, 0.0), (math.pi, 0.0), (0.0, math.pi), (math.pi, math.pi)])
def test_drakes_own_acrobot_against_drakes_linearization(q):
    pydrake = pytest.importorskip("pydrake")
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.systems.primitives import Linearize

    path = os.path.join(os.path.dirname(pydrake.__file__), "share", "drake", "examples", "acrobot", "Acrobot.urdf")
    plant = MultibodyPlant(0.0)
    Parser(plant).AddModels(path)
    plant.Finalize()
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, np.array(q))
    actuation = plant.get_actuation_input_port()
    actuation.FixValue(ctx, np.zeros(plant.num_actuators()))
    lin = Linearize(plant, ctx, input_port_index=actuation.get_index(), output_port_index=plant.get_state_output_port().get_index())
    a = analyze_request(Request.parse(path, at="q=" + ",".join(repr(x) for x in q)))
    assert a.io.actuated == [1] and plant.num_actuators() == 1  # the file's transmission: the elbow is the motor
    assert a.point.equilibrium and any("world" in n for n in a.model.notes)
    ref = a.techniques["reference"]
    assert np.abs(lin.A()).max() > 10  # gravity stiffness and the joints' damping: not zeros against zeros
    assert np.abs(ref.A0 - lin.A()).max() < 1e-10 and np.abs(ref.B0 - lin.B()).max() < 1e-10, (
        np.abs(ref.A0 - lin.A()).max(), np.abs(ref.B0 - lin.B()).max())
