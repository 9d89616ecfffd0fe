# The baseline: sampling_1kg.yaml with the fixed-gain PID controller in place of the adaptive one
# (the same K_p and K_v; the integral gain is the PID's own, see docs/controller.md).
description: >
  Reference path -> PID baseline controller -> state/disturbance observer (eqs 32-41) ->
  8 thrusters (eqs 13-16) -> vehicle (eqs 1-12), closed through the vehicle's eta and nu.
  A 1 kg object is picked up at t = 71 s.
step: 0.01
stop: 140.0
algorithm:
  type: gauss-seidel
  order: [controller, allocation, thrusters, vehicle, reference]
units:
  reference:
    builtin: reference
  controller:
    builtin: pid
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
  - {at: 71.0, set: vehicle.payload_mass, value: 1.0}
output:
  record: [reference.*, controller.*, thrusters.f_*, thrusters.sat_*, thrusters.t_sat_*, vehicle.*]
