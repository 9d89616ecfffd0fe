"""The arm's recorded motion as the model's prescribed joint motion q, qd, qdd on a uniform grid.

The model's joints are q_1..q_4 = axis_e, axis_d, axis_c, axis_b as recorded (same zero and sign),
plus `offsets` (rad, default zero); axis_a, the jaw, is not modelled (Joints.pos keeps it).

The joint log repeats a message's values until the next one arrives (about 60 % of its rows); only
the first row of each run of equal positions is kept. Each joint is then fitted with a quintic
smoothing spline (scipy UnivariateSpline, k = 5, so qdd is smooth) whose residual sum of squares is
s = n sigma^2, sigma the encoder's noise estimated from the second differences of the kept samples:
    sigma^2 = mean((q_k+1 - 2 q_k + q_k-1)^2) / 6     (white noise: var(d^2 q) = 6 sigma^2).
The motion adds to d^2 q, so this sigma errs on the smooth side (a median-based estimate is zero on
these quantised, mostly still logs and overfits them: velocity errors of rad/s).
"""
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.interpolate import UnivariateSpline

MODEL_AXES = (4, 3, 2, 1)       # q_1..q_4 = axis_e, axis_d, axis_c, axis_b (columns of Joints.pos)
COLUMNS = (("time",) + tuple(f"q_{i}" for i in range(1, 5)) + tuple(f"qd_{i}" for i in range(1, 5))
           + tuple(f"qdd_{i}" for i in range(1, 5)))


@dataclass(frozen=True)
class PrescribedMotion:
    t: np.ndarray               # (M,) s, trial clock, uniform
    q: np.ndarray               # (M, 4) rad, q_1..q_4
    qd: np.ndarray              # (M, 4) rad/s
    qdd: np.ndarray             # (M, 4) rad/s^2
    noise: np.ndarray           # (4,) rad, the encoder noise sigma the smoothing used
    position_rms: np.ndarray    # (4,) rad, RMS of recorded position - spline at the kept samples
    velocity_rms: np.ndarray    # (4,) rad/s, RMS of recorded velocity - spline derivative there

    def write_csv(self, path):
        """`time,q_1..q_4,qd_1..qd_4,qdd_1..qdd_4`, one row a grid time."""
        table = np.column_stack([self.t, self.q, self.qd, self.qdd])
        np.savetxt(Path(path), table, delimiter=",", header=",".join(COLUMNS), comments="", fmt="%.9g")


def model_joints(joints, offsets=(0.0, 0.0, 0.0, 0.0)):
    """(t (N,), q (N, 4), qd (N, 4)) of a Joints log: q_i = axis of q_i + offsets[i], qd_i its velocity."""
    return joints.t, joints.pos[:, MODEL_AXES] + np.asarray(offsets, float), joints.vel[:, MODEL_AXES]


def fresh_samples(t, q):
    """Mask of the rows that start a run of equal positions and advance the time (the new messages)."""
    new = np.ones(len(t), bool)
    new[1:] = np.any(q[1:] != q[:-1], axis=1) & (np.diff(t) > 0)
    return new


def noise_sigma(q):
    """Per column of q (N, k): sqrt(mean(d^2 q ^2) / 6), the white-noise sigma of the samples."""
    return np.sqrt(np.mean(np.diff(q, 2, axis=0) ** 2, axis=0) / 6.0)


def smooth(t, y, sigma):
    """A quintic UnivariateSpline of y(t) with residual sum of squares len(y) sigma^2."""
    return UnivariateSpline(t, y, k=5, s=len(y) * max(float(sigma), 1e-9) ** 2)


def prescribed_motion(joints, rate=200.0, offsets=(0.0, 0.0, 0.0, 0.0), span=None):
    """A PrescribedMotion of the joint log on the grid t_0, t_0 + 1/rate, ... <= t_end (s, trial clock);
    `span` (t_0, t_end) defaults to the log's."""
    t, q, qd = model_joints(joints, offsets)
    new = fresh_samples(t, q)
    t, q, qd = t[new], q[new], qd[new]
    sigma = noise_sigma(q)
    splines = [smooth(t, q[:, i], sigma[i]) for i in range(4)]
    t0, t1 = span if span is not None else (t[0], t[-1])
    grid = t0 + np.arange(int(np.floor((t1 - t0) * rate + 1e-9)) + 1) / rate
    values = [np.column_stack([s.derivative(n)(grid) if n else s(grid) for s in splines]) for n in range(3)]
    pos_rms = np.sqrt(np.mean((np.column_stack([s(t) for s in splines]) - q) ** 2, axis=0))
    vel_rms = np.sqrt(np.mean((np.column_stack([s.derivative()(t) for s in splines]) - qd) ** 2, axis=0))
    return PrescribedMotion(grid, *values, sigma, pos_rms, vel_rms)
