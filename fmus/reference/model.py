"""Reference flight path for sampling (section 3.4, section 4): eta_r(t) and its first two derivatives.

Phases: commissioning hold at the start; rectilinear approach down to a point above the object, bow
pitched down towards it; pause while the object is seized; backward retreat along the same line to the
start; turn on the spot (yaw) to head back. Every motion is a rest-to-rest quintic smooth step, so
position, velocity and acceleration are continuous everywhere (docs/reference.md). The evaluation is
one `@kernel` (fmus/common/jit.py), path_point, which calls the smooth-step kernel (fmus/common/profiles.py).
"""
import numpy as np

from ..common.jit import kernel
from ..common.profiles import smooth_step

# Phase timings (s) of the two missions of section 4: the pause holds the mass step.
PRESETS = {
    "mass_1kg": {},                               # the defaults: pause [60, 80] s holds t = 71 s
    "mass_2p25kg": {"hold_time": 4.0, "approach_time": 22.0, "pause_time": 20.0,
                    "retreat_time": 30.0},        # pause [26, 46] s holds t = 31 s (figure 6)
}


@kernel
def path_point(t, eta0, t0, T, A, out):
    """Section 3.4: out = [eta_r, eta_r_dot, eta_r_ddot] (3, 6) at t, eta_r = eta0 + sum_k A_k s(tau_k),
    eta_r_dot = sum_k A_k s'(tau_k) / T_k, eta_r_ddot = sum_k A_k s''(tau_k) / T_k^2, tau_k = (t - t0_k) / T_k."""
    for j in range(6):
        out[0, j], out[1, j], out[2, j] = 0.0, 0.0, 0.0
    for k in range(t0.shape[0]):
        s, ds, dds = smooth_step((t - t0[k]) / T[k])
        ds = ds / T[k]
        dds = dds / (T[k] * T[k])
        for j in range(6):
            out[0, j] += s * A[k, j]
            out[1, j] += ds * A[k, j]
            out[2, j] += dds * A[k, j]
    for j in range(6):
        out[0, j] = eta0[j] + out[0, j]


class SamplingPath:
    """eta_r(t) = eta_0 + sum_k a_k s((t - t_k) / T_k), a sum of five smooth steps.

    Geometry: start = (x, y, z) NED of the upper starting point (z down); heading = yaw psi_0 along the
    approach (rad); approach_run / approach_drop = horizontal / vertical (down) travel to the pick-up
    point; pitch = theta_r held while approaching and paused (rad, negative = bow down); turn_angle =
    yaw turned on the spot at the end (rad). Timing (s): hold_time, approach_time, pause_time,
    retreat_time, turn_time; pitch_time is the duration of the pitch change at the start of the approach
    and at the end of the retreat.

    Attributes: joint_times (sorted starts and ends of the steps), pause_interval (start, end),
    end_time (end of the turn), length (distance covered, 2 |P_1 - P_0|), eta0 (the start pose).
    """

    def __init__(self, start=(0.0, 0.0, 2.0), heading=0.0, approach_run=4.4, approach_drop=3.3,
                 pitch=np.radians(-15.0), turn_angle=np.pi, hold_time=5.0, approach_time=55.0,
                 pause_time=20.0, retreat_time=40.0, turn_time=20.0, pitch_time=10.0):
        durations = dict(hold_time=hold_time, approach_time=approach_time, pause_time=pause_time,
                         retreat_time=retreat_time, turn_time=turn_time, pitch_time=pitch_time)
        for name, value in durations.items():
            if not value > 0.0:
                raise ValueError(f"{name} must be > 0, got {value}")
        if pitch_time > min(approach_time, retreat_time):
            raise ValueError("pitch_time must not exceed approach_time or retreat_time")
        if not abs(pitch) < np.radians(60.0):
            raise ValueError("|pitch| must stay below 60 deg (far from the Euler-angle singularity)")
        self.eta0 = np.array([*start, 0.0, 0.0, heading], dtype=float)
        self.length = 2.0 * np.hypot(approach_run, approach_drop)
        travel = np.array([approach_run * np.cos(heading), approach_run * np.sin(heading), approach_drop,
                           0.0, 0.0, 0.0])
        e_theta, e_psi = np.eye(6)[4], np.eye(6)[5]
        t_approach = hold_time
        t_pause = t_approach + approach_time
        t_retreat = t_pause + pause_time
        t_turn = t_retreat + retreat_time
        # (start time, duration, amplitude) of each smooth step
        steps = [(t_approach, approach_time, travel),
                 (t_approach, pitch_time, pitch * e_theta),
                 (t_retreat, retreat_time, -travel),
                 (t_turn - pitch_time, pitch_time, -pitch * e_theta),
                 (t_turn, turn_time, turn_angle * e_psi)]
        self._t0 = np.array([s[0] for s in steps])
        self._T = np.array([s[1] for s in steps])
        self._A = np.array([s[2] for s in steps])
        self.pause_interval = (t_pause, t_retreat)
        self.end_time = t_turn + turn_time
        self.joint_times = sorted({float(t) for t in np.concatenate([self._t0, self._t0 + self._T])})

    @classmethod
    def from_preset(cls, name, **overrides):
        """The path of a section-4 mission ("mass_1kg" or "mass_2p25kg"), with any parameter overridden."""
        if name not in PRESETS:
            raise ValueError(f"unknown preset {name!r}; choose one of {sorted(PRESETS)}")
        return cls(**{**PRESETS[name], **overrides})

    def evaluate(self, t):
        """[eta_r, eta_r_dot, eta_r_ddot] at time t, a new array (3, 6)."""
        out = np.empty((3, 6))
        path_point(float(t), self.eta0, self._t0, self._T, self._A, out)
        return out
