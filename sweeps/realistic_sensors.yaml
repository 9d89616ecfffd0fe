# Precision against the sensor suite (issue 18): the realistic 1 kg mission with the navigation unit's
# position and velocity groups sampled every step (100 Hz, white noise of the same sigma, no hold), at
# 10 Hz (the bluerov2 preset) or at 5 Hz (held), under the adaptive controller and under the PID baseline
# (6 full missions, the axes zipped: each controller with each suite). With fresh, unheld fixes the
# observer's k_n is 2: its amplification of the noisy demand (docs/observer.md, "Limits") clips single steps
# of the thrusters' references at k_n = 6 (docs/robustness.md, section 5).
name: realistic_sensors
description: tracking against the position and velocity sample rate, both controllers
combine: zip
grid:
  controller:
    key: base
    values: [../scenarios/sampling_1kg_realistic.yaml, ../scenarios/sampling_1kg_realistic.yaml,
             ../scenarios/sampling_1kg_realistic.yaml, ../scenarios/sampling_1kg_realistic_pid.yaml,
             ../scenarios/sampling_1kg_realistic_pid.yaml, ../scenarios/sampling_1kg_realistic_pid.yaml]
    labels: [adaptive, adaptive, adaptive, PID, PID, PID]
  rate_position_hz:                             # 0: every communication step (100 Hz)
    key: units.navigation.parameters.rate_position
    values: [0.0, 10.0, 5.0, 0.0, 10.0, 5.0]
  rate_velocity_hz:
    key: units.navigation.parameters.rate_velocity
    values: [0.0, 10.0, 5.0, 0.0, 10.0, 5.0]
  observer_k_n:
    key: units.allocation.parameters.k_n
    values: [2.0, 6.0, 6.0, 2.0, 6.0, 6.0]
plots:
  - {metric: rms_position_error_moving_m, x: rate_position_hz, by: controller}
  - {metric: max_pitch_error_after_commissioning_deg, x: rate_position_hz, by: controller}
