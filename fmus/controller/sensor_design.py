"""The adaptive controller's settings that follow its sensors (docs/robustness.md, "Settings that follow
the sensors"; the options are those of section 9 of docs/controller.md).

The pose fix of DOF k reaches the controller L_k after it was measured (its sensor's latency and the
link's) plus m steps of h that the master's exchange adds on the way, and is held for 1/f_k until the next
fix: a zero-order hold adds on average half its period, A_k = 1 / (2 f_k) (0 for a fix at every step,
f_k = 0 or f_k >= 1/h). With n the steps the exchange adds around the loop beyond a sampled controller's one:

    sample_age             true: the prediction follows each fix's age
    transport_latency[k] = L_k + m h                    the prediction's horizon beyond that age
    design_latency[k]    = L_k + A_k + n h / 2          the latency the gains are scheduled for

The last is the rule the realistic scenarios were tuned with (docs/robustness.md, section 4): the mean
latency of the fixes, and half the delay that Jacobi exchange adds around the loop (20 of its 40 ms).
"""


def mean_age(rate, h):
    """A_k: the mean age of a fix held at `rate` Hz on a step h (0: a fix at every step)."""
    return 0.0 if rate == 0.0 or rate * h >= 1.0 else 0.5 / rate


def controller_settings(rates, latencies, pose_groups, h, measurement_steps, loop_steps):
    """{parameter: value} of the adaptive controller for the suite (`rates`, `latencies`: per group, Hz and s;
    `pose_groups`: the group of each pose DOF x y z phi theta psi)."""
    settings = {"sample_age": True}
    for k, group in enumerate(pose_groups, start=1):
        settings[f"transport_latency[{k}]"] = round(latencies[group] + measurement_steps * h, 12)
    for k, group in enumerate(pose_groups, start=1):
        settings[f"design_latency[{k}]"] = round(latencies[group] + mean_age(rates[group], h) + loop_steps * h / 2, 12)
    return settings
