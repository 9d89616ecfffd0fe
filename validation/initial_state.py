"""The vehicle's state at the start of a replayed trial, estimated from the motion capture.

The trial starts where the vehicle was let go: it swings, and some trials start with it pushed down.
The replay starts from the measured state (not from rest): pose and velocity at t0 from a quadratic
fitted by least squares to the first FIT_S of the NED position and of the zyx angles (the quaternion
interpolated at the fit's times, frames.interpolate_attitude), differentiated at t0, then
    nu_1 = R(eta)^T p_dot                                   (eq 2 inverted: linear velocity, body)
    nu_2 = T(eta)^-1 Theta_dot:  p = phi_dot - psi_dot s(theta)
                                 q = theta_dot c(phi) + psi_dot c(theta) s(phi)
                                 r = -theta_dot s(phi) + psi_dot c(theta) c(phi)
"""
import numpy as np

from .frames import euler_to_matrix, interpolate_attitude, zup_to_ned

FIT_S = 0.4           # s of the record fitted at the start
FIT_RATE_HZ = 100.0   # the fit's sample times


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
    psi = (psi + np.pi) % (2 * np.pi) - np.pi
    return np.array([*p0, phi, theta, psi]), np.concatenate([nu_1, nu_2])
