# The PID twin of sampling_1kg_realistic_jacobi.yaml (Jacobi exchange) (same sensors, latency and current): the controller sees the state through the
# navigation sensors of a BlueROV2 (sample rates, noise, quantisation; fmus/navigation/bluerov2_sensors.yaml)
# 50 ms late, and a 0.1 m/s sea current comes from the beam. The adaptive controller is configured for
# that latency (docs/robustness.md).
description: >
  Reference path -> PID baseline -> observer ->
  8 thrusters -> vehicle in a 0.1 m/s current -> navigation sensors (bluerov2 preset, 50 ms latency)
  -> controller. A 1 kg object is picked up at t = 71 s.
step: 0.01
stop: 140.0
algorithm:
  type: jacobi
  order: [controller, allocation, thrusters, vehicle, navigation, reference]
# the sensor suite the observer is designed for: its k_n follows the navigation unit's rates (cosim/sensors.py)
sensors: navigation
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
    inputs: {V_c_*: 0.0, V_c_E: 0.1, F_c_*: 0.0, F_m_*: 0.0, M_m_*: 0.0}  # current from the beam (NED, m/s); no cable; arm lumped in
  navigation:
    builtin: navigation
    parameters: {preset: bluerov2, latency: 0.05, seed: 1}
connections:
  - reference.*_r -> controller.*_r
  - reference.*_r_dot -> controller.*_r_dot
  - reference.*_r_ddot -> controller.*_r_ddot
  - vehicle.* -> navigation.*_true
  - navigation.* -> controller.*
  - controller.tau_d_* -> allocation.tau_d_*
  - allocation.n_ref_* -> thrusters.n_ref_*
  - thrusters.tau_* -> vehicle.tau_*
events:
  - {at: 71.0, set: vehicle.payload_mass, value: 1.0}
output:
  record: [reference.*, controller.*, thrusters.f_*, thrusters.sat_*, thrusters.t_sat_*, vehicle.*]
