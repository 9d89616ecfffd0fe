"""One trial's record: our replay and the authors' simulation scored against the motion capture
(score.py), the joint replay's error, the static trim error, the flags (docs/validation.md, "Scores")."""
import numpy as np
from scipy.interpolate import PchipInterpolator

from .checks import flags
from .frames import interpolate_attitude, zup_to_ned
from .score import attitude_score, heave_rmse, joint_replay_error, still_window, trim_error
from .trial_scenario import joint_samples


def measured_attitude(trial):
    """times -> (phi, theta) of the mocap (NED/FRD): the quaternion interpolated, then Euler angles."""
    def sample(times):
        angles = interpolate_attitude(times, trial)
        return angles[:, 0], angles[:, 1]
    return sample


def _column(columns, rows, name):
    return rows[:, columns.index(name)]


def _z_measured(trial, times):
    return np.interp(times, trial.mocap.t, zup_to_ned(trial.mocap.position)[:, 2])


def evaluate(trial, columns, rows, trim=None):
    """The trial's record (a JSON-able dict). `trim`: (phi, theta) rad of the model's static equilibrium
    in the trial's start pose, for the trim error."""
    measured = measured_attitude(trial)
    t = rows[:, 0]          # the replay's span: from the release, the mocap's longest clean stretch
    phi, theta = _column(columns, rows, "vehicle.phi"), _column(columns, rows, "vehicle.theta")
    z, z_meas = _column(columns, rows, "vehicle.z"), _z_measured(trial, t)
    ours = attitude_score(t, phi, theta, measured).as_dict()
    ours["heave_rmse"] = round(heave_rmse(t, z, z_meas), 4)
    ours["rise_m"] = round(float(z[0] - z[-1]), 4)
    xy = np.column_stack([_column(columns, rows, "vehicle.x"), _column(columns, rows, "vehicle.y")])
    xy_meas = np.column_stack([np.interp(t, trial.mocap.t, trial.mocap.position[:, i]) for i in range(2)])
    ours["drift_m"] = round(float(np.linalg.norm(xy[-1] - xy[0])), 4)       # horizontal: reported, not fitted
    record = {"id": trial.id, "family": trial.family, "status": "ok", "arm_start_s": trial.start_time,
              "scored_s": [round(float(t[0]), 3), round(float(t[-1]), 3)], "ours": ours,
              "measured": {"rise_m": round(float(z_meas[0] - z_meas[-1]), 4),
                           "drift_m": round(float(np.linalg.norm(xy_meas[-1] - xy_meas[0])), 4)},
              "flags": [line.removeprefix(f"{trial.id}: ") for line in flags(trial)]}
    sim = trial.authors_sim
    if sim is not None:
        inside = (t >= sim.t[0]) & (t <= sim.t[-1])
        their_phi, their_theta = authors_attitude(sim, t[inside])
        record["theirs"] = attitude_score(t[inside], their_phi, their_theta, measured).as_dict()
    q_model = np.column_stack([_column(columns, rows, f"manipulator.q_{j}") for j in range(1, 5)])
    t_log, q_log, new = joint_samples(trial)      # the log's samples that carry information
    t_log, q_log = t_log[new], q_log[new]
    record_q = PchipInterpolator(t_log, q_log, axis=0, extrapolate=False)   # the record between its samples
    rms, worst = joint_replay_error(t, q_model, record_q)
    record["joints"] = {"rms_deg": round(rms, 4), "max_deg": round(worst, 4)}
    if t[0] > trial.mocap.t[0] + 0.5:
        record["flags"].append(f"released at {t[0]:.2f} s: replayed and scored from there")
    if t_log[0] > t[0] + 0.5 or t_log[-1] < t[-1] - 0.5:
        record["flags"].append(f"the joint log covers {t_log[0]:.2f}-{t_log[-1]:.2f} s of the replay's "
                               f"{t[0]:.2f}-{t[-1]:.2f} s: its end values held outside")
    window = still_window(t[0], trial.start_time)
    if trim is not None and window is not None:
        roll, pitch = trim_error(window, trim[0], trim[1], measured)
        record["trim"] = {"roll_deg": round(roll, 4), "pitch_deg": round(pitch, 4),
                          "window_s": [round(window[0], 3), round(window[1], 3)]}
    return record


def authors_attitude(sim, times):
    """The authors' simulated roll and pitch at `times` in NED/FRD. Their simulated attitude is qs1..qs3
    (roll, pitch, yaw: FLU zyx angles; phi kept, theta negated, frames.py); the file's `roll` and `pitch`
    columns are NOT the simulation: they are the IMU's measured angles at the simulation's times (equal
    to 0.1 deg, docs/validation.md)."""
    return np.interp(times, sim.t, sim.qs[:, 0]), -np.interp(times, sim.t, sim.qs[:, 1])


def residuals(trial, columns, rows, rate_hz=None, heave_scale=None):
    """The identification's residuals of one replay (identification.py): pitch and roll errors (deg) and
    the heave displacement error / heave_scale, at rate_hz over the replay's span."""
    from .identification import HEAVE_SCALE, RATE_HZ

    rate_hz, heave_scale = rate_hz or RATE_HZ, heave_scale or HEAVE_SCALE
    times = rows[:, 0]
    t = np.arange(times[0], times[-1] + 1e-9, 1.0 / rate_hz)
    m_phi, m_theta = measured_attitude(trial)(t)
    phi, theta, z = (np.interp(t, times, _column(columns, rows, f"vehicle.{n}")) for n in ("phi", "theta", "z"))
    z_m = _z_measured(trial, t)
    return np.concatenate([np.degrees(theta - m_theta), np.degrees(phi - m_phi),
                           ((z - z[0]) - (z_m - z_m[0])) / heave_scale])


def attitude_rmse(record):
    """(pitch RMSE, roll RMSE) of a record, deg."""
    return record["ours"]["pitch_rmse"], record["ours"]["roll_rmse"]
