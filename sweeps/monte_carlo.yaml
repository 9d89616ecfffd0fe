# The adaptive controller over a distribution of pick-ups: 200 missions with a random payload mass, a
# grip point off its nominal place (x_p 0.45 m, z_p 0.3 m ahead of and below O'), and a pick-up time
# anywhere in the pause at the pick-up point ([60, 80] s), drawn as a Latin hypercube with a fixed seed.
# Add a grid axis `units.controller.builtin: [controller, pid]` to run the PID on the same draws.
description: 200 random pick-ups (mass, grip point, time) under the adaptive controller
base: ../scenarios/sampling_1kg.yaml
random:
  samples: 200
  seed: 2026
  latin_hypercube: true
  axes:
    payload_kg: {key: "events[vehicle.payload_mass].value", uniform: [0.25, 2.5]}
    grip_x_m: {key: units.vehicle.parameters.x_p, normal: [0.45, 0.03], clip: [0.35, 0.55]}
    grip_z_m: {key: units.vehicle.parameters.z_p, normal: [0.3, 0.03], clip: [0.2, 0.4]}
    pickup_s: {key: "events[vehicle.payload_mass].at", uniform: [61.0, 79.0], round: 0.01}  # on the 10 ms step grid
plots:
  - {metric: pickups.0.peak_heave_deviation_m, x: payload_kg, hline: 0.04}
  - {metric: pickups.0.peak_pitch_deviation_deg, x: grip_x_m}
