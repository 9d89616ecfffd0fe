# The sampling mission of section 4 (scenarios/sampling_1kg.yaml) in real time, hardware-in-the-loop
# style: the thruster bank is a DCP 1.0 slave in soft real time (its own clock; the master sends the
# inputs every step and uses the latest outputs, docs/hil.md), the master paced to the wall clock
# (docs/realtime.md). Start the slave first, from the repository's root (or on the device's computer):
#     python -m cosim serve thrusters --port 5555 --dcpx-out build/thrusters.dcpx
# then `python -m cosim run scenarios/sampling_1kg_dcp.yaml` (140 s of wall time).
description: >
  Reference path -> adaptive controller (eqs 19-31) -> state/disturbance observer (eqs 32-41) ->
  8 thrusters (eqs 13-16) -> vehicle (eqs 1-12), closed through the vehicle's eta and nu. The
  controller starts with no information (all U_i = 0); a 1 kg object is picked up at t = 71 s.
step: 0.01
stop: 140.0
mode: in-process                   # the local units in this process: the least work per step
real_time: {paced: true, overrun: continue}
algorithm:
  type: gauss-seidel
  order: [controller, allocation, thrusters, vehicle, reference]
units:
  reference:
    builtin: reference
  controller:
    builtin: controller
    inputs: {F_c_*: 0.0}            # no umbilical cable: the measured cable force F_c is zero
  allocation:
    builtin: observer
  thrusters:
    dcp: ../build/thrusters.dcpx           # written by `serve`
    host: 127.0.0.1
    port: 5555
    mode: srt
    hold_steps: 10                   # up to 10 steps without fresh outputs are held, then the run stops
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
