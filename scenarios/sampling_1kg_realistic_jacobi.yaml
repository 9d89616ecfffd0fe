# sampling_1kg_realistic.yaml under Jacobi exchange, as libcosim and OMSimulator run it (every link of the
# loop one step late: 40 ms more around it), with the controller designed for that. The 1 kg mission as a
# real vehicle flies it: the controller sees the state through the
# navigation sensors of a BlueROV2 (sample rates, noise, quantisation; fmus/navigation/bluerov2_sensors.yaml)
# 50 ms late, and a 0.1 m/s sea current comes from the beam. The adaptive controller is designed for the
# latency it sees (docs/robustness.md); its bias law takes up the current's drag.
description: >
  Reference path -> adaptive controller (eqs 19-31, designed for 120 ms on x y z and 70 ms on phi theta psi, bias law) -> observer ->
  8 thrusters -> vehicle in a 0.1 m/s current -> navigation sensors (bluerov2 preset, 50 ms latency)
  -> controller. A 1 kg object is picked up at t = 71 s.
step: 0.01
stop: 140.0
algorithm:
  type: jacobi
  order: [controller, allocation, thrusters, vehicle, navigation, reference]
# the sensor suite the controller and observer are designed for: the navigation unit's rates and latencies
# (cosim/sensors.py): the controller predicts over each fix's latency and age (sample_age, transport_latency),
# schedules its gains for the fixes' mean latency (design_latency) and sizes its dead zone to their noise
# (dead_zone); the observer's k_n follows the rates
sensors: navigation
units:
  reference:
    builtin: reference
  controller:
    builtin: controller
    inputs: {F_c_*: 0.0}            # no umbilical cable: the measured cable force F_c is zero
    parameters:                     # the realistic configuration (docs/robustness.md)
      "K_v[5]": 6.0                 # pitch damping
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
