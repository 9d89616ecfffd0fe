# How large a payload before the pick-up disturbs the vehicle too much: the 1 kg mission with 0 to 3 kg
# picked up at t = 71 s, under the adaptive controller and under the PID baseline (26 full missions).
description: pick-up peak heave deviation and worst pitch error against the payload mass, both controllers
base: ../scenarios/sampling_1kg.yaml
grid:
  controller:                                   # which unit implements the controller's role
    key: units.controller.builtin
    values: [controller, pid]
    labels: [adaptive, PID]
  payload_kg:
    key: events[vehicle.payload_mass].value
    range: [0.0, 3.0, 0.25]
plots:
  - {metric: pickups.0.peak_heave_deviation_m, x: payload_kg, by: controller, hline: 0.04}   # the 4 cm target
  - {metric: max_pitch_error_after_commissioning_deg, x: payload_kg, by: controller}
