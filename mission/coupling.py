"""The coupling of vehicle and arm (docs/manipulator.md, "Coupling"): the largest eigenvalue of M^-1 M_m,
M the vehicle's mass matrix with added mass (vehicle_no_arm data, eq 3) and M_m the arm's and object's
inertia reflected at O' (eq M8), in the stowed pose, the reach pose, and holding 1 kg and 2.25 kg there.

The plain explicit exchange (the arm's wrench computed with the previous step's acceleration, the
vehicle integrating with M alone) propagates an acceleration error e_{k+1} = -M^-1 M_m e_k: it grows
at every step where that eigenvalue exceeds 1. With M_m in the vehicle's mass matrix (eq M13) the
error obeys e_{k+1} = -(M + M_m)^-1 (M_m - M_m') e_k, zero when the arm gives its M_m.

    python -m mission.coupling
"""
import numpy as np

from fmus.manipulator.data import ArmData
from fmus.manipulator.dynamics import ArmDynamics
from fmus.manipulator.schedule import GRASP_POSE, OBJECT, STOW, ArmPlan
from fmus.manipulator.schedule_slave import TIMES
from fmus.vehicle.model import VehicleModel
from fmus.vehicle.slave import NO_ARM


def vehicle_mass_matrix():
    return VehicleModel(NO_ARM).M


def largest_eigenvalue(M, M_m):
    return float(np.max(np.abs(np.linalg.eigvals(np.linalg.solve(M, M_m)))))


def cases(arm=None, density=2700.0):
    """(name, q, held mass) of the analysis."""
    arm = arm or ArmData.from_yaml()
    times = {name: value for name, value, _ in TIMES} | {"fold_time": 12.0}
    plan = ArmPlan(arm, STOW, OBJECT, GRASP_POSE, times, 0.06)
    return [("stowed", np.array(STOW), 0.0), ("reach pose", plan.q_reach, 0.0),
            ("holding 1 kg", plan.q_reach, 1.0), ("holding 2.25 kg", plan.q_reach, 2.25)]


def main():
    arm, M = ArmData.from_yaml(), vehicle_mass_matrix()
    rho, g = NO_ARM.rho, NO_ARM.g
    print("case              lambda_max(M^-1 M_m)   lambda_max((M + M_m)^-1 M_m)")
    for name, q, held in cases(arm):
        M_m = ArmDynamics(arm, q, rho, g, held, 2700.0).M_m
        print(f"{name:17s} {largest_eigenvalue(M, M_m):10.3f} {largest_eigenvalue(M + M_m, M_m):22.3f}")


if __name__ == "__main__":
    main()
