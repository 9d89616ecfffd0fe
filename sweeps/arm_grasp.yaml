# How far may the object lie from where the arm reaches, and how heavy may it be: the realistic arm mission
# (sampling_1kg_arm_realistic.yaml: BlueROV2 navigation 50 ms late, 0.1 m/s current) with the object
# displaced sideways (east) from its nominal NED position (4.757, 0, 5.706) m by 0 to 35 mm, weighing 0.5,
# 1 or 2 kg, while the arm's reference still reaches for the nominal position (the grasp tolerance is
# 20 mm); under the adaptive controller and under the PID baseline (2 x 8 x 3 = 48 full missions).
description: grasp success and tracking against the object's position error and mass, both controllers
grid:
  controller:                                   # the realistic adaptive mission and its PID twin
    key: base
    values: [../scenarios/sampling_1kg_arm_realistic.yaml, ../scenarios/sampling_1kg_arm_realistic_pid.yaml]
    labels: [adaptive, PID]
  object_error_m:                               # the object's east offset from where the arm reaches
    key: units.manipulator.parameters.object_y
    range: [0.0, 0.035, 0.005]
  object_kg:
    key: units.manipulator.parameters.object_mass
    values: [0.5, 1.0, 2.0]
plots:
  - {metric: manipulator.manipulator.grasp_distance_m, x: object_error_m, by: controller, hline: 0.02}   # the tolerance
  - {metric: pickups.0.peak_heave_deviation_m, x: object_kg, by: controller}
  - {metric: max_heave_error_m, x: object_error_m, by: controller}
