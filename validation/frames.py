"""Frames: the pool's motion capture (z-up world, FLU body) to the model's NED world and FRD body.

Quaternions are (x, y, z, w), unit, q and -q the same rotation; R(q) maps body to world. Euler angles
are zyx (roll phi, pitch theta, yaw psi): R = Rz(psi) Ry(theta) Rx(phi). The pool's world x, y are
arbitrary (its own frame): only heave, z, and the attitude compare with the model.

With F = Rx(pi) = diag(1, -1, -1) (x kept, y and z flipped):
    p_NED = F p_zup,    R_NED<-FRD = F R_zup<-FLU F,
so for the same motion phi_FRD = phi_FLU, theta_FRD = -theta_FLU, psi_FRD = -psi_FLU.
"""
import numpy as np

F = np.diag([1.0, -1.0, -1.0])      # Rx(pi)


def quat_to_matrix(q):
    """R (..., 3, 3) of unit quaternions q (..., 4) = (x, y, z, w):
    R = I + 2 w [v]x + 2 [v]x^2, v = (x, y, z) (q is normalised first)."""
    q = np.asarray(q, float)
    x, y, z, w = np.moveaxis(q / np.linalg.norm(q, axis=-1, keepdims=True), -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)], -2)


def matrix_to_quat(R):
    """Unit quaternions (..., 4) = (x, y, z, w) of rotation matrices R (..., 3, 3), w >= 0: the largest of
    4w^2 = 1 + tr R, 4x^2 = 1 + R11 - R22 - R33, ... chosen for accuracy, the others from the off-diagonal."""
    R = np.asarray(R, float)
    m = R.reshape(-1, 3, 3)
    tr = np.trace(m, axis1=1, axis2=2)
    s = (1 + m[:, 0, 0] - m[:, 1, 1] - m[:, 2, 2], 1 - m[:, 0, 0] + m[:, 1, 1] - m[:, 2, 2],
         1 - m[:, 0, 0] - m[:, 1, 1] + m[:, 2, 2], 1 + tr)
    a = {(0, 1): m[:, 1, 0] + m[:, 0, 1], (0, 2): m[:, 0, 2] + m[:, 2, 0], (1, 2): m[:, 2, 1] + m[:, 1, 2],
         (0, 3): m[:, 2, 1] - m[:, 1, 2], (1, 3): m[:, 0, 2] - m[:, 2, 0], (2, 3): m[:, 1, 0] - m[:, 0, 1]}
    k = np.argmax(np.stack(s, -1), -1)
    q = np.empty((len(m), 4))
    for i in range(4):
        rows = k == i
        r = 2 * np.sqrt(np.maximum(s[i][rows], 1e-300))
        for j in range(4):
            q[rows, j] = r / 4 if j == i else a[tuple(sorted((i, j)))][rows] / r
    q *= np.where(q[:, 3:] < 0, -1.0, 1.0)
    return q.reshape(R.shape[:-2] + (4,))


def euler_to_matrix(euler):
    """R = Rz(psi) Ry(theta) Rx(phi) (..., 3, 3) of zyx Euler angles (..., 3) = (phi, theta, psi), rad."""
    phi, theta, psi = np.moveaxis(np.asarray(euler, float), -1, 0)
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    return np.stack([
        np.stack([cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf], -1),
        np.stack([sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf], -1),
        np.stack([-st, ct * sf, ct * cf], -1)], -2)


def matrix_to_euler(R):
    """zyx Euler angles (..., 3) = (phi, theta, psi) of R = Rz(psi) Ry(theta) Rx(phi):
    phi = atan2(R32, R33), theta = -asin(R31), psi = atan2(R21, R11); theta in [-pi/2, pi/2]."""
    R = np.asarray(R, float)
    return np.stack([np.arctan2(R[..., 2, 1], R[..., 2, 2]), -np.arcsin(np.clip(R[..., 2, 0], -1.0, 1.0)),
                     np.arctan2(R[..., 1, 0], R[..., 0, 0])], -1)


def quat_to_euler(q):
    """zyx Euler angles (phi, theta, psi) of quaternions (x, y, z, w): matrix_to_euler(quat_to_matrix(q))."""
    return matrix_to_euler(quat_to_matrix(q))


def zup_to_ned(p):
    """p_NED = F p_zup = (x, -y, -z): NED position (..., 3) of a z-up world position (m)."""
    return np.asarray(p, float) @ F


def flu_to_frd(R):
    """R_NED<-FRD = F R_zup<-FLU F (..., 3, 3): world and body each with y and z flipped."""
    return F @ np.asarray(R, float) @ F


def flu_quat_to_frd(q):
    """The FRD/NED quaternion of a FLU/z-up one, (x, y, z, w) -> (x, -y, -z, w): F R(q) F = R(F v, w)."""
    return np.asarray(q, float) * np.array([1.0, -1.0, -1.0, 1.0])


def ned_pose(mocap):
    """(p_NED (N, 3) m, euler_FRD (N, 3) rad) of a Mocap log: zup_to_ned(position), and the zyx angles
    (phi, theta, psi) of R_NED<-FRD = F R(q) F."""
    return zup_to_ned(mocap.position), quat_to_euler(flu_quat_to_frd(mocap.quat))


def continuous(q):
    """Quaternions (N, 4) with signs chosen so that consecutive ones have q_k . q_{k-1} >= 0."""
    q = np.array(q, float)
    flips = np.concatenate([[1.0], np.where(np.einsum("ij,ij->i", q[1:], q[:-1]) < 0, -1.0, 1.0)])
    return q * np.cumprod(flips)[:, None]


def interpolate_quat(times, t, q, method="linear"):
    """Quaternions (M, 4) at `times` from samples q (N, 4) at increasing t (N,), made sign-continuous first.
    'linear': component-wise q = (1 - s) q_k + s q_k+1, renormalised; 'slerp':
    q = sin((1 - s) a) / sin a q_k + sin(s a) / sin a q_k+1, cos a = q_k . q_k+1; s = (time - t_k) / (t_k+1 - t_k).
    Times outside [t_0, t_N-1] take the end sample."""
    q, times = continuous(q), np.asarray(times, float)
    k = np.clip(np.searchsorted(t, times, side="right") - 1, 0, len(t) - 2)
    s = np.clip((times - t[k]) / (t[k + 1] - t[k]), 0.0, 1.0)[:, None]
    q0, q1 = q[k], q[k + 1]
    if method == "linear":
        out = (1 - s) * q0 + s * q1
    elif method == "slerp":
        a = np.arccos(np.clip(np.einsum("ij,ij->i", q0, q1), -1.0, 1.0))[:, None]
        small = a < 1e-9
        sa = np.where(small, 1.0, np.sin(a))
        out = np.where(small, (1 - s) * q0 + s * q1, (np.sin((1 - s) * a) * q0 + np.sin(s * a) * q1) / sa)
    else:
        raise ValueError(f"method is 'linear' or 'slerp', not {method!r}")
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def interpolate_attitude(times, trial, method="linear", frame="NED"):
    """zyx Euler angles (M, 3) = (phi, theta, psi), rad, of the trial's mocap attitude at `times` (s, trial
    clock): the quaternion interpolated (interpolate_quat) then turned into angles; frame 'NED' (FRD body,
    the model's) or 'FLU' (the file's own frames)."""
    q = interpolate_quat(times, trial.mocap.t, trial.mocap.quat, method)
    if frame == "NED":
        q = flu_quat_to_frd(q)
    elif frame != "FLU":
        raise ValueError(f"frame is 'NED' or 'FLU', not {frame!r}")
    return quat_to_euler(q)
