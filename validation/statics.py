"""The statics of vehicle and arm at rest: the trim in closed form, and the centre of buoyancy and the
arm's base-joint zero identified from the still windows of the trials (identification.py's first stage;
docs/validation.md).

At rest the moment about O' of every weight and buoyancy is d x g_b, with g_b = R^T [0, 0, 1] the
downward vertical in the body frame and
    d = W r_G - W_w r_B + d_arm(q),     d_arm = sum_i (m_i g c_i - rho g V_i b_i)      (eq 12 and M9)
(the arm's links at their centres of mass c_i and of buoyancy b_i in the pose q). The moment vanishes
when g_b is along d, and the equilibrium is stable when the weights hang below: g_b = d / |d|, so
    phi = atan2(d_y, d_z),   theta = -asin(d_x / |d|)                                   (trim)
the same equilibrium cosim/trim.py finds numerically (checked in tests/validation/test_statics.py).

A still window is a stretch in which the arm does not move: before it starts (score.still_window) and
after its last move. Its measured attitude is the mean over the window (the vehicle swings after its
release); the model's is the trim in the window's mean pose.
"""
import types
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from .score import STILL_MIN_S, still_window

SETTLED_S = 1.0          # after the arm's last move, the window starts this much later
MOVE_RAD = 0.01          # a joint that moves this far from a window's first sample ends it


@dataclass(frozen=True)
class StillWindow:
    trial: str
    t0: float
    t1: float
    q: np.ndarray         # (4,) rad, the mean pose
    phi: float            # rad, the mean measured attitude (NED/FRD)
    theta: float


def arm_moment_vector(arm, q, rho, g):
    """d_arm (3,) of the arm in pose q: from its static moment (fmus/manipulator/dynamics.static_wrench)
    at two attitudes, M = d_arm x g_b: level (g_b = e_z) gives (d_y, -d_x, 0); rolled 90 deg (g_b = e_y)
    gives (-d_z, 0, d_x)."""
    from fmus.manipulator.dynamics import static_wrench

    level = static_wrench(arm, q, np.zeros(6), rho, g)[3:]
    rolled = static_wrench(arm, q, np.array([0.0, 0.0, 0.0, np.pi / 2, 0.0, 0.0]), rho, g)[3:]
    return np.array([-level[1], level[0], -rolled[0]])


def trim_angles(d):
    """(phi, theta), rad, of the stable rest with moment vector d (module docstring)."""
    return float(np.arctan2(d[1], d[2])), float(-np.arcsin(np.clip(d[0] / np.linalg.norm(d), -1.0, 1.0)))


def vehicle_moment_vector(values):
    """W r_G - W_w r_B of the vehicle's parameters {FMI name: value} (no payload)."""
    W, W_w = values["m"] * values["g"], values["rho"] * values["g"] * values["V"]
    r_G = np.array([values["x_G"], values["y_G"], values["z_G"]])
    r_B = np.array([values["x_B"], values["y_B"], values["z_B"]])
    return W * r_G - W_w * r_B


def arm_model(arm_values):
    """ArmData of the manipulator's parameters {FMI name: value}."""
    from fmus.manipulator.slave import Manipulator

    return Manipulator.arm_data(types.SimpleNamespace(par=arm_values))


def still_windows(trial, measured):
    """The trial's StillWindows: before the arm starts and after it settles (each >= STILL_MIN_S)."""
    from .trial_scenario import joint_samples

    t_log, q_log, _ = joint_samples(trial)
    spans = []
    before = still_window(trial.mocap.t[0], trial.start_time)
    if before is not None:
        spans.append(before)
    moving = np.nonzero(np.any(np.abs(q_log - q_log[-1]) > MOVE_RAD, axis=1))[0]
    if len(moving) and trial.start_time is not None:
        t0, t1 = t_log[moving[-1]] + SETTLED_S, trial.mocap.t[-1]
        if t1 - t0 >= STILL_MIN_S:
            spans.append((t0, t1))
    windows = []
    for t0, t1 in spans:
        times = np.arange(t0, t1, 0.02)
        phi, theta = measured(times)
        q = np.array([np.mean(np.interp(times, t_log, q_log[:, j])) for j in range(4)])
        windows.append(StillWindow(trial.id, float(t0), float(t1), q, float(np.mean(phi)), float(np.mean(theta))))
    return windows


STATIC = (("vehicle", "x_B"), ("vehicle", "y_B"), ("vehicle", "z_B"), ("manipulator", "dh_offset[1]"))
"""Stage 1's parameters (unit, FMI name): the centre of buoyancy, and the zero of the arm's base joint
(joint E), whose mounting on the vehicle no file of the data set measures: a turn of the whole arm about
its base axis, which moves the arm's weight sideways the more, the further the arm reaches."""


def fit_statics(windows, vehicle, arm_values):
    """least_squares of STATIC so that the trims match the windows' mean attitudes; returns (estimate,
    95 % half-widths clustered by trial, residuals before and after (deg))."""
    measured = np.array([[w.phi, w.theta] for w in windows])
    rho, g = arm_values["rho"], arm_values["g"]

    def residuals(x):
        values = dict(vehicle, x_B=x[0], y_B=x[1], z_B=x[2])
        arm = arm_model(dict(arm_values, **{"dh_offset[1]": x[3]}))
        d_v = vehicle_moment_vector(values)
        model = np.array([trim_angles(d_v + arm_moment_vector(arm, w.q, rho, g)) for w in windows])
        return np.degrees(model - measured).ravel()

    x0 = np.array([vehicle["x_B"], vehicle["y_B"], vehicle["z_B"], arm_values["dh_offset[1]"]])
    fit = least_squares(residuals, x0, x_scale=np.array([0.01, 0.01, 0.01, 0.1]), method="lm")
    from .identification import covariance
    groups = np.repeat(np.unique([w.trial for w in windows], return_inverse=True)[1], 2)
    robust, _ = covariance(fit.jac, fit.fun, groups)
    return fit.x, 1.96 * np.sqrt(np.maximum(np.diag(robust), 0.0)), residuals(x0), fit.fun
