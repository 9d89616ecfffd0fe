"""The grasp of eq M12 (fmus/manipulator/model.py): ManipulatorModel.update_grip and the held object's load.

The object is placed relative to the jaw centre in NED, which is computed with kinematics.jaw_ned for the
vehicle's pose eta (that function is tested in test_arm_kinematics.py).
"""
import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # the repository root, for `import fmus`

from fmus.manipulator.data import ArmData  # noqa: E402
from fmus.manipulator.kinematics import jaw_ned  # noqa: E402
from fmus.manipulator.model import ManipulatorModel, ObjectSpec  # noqa: E402

RHO, G = 1000.0, 9.82
Q0 = np.array([np.pi, 1.6, 2.2, 0.4])
ETA = np.array([3.0, -2.0, 12.0, 0.15, -0.2, 0.8])              # the vehicle's pose, NED
MASS, DENSITY = 1.5, 2700.0                                      # kg, kg/m^3: an aluminium object
UNIT = np.array([2.0, -1.0, 2.0]) / 3.0                          # a unit direction, NED


@pytest.fixture(scope="module")
def arm():
    return ArmData.from_yaml()


def model_with_object_at(arm, offset):
    """A model at Q0, jaws open, with the object `offset` (NED, m) from the jaw centre at ETA."""
    position = jaw_ned(arm, Q0, ETA) + offset
    return ManipulatorModel(arm, Q0, ObjectSpec(position, MASS, DENSITY), RHO, G), position


def level(eta):
    return np.r_[eta[:3], 0.0, 0.0, eta[5]]


def rest_wrench(model, eta):
    """F_m with the vehicle at rest in still water and the servos at rest (qd = 0, no step taken: qdd = 0)."""
    assert not np.any(model.servos.qd) and not np.any(model.qdd_mean)
    return model.wrench(eta, np.zeros(6), np.zeros(6), np.zeros(3))[0]


def test_the_grasp_tolerance_is_the_data_file_value(arm):
    assert arm.grasp_tolerance == 0.02


@pytest.mark.parametrize("distance", [0.0, 0.010, 0.019])
def test_closing_within_the_tolerance_holds_the_object(arm, distance):
    model, position = model_with_object_at(arm, distance * UNIT)
    assert model.update_grip(0.0, ETA) is None                   # already open: nothing happens
    assert model.held_mass == 0.0 and not model.held
    assert model.update_grip(1.0, ETA) == "held"
    assert model.held and model.closed and model.misses == 0
    assert model.held_mass == MASS
    # 1e-12 m: the distance is |jaw - object| of the same jaw_ned arithmetic
    assert abs(model.grasp_distance - distance) < 1e-12
    assert model.dynamics.mass_properties()[0] == pytest.approx(arm.mass.sum() + MASS, rel=1e-15)


@pytest.mark.parametrize("distance", [0.021, 0.05, 1.0])
def test_closing_outside_the_tolerance_misses(arm, distance):
    model, position = model_with_object_at(arm, distance * UNIT)
    assert model.update_grip(1.0, ETA) == "missed"
    assert model.misses == 1 and not model.held and model.held_mass == 0.0
    assert abs(model.grasp_distance - distance) < 1e-12
    assert np.array_equal(model.obj.position, position)           # it stays where it lies, to the bit
    assert model.dynamics.mass_properties()[0] == pytest.approx(arm.mass.sum(), rel=1e-15)
    # opening after a miss releases nothing; closing again misses again and counts
    assert model.update_grip(0.0, ETA) is None
    assert model.update_grip(1.0, ETA) == "missed"
    assert model.misses == 2
    assert np.array_equal(model.obj.position, position)


def test_closing_when_closed_changes_nothing(arm):
    for distance, outcome in ((0.01, "held"), (0.05, "missed")):
        model, position = model_with_object_at(arm, distance * UNIT)
        assert model.update_grip(1.0, ETA) == outcome
        state = (model.held, model.held_mass, model.misses, model.closed, model.grasp_distance)
        # still closed (any grip >= 0.5), even with the jaw moved onto or away from the object
        far = ETA + np.r_[0.5, 0.0, 0.0, 0.0, 0.0, 0.0]
        for grip, eta in ((1.0, ETA), (0.7, ETA), (0.5, far), (1.0, far)):
            assert model.update_grip(grip, eta) is None
            assert (model.held, model.held_mass, model.misses, model.closed, model.grasp_distance) == state
            assert np.array_equal(model.obj.position, position)


def test_opening_releases_the_object_where_the_jaw_is(arm):
    model, position = model_with_object_at(arm, 0.012 * UNIT)
    assert model.update_grip(1.0, ETA) == "held"
    # carry it: the vehicle moves and turns, the servos move the arm
    q_ref = np.array([np.pi + 0.3, 1.2, 2.6, 1.0])
    for _ in range(50):
        model.step(0.02, q_ref)
    assert np.linalg.norm(model.servos.q - Q0) > 0.1               # the arm did move
    eta = np.array([4.5, -1.0, 11.0, -0.1, 0.25, 1.7])
    jaw = jaw_ned(arm, model.servos.q, eta)
    assert np.linalg.norm(jaw - position) > 0.5
    assert model.update_grip(0.2, eta) == "released"
    assert not model.held and not model.closed and model.held_mass == 0.0
    # 1e-12 m: the same jaw_ned arithmetic (model.jaw_ned against kinematics.jaw_ned)
    np.testing.assert_allclose(model.obj.position, jaw, rtol=0.0, atol=1e-12)
    assert model.misses == 0
    # it can be picked up again where it was released
    assert model.update_grip(1.0, eta) == "held"
    assert model.grasp_distance < 1e-12


def test_the_held_object_weighs_on_the_vehicle(arm):
    """In the level attitude F_Z grows by the object's wet weight m g (1 - rho/rho_obj), F_X and F_Y stay 0;
    the moment grows by the jaw centre (body frame) x that force."""
    model, _ = model_with_object_at(arm, 0.005 * UNIT)
    eta = level(ETA)
    # the object was placed for ETA; at the level attitude the jaw is elsewhere, so grasp at ETA first
    before = rest_wrench(model, eta)
    assert model.update_grip(1.0, ETA) == "held"
    after = rest_wrench(model, eta)
    wet_weight = MASS * G * (1.0 - RHO / DENSITY)                # 9.2744 N
    assert math.isclose(wet_weight, 9.2744, abs_tol=1e-4)
    # 1e-9 N: round-off of sums of ~10 N terms
    assert abs((after[2] - before[2]) - wet_weight) < 1e-9
    assert abs(after[0] - before[0]) < 1e-12 and abs(after[1] - before[1]) < 1e-12
    jaw_body = model.dynamics.pose.p_jaw
    np.testing.assert_allclose(after[3:] - before[3:], np.cross(jaw_body, [0.0, 0.0, wet_weight]),
                               rtol=0.0, atol=1e-9)
    # released, the wrench returns to the arm's own
    assert model.update_grip(0.0, eta) == "released"
    np.testing.assert_allclose(rest_wrench(model, eta), before, rtol=0.0, atol=1e-12)
