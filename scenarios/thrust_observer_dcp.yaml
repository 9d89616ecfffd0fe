# scenarios/thrust_observer.yaml with the thruster bank served over DCP 1.0 (NRT, lockstep): start the
# slave first, from the repository's root:
#     python -m cosim serve thrusters --port 5555 --dcpx-out build/thrusters.dcpx
# then `python -m cosim run scenarios/thrust_observer_dcp.yaml --in-process`; the CSV is bit-identical to
# the local run's (tests/dcp/test_dcp_run.py). docs/hil.md describes the protocol.
description: >
  A demand profile of steps and ramps in surge, heave and yaw feeds the state/disturbance observer
  (eqs 32-41), whose rpm references drive the 8 thrusters; their generalised thrust B f moves the
  vehicle. Gauss-Seidel order: each unit sees its source's output of the same step. The observer
  overdrives the drivers at each step of the demand; the first, surge 10 N with heave -5 N at t = 1 s,
  puts thrusters 3 and 4 at their reverse limit (-3465 rpm) in the step after it (0.01 s, the run's only
  saturation); the later, smaller steps stay within the limits (larger ones saturate for longer).
step: 0.01
stop: 20.0
algorithm: {type: gauss-seidel, order: [allocation, thrusters, vehicle]}
units:
  allocation:
    builtin: observer
    inputs: {tau_d_Y: 0.0, tau_d_K: 0.0}  # no sway or roll demand (the events set the rest)
  thrusters:
    dcp: ../build/thrusters.dcpx
    host: 127.0.0.1
    port: 5555
    mode: nrt
    hold_steps: 2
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
