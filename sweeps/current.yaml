# The realistic 1 kg mission (BlueROV2 sensors 50 ms late) in a beam sea current from still water to
# 0.3 m/s (the vehicle's V_c_E input, NED), adaptive controller and PID twin (14 missions).
description: tracking against the speed of a beam current, both controllers
grid:
  controller:
    key: base
    values: [../scenarios/sampling_1kg_realistic.yaml, ../scenarios/sampling_1kg_realistic_pid.yaml]
    labels: [adaptive, PID]
  current_m_s:
    key: units.vehicle.inputs.V_c_E
    range: [0.0, 0.3, 0.05]
plots:
  - {metric: max_horizontal_error_m, x: current_m_s, by: controller}
  - {metric: thrusters.time_any_saturated_s, x: current_m_s, by: controller}
