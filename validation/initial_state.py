"""Where a replayed trial starts, and the vehicle's state there, estimated from the motion capture.

A trial's log starts while the vehicle may still be in a diver's hands: in some it is pushed down in
the first seconds (heave accelerations of 0.7-2 m/s^2, where the free vehicle's stay below 0.25 even
while the arm moves). The replay starts at the release: HAND_S after the last time before the arm
starts at which |z_ddot| > HAND_ACCELERATION (z smoothed by a Savitzky-Golay filter, SMOOTH_S, second
order), or at the log's start when there is none (a baseline, whose arm never starts: within its first
BASELINE_SEARCH_S). It starts from the measured state (not from rest): pose and velocity at t0 from a quadratic
fitted by least squares to the first FIT_S of the NED position and of the zyx angles (the quaternion
interpolated at the fit's times, frames.interpolate_attitude), differentiated at t0, then
    nu_1 = R(eta)^T p_dot                                   (eq 2 inverted: linear velocity, body)
    nu_2 = T(eta)^-1 Theta_dot:  p = phi_dot - psi_dot s(theta)
                                 q = theta_dot c(phi) + psi_dot c(theta) s(phi)
                                 r = -theta_dot s(phi) + psi_dot c(theta) c(phi)
except that the angular rates come from the IMU's gyro where its log covers t0 (FLU body: nu_2 =
(p, -q, -r) of it, interpolated at t0): the motion capture's angles carry glitches of a few degrees that
a 0.4 s fit turns into a swing the vehicle did not have (the gyro and the smoothed mocap rates agree
with slope 0.95-1.0 in roll and pitch on the dev trials).
"""
import numpy as np
from scipy.signal import savgol_filter

from .frames import euler_to_matrix, interpolate_attitude, zup_to_ned

FIT_S = 0.4           # s of the record fitted at the start
FIT_RATE_HZ = 100.0   # the fit's sample times
HAND_ACCELERATION = 0.3   # m/s^2: a heave acceleration no free vehicle reaches here (module docstring)
HAND_S = 0.3          # s after the last such acceleration
SMOOTH_S = 0.4        # s, the Savitzky-Golay window
GYRO_HOLD_S = 0.1     # s: the gyro's first sample stands for t0 this much before it (20 Hz)
BASELINE_SEARCH_S = 10.0  # s searched for the release when the arm never starts (a baseline)


def release_time(trial, first=None):
    """The time (s, trial clock) the vehicle is free from: see the module docstring; `first` is the
    earliest time considered (default the log's start)."""
    m = trial.mocap
    first = m.t[0] if first is None else first
    end = trial.start_time if trial.start_time is not None else first + BASELINE_SEARCH_S
    grid = np.arange(first, max(end, first + 2 * SMOOTH_S), 0.01)
    z = np.interp(grid, m.t, m.position[:, 2])
    window = int(round(SMOOTH_S / 0.01)) | 1
    if len(grid) <= window:
        return float(first)
    a = savgol_filter(z, window, 2, deriv=2, delta=0.01)
    hand = np.nonzero(np.abs(a) > HAND_ACCELERATION)[0]
    return float(first) if not len(hand) else float(min(grid[hand[-1]] + HAND_S, end))


def _value_and_rate(times, values):
    """(value, rate) at times[0] of a quadratic least-squares fit to values (M, k) at times (M,)."""
    tau = times - times[0]
    basis = np.column_stack([np.ones_like(tau), tau, tau * tau])
    coef, *_ = np.linalg.lstsq(basis, values, rcond=None)
    return coef[0], coef[1]


def measured_state(trial, t0):
    """(eta (6,), nu (6,)) of the vehicle at t0 (s, trial clock), NED / FRD at the mocap's body origin."""
    times = t0 + np.arange(0.0, FIT_S + 1e-9, 1.0 / FIT_RATE_HZ)
    position = zup_to_ned(np.column_stack([np.interp(times, trial.mocap.t, trial.mocap.position[:, i])
                                           for i in range(3)]))
    angles = interpolate_attitude(times, trial)
    angles[:, 2] = np.unwrap(angles[:, 2])
    p0, p_dot = _value_and_rate(times, position)
    a0, a_dot = _value_and_rate(times, angles)
    phi, theta, psi = a0
    nu_1 = euler_to_matrix(a0).T @ p_dot
    phi_dot, theta_dot, psi_dot = a_dot
    nu_2 = np.array([phi_dot - psi_dot * np.sin(theta),
                     theta_dot * np.cos(phi) + psi_dot * np.cos(theta) * np.sin(phi),
                     -theta_dot * np.sin(phi) + psi_dot * np.cos(theta) * np.cos(phi)])
    gyro = trial.imu
    if gyro.t[0] - GYRO_HOLD_S <= t0 <= gyro.t[-1]:
        nu_2 = np.array([1.0, -1.0, -1.0]) * np.array([np.interp(t0, gyro.t, gyro.angvel[:, i]) for i in range(3)])
    psi = (psi + np.pi) % (2 * np.pi) - np.pi
    return np.array([*p0, phi, theta, psi]), np.concatenate([nu_1, nu_2])
