# How much measurement latency before the loop loses its bound (docs/robustness.md; the sweep of
# scripts/sweep_latency.py): the realistic 1 kg mission (BlueROV2 sensors, 0.1 m/s beam current) with the
# navigation unit's transport delay from 0 to 120 ms, adaptive controller and PID twin (18 missions).
description: tracking against the navigation unit's latency, both controllers
grid:
  controller:                                   # the realistic scenarios differ in more than the unit
    key: base                                   # (the adaptive one is designed for the latency), so
    values: [../scenarios/sampling_1kg_realistic.yaml, ../scenarios/sampling_1kg_realistic_pid.yaml]
    labels: [adaptive, PID]                     # the base scenario itself is the axis
  latency_s:
    key: units.navigation.parameters.latency
    values: [0.0, 0.02, 0.04, 0.05, 0.06, 0.07, 0.08, 0.1, 0.12]
plots:
  - {metric: max_heave_error_m, x: latency_s, by: controller, hline: 0.03}   # bounded: <= 3 cm (issue 8)
  - {metric: rms_position_error_moving_m, x: latency_s, by: controller}
