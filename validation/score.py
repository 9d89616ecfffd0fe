"""Scoring a replayed trial against its measurement: attitude and heave errors, the best time shift, the
joint replay's error and the static trim error (docs/validation.md, "Scores").

Every function takes arrays already on one clock (the trial's own, the motion capture's `time_secs`).
The measured attitude is sampled at the simulation's times as the data set's authors did (their
alignment: the mocap quaternion interpolated linearly at the simulation's times, then turned into Euler
angles); `measured` is that sampling, a callable times -> (phi, theta) in rad, NED/FRD.
"""
from dataclasses import dataclass

import numpy as np

SHIFTS_S = np.round(np.arange(-2.0, 2.0 + 1e-9, 0.02), 10)   # time shifts searched, s (model later: > 0)
STILL_MARGIN_S = 0.2      # the trim window ends this long before the arm starts
STILL_MIN_S = 1.0         # a trim window shorter than this is not scored


def rmse(error):
    """Root mean square of an error series (NaN-free)."""
    error = np.asarray(error, dtype=float)
    return float(np.sqrt(np.mean(error * error))) if error.size else float("nan")


@dataclass
class AttitudeScore:
    """Pitch and roll errors of a model over the scored times, in degrees."""
    pitch_rmse: float
    pitch_max: float
    roll_rmse: float
    roll_max: float
    shift_s: float            # the time shift s minimising the pitch RMSE: model(t) against measured(t - s)
    pitch_rmse_shifted: float
    roll_rmse_shifted: float

    def as_dict(self):
        return {k: round(v, 4) for k, v in self.__dict__.items()}


def attitude_score(times, phi, theta, measured, shifts=SHIFTS_S):
    """Errors of the model's (phi, theta)(times) against measured(times), rad in, degrees out.

    The best shift s (a model late by s matches measured(t - s)) is searched over `shifts` on the times
    where the shifted measurement exists.
    """
    times = np.asarray(times, dtype=float)
    m_phi, m_theta = measured(times)
    e_pitch, e_roll = np.degrees(theta - m_theta), np.degrees(phi - m_phi)
    best = (np.inf, 0.0, np.nan)
    for shift in shifts:
        inside = (times - shift >= times[0]) & (times - shift <= times[-1])
        if inside.sum() < 0.5 * times.size:
            continue
        s_phi, s_theta = measured(times[inside] - shift)
        pitch = rmse(np.degrees(theta[inside] - s_theta))
        if pitch < best[0]:
            best = (pitch, float(shift), rmse(np.degrees(phi[inside] - s_phi)))
    return AttitudeScore(rmse(e_pitch), float(np.max(np.abs(e_pitch))), rmse(e_roll),
                         float(np.max(np.abs(e_roll))), best[1], best[0], best[2])


def heave_rmse(times, z_model, z_measured):
    """RMSE of the heave displacement from the first scored time, m: (z - z(t0)) of model and measurement
    (NED, down positive)."""
    return rmse((z_model - z_model[0]) - (z_measured - z_measured[0]))


def joint_replay_error(times_model, q_model, q_record):
    """Largest RMS and largest absolute difference (deg) over the joints between the model's joints
    q_model (n, 4) at its communication points times_model and the record there: q_record(times) (m, 4),
    the log's interpolant, called on the times inside its own span."""
    recorded = q_record(times_model)
    inside = np.all(np.isfinite(recorded), axis=1)
    error = np.degrees(q_model[inside] - recorded[inside])
    return (float(max(rmse(error[:, j]) for j in range(error.shape[1]))),
            float(np.max(np.abs(error))) if error.size else float("nan"))


def still_window(t_first, arm_start):
    """(t0, t1) of the measurement before the arm moves, or None when it is shorter than STILL_MIN_S."""
    if arm_start is None:
        return None
    t1 = arm_start - STILL_MARGIN_S
    return (t_first, t1) if t1 - t_first >= STILL_MIN_S else None


def trim_error(window, trim_phi, trim_theta, measured, rate_hz=50.0):
    """(roll, pitch) error in degrees of the model's static trim against the mean measured attitude
    over `window` (the vehicle swings after its release: the mean is the estimate of its rest)."""
    times = np.arange(window[0], window[1], 1.0 / rate_hz)
    m_phi, m_theta = measured(times)
    return float(np.degrees(trim_phi - np.mean(m_phi))), float(np.degrees(trim_theta - np.mean(m_theta)))


def summarise(rows, keys):
    """Mean of each key over the rows that have a finite value for it."""
    out = {}
    for key in keys:
        values = [row[key] for row in rows if row.get(key) is not None and np.isfinite(row[key])]
        out[key] = round(float(np.mean(values)), 4) if values else None
    return out
