# sampling_1kg_realistic.yaml under Jacobi exchange, as libcosim and OMSimulator run it (every link of the
# loop one step late: 40 ms more around it), with the controller designed for that. The 1 kg mission as a
# real vehicle flies it: the controller sees the state through the
# navigation sensors of a BlueROV2 (sample rates, noise, quantisation; fmus/navigation/bluerov2_sensors.yaml)
# 50 ms late, and a 0.1 m/s sea current comes from the beam. The adaptive controller is designed for the
# latency it sees (docs/robustness.md); its bias law takes up the current's drag.
name: sampling_1kg_realistic_jacobi
description: >
  Reference path -> adaptive controller (eqs 19-31, designed for 120 ms on x y z and 70 ms on phi theta psi, bias law) -> observer ->
  8 thrusters -> vehicle in a 0.1 m/s current -> navigation sensors (bluerov2 preset, 50 ms latency)
  -> controller. A 1 kg object is picked up at t = 71 s.
step: 0.01
stop: 140.0
algorithm:
  type: jacobi
  order: [controller, allocation, thrusters, vehicle, navigation, reference]
units:
  reference:
    builtin: reference
  controller:
    builtin: controller
    inputs: {F_c_*: 0.0}            # no umbilical cable: the measured cable force F_c is zero
    parameters:                     # the realistic configuration (docs/robustness.md)
      "design_latency[1]": 0.12     # sampling_1kg_realistic's design + 20 ms (docs/robustness.md)
      "design_latency[2]": 0.12
      "design_latency[3]": 0.12
      "design_latency[4]": 0.07
      "design_latency[5]": 0.07
      "design_latency[6]": 0.07
      "K_v[5]": 6.0                 # pitch damping
      "Gamma_b[1]": 100.0           # bias law on the earth-frame forces (the current's drag)
      "Gamma_b[2]": 100.0
      "Gamma_b[3]": 100.0
      "dead_zone[1]": 0.004         # ~3.5 sigma of the sensor noise in nu_tilde low-passed at 0.5 rad/s
      "dead_zone[2]": 0.004
      "dead_zone[3]": 0.004
      "dead_zone[4]": 0.001
      "dead_zone[5]": 0.001
      "dead_zone[6]": 0.001
      dead_zone_bandwidth: 0.5
      sample_age: true              # predict over the link's 50 ms and Jacobi's 10 ms plus the age of each held sample
      "transport_latency[1]": 0.06  # (the prediction follows the sensor suite; design_latency schedules the gains)
      "transport_latency[2]": 0.06
      "transport_latency[3]": 0.06
      "transport_latency[4]": 0.06
      "transport_latency[5]": 0.06
      "transport_latency[6]": 0.06
      supervisor: true              # the safety net beyond the delay margin (docs/controller.md, section 10)
      "sup_tau_max[1]": 49.5        # demand limits: 45 % of the bank's capacity per DOF alone (110 110 156 N,
      "sup_tau_max[2]": 49.5        # 43 28 29 N m from its B and thrust curve): an instability shows in the
      "sup_tau_max[3]": 70.2        # demand before the thrusters saturate
      "sup_tau_max[4]": 19.4
      "sup_tau_max[5]": 12.6
      "sup_tau_max[6]": 13.1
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
