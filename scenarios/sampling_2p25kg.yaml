# Figure 6's case: the sampling mission with a 2.25 kg object seized at t = 31 s. The path is the one
# of section 3.4 with a shorter approach, so that its pause at the pick-up point, [26, 46] s, holds t = 31 s.
description: >
  Reference path -> adaptive controller (eqs 19-31) -> state/disturbance observer (eqs 32-41) ->
  8 thrusters (eqs 13-16) -> vehicle (eqs 1-12), closed through the vehicle's eta and nu. The
  controller starts with no information (all U_i = 0); a 2.25 kg object is picked up at t = 31 s.
step: 0.01
stop: 120.0
algorithm:
  type: gauss-seidel
  order: [controller, allocation, thrusters, vehicle, reference]
units:
  reference:
    builtin: reference
    parameters: {hold_time: 4.0, approach_time: 22.0, pause_time: 20.0, retreat_time: 30.0}
  controller:
    builtin: controller
    inputs: {F_c_*: 0.0}            # no umbilical cable: the measured cable force F_c is zero
  allocation:
    builtin: observer
  thrusters:
    builtin: thrusters
  vehicle:
    builtin: vehicle
    parameters: {z_0: 2.0}          # starts at the path's upper starting point
    inputs: {F_c_*: 0.0, V_c_*: 0.0, F_m_*: 0.0, M_m_*: 0.0}  # no cable, still water, arm lumped in (no arm unit)
connections:
  - reference.*_r -> controller.*_r
  - reference.*_r_dot -> controller.*_r_dot
  - reference.*_r_ddot -> controller.*_r_ddot
  - vehicle.* -> controller.*
  - controller.tau_d_* -> allocation.tau_d_*
  - allocation.n_ref_* -> thrusters.n_ref_*
  - thrusters.tau_* -> vehicle.tau_*
events:
  - {at: 31.0, set: vehicle.payload_mass, value: 2.25}
output:
  record: [reference.*, controller.*, thrusters.f_*, thrusters.sat_*, thrusters.t_sat_*, vehicle.*]
