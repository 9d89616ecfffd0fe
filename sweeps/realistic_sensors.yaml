# Precision against the sensor suite (issue 30): the realistic 1 kg mission with the navigation unit's
# position, depth and velocity groups sampled every step (100 Hz, white noise of the same sigma, no hold),
# at 20 Hz, at 10 Hz (the bluerov2 preset) or at 5 Hz (held), under the adaptive controller and under the PID
# baseline (8 full missions, the axes zipped: each controller with each suite). Nothing else changes: the
# scenarios' `sensors: navigation` gives the controller's latency design and dead zone and the observer's
# k_n for each suite (cosim/sensors.py; docs/robustness.md, "Settings that follow the sensors").
description: tracking against the position and velocity sample rate, both controllers
combine: zip
grid:
  controller:
    key: base
    values: [../scenarios/sampling_1kg_realistic.yaml, ../scenarios/sampling_1kg_realistic.yaml,
             ../scenarios/sampling_1kg_realistic.yaml, ../scenarios/sampling_1kg_realistic.yaml,
             ../scenarios/sampling_1kg_realistic_pid.yaml, ../scenarios/sampling_1kg_realistic_pid.yaml,
             ../scenarios/sampling_1kg_realistic_pid.yaml, ../scenarios/sampling_1kg_realistic_pid.yaml]
    labels: [adaptive, adaptive, adaptive, adaptive, PID, PID, PID, PID]
  rate_position_hz:                             # 0: every communication step (100 Hz)
    key: units.navigation.parameters.rate_position
    values: [0.0, 20.0, 10.0, 5.0, 0.0, 20.0, 10.0, 5.0]
  rate_depth_hz:
    key: units.navigation.parameters.rate_depth
    values: [0.0, 20.0, 10.0, 5.0, 0.0, 20.0, 10.0, 5.0]
  rate_velocity_hz:
    key: units.navigation.parameters.rate_velocity
    values: [0.0, 20.0, 10.0, 5.0, 0.0, 20.0, 10.0, 5.0]
plots:
  - {metric: rms_position_error_moving_m, x: rate_position_hz, by: controller}
  - {metric: max_pitch_error_after_commissioning_deg, x: rate_position_hz, by: controller}
