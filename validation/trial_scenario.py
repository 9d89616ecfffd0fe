"""A pool trial as a scenario of the project's units: the recorded joints replayed into the manipulator
(prescribed motion), the manipulator on the Hinsdale vehicle, no thrust, no controller.

    joints (replay of the spline table) --q_set, qd_set, qdd_set--> manipulator <--eta, nu, nu_dot-- vehicle
                                                                   manipulator --F_m, M_m--> vehicle

The vehicle is `vehicle_no_arm` with the Hinsdale data file (fmus/vehicle/hinsdale_bluerov2.yaml), the
arm `manipulator` with fmus/manipulator/hinsdale_alpha.yaml; both are plain scenario keys, so each
trial's scenario (written beside its results) runs again with `python -m cosim run`.
"""
import functools
from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy.interpolate import PchipInterpolator

import fmus

from .checks import clean_span
from .initial_state import measured_state, release_time
from .joints import fresh_samples, model_joints, prescribed_motion

VEHICLE_DATA = Path(fmus.__file__).parent / "vehicle" / "hinsdale_bluerov2.yaml"
ARM_DATA = Path(fmus.__file__).parent / "manipulator" / "hinsdale_alpha.yaml"
STEP_S = 0.02         # communication step of a replay (docs/validation.md: its convergence)
ETA, NU = ("x", "y", "z", "phi", "theta", "psi"), ("u", "v", "w", "p", "q", "r")
RECORD = ["vehicle.*", "manipulator.*"]     # every output of both: the trial's CSV for any later check


def span(trial, step=STEP_S):
    """(start, stop) of the replay on the trial's clock: the motion capture's longest stretch without a
    flip (checks.clean_span) from the vehicle's release (initial_state.release_time), on the step's grid."""
    first, last = clean_span(trial)
    first = release_time(trial, first)
    start = np.ceil(first / step - 1e-9) * step
    stop = start + np.floor((last - start) / step + 1e-9) * step
    return round(float(start), 9), round(float(stop), 9)


@functools.lru_cache(maxsize=1)
def vehicle_data():
    """The Hinsdale vehicle file's parameters {FMI name: value} (read once per process)."""
    from fmus.vehicle.parts import load_parameters

    return load_parameters(VEHICLE_DATA)


_MOTIONS = {}       # joint table path -> its PrescribedMotion, in this process


JITTER_S = 0.005    # a joint message this soon after the previous one is a jittered repeat


def joint_samples(trial):
    """(t, q (N, 4), mask) of the joint log and its samples that carry information: new values
    (joints.fresh_samples) not within JITTER_S of the previous sample (the log has pairs of messages
    0-1 ms apart with values up to 3 deg apart, an apparent 50 rad/s: timestamp jitter, not motion)."""
    t, q, _ = model_joints(trial.joints)
    new = fresh_samples(t, q)
    new[1:] &= np.diff(t) >= JITTER_S
    return t, q, new


def write_joint_table(trial, path):
    """The trial's prescribed joint motion as the replay unit's CSV, its columns named for the
    manipulator's inputs: time, q_set_1..4, qd_set_1..4, qdd_set_1..4, at 200 Hz on the log's own span
    (the replay holds its end rows outside it). q is the record itself, through its samples (joint_samples)
    by a monotone cubic (PCHIP: no overshoot, exact at the samples); qd and qdd are the derivatives of the
    quintic smoothing spline of joints.py. Returns the PrescribedMotion, q replaced."""
    motion = prescribed_motion(trial.joints)
    t_log, q_log, new = joint_samples(trial)
    q = PchipInterpolator(t_log[new], q_log[new], axis=0, extrapolate=False)(motion.t)
    q = np.where(np.isnan(q), np.where(motion.t[:, None] < t_log[new][0], q_log[new][0], q_log[new][-1]), q)
    names = ["time"] + [f"{kind}_set_{j}" for kind in ("q", "qd", "qdd") for j in range(1, 5)]
    table = np.column_stack([motion.t, q, motion.qd, motion.qdd])
    np.savetxt(path, table, delimiter=",", header=",".join(names), comments="", fmt="%.10g")
    return replace(motion, q=q)


def _mapping(values, indent):
    pad = " " * indent
    return "".join(f"{pad}{key}: {value!r}\n" for key, value in values.items())


def trial_scenario(trial, folder, params=None, step=STEP_S):
    """Write trial `trial`'s scenario and joint table into `folder`; return the scenario's path.

    params: {"vehicle": {FMI name: value}, "manipulator": {...}} laid over the data files (an
    identification's estimates, `validate --params`).
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    start, stop = span(trial, step)
    joints_csv = folder / f"{trial.id}_joints.csv"
    motion = _MOTIONS.get(joints_csv)
    if motion is None:               # an identification replays a trial many times: its table is written once
        motion = _MOTIONS[joints_csv] = write_joint_table(trial, joints_csv)
    eta, nu = measured_state(trial, start)
    params = params or {}
    vehicle = {f"{name}_0": float(value) for name, value in zip(ETA + NU, np.concatenate([eta, nu]))}
    vehicle.update(params.get("vehicle", {}))
    water = vehicle_data()
    arm = {"joint_drive": 1, "object_mass": 0.0, "rho": water["rho"], "g": water["g"]}   # the vehicle's water
    arm.update({f"q_{j + 1}_0": float(motion.q[0, j]) for j in range(4)})
    arm.update(params.get("manipulator", {}))
    text = (f"# Hinsdale 2023 pool trial {trial.id} (hkolano/UVMS-SysID-with-EAs, MIT): the recorded joints\n"
            f"# replayed into the arm on the free vehicle, from the measured state at {start} s.\n"
            f"name: hinsdale_{trial.id}\n"
            f"start: {start}\nstop: {stop}\nstep: {step}\nmode: in-process\n"
            "algorithm: {type: gauss-seidel, order: [joints, manipulator, vehicle]}\n"
            "units:\n"
            "  joints:\n"
            f"    replay: {joints_csv.name}\n"
            "    hold: linear\n"
            "    units: {q_set_*: rad, qd_set_*: rad/s, qdd_set_*: rad/s2}\n"
            "  vehicle:\n"
            "    builtin: vehicle_no_arm\n"
            f"    data: {VEHICLE_DATA}\n"
            "    inputs: {F_c_*: 0.0, V_c_*: 0.0, payload_mass: 0.0, tau_*: 0.0}\n"
            "    parameters:\n" + _mapping(vehicle, 6) +
            "  manipulator:\n"
            "    builtin: manipulator\n"
            f"    data: {ARM_DATA}\n"
            "    inputs: {V_c_*: 0.0, grip: 0.0}\n"
            "    parameters:\n" + _mapping(arm, 6) +
            "connections:\n"
            "  - joints.* -> manipulator.*\n"
            "  - vehicle.* -> manipulator.*\n"
            "  - manipulator.F_* -> vehicle.F_m_*\n"
            "  - manipulator.M_m_* -> vehicle.M_m_*\n"
            "output:\n"
            f"  record: [{', '.join(RECORD)}]\n")
    path = folder / f"{trial.id}.yaml"
    path.write_text(text)
    return path
