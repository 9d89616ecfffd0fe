# How far may the object lie from where the arm reaches, and how heavy may it be: the realistic arm mission
# (sampling_1kg_arm_realistic.yaml: BlueROV2 navigation 50 ms late, 0.1 m/s current) with the object
# displaced from its nominal NED position (4.757, 0, 5.706) m by up to 3.5 cm north and east and 2 cm
# down, and weighing 0.5-2 kg, while the arm's reference still reaches for the nominal position; under
# the adaptive controller and under the PID baseline (2 x 24 full missions, Latin hypercube).
name: arm_grasp
description: grasp success and tracking against the object's position error and mass, both controllers
grid:
  controller:                                   # the realistic adaptive mission and its PID twin
    key: base
    values: [../scenarios/sampling_1kg_arm_realistic.yaml, ../scenarios/sampling_1kg_arm_realistic_pid.yaml]
    labels: [adaptive, PID]
random:
  samples: 24
  seed: 16
  latin_hypercube: true
  axes:
    object_x_m: {key: units.manipulator.parameters.object_x, uniform: [4.722, 4.792], round: 0.001}
    object_y_m: {key: units.manipulator.parameters.object_y, uniform: [-0.035, 0.035], round: 0.001}
    object_z_m: {key: units.manipulator.parameters.object_z, uniform: [5.686, 5.726], round: 0.001}
    object_kg: {key: units.manipulator.parameters.object_mass, uniform: [0.5, 2.0], round: 0.01}
plots:
  - {metric: manipulator.manipulator.grasp_distance_m, x: object_x_m, by: controller, hline: 0.02}   # the tolerance
  - {metric: manipulator.manipulator.grasp_distance_m, x: object_y_m, by: controller, hline: 0.02}
  - {metric: max_heave_error_m, x: object_kg, by: controller}
