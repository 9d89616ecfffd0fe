# The same open-loop demand as thrust_observer.yaml, allocated statically (eqs 13-14), no observer.
# Swap back to the observer by changing `builtin: allocator` to `builtin: observer`.
description: >
  A demand profile of steps and ramps in surge, heave and yaw feeds the static allocation (eqs 13-14),
  whose rpm references drive the 8 thrusters; their generalised thrust B f moves the vehicle.
  Gauss-Seidel order: each unit sees its source's output of the same step. Without the observer's
  overdrive the drivers follow the steps with their own lag, and no thruster saturates.
step: 0.01
stop: 20.0
algorithm: {type: gauss-seidel, order: [allocation, thrusters, vehicle]}
units:
  allocation:
    builtin: allocator
    inputs: {tau_d_Y: 0.0, tau_d_K: 0.0}  # no sway or roll demand (the events set the rest)
  thrusters:
    builtin: thrusters
  vehicle:
    builtin: vehicle
    inputs: {payload_mass: 0.0, F_c_*: 0.0, V_c_*: 0.0, F_m_*: 0.0, M_m_*: 0.0}  # nothing picked up, no cable, still water, arm lumped in
connections:
  - allocation.n_ref_* -> thrusters.n_ref_*
  - thrusters.tau_* -> vehicle.tau_*
events:
  - {at: 1.0, set: allocation.tau_d_X, value: 10.0}
  - {at: 1.0, set: allocation.tau_d_Z, value: -5.0}
  - {at: 4.0, set: allocation.tau_d_N, value: 1.0}
  - {at: 6.0, ramp: allocation.tau_d_X, to: -7.5, duration: 2.0}
  - {at: 9.0, set: allocation.tau_d_N, value: -1.0}
  - {at: 12.0, set: allocation.tau_d_M, value: 0.75}
  - {at: 14.0, set: allocation.tau_d_Z, value: 2.5}
  - {at: 16.0, set: allocation.tau_d_X, value: 0.0}
output:
  record: [allocation.n_ref_*, thrusters.*, vehicle.*]
