"""The identification's statistics on linear problems, where least squares has closed forms: the
leave-one-out Gauss-Newton step is the exact refit, and the clustered covariance is the textbook one."""
import numpy as np

from validation.identification import covariance, leave_one_out
from validation.statics import trim_angles


def _linear_problem(seed=1, trials=6, rows=40):
    rng = np.random.default_rng(seed)
    J = rng.normal(size=(trials * rows, 3))
    groups = np.repeat(np.arange(trials), rows)
    y = J @ np.array([1.0, -2.0, 0.5]) + rng.normal(scale=0.1, size=len(J))
    x = np.linalg.lstsq(J, y, rcond=None)[0]
    return J, J @ x - y, groups, x, y


def test_one_gauss_newton_step_without_a_family_is_its_exact_refit():
    J, r, groups, x, y = _linear_problem()
    families = ["a", "a", "b", "c", "c", "d"]
    steps = leave_one_out(J, r, groups, families)
    for family, step in steps.items():
        keep = ~np.isin(groups, [g for g, f in enumerate(families) if f == family])
        refit = np.linalg.lstsq(J[keep], y[keep], rcond=None)[0]
        assert np.allclose(x + step, refit, atol=1e-12)


def test_the_clustered_covariance_is_the_sandwich_over_trials():
    J, r, groups, _, _ = _linear_problem()
    robust, ordinary = covariance(J, r, groups)
    bread = np.linalg.inv(J.T @ J)
    meat = sum(np.outer(J[groups == g].T @ r[groups == g], J[groups == g].T @ r[groups == g]) for g in range(6))
    assert np.allclose(robust, 6 / 5 * bread @ meat @ bread)
    assert np.allclose(ordinary, r @ r / (len(r) - 3) * bread)


def test_the_trim_hangs_the_weights_below_the_buoyancy():
    assert trim_angles(np.array([0.0, 0.0, 2.0])) == (0.0, 0.0)
    phi, theta = trim_angles(np.array([0.0, 0.1, 1.0]))       # weight to starboard: rolls to starboard
    assert phi == np.arctan2(0.1, 1.0) and theta == 0.0
    phi, theta = trim_angles(np.array([0.1, 0.0, 1.0]))       # weight forward: the bow goes down
    assert theta < 0.0 and phi == 0.0


def test_the_shipped_estimates_are_vehicle_parameters_and_physically_plausible():
    from pathlib import Path

    from fmus.vehicle.parts import load_parameters
    from validation.cli import read_params
    from validation.trial_scenario import VEHICLE_DATA

    from fmus.manipulator.data import load_parameters as arm_parameters
    from validation.trial_scenario import ARM_DATA

    params = read_params(Path(__file__).resolve().parents[2] / "validation" / "hinsdale_identified.yaml")
    shipped, data = params["vehicle"], load_parameters(VEHICLE_DATA)
    assert set(shipped) <= set(data)                          # every name is one of the vehicle's parameters
    arm = arm_parameters(ARM_DATA)
    assert set(params["manipulator"]) <= set(arm)
    assert abs(params["manipulator"]["dh_offset[1]"] - arm["dh_offset[1]"]) < np.radians(15.0)   # a mounting error
    dissipative = [n for n in shipped if n.startswith(("D_l[", "D_q[", "M_a["))]
    assert len(dissipative) >= 5
    for name in dissipative:
        assert shipped[name] >= 0.0                           # damping and added inertia dissipate, never feed
    assert shipped["z_B"] < data["z_G"]                      # B above G (z down): the vehicle rights itself
    net = (shipped["V"] * data["rho"] - data["m"]) * data["g"]
    assert 0.0 < net < 20.0                                  # light in water by what the arm's weight offsets
