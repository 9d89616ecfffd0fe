# The realistic arm mission (sampling_1kg_arm_realistic_pid.yaml: BlueROV2 navigation 50 ms late, a 0.1 m/s
# beam current on hull and links) lifting 2.25 kg, above the Reach Alpha 5's rated 2 kg at full reach
# (fmus/manipulator/alpha5.yaml). A six-axis load cell under the arm's base measures the arm's wrench on
# the vehicle (50 ms late, with noise) and feeds the controller's measured-force channel F_c of eq (24),
# low-passed at 15 rad/s, below the arm's own dynamics (docs/manipulator.md, "The load cell").
# The controller still knows no mass: it measures a wrench.
description: >
  Reference path -> PID baseline -> observer -> 8 thrusters -> vehicle without the arm
  <-> manipulator (Reach Alpha 5: servos, Newton-Euler dynamics on the moving vehicle, grasp) <- arm
  reference (stow, deploy, reach, grip at 71 s, lift, stow). The 2.25 kg object lies where the path's
  pick-up pose puts the jaw. Navigation: bluerov2 preset, 50 ms latency; current 0.1 m/s east. The arm's base load cell feeds F_c.
step: 0.01
stop: 140.0
algorithm:
  type: gauss-seidel
  order: [controller, allocation, thrusters, manipulator, vehicle, navigation, arm_reference, reference]
# the sensor suite the observer is designed for: its k_n follows the navigation unit's rates (cosim/sensors.py)
sensors: navigation
units:
  reference:
    builtin: reference
  controller:
    builtin: pid
    parameters: {F_c_bandwidth: 15.0}   # the measured wrench low-passed below the arm's dynamics
  allocation:
    builtin: observer
  thrusters:
    builtin: thrusters
  vehicle:
    builtin: vehicle_no_arm
    parameters: {z_0: 2.0}          # starts at the path's upper starting point
    inputs: {F_c_*: 0.0, V_c_*: 0.0, V_c_E: 0.1, payload_mass: 0.0}  # current from the beam; no cable; the object is the arm's
  manipulator:
    builtin: manipulator
    parameters:                     # the object lies at its default NED position (object_x, _y, _z)
      object_mass: 2.25
      load_cell_latency: 0.05         # the same link as the navigation fixes
      load_cell_sigma_force: 0.5      # assumed noise of a small six-axis cell (not a datasheet value)
      load_cell_sigma_moment: 0.05
    inputs: {V_c_*: 0.0, V_c_E: 0.1,  # the same current on the links
             q_set_*: 0.0, qd_set_*: 0.0, qdd_set_*: 0.0}  # unused: the servos drive the joints (joint_drive 0)
  arm_reference:
    builtin: arm_reference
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
  - vehicle.* -> manipulator.*
  - arm_reference.* -> manipulator.*
  - manipulator.F_* -> vehicle.F_m_*
  - manipulator.M_m_* -> vehicle.M_m_*
  - manipulator.F_meas_* -> controller.F_c_*   # the load cell as the measured force of eq (24)
output:
  record: [reference.*, controller.*, thrusters.f_*, thrusters.sat_*, thrusters.t_sat_*, vehicle.*, manipulator.*]
