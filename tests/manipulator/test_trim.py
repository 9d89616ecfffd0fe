"""The vehicle without the arm (bluerov2_heavy_no_arm.yaml) is trimmed for the stowed arm: vehicle, foam
and arm float with B - W = +1.0 N and no pitch moment level (docs/manipulator.md, "Trim without the arm")."""
import numpy as np

from fmus.manipulator.data import ArmData
from fmus.manipulator.dynamics import static_wrench
from fmus.manipulator.schedule import STOW
from fmus.vehicle.equations import F_b
from fmus.vehicle.parameters import with_payload
from fmus.vehicle.slave import NO_ARM

LEVEL = np.zeros(6)


def net_wrench(eta, q):
    """Weight minus buoyancy of vehicle (eq 12, on the physical side: -F_b) and arm (M9), at O'."""
    props = with_payload(NO_ARM, 0.0)
    vehicle = -F_b(eta, props.W, props.W_w, props.r_G, props.r_B)
    return vehicle + static_wrench(ArmData.from_yaml(), q, eta, NO_ARM.rho, NO_ARM.g)


def test_the_stowed_arm_floats_one_newton_light_and_level():
    F = net_wrench(LEVEL, np.array(STOW))
    assert abs(F[2] - (-1.0)) < 1e-5                  # 1.0 N up (z down), the data's margin
    assert abs(F[4]) < 1e-5                           # no pitch moment
    assert abs(F[3]) < 0.02                           # roll: the links' y offsets (0.019 N m, documented)


def test_with_the_stowed_arm_g_lies_below_b_so_a_pitch_is_righted():
    for theta in (np.radians(5.0), np.radians(-5.0)):
        pitched = np.array([0.0, 0.0, 0.0, 0.0, theta, 0.0])
        assert net_wrench(pitched, np.array(STOW))[4] * theta < 0.0
