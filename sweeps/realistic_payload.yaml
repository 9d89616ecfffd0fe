# Heavier objects in the realistic loop (issue 18): the realistic 1 kg mission (BlueROV2 navigation 50 ms
# late, 0.1 m/s beam current) with 1, 2.25 or 3 kg picked up at t = 71 s, under the adaptive controller and
# under the PID baseline (2 x 3 = 6 full missions). The lumped payload stands for the object; the Reach
# Alpha 5 itself is rated for 2 kg at full reach (fmus/manipulator/alpha5.yaml), so 2.25 and 3 kg are
# beyond what the arm lifts there.
description: pick-up peak and worst pitch against the payload mass in the realistic loop, both controllers
grid:
  controller:
    key: base
    values: [../scenarios/sampling_1kg_realistic.yaml, ../scenarios/sampling_1kg_realistic_pid.yaml]
    labels: [adaptive, PID]
  payload_kg:
    key: events[vehicle.payload_mass].value
    values: [1.0, 2.25, 3.0]
plots:
  - {metric: pickups.0.peak_heave_deviation_m, x: payload_kg, by: controller, hline: 0.04}   # the 4 cm target
  - {metric: max_pitch_error_after_commissioning_deg, x: payload_kg, by: controller, hline: 3.0}
