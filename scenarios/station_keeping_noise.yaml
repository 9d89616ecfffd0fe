# One hour of station keeping with the bluerov2 navigation noise: the adaptive controller in its
# realistic configuration (sampling_1kg_realistic.yaml) holds a fixed pose; its U_i must stay bounded.
name: station_keeping_noise
description: >
  Reference hold (no path motion) -> adaptive controller (realistic configuration) -> observer ->
  8 thrusters -> vehicle -> navigation sensors (bluerov2 preset, 50 ms latency) -> controller, 1 hour.
step: 0.01
stop: 3600.0
algorithm:
  type: gauss-seidel
  order: [controller, allocation, thrusters, vehicle, navigation, reference]
units:
  reference:
    builtin: reference
    parameters: {hold_time: 7200.0}   # the path's first motion starts after the run
  controller:
    builtin: controller
    parameters: {latency: 0.1, "K_v[4]": 8.0, "K_v[5]": 8.0, "K_v[6]": 8.0,
                 "Gamma_b[1]": 100.0, "Gamma_b[2]": 100.0, "Gamma_b[3]": 100.0,
                 dead_zone: 0.01, leakage: 0.002}
  allocation:
    builtin: observer
  thrusters:
    builtin: thrusters
  vehicle:
    builtin: vehicle
    parameters: {z_0: 2.0}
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
output:
  file: results/station_keeping_noise.csv
  interval: 1.0
  record: [reference.*, controller.*, thrusters.sat_*, thrusters.t_sat_*, vehicle.*]
