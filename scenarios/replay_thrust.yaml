# Hardware-in-the-loop playback: a recorded thrust log drives the vehicle (docs/replay.md).
description: >
  The generalised thrust B f that the thruster bank gave in scenarios/thrust_observer.yaml, logged at
  20 Hz (data/thrust_observer_log.csv: the columns thrusters.tau_* of that run's results, 6 digits),
  replayed into the vehicle alone: the vehicle flies that run's surge, heave and yaw manoeuvres without
  observer or thrusters. Linear hold between the samples; Gauss-Seidel, the log first, so that the
  vehicle steps with the thrust at the end of each step as the bank gave it.
step: 0.01
stop: 20.0
algorithm: {type: gauss-seidel}
units:
  log:
    replay: data/thrust_observer_log.csv
    hold: linear
    units: {thrusters.tau_X: N, thrusters.tau_Y: N, thrusters.tau_Z: N,
            thrusters.tau_K: N.m, thrusters.tau_M: N.m, thrusters.tau_N: N.m}
  vehicle:
    builtin: vehicle
    inputs: {payload_mass: 0.0, F_c_*: 0.0, V_c_*: 0.0, F_m_*: 0.0, M_m_*: 0.0}  # nothing picked up, no cable, still water, arm lumped in
connections:
  - log.thrusters.tau_* -> vehicle.tau_*
output:
  record: [log.*, vehicle.*]
