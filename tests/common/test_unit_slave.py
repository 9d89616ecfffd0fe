"""UnitSlave's value access: get_real answers any list of value references as the per-variable getters do."""
import random

import pytest

from fmus.controller.slave import Controller
from fmus.thrusters.slave import Thrusters


@pytest.mark.parametrize("cls", [Controller, Thrusters])
def test_get_real_of_any_list_equals_the_getters_one_by_one(cls):
    slave = cls(instance_name="x", resources=None)
    slave.setup_experiment(0.0, 1.0, None)
    slave.enter_initialization_mode()
    slave.exit_initialization_mode()
    slave.do_step(0.0, 0.01)
    reals = [row["vr"] for row in slave.describe() if row["type"] == "Real"]
    rng = random.Random(1)
    for _ in range(50):               # outputs of several arrays, parameters and inputs, in any order, repeated
        vrs = rng.choices(reals, k=rng.randint(1, 40))
        assert slave.get_real(vrs) == [float(slave.vars[vr].getter()) for vr in vrs]
        assert all(type(v) is float for v in slave.get_real(vrs))


def test_get_real_refuses_a_value_reference_that_is_not_a_real():
    slave = Controller(instance_name="x", resources=None)
    not_real = next(row["vr"] for row in slave.describe() if row["type"] != "Real")
    with pytest.raises(TypeError, match=f"valueReference={not_real} is not of type Real"):
        slave.get_real([0, not_real])
