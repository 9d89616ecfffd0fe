"""The adaptive controller's settings that follow its sensors (docs/robustness.md, "Settings that follow
the sensors"; the options are those of section 9 of docs/controller.md).

The pose fix of DOF k reaches the controller L_k after it was measured (its sensor's latency and the
link's) plus m steps of h that the master's exchange adds on the way, and is held for T_k = max(1/f_k, h)
until the next one: a zero-order hold adds on average half its period, A_k = 1 / (2 f_k) (0 for a fix at
every step, f_k = 0 or f_k >= 1/h). With n the steps the exchange adds around the loop beyond a sampled
controller's one:

    sample_age             true: the prediction follows each fix's age
    transport_latency[k] = L_k + m h                    the prediction's horizon beyond that age
    design_latency[k]    = L_k + A_k + n h / 2          the latency the gains are scheduled for
    dead_zone[k]         = delta_k sqrt(T_k / T*_k)     the dead zone on the low-passed velocity error

The design is the rule the realistic scenarios were tuned with (docs/robustness.md, section 4): the mean
latency of the fixes, and half the delay that Jacobi exchange adds around the loop (20 of its 40 ms). The
dead zone is a multiple of the noise that the fixes leave in nu_tilde low-passed at omega_e: white noise
of sigma per sample held for T has the low-frequency density sigma^2 T, so its low-passed deviation is
sigma sqrt(T omega_e / 2), proportional to sqrt(T). delta_k was tuned with the bluerov2 suite on the 10 ms
step (T*_k: 0.1 s, its 10 Hz position, depth and DVL fixes, on x y z; 0.01 s, its 400 Hz AHRS and gyro
sampled at every step, on phi theta psi); T_k is the longer hold of DOF k's pose and velocity groups.
"""

from ..common.clock import every_step

TUNED_DEAD_ZONE = (0.004, 0.004, 0.004, 0.001, 0.001, 0.001)   # m/s, rad/s: ~3.5 sigma (docs/robustness.md)
TUNED_HOLD = (0.1, 0.1, 0.1, 0.01, 0.01, 0.01)                 # s: the holds they were tuned with
VELOCITY_GROUPS = ("velocity",) * 3 + ("rates",) * 3             # of u v w p q r


def mean_age(rate, h):
    """A_k: the mean age of a fix held at `rate` Hz on a step h (0: a fix at every step)."""
    return 0.0 if every_step(rate, h) else 0.5 / rate


def hold(rate, h):
    """T_k: how long a fix at `rate` Hz is held on a step h (h: a fix at every step)."""
    return h if every_step(rate, h) else 1.0 / rate


def controller_settings(rates, latencies, pose_groups, h, measurement_steps, loop_steps):
    """{parameter: value} of the adaptive controller for the suite (`rates`, `latencies`: per group, Hz and s;
    `pose_groups`: the group of each pose DOF x y z phi theta psi)."""
    settings = {"sample_age": True}
    for k, group in enumerate(pose_groups, start=1):
        settings[f"transport_latency[{k}]"] = round(latencies[group] + measurement_steps * h, 12)
    for k, group in enumerate(pose_groups, start=1):
        settings[f"design_latency[{k}]"] = round(latencies[group] + mean_age(rates[group], h) + loop_steps * h / 2, 12)
    for k, (group, velocity) in enumerate(zip(pose_groups, VELOCITY_GROUPS), start=1):
        held = max(hold(rates[group], h), hold(rates[velocity], h))
        settings[f"dead_zone[{k}]"] = round(TUNED_DEAD_ZONE[k - 1] * (held / TUNED_HOLD[k - 1]) ** 0.5, 9)
    return settings
