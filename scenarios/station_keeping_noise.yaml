# One hour of station keeping with the bluerov2 navigation noise: the adaptive controller in its
# realistic configuration (sampling_1kg_realistic.yaml) holds a fixed pose; its U_i must stay bounded.
description: >
  Reference hold (no path motion) -> adaptive controller (realistic configuration) -> observer ->
  8 thrusters -> vehicle -> navigation sensors (bluerov2 preset, 50 ms latency) -> controller, 1 hour.
step: 0.01
stop: 3600.0
algorithm:
  type: gauss-seidel
  order: [controller, allocation, thrusters, vehicle, navigation, reference]
# the sensor suite the controller and observer are designed for: the navigation unit's rates and latencies
# (cosim/sensors.py): the controller predicts over each fix's latency and age (sample_age, transport_latency),
# schedules its gains for the fixes' mean latency (design_latency) and sizes its dead zone to their noise
# (dead_zone); the observer's k_n follows the rates
sensors: navigation
units:
  reference:
    builtin: reference
    parameters: {hold_time: 7200.0}   # the path's first motion starts after the run
  controller:
    builtin: controller
    inputs: {F_c_*: 0.0}            # no umbilical cable: the measured cable force F_c is zero
    parameters:                     # the realistic configuration (docs/robustness.md)
      "K_p[1]": 1.5                 # x, y, z: stiffer position rows (docs/robustness.md, "precision behind the net")
      "K_p[2]": 1.5
      "K_p[3]": 1.5
      "K_p[5]": 1.3                 # pitch: stiffer, with more damping
      "K_v[5]": 8.0
      "Gamma_b[1]": 100.0           # bias law on the earth-frame forces (the current's drag)
      "Gamma_b[2]": 100.0
      "Gamma_b[3]": 100.0
      dead_zone_bandwidth: 0.5
      supervisor: true              # the safety net beyond the delay margin (docs/controller.md, section 10)
      "sup_tau_max[1]": 88.2        # demand limits: 80 % of the bank's capacity in each DOF alone (110 110 156 N,
      "sup_tau_max[2]": 88.2        # 34.0 18.7 29.4 N m: ThrusterData.capacity_per_dof); the demand sums
      "sup_tau_max[3]": 124.7       # |F_k| / limit_k, which bounds every thruster's load by 80 % of its limit
      "sup_tau_max[4]": 27.2
      "sup_tau_max[5]": 15.0
      "sup_tau_max[6]": 23.6
  allocation:
    builtin: observer
  thrusters:
    builtin: thrusters
  vehicle:
    builtin: vehicle
    parameters: {z_0: 2.0}
    inputs: {payload_mass: 0.0, F_c_*: 0.0, V_c_*: 0.0, F_m_*: 0.0, M_m_*: 0.0}  # nothing picked up, no cable, still water, arm lumped in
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
  interval: 1.0
  record: [reference.*, controller.*, thrusters.sat_*, thrusters.t_sat_*, vehicle.*]
