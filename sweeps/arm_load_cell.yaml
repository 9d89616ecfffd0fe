# Heavier objects on the arm with a base load cell (issue 18): the realistic arm mission with its load cell
# feeding the measured force F_c (scenarios/sampling_2p25kg_arm_load_cell.yaml) lifting 1, 2.25 or 3 kg at
# t = 71 s, under the adaptive controller and its PID twin, three seeds of the navigation noise
# (2 x 3 x 3 = 18 full missions). The Reach Alpha 5 is rated for 2 kg at full reach.
description: pick-up peak and worst pitch against the object's mass, the arm's wrench measured, both controllers
grid:
  controller:
    key: base
    values: [../scenarios/sampling_2p25kg_arm_load_cell.yaml, ../scenarios/sampling_2p25kg_arm_load_cell_pid.yaml]
    labels: [adaptive, PID]
  object_kg:
    key: units.manipulator.parameters.object_mass
    values: [1.0, 2.25, 3.0]
  seed:
    key: units.navigation.parameters.seed
    values: [1, 2, 3]
plots:
  - {metric: pickups.0.peak_heave_deviation_m, x: object_kg, by: controller, hline: 0.04}   # the 4 cm target
  - {metric: max_pitch_error_after_commissioning_deg, x: object_kg, by: controller, hline: 3.0}
